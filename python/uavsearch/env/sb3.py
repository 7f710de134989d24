"""Stable-Baselines3's ``VecEnv`` over :class:`uavsearch.env.VectorSearchEnv`:
every env stepped in one call in Rust (the GIL released), SB3's conventions
(same-step autoreset with ``infos[i]["terminal_observation"]`` and
``"TimeLimit.truncated"``) and ``action_masks()`` for sb3-contrib's
MaskablePPO. Needs stable-baselines3 (``pip install stable-baselines3``);
only this module imports it.

    from sb3_contrib import MaskablePPO
    from uavsearch.env.sb3 import SB3VectorEnv

    envs = SB3VectorEnv(16, "paper", observation="image", reward="information")
    model = MaskablePPO("CnnPolicy", envs).learn(10_000)
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from gymnasium.vector import AutoresetMode
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvIndices

from ..scenario import Scenario
from .vector import VectorSearchEnv


class SB3VectorEnv(VecEnv):
    """``num_envs`` centralised envs as one SB3 ``VecEnv``. Arguments as
    :class:`~uavsearch.env.VectorSearchEnv` (``autoreset_mode`` is SB3's
    same-step). :meth:`seed` seeds the next :meth:`reset`: env i gets seed + i."""

    def __init__(self, num_envs: int = 16, scenario: str | Scenario | None = "paper", **options: Any):
        if "autoreset_mode" in options:
            raise TypeError("SB3VectorEnv: autoreset_mode is SB3's same-step; it takes no autoreset_mode")
        #: The Gymnasium vector env underneath.
        self.venv = VectorSearchEnv(num_envs, scenario, autoreset_mode=AutoresetMode.SAME_STEP, **options)
        self._actions: np.ndarray | None = None
        super().__init__(num_envs, self.venv.single_observation_space, self.venv.single_action_space)

    def reset(self) -> np.ndarray:
        first = self._seeds[0]
        seed = None if first is None else [int(s) for s in self._seeds]
        obs, _ = self.venv.reset(seed=seed)
        self._reset_seeds()
        self.reset_infos = [{"action_mask": m} for m in self.venv.action_masks()]
        return obs

    def seed(self, seed: int | None = None) -> Sequence[None | int]:
        """Seeds for the next reset: env i gets ``seed + i`` (None: drawn from the env's generator)."""
        self._seeds = [None if seed is None else seed + i for i in range(self.num_envs)]
        return self._seeds

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions).reshape(self.num_envs, -1)

    def step_wait(self):
        if self._actions is None:
            raise RuntimeError("step_wait: call step_async first")
        obs, rewards, terminated, truncated, info = self.venv.step(self._actions)
        self._actions = None
        dones = terminated | truncated
        infos: list[dict[str, Any]] = [
            {"found": int(info["found"][i]), "false_locks": int(info["false_locks"][i])} for i in range(self.num_envs)]
        for i in np.flatnonzero(dones):
            infos[i]["terminal_observation"] = info["final_obs"][i]
            infos[i]["found"] = int(info["final_info"]["found"][i])
            infos[i]["false_locks"] = int(info["final_info"]["false_locks"][i])
            infos[i]["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
        return obs, rewards.astype(np.float32), dones, infos

    def action_masks(self) -> np.ndarray:
        """Every env's legal controls, bool (num_envs, N_U * 9), for the current observations."""
        return self.venv.action_masks()

    def close(self) -> None:
        self.venv.close()

    # SB3 reaches attributes and methods of the envs through these; MaskablePPO
    # calls env_method("action_masks") on a VecEnv.
    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        idx = self._get_indices(indices)
        if attr_name == "render_mode":
            return [None for _ in idx]
        if attr_name == "action_masks":
            masks = self.venv.action_masks()
            return [(lambda m=masks[i]: m) for i in idx]
        value = getattr(self.venv, attr_name)
        return [value for _ in idx]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        raise AttributeError(f"SB3VectorEnv: the envs' attributes are set at construction, not {attr_name!r}")

    def env_method(self, method_name: str, *method_args, indices: VecEnvIndices = None, **method_kwargs) -> list[Any]:
        idx = self._get_indices(indices)
        if method_name == "action_masks":
            masks = self.venv.action_masks()
            return [masks[i] for i in idx]
        raise AttributeError(f"SB3VectorEnv: the envs have no method {method_name!r} reachable one by one "
                             "(they step together in Rust); action_masks is")

    def env_is_wrapped(self, wrapper_class: type, indices: VecEnvIndices = None) -> list[bool]:
        return [False for _ in self._get_indices(indices)]
