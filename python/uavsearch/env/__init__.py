"""The search as a learning environment (needs the extra ``uavsearch[env]``).

- :func:`parallel_env` returns a PettingZoo ``ParallelEnv``: agents ``uav_0``,
  ``uav_1``, ..., each with ``Discrete(9)`` actions (the grid's controls,
  0-7 = E, NE, N, NW, W, SW, S, SE, 8 = stay) and an action mask.
- :class:`SearchEnv` is a centralised ``gymnasium.Env`` with
  ``MultiDiscrete([9] * N_U)`` actions, registered as ``"uavsearch/Search-v0"``.
- :class:`VectorSearchEnv` steps N of them in Rust across threads (a
  ``gymnasium.vector.VectorEnv``); :mod:`uavsearch.env.sb3` has the same as a
  Stable-Baselines3 ``VecEnv`` (imports stable-baselines3).
- :class:`PolicyPlanner` runs a policy of these envs (a trained agent) as a
  planner: in ``run_mission``, sweeps and comparisons beside the built-in methods.

Every env pickles and deep-copies, and a copy continues bit for bit as the original.

Finding, locking, false locks and tracking (Table 2) are the core's, the same
code the built-in missions run: an env driven with a built-in planner's
controls finds what that planner's mission finds. Observations, rewards and
episode ends are documented in :mod:`uavsearch.env.spaces`.
"""

from gymnasium.envs.registration import register, registry

from .gym import SearchEnv
from .parallel import SearchParallelEnv, parallel_env
from .policy import PolicyPlanner, checkpoint_fingerprint
from .vector import VectorSearchEnv

ENV_ID = "uavsearch/Search-v0"

if ENV_ID not in registry:
    register(id=ENV_ID, entry_point="uavsearch.env.gym:SearchEnv")

__all__ = ["parallel_env", "SearchParallelEnv", "SearchEnv", "VectorSearchEnv", "ENV_ID", "PolicyPlanner", "checkpoint_fingerprint"]
