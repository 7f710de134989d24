"""The PettingZoo ParallelEnv: one agent per UAV (see :mod:`uavsearch.env.spaces`)."""

from __future__ import annotations

import numbers
from typing import Any

import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from pettingzoo import ParallelEnv

from .. import _core
from ..scenario import Scenario
from .render import free_cells, render_world
from .spaces import (DEFAULTS, RENDER_MODES, EnvError, check_observation, check_options, check_reset_options, check_seed,
                     check_window, core_options, observation_box, scenario_of, to_image)

_SEED_BOUND = 2**63


def action_value(a: Any, who: str) -> int:
    """One agent's action as an int in [0, 8], or an error naming the agent."""
    if isinstance(a, np.ndarray) and a.shape == ():
        a = a.item()
    if isinstance(a, (bool, np.bool_)) or not isinstance(a, numbers.Integral):
        raise EnvError(f"{who}: action {a!r} ({type(a).__name__}) is not an integer control in [0, 8]")
    a = int(a)
    if not 0 <= a <= 8:
        raise EnvError(f"{who}: action {a} is out of range: must be an integer control in [0, 8]")
    return a


class SearchParallelEnv(ParallelEnv):
    """The search of a scenario as a PettingZoo ParallelEnv.

    ``scenario`` is a preset name, a .toml file or a :class:`~uavsearch.Scenario`;
    ``options`` override scenario fields by dotted name. ``steps`` is the
    step limit (truncation), ``window`` the half-width of a local view (None:
    the whole grid). ``observation`` is ``"dict"`` (the array and the action
    mask), ``"box"`` (the float32 array alone, the mask in ``info["action_mask"]``:
    for SuperSuit's wrappers and other tools that take a Box) or ``"image"``
    (as ``"box"``, uint8 in [0, 255]). ``reward`` is ``"found"`` or
    ``"information"``. ``maps`` (with ``[comms]``): ``"own"``, each agent
    observes its own maps (the default), or ``"shared"``, the shared maps.
    Rewards, penalties, masks and the observation layout are described in
    :mod:`uavsearch.env.spaces`.
    """

    metadata = {"name": "uavsearch_v0", "render_modes": list(RENDER_MODES), "render_fps": 5, "is_parallelizable": True}

    def __init__(self, scenario: str | Scenario | None = "paper", *, options: dict | None = None, steps: int | None = None,
                 window: int | None = None, observation: str = "dict", reward: str = DEFAULTS["reward"],
                 reward_found: float = DEFAULTS["reward_found"], false_lock_penalty: float = DEFAULTS["false_lock_penalty"], step_penalty: float = DEFAULTS["step_penalty"],
                 invalid_action: str = DEFAULTS["invalid_action"], render_mode: str | None = None, maps: str = DEFAULTS["maps"]):
        check_options(steps, window, render_mode, invalid_action)
        check_observation(observation)
        #: The form of an observation: "dict", "box" or "image".
        self.observation = observation
        self.scenario = scenario_of(scenario, options)
        check_window(self.scenario, window, self.scenario.n_uavs)
        self._free = free_cells(self.scenario)
        self.render_mode = render_mode
        self.invalid_action = invalid_action
        opts = core_options(steps, window, reward_found, false_lock_penalty, step_penalty, invalid_action, reward, maps)
        #: Whose maps each agent observes with [comms]: "own" or "shared".
        self.maps = maps
        self._core = _core.SearchEnvCore(self.scenario.to_json(), 0, "agents", opts)
        n = self._core.n_uavs
        self.possible_agents = [f"uav_{i}" for i in range(n)]
        self.agents: list[str] = []
        self._index = {a: i for i, a in enumerate(self.possible_agents)}
        #: The channel names of an observation, in order.
        self.channels = tuple(self._core.channels)
        box = observation_box(self._core.obs_shape, observation)
        obs = box if observation != "dict" else spaces.Dict({
            "observation": box, "action_mask": spaces.Box(0, 1, shape=(9,), dtype=np.int8)})
        self.observation_spaces = {a: obs if i == 0 else _copy_space(obs) for i, a in enumerate(self.possible_agents)}
        self.action_spaces = {a: spaces.Discrete(9) for a in self.possible_agents}
        #: The space of :meth:`state`, the whole team's view.
        self.state_space = spaces.Box(0.0, 1.0, shape=tuple(self._core.observe("central").shape), dtype=np.float32)
        self._np_random: np.random.Generator | None = None
        self._masks = np.zeros((n, 9), dtype=np.int8)

    def observation_space(self, agent: str) -> spaces.Space:
        return self.observation_spaces[agent]

    def action_space(self, agent: str) -> spaces.Space:
        return self.action_spaces[agent]

    @property
    def world_seed(self) -> int:
        """The seed of the current episode's world (``World(scenario, seed)``)."""
        return self._core.seed

    def reset(self, seed: int | None = None, options: dict | None = None):
        """A new episode: on world seed ``seed`` if given, else on one drawn
        from the env's generator (seeded by the last ``reset(seed=...)``)."""
        check_reset_options(options)
        if seed is not None:
            world_seed = check_seed(seed)
            self._np_random, _ = seeding.np_random(world_seed)
        else:
            if self._np_random is None:
                self._np_random, _ = seeding.np_random(None)
            world_seed = int(self._np_random.integers(_SEED_BOUND))
        self._core.reset(world_seed)
        self.agents = self.possible_agents[:]
        return self._observations(), self._infos()

    def _observations(self, obs=None, masks=None) -> dict:
        if obs is None:
            obs, masks = self._core.observe(), self._core.masks_i8()
        self._masks = masks
        if self.observation != "dict":
            obs = to_image(obs) if self.observation == "image" else obs
            return {a: obs[i] for i, a in enumerate(self.possible_agents)}
        return {a: {"observation": obs[i], "action_mask": masks[i]} for i, a in enumerate(self.possible_agents)}

    def _infos_of(self, found: int, false_locks: int) -> dict:
        c = self._core
        step = c.steps_run
        left, active = c.left, c.active

        def state(i: int, t: int | None) -> str:
            return "left" if left[i] else "waiting" if not active[i] else "searching" if t is None else "tracking"
        infos = {a: {"found": found, "false_locks": false_locks, "tracking": -1 if t is None else t,
                     "state": state(i, t), "step": step}
                 for i, (a, t) in enumerate(zip(self.possible_agents, c.tracking))}
        if self.observation != "dict":
            for i, a in enumerate(self.possible_agents):
                infos[a]["action_mask"] = self._masks[i]
        return infos

    def _infos(self) -> dict:
        return self._infos_of(self._core.found, self._core.false_locks)

    def _actions(self, actions: dict) -> np.ndarray:
        if not isinstance(actions, dict):
            raise EnvError(f"actions: expected a dict {{agent: control}}, got {type(actions).__name__}")
        out = [8] * len(self.possible_agents)
        index, raise_masked = self._index, self.invalid_action == "raise"
        for agent, a in actions.items():
            i = index.get(agent)
            if i is None:
                raise EnvError(f"actions: unknown agent {agent!r}: the agents are {', '.join(self.possible_agents)}")
            if type(a) is not int or not 0 <= a <= 8:  # the fast path takes plain ints
                a = action_value(a, agent)
            out[i] = a
            if raise_masked and not self._masks[i, a]:
                raise EnvError(f"{agent}: action {a} is masked: it leaves the grid or enters another UAV's cell")
        if len(actions) != len(self.agents):
            missing = [a for a in self.agents if a not in actions]
            raise EnvError(f"actions: no action for {', '.join(missing)}: give one for every live agent")
        return out

    def step(self, actions: dict):
        if not self.agents:
            raise EnvError("step: the episode has ended; call reset() first")
        boxed = self.observation != "dict"
        fast = self._core.step_agents(actions, boxed) if type(actions) is dict else None
        if fast is not None:  # plain ints for every agent: dicts made in the core
            obs, self._masks, reward, terminated, truncated, infos = fast
            if self.observation == "image":
                obs = {a: to_image(o) for a, o in obs.items()}
        else:  # anything else is checked here, and refused naming the agent
            a = self._actions(actions)
            obs, masks, reward, found, false_locks, terminated, truncated = self._core.step_observe(a)
            obs, infos = self._observations(obs, masks), self._infos_of(found, false_locks)
        agents = self.agents
        if len(agents) < len(self.possible_agents):  # agents that left get no more entries
            obs, infos = {a: obs[a] for a in agents}, {a: infos[a] for a in agents}
        rewards = dict.fromkeys(agents, reward)
        terminations = dict.fromkeys(agents, terminated)
        truncations = dict.fromkeys(agents, truncated)
        if terminated or truncated:
            self.agents = []
        else:
            # A UAV past its endurance (a `uavs` table) leaves: terminated, and out of the agents.
            left = self._core.left
            for a in agents:
                if left[self._index[a]]:
                    terminations[a] = True
            self.agents = [a for a in agents if not left[self._index[a]]]
        return obs, rewards, terminations, truncations, infos

    def render(self):
        if self.render_mode is None:
            return None
        return render_world(self._core.world(), self._core.tracking, self.scenario.area.l_u, self._free)

    def close(self):
        pass

    def state(self) -> np.ndarray:
        """The whole team's view, (3 + N_U, N_y, N_x): the centralised observation."""
        return self._core.observe("central")


def _copy_space(s: spaces.Space) -> spaces.Space:
    if isinstance(s, spaces.Dict):
        return spaces.Dict({k: _copy_space(v) for k, v in s.spaces.items()})
    return spaces.Box(s.low, s.high, shape=s.shape, dtype=s.dtype)


def parallel_env(scenario: str | Scenario | None = "paper", **kwargs) -> SearchParallelEnv:
    """A PettingZoo ParallelEnv of the search (see :class:`SearchParallelEnv`)."""
    return SearchParallelEnv(scenario, **kwargs)
