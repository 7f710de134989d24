"""A process forked from one that already ran the core's parallel passes (a
batch of envs, a planner on a thread pool) runs them again: rayon's pools do
not survive fork(), so the core builds its pools again in the child
(crates/uavsearch-core/src/threads.rs). Before, the child waited forever:
with Python's multiprocessing "fork" start method (Linux's default), after
the parent had stepped a VectorSearchEnv (this test's steps hung at d07d9bc)."""

import numpy as np

import uavsearch as us
from forked import in_forked_child
from uavsearch.env import VectorSearchEnv

FAST = {"planner.horizon": 3, "igafa.n_p": 4, "igafa.n_it": 2, "planner.threads": 2}


def _batch_rewards(seed: int) -> list[float]:
    v = VectorSearchEnv(4, "paper", steps=6)
    v.reset(seed=seed)
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(6):
        _, r, *_ = v.step(rng.integers(0, 9, size=(4, v.n_uavs)))
        out.append(float(np.sum(r)))
    return out


def _mission_found(seed: int) -> list:
    s = us.Scenario.paper().replace(steps=8, **FAST)
    return us.run_mission(s, "csmtpe", seed=seed).trajectories.tolist()


def _both() -> tuple:
    return _batch_rewards(1), _mission_found(1)


def test_a_forked_child_runs_batches_and_planners_as_the_parent():
    parent = _both()  # the parent's pools are running now
    assert in_forked_child(_both, hang="the forked child hung on its first parallel pass") == parent
