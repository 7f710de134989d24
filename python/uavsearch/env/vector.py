"""N centralised envs stepped together in Rust, across threads, with the GIL
released: a ``gymnasium.vector.VectorEnv`` with Gymnasium 1.x's autoreset
(next-step by default, same-step on request)."""

from __future__ import annotations

import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from .. import _core

from ..scenario import Scenario
from .parallel import _SEED_BOUND
from .spaces import (DEFAULTS, EnvError, check_observation, check_options, check_reset_options, check_seed, core_options, no_bools,
                     observation_box, scenario_of, to_image)

#: The autoreset modes a :class:`VectorSearchEnv` offers, and the core's name of each.
AUTORESET = {AutoresetMode.NEXT_STEP: "next_step", AutoresetMode.SAME_STEP: "same_step"}


class VectorSearchEnv(VectorEnv):
    """``num_envs`` copies of :class:`uavsearch.env.SearchEnv`, stepped in one
    call. ``autoreset_mode`` is Gymnasium's: with ``AutoresetMode.NEXT_STEP``
    (the default) an env whose episode ended at the last step is reset by
    the next ``step`` (its action ignored, reward 0); with
    ``AutoresetMode.SAME_STEP`` it is reset in the step that ends it, its
    observation is the new episode's first and the last one is in
    ``infos["final_obs"]`` (``infos["final_info"]`` the last info). A new
    episode starts on the seed that follows the env's last in a fixed chain
    (SplitMix64), so a batch's episodes follow from its seeds.
    ``reset(seed=s)`` seeds env i with ``s + i``. ``infos`` holds ``found``,
    ``false_locks`` and ``action_mask`` (num_envs, N_U, 9), each with its
    ``_key`` mask as Gymnasium's vector envs give them. ``observation`` is
    ``"box"`` (float32) or ``"image"`` (uint8); ``reward`` ``"found"`` or
    ``"information"`` (:mod:`uavsearch.env.spaces`). The envs step on the
    core's thread pool; in a process that has the machine to itself,
    ``uavsearch.pin_threads(True)`` keeps its workers one to a CPU (1.93x one
    env pinned against 1.40x free on 2 cores in `uavsearch bench`; the user
    guide's Threads)."""

    metadata = {"render_modes": [], "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(self, num_envs: int = 16, scenario: str | Scenario | None = "paper", *, options: dict | None = None,
                 steps: int | None = None, observation: str = "box", reward: str = DEFAULTS["reward"], reward_found: float = DEFAULTS["reward_found"],
                 false_lock_penalty: float = DEFAULTS["false_lock_penalty"], step_penalty: float = DEFAULTS["step_penalty"],
                 autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP):
        try:  # the core's range (limits.rs); the memory budget is checked when the batch is made
            num_envs = int(_core.check_int("num_envs", num_envs))
        except _core.ScenarioError as e:
            raise EnvError(str(e)) from None
        check_options(steps, None)
        check_observation(observation, ("box", "image"))
        try:
            mode = AutoresetMode(autoreset_mode)
        except ValueError:
            mode = None
        if mode not in AUTORESET:
            raise EnvError(f"autoreset_mode = {autoreset_mode!r}: must be AutoresetMode.NEXT_STEP or SAME_STEP")
        self.metadata = {**type(self).metadata, "autoreset_mode": mode}
        self.autoreset_mode = mode
        self.observation = observation
        self.scenario = scenario_of(scenario, options)
        opts = core_options(steps, None, reward_found, false_lock_penalty, step_penalty, "stay", reward)
        self._batch = _core.EnvBatch(self.scenario.to_json(), list(range(num_envs)), "central", opts,
                                     autoreset=AUTORESET[mode])
        self.num_envs = num_envs
        self.n_uavs = self._batch.n_uavs
        self.single_observation_space = observation_box(self._batch.obs_shape, observation)
        self.single_action_space = spaces.MultiDiscrete([9] * self.n_uavs)
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self._np_random, _ = seeding.np_random(None)
        self._reset = False  # reset() before the first step
        self._masks = np.zeros((num_envs, self.n_uavs, 9), dtype=bool)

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
        return self._form(self._batch.observe()), self._infos(None, None)

    def _form(self, obs: np.ndarray) -> np.ndarray:
        return to_image(obs) if self.observation == "image" else obs

    def _infos(self, found, false_locks) -> dict:
        self._masks = masks = self._batch.masks()
        if found is None:
            found = np.zeros(self.num_envs, dtype=np.int64)
            false_locks = np.zeros(self.num_envs, dtype=np.int64)
        every = np.ones(self.num_envs, dtype=bool)
        return {"found": found, "_found": every, "false_locks": false_locks, "_false_locks": every.copy(),
                "action_mask": masks, "_action_mask": every.copy()}

    def action_masks(self) -> np.ndarray:
        """The legal controls of every env's UAVs, bool (num_envs, N_U * 9) (as MaskablePPO reads them)."""
        return self._masks.reshape(self.num_envs, -1)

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
        obs, (rewards, terminated, truncated, reset, found, false_locks), finals = self._batch.step_observe(
            np.ascontiguousarray(a, dtype=np.int64))
        if finals is None or not reset.any():
            return self._form(obs), rewards, terminated, truncated, self._infos(found, false_locks)
        # Same-step autoreset: the ended envs' found and false locks are the new episodes' (0) from here on.
        infos = self._infos(np.where(reset, 0, found), np.where(reset, 0, false_locks))
        ended = np.flatnonzero(reset)
        final_obs = np.full(self.num_envs, None, dtype=object)
        for i in ended:
            final_obs[i] = self._form(finals[i])
        last = np.zeros(self.num_envs, dtype=bool)
        last[ended] = True
        infos["final_obs"], infos["_final_obs"] = final_obs, last
        infos["final_info"] = {"found": found, "_found": last, "false_locks": false_locks, "_false_locks": last.copy()}
        infos["_final_info"] = last.copy()
        return self._form(obs), rewards, terminated, truncated, infos

    @property
    def seeds(self) -> list[int]:
        """Each env's current episode seed."""
        return list(self._batch.seeds)
