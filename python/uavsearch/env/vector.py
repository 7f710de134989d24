"""N centralised envs stepped together in Rust, across threads, with the GIL
released: a ``gymnasium.vector.VectorEnv`` with next-step autoreset."""

from __future__ import annotations

import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from .. import _core

from ..scenario import Scenario
from .parallel import _SEED_BOUND
from .spaces import EnvError, check_options, check_reset_options, check_seed, core_kwargs, no_bools, scenario_of


class VectorSearchEnv(VectorEnv):
    """``num_envs`` copies of :class:`uavsearch.env.SearchEnv`, stepped in one
    call. An env whose episode ended at the last step is reset by the next
    ``step`` (its action ignored, reward 0), on the seed that follows its last
    in a fixed chain (SplitMix64), so a batch's episodes follow from its seeds.
    ``reset(seed=s)`` seeds env i with ``s + i``. ``infos`` holds ``found``,
    ``false_locks`` and ``action_mask`` (num_envs, N_U, 9)."""

    metadata = {"render_modes": [], "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(self, num_envs: int = 16, scenario: str | Scenario | None = "paper", *, options: dict | None = None,
                 steps: int | None = None, reward_found: float = 1.0, false_lock_penalty: float = 0.0,
                 step_penalty: float = 0.0):
        try:  # the core's range (limits.rs); the memory budget is checked when the batch is made
            num_envs = int(_core.check_int("num_envs", num_envs))
        except _core.ScenarioError as e:
            raise EnvError(str(e)) from None
        check_options(steps, None)
        self.scenario = scenario_of(scenario, options)
        kw = core_kwargs(steps, None, reward_found, false_lock_penalty, step_penalty, "stay")
        self._batch = _core.EnvBatch(self.scenario.to_json(), list(range(num_envs)), "central", **kw)
        self.num_envs = num_envs
        self.n_uavs = self._batch.n_uavs
        self.single_observation_space = spaces.Box(0.0, 1.0, shape=self._batch.obs_shape, dtype=np.float32)
        self.single_action_space = spaces.MultiDiscrete([9] * self.n_uavs)
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self._np_random, _ = seeding.np_random(None)
        self._reset = False  # reset() before the first step

    def reset(self, *, seed: int | list[int] | None = None, options: dict | None = None):
        check_reset_options(options)
        if seed is None:
            seeds = [int(s) for s in self._np_random.integers(_SEED_BOUND, size=self.num_envs)]
        elif isinstance(seed, (list, tuple, np.ndarray)):
            seeds = list(np.asarray(seed, dtype=object).reshape(-1)) if isinstance(seed, np.ndarray) else list(seed)
            if len(seeds) != self.num_envs:
                raise EnvError(f"seed: expected one seed per env ({self.num_envs}), got {len(seeds)}")
        else:
            first = check_seed(seed)
            if first + self.num_envs > 2**64:
                raise EnvError(f"seed = {first} is out of range: env i gets seed + i, so it must be below "
                               f"2^64 - {self.num_envs}")
            self._np_random, _ = seeding.np_random(first)
            seeds = [first + i for i in range(self.num_envs)]
        seeds = [check_seed(s) for s in seeds]
        self._batch.reset(seeds)
        self._reset = True
        return self._batch.observe(), self._infos(None, None)

    def _infos(self, found, false_locks) -> dict:
        masks = self._batch.masks()
        if found is None:
            found = np.zeros(self.num_envs, dtype=np.int64)
            false_locks = np.zeros(self.num_envs, dtype=np.int64)
        return {"found": found, "false_locks": false_locks, "action_mask": masks}

    def step(self, actions):
        if not self._reset:
            raise EnvError("step: call reset() before the first step")
        no_bools(actions, "actions")
        a = np.asarray(actions)
        if a.shape != (self.num_envs, self.n_uavs) or a.dtype.kind not in "iu":
            raise EnvError(f"actions: expected integers of shape (num_envs, N_U) = ({self.num_envs}, {self.n_uavs}), "
                           f"got {a.dtype} of shape {a.shape}")
        if a.size and (a.min() < 0 or a.max() > 8):
            env, uav = map(int, np.argwhere((a < 0) | (a > 8))[0])
            raise EnvError(f"env {env}, uav_{uav}: action {int(a[env, uav])} is out of range: must be an integer control in [0, 8]")
        obs, (rewards, terminated, truncated, _, found, false_locks) = self._batch.step_observe(
            np.ascontiguousarray(a, dtype=np.int64))
        return obs, rewards, terminated, truncated, self._infos(found, false_locks)

    @property
    def seeds(self) -> list[int]:
        """Each env's current episode seed."""
        return list(self._batch.seeds)
