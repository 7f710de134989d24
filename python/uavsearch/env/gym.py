"""The centralised Gymnasium env: one agent moves every UAV (see :mod:`uavsearch.env.spaces`)."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from .. import _core
from ..scenario import Scenario
from .parallel import _SEED_BOUND, action_value
from .render import free_cells, render_world
from .spaces import (DEFAULTS, RENDER_MODES, EnvError, check_observation, check_options, check_reset_options, check_seed,
                     core_options, no_bools, observation_box, scenario_of, to_image)


class SearchEnv(gym.Env):
    """The search of a scenario as a ``gymnasium.Env`` with
    ``MultiDiscrete([9] * N_U)`` actions and a (3 + N_U, N_y, N_x) float32
    observation, the masks in ``info["action_mask"]`` and :meth:`action_masks`.
    ``observation="dict"`` makes it a Dict of ``observation`` and
    ``action_mask`` (N_U, 9) (for SB3's ``MultiInputPolicy``), ``"image"``
    uint8 in [0, 255] (for SB3's ``CnnPolicy`` as it is). Other options as
    :class:`uavsearch.env.SearchParallelEnv`.
    ``gymnasium.make("uavsearch/Search-v0", scenario="3v2")`` makes one."""

    metadata = {"render_modes": list(RENDER_MODES), "render_fps": 5}

    def __init__(self, scenario: str | Scenario | None = "paper", *, options: dict | None = None, steps: int | None = None,
                 observation: str = "box", reward: str = DEFAULTS["reward"], reward_found: float = DEFAULTS["reward_found"],
                 false_lock_penalty: float = DEFAULTS["false_lock_penalty"], step_penalty: float = DEFAULTS["step_penalty"], invalid_action: str = DEFAULTS["invalid_action"],
                 render_mode: str | None = None):
        check_options(steps, None, render_mode, invalid_action)
        check_observation(observation)
        #: The form of an observation: "box", "dict" or "image".
        self.observation = observation
        self.scenario = scenario_of(scenario, options)
        self._free = free_cells(self.scenario)
        self.render_mode = render_mode
        self.invalid_action = invalid_action
        opts = core_options(steps, None, reward_found, false_lock_penalty, step_penalty, invalid_action, reward)
        self._core = _core.SearchEnvCore(self.scenario.to_json(), 0, "central", opts)
        n = self._core.n_uavs
        self.n_uavs = n
        self.channels = tuple(self._core.channels)
        box = observation_box(self._core.obs_shape, observation)
        self.observation_space = box if observation != "dict" else spaces.Dict({
            "observation": box, "action_mask": spaces.Box(0, 1, shape=(n, 9), dtype=np.int8)})
        self.action_space = spaces.MultiDiscrete([9] * n)
        self._masks = np.zeros((n, 9), dtype=np.int8)
        self._reset = False  # Gymnasium's rule: reset() before the first step

    @property
    def world_seed(self) -> int:
        """The seed of the current episode's world (``World(scenario, seed)``)."""
        return self._core.seed

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """A new episode: on world seed ``seed`` if given, else on one drawn
        from ``self.np_random`` (seeded by the last ``reset(seed=...)``)."""
        if seed is not None:
            seed = check_seed(seed)  # a numpy integer too, as a Python int (Gymnasium takes only those)
        check_reset_options(options)
        super().reset(seed=seed)
        world_seed = seed if seed is not None else int(self.np_random.integers(_SEED_BOUND))
        self._core.reset(world_seed)
        self._reset = True
        return self._observe(), self._info()

    def _observe(self):
        self._masks = self._core.masks_i8()
        return self._form(self._core.observe())

    def _form(self, obs: np.ndarray):
        """The observation in this env's form (``observation=``)."""
        if self.observation == "dict":
            return {"observation": obs, "action_mask": self._masks}
        return to_image(obs) if self.observation == "image" else obs

    def _info(self, found: int | None = None, false_locks: int | None = None) -> dict[str, Any]:
        c = self._core
        if found is None:
            found, false_locks = c.found, c.false_locks
        return {"found": found, "false_locks": false_locks, "step": c.steps_run,
                "tracking": np.array([-1 if t is None else t for t in c.tracking], dtype=np.int64),
                "action_mask": self._masks}

    def action_masks(self) -> np.ndarray:
        """The legal controls of every UAV, flat bool (N_U * 9) (sb3-contrib's MaskablePPO reads this)."""
        return self._masks.reshape(-1).astype(bool)

    def _actions(self, action) -> np.ndarray:
        if isinstance(action, (str, bytes, dict)):
            raise EnvError(f"action: expected {self.n_uavs} integer controls, got {type(action).__name__}")
        no_bools(action, "action")
        a = np.asarray(action)
        if a.shape != (self.n_uavs,):
            raise EnvError(f"action: expected shape ({self.n_uavs},), one control per UAV, got shape {a.shape}")
        if a.dtype.kind not in "iu" or a.min() < 0 or a.max() > 8:
            values = action if isinstance(action, (list, tuple)) else list(a)
            out = np.array([action_value(v, f"uav_{i}") for i, v in enumerate(values)], dtype=np.int64)
        else:
            out = a.astype(np.int64)
        if self.invalid_action == "raise":
            for i, u in enumerate(out):
                if not self._masks[i, u]:
                    raise EnvError(f"uav_{i}: action {u} is masked: it leaves the grid or enters another UAV's cell")
        return out

    def step(self, action):
        if not self._reset:
            raise EnvError("step: call reset() before the first step")
        if self._core.done:
            raise EnvError("step: the episode has ended; call reset() first")
        obs, self._masks, reward, found, false_locks, terminated, truncated = self._core.step_observe(self._actions(action).tolist())
        return self._form(obs), reward, terminated, truncated, self._info(found, false_locks)

    def render(self):
        if self.render_mode is None:
            return None
        return render_world(self._core.world(), self._core.tracking, self.scenario.area.l_u, self._free)
