"""What the envs share: options, observation layout, rewards and episode ends.

**Observations** are float32, channels first, ``(C, H, W)``, one pixel per
mission cell, row 0 at y = 0 (``row = y // L_U``, ``col = x // L_U``; draw
with ``origin="lower"``). Values lie in [0, 1].

Per agent (:func:`uavsearch.env.parallel_env`), ``observation`` has C = 5
channels over the whole mission grid (H, W = N_y, N_x):

====  =========  ======================================================
 ch   name       content
====  =========  ======================================================
 0    existence  P(T_rc), the probability that the cell holds a target (Eq 7)
 1    certainty  chi, the certainty map (Eq 14-15)
 2    response   psi, the detection response map (Eq 16-18)
 3    self       1 at this UAV's cell
 4    others     1 at each other UAV's cell
====  =========  ======================================================

With ``window=r`` each agent sees the (2r + 1) x (2r + 1) cells centred on
it, and a sixth channel ``inside`` (1 inside the area, 0 outside, where the
other channels are 0). Beside ``observation`` is ``action_mask`` (int8, 9).

With ``[comms]`` (docs/comms.md) channels 0-2 are the agent's own maps and
channel 4 holds the others where it last heard of them: a partially
observed task. ``maps="shared"`` gives every agent the shared maps (every
reading at once) and the others' true cells instead, as without ``[comms]``;
the missions are the same either way (only the observation changes).

Centralised (:class:`uavsearch.env.SearchEnv`): C = 3 + N_U channels, the
three maps and then one per UAV with 1 at its cell; the masks are in
``info["action_mask"]`` (N_U, 9) and ``env.action_masks()``.

**Forms** (``observation=``): ``"dict"`` (the array and ``action_mask``; the
ParallelEnv's default), ``"box"`` (the float32 array alone, the mask in
``info["action_mask"]``; the Gymnasium env's default) and ``"image"`` (as
``"box"``, uint8 ``round(255 v)``, :func:`to_image`), for tools that take a
Box (SuperSuit) or an 8-bit image (SB3's ``CnnPolicy``).

**Actions**: the nine controls of :mod:`uavsearch.world`. The mask marks the
legal ones: inside the grid and off the cells other UAVs hold now (the
core's ``Grid::legal_controls``). Requests are resolved UAV after UAV: a
request is applied if it is legal after the earlier UAVs' moves, otherwise
the UAV stays (``invalid_action="stay"``, the default); with
``invalid_action="raise"`` a masked request is an error naming the agent. A
tracking UAV (one that has found a target) follows its target as Table 2
says: its mask is stay alone and its action is ignored.

**Rewards** (the team's, every agent gets it): with ``reward="found"`` (the
default) ``reward_found`` (1) per target found in the step; with
``reward="information"`` the drop over the step of the existence map's
uncertainty, the sum over the mission cells of the binary entropy of
P(T_rc), ``-p ln p - (1 - p) ln(1 - p)``, in nats (docs/assumptions.md);
either minus ``false_lock_penalty`` (0) per false lock, minus
``step_penalty`` (0) per step. **Termination**: every target found.
**Truncation**: the step limit (``steps``, default the scenario's 100).

**info**: ``found`` and ``false_locks`` (totals), ``tracking`` (the target a UAV
tracks, or -1: it searches), ``state`` ("searching" or "tracking") per agent,
``step``.
"""

from __future__ import annotations

import math
import numbers
from typing import Any

import numpy as np

from gymnasium import spaces

from .. import _core
from .._core import UavSearchError
from ..scenario import Scenario, load_scenario

AGENT_CHANNELS = ("existence", "certainty", "response", "self", "others")


def scenario_of(scenario: str | Scenario | None, options: dict[str, Any] | None) -> Scenario:
    if options is not None and not isinstance(options, dict):
        raise EnvError(f"options: expected a dict of scenario fields, e.g. {{'sensing.p_false': 0.02}}, "
                       f"got {type(options).__name__}")
    s = load_scenario(scenario) if isinstance(scenario, (str, type(None))) else scenario
    if not isinstance(s, Scenario):
        raise TypeError(f"scenario: expected a preset name, a .toml file or a Scenario, got {type(s).__name__}")
    return s.replace(**options) if options else s


def _number(name: str, v: Any) -> float:
    """A reward option: a finite real number (not a boolean, a string or NaN)."""
    try:
        ok = not isinstance(v, (bool, np.bool_)) and isinstance(v, numbers.Real) and math.isfinite(float(v))
    except OverflowError:  # an integer beyond any float
        ok = False
    if not ok:
        raise EnvError(f"{name} = {str(v)[:40]} is out of range: must be a finite number")
    return float(v)


#: The env options' defaults, defined once in the core (``EnvOptions::default``):
#: the envs' keywords take them from here.
DEFAULTS: dict[str, Any] = _core.env_defaults()

#: Every named choice of the env options, {keyword: names} (the core's ``env::names``):
#: ``reward`` (targets found, or the information gained), ``maps`` (whose maps an
#: agent observes with [comms]), ``invalid_action``, ``layout``, ``autoreset``.
CHOICES: dict[str, tuple[str, ...]] = {k: tuple(v) for k, v in _core.env_choices().items()}
REWARDS = CHOICES["reward"]
MAPS = CHOICES["maps"]


def _choice(name: str, v: Any) -> str:
    if not isinstance(v, str) or v not in CHOICES[name]:
        allowed = " or ".join('"' + c + '"' for c in CHOICES[name])
        raise EnvError(f"{name} = {v!r} is not known: must be {allowed}")
    return v


def core_options(steps, window, reward_found, false_lock_penalty, step_penalty, invalid_action,
                 reward=DEFAULTS["reward"], maps=DEFAULTS["maps"]) -> _core.EnvOptions:
    """The core's options of an env, each checked here first (an :class:`EnvError` naming it)."""
    _choice("maps", maps)
    _choice("reward", reward)
    reward_found = _number("reward_found", reward_found)
    if reward != "found" and reward_found != DEFAULTS["reward_found"]:
        raise EnvError(f"reward_found = {reward_found} applies to reward=\"found\" only; with reward={reward!r} "
                       "the reward is the drop of the existence map's entropy, in nats")
    return _core.EnvOptions(steps=steps, window=window, reward=reward, reward_found=reward_found,
                            false_lock_penalty=_number("false_lock_penalty", false_lock_penalty),
                            step_penalty=_number("step_penalty", step_penalty), invalid_action=invalid_action,
                            maps=maps)


#: The forms of an observation (``observation=``): a Dict of the array and the
#: action mask; the float32 array alone (the mask in ``info["action_mask"]``);
#: the array as an 8-bit image, uint8 in [0, 255] (the mask in ``info``).
OBSERVATIONS = ("dict", "box", "image")


def check_observation(observation, allowed: tuple[str, ...] = OBSERVATIONS) -> None:
    if not isinstance(observation, str) or observation not in allowed:
        raise EnvError(f"observation = {observation!r} is not known: must be one of "
                       f"{', '.join(map(repr, allowed))}")


def observation_box(shape: tuple[int, ...], observation: str) -> spaces.Box:
    """The Box of one observation: float32 in [0, 1], or uint8 in [0, 255] for ``"image"``."""
    if observation == "image":
        return spaces.Box(0, 255, shape=tuple(shape), dtype=np.uint8)
    return spaces.Box(0.0, 1.0, shape=tuple(shape), dtype=np.float32)


def to_image(obs: np.ndarray) -> np.ndarray:
    """An observation in [0, 1] as uint8 in [0, 255]: ``round(255 v)`` (values
    below 1/510 read 0; the one place this rule lives)."""
    return np.rint(obs * np.float32(255.0)).astype(np.uint8)


#: The options ``reset(options=...)`` takes: none (scenario fields go to the constructor's ``options``).
RESET_OPTIONS: tuple[str, ...] = ()


def check_reset_options(options) -> None:
    """``reset(options=...)``: not a dict is an EnvError; a key that is not one
    of :data:`RESET_OPTIONS` (there are none) is named in a warning, never
    ignored silently. A warning rather than an error: PettingZoo's own API test
    (``parallel_api_test``) resets with ``options={"options": 1}`` to check that
    ``reset`` takes the argument."""
    if options is None:
        return
    if not isinstance(options, dict):
        raise EnvError(f"reset(options=...): expected a dict or None, got {type(options).__name__}")
    unknown = [k for k in options if k not in RESET_OPTIONS]
    if unknown:
        import warnings

        warnings.warn(f"reset(options=...): {', '.join(map(repr, unknown))} ignored: this env takes no reset "
                      "options; scenario fields go to the constructor: options={'sensing.p_false': 0.02, ...}",
                      UserWarning, stacklevel=3)


def check_window(scenario: Scenario, window: int | None, n_agents: int) -> None:
    """A local window that fits the grid and the memory budget: r at most the
    grid's larger side (a larger window shows nothing more), and the agents'
    observation spaces and buffers ((2r + 1)^2 cells of 6 channels each,
    about 14 bytes a cell) within ``UAVSEARCH_MEMORY_BUDGET``."""
    if window is None:
        return
    a = scenario.area
    side = max(int(round(a.width / a.l_u)), int(round(a.height / a.l_u)))
    if window > side:
        raise EnvError(f"window = {window} is out of range: must be an integer in [0, {side}] or None "
                       f"(the grid is at most {side} cells across; a larger window shows nothing more)")
    need = 14.0 * 6 * (2 * window + 1) ** 2 * max(n_agents, 1)
    budget = _core.memory_budget()
    if need > budget:
        raise EnvError(f"window = {window}: the agents' observations need about {need / 1e9:.1f} GB, more than the "
                       f"memory budget of {budget / 1e9:.1f} GB (use a smaller window, or raise UAVSEARCH_MEMORY_BUDGET)")


class EnvError(UavSearchError, ValueError):
    """A bad argument to an env (an action, an option), naming the agent or the option."""


def check_seed(seed) -> int:
    """A world seed: an integer (Python or numpy) in [0, 2^64), returned as a Python int."""
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, numbers.Integral) or not 0 <= int(seed) < 2**64:
        raise EnvError(f"seed = {seed!r} is out of range: must be an integer in [0, 2^64)")
    return int(seed)


#: The render modes every env offers.
RENDER_MODES = ("rgb_array",)


def check_options(steps, window, render_mode=None, invalid_action=DEFAULTS["invalid_action"]) -> None:
    for name, v, lo in (("steps", steps, 0), ("window", window, 0)):
        if v is not None and (isinstance(v, bool) or not isinstance(v, int) or v < lo):
            raise EnvError(f"{name} = {v!r} is out of range: must be an integer >= {lo} or None")
    if steps is not None:
        try:
            _core.check_int("steps", steps)  # the core's range (limits.rs)
        except _core.ScenarioError as e:
            raise EnvError(str(e)) from None
    if not isinstance(invalid_action, str):
        raise EnvError(f"invalid_action = {invalid_action!r}: must be \"stay\" or \"raise\"")
    if render_mode is not None and render_mode not in RENDER_MODES:
        raise EnvError(f"render_mode = {render_mode!r}: must be None or \"rgb_array\"")


def no_bools(actions: Any, name: str) -> None:
    """Refuse ``True``/``False`` among controls given as a list (numpy would read
    ``[0, 0, True]`` as ``[0, 0, 1]``); an array of booleans is refused by its dtype."""
    if isinstance(actions, (list, tuple)):
        for i, a in enumerate(actions):
            if isinstance(a, (bool, np.bool_)):
                raise EnvError(f"{name}[{i}]: {a!r} is a boolean, not an integer control in [0, 8]")
            if isinstance(a, (list, tuple)):
                no_bools(a, f"{name}[{i}]")
