"""A policy as a planner: a trained agent (or any function of the env's
observation) run under the rules of the built-in methods.

``PolicyPlanner(policy)`` is a Python planner (:mod:`uavsearch.planners`):
each step it builds the env's observation and action masks from the planner's
view with the env's own code (the core's ``env::observe`` and ``env::masks``,
the very functions :class:`~uavsearch.env.SearchEnv` steps with), asks the
policy for one control per UAV, and resolves them UAV after UAV as an env
step does (``env::requested_controls``). So, for a policy whose actions
depend on the observation alone, an episode of the env on world seed ``s``
and the mission of the planner on seed ``s`` are one run: same moves, same
targets found at the same steps (``tests/test_policy.py`` checks it per
seed). In a sweep the planner's results sit beside CSMTPE's. (The planner is
not asked at steps where no UAV searches.)

The policy is either

- an object with ``predict`` (Stable-Baselines3's models):
  ``policy.predict(obs, action_masks=mask, deterministic=deterministic)``
  (``action_masks`` only if its ``predict`` takes it, as MaskablePPO's does),
  the first item of what it returns is the action;
- or a callable ``policy(obs, mask)`` returning the action; it also gets
  ``deterministic=`` if it takes that keyword.

With ``observation="central"`` (the Gymnasium env's layout) ``obs`` is float32
(3 + N_U, N_y, N_x), ``mask`` is bool (N_U * 9), as ``SearchEnv.action_masks()``
gives it, and the action is N_U controls. With ``observation="agents"`` (the
PettingZoo env's, ``window`` its local view) the policy is asked once per live
agent, with that agent's ``{"observation", "action_mask"}`` entry and its mask
(int8, 9), and returns one control.

A stochastic policy (``deterministic=False``) with ``set_random_seed`` (SB3's
models) is seeded with the run's seed in ``reset``, so a run repeats.
"""

from __future__ import annotations

import hashlib
import inspect
import numbers
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from .._core import PlannerError
from ..planners import MissionView
from ..scenario import Scenario
from .spaces import CHOICES, DEFAULTS, check_window

LAYOUTS = ("central", "agents")  # the order of the message below; the core's CHOICES["layout"] has the same names
INVALID_ACTIONS = CHOICES["invalid_action"]


def checkpoint_fingerprint(path: str | Path) -> str:
    """``sha256:<hex>`` of a file's bytes (a saved model): what a planner that
    loads it gives as its fingerprint, so that runs of another checkpoint are
    never taken for this one's."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return f"sha256:{h.hexdigest()}"


def _takes(fn: Callable, name: str) -> bool:
    try:
        params = inspect.signature(fn).parameters
    except (TypeError, ValueError):
        return False
    return name in params or any(p.kind is inspect.Parameter.VAR_KEYWORD for p in params.values())


class PolicyPlanner:
    """A planner that asks ``policy`` for the env's actions (see the module).

    ``name`` labels the method in results (default: the policy's class or
    function name); ``fingerprint`` (e.g. :func:`checkpoint_fingerprint` of its
    checkpoint) is part of :meth:`fingerprint`, with the wrapper's own settings.
    ``invalid_action`` as the envs': ``"stay"`` (a masked request stays) or
    ``"raise"`` (an error naming the step and UAV). ``maps`` as the PettingZoo
    env's, for ``observation="agents"`` with ``[comms]``: ``"own"`` (each agent
    its own maps, the default) or ``"shared"``.
    """

    def __init__(self, policy: Any, observation: str = "central", *, window: int | None = None,
                 deterministic: bool = True, invalid_action: str = DEFAULTS["invalid_action"], name: str | None = None,
                 fingerprint: str | None = None, maps: str = DEFAULTS["maps"]):
        if observation not in LAYOUTS:
            raise PlannerError(f"observation = {observation!r}: must be \"central\" (SearchEnv) or \"agents\" "
                               "(the PettingZoo env)")
        if window is not None and (observation != "agents" or isinstance(window, bool)
                                   or not isinstance(window, numbers.Integral) or window < 0):
            raise PlannerError(f"window = {window!r}: a local view is an integer >= 0, for observation=\"agents\" only")
        if maps not in CHOICES["maps"]:
            raise PlannerError(f"maps = {maps!r}: must be \"own\" (each agent's own maps with [comms]) or \"shared\"")
        if maps != DEFAULTS["maps"] and observation != "agents":
            raise PlannerError(f"maps = {maps!r}: whose maps an agent sees, for observation=\"agents\" only")
        if invalid_action not in INVALID_ACTIONS:
            raise PlannerError(f"invalid_action = {invalid_action!r}: must be \"stay\" or \"raise\"")
        if not isinstance(deterministic, bool):
            raise PlannerError(f"deterministic = {deterministic!r}: must be True or False")
        predict = getattr(policy, "predict", None)
        if not callable(predict) and not callable(policy):
            raise PlannerError(f"policy: a {type(policy).__name__} is neither callable nor has predict()")
        self.policy = policy
        self.observation = observation
        self.window = None if window is None else int(window)
        self.maps = maps
        self.deterministic = deterministic
        self.invalid_action = invalid_action
        self.name = name or getattr(policy, "__name__", None) or type(policy).__name__
        self._fingerprint = fingerprint
        if callable(predict):
            masks = _takes(predict, "action_masks")
            self._ask = lambda obs, mask: predict(obs, **({"action_masks": mask} if masks else {}),
                                                  deterministic=deterministic)[0]
        else:
            kw = {"deterministic": deterministic} if _takes(policy, "deterministic") else {}
            self._ask = lambda obs, mask: policy(obs, mask, **kw)

    def fingerprint(self) -> str:
        """What, besides this module's source, decides the runs: the wrapper's
        settings and the policy's own fingerprint (its checkpoint's hash)."""
        own = f" {self._fingerprint}" if self._fingerprint else ""
        maps = f", maps={self.maps}" if self.maps != DEFAULTS["maps"] else ""  # the default leaves earlier runs' keys as they were
        return (f"PolicyPlanner(observation={self.observation}, window={self.window}, "
                f"deterministic={self.deterministic}, invalid_action={self.invalid_action}{maps}){own}")

    def reset(self, scenario: Scenario, seed: int) -> None:
        if self.observation == "agents":
            check_window(scenario, self.window, scenario.n_uavs)
        seeder = getattr(self.policy, "set_random_seed", None)
        if not self.deterministic and callable(seeder):
            seeder(int(seed) % 2**32)

    def plan(self, view: MissionView) -> list[int]:
        masks = view.env_masks()
        n = masks.shape[0]
        if self.observation == "central":
            obs = view.env_observation("central")
            requested = self._controls(self._ask(obs, masks.reshape(-1).astype(bool)), n, view)
        else:
            obs = view.env_observation("agents", self.window, self.maps)
            requested = [8] * n
            for i, left in enumerate(view.left):
                if not left:  # the env's live agents
                    entry = {"observation": obs[i], "action_mask": masks[i]}
                    requested[i] = self._controls(self._ask(entry, masks[i]), 1, view, uav=i)[0]
        return view.requested_controls(requested, self.invalid_action)

    def _controls(self, out: Any, n: int, view: MissionView, uav: int | None = None) -> list[int]:
        """The policy's action as n integer controls, or a one-line error naming the step (and UAV)."""
        a = np.asarray(out)
        who = f"step {view.step}: policy {self.name}"
        if a.dtype.kind not in "iu" or a.size != n:
            raise PlannerError(f"{who} returned {a.dtype} of shape {a.shape}: expected {n} integer control(s) in [0, 8]")
        values = a.reshape(-1)
        for i, u in enumerate(values):
            if not 0 <= u <= 8:
                raise PlannerError(f"{who}: control {u} for UAV {i if uav is None else uav} is out of range: "
                                   "must be an integer in [0, 8]")
        return [int(u) for u in values]
