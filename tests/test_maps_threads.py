"""Eq 10 on two threads (``maps.threads = 2``, docs/assumptions.md "Eq 10 on
two threads"): the calling thread and one helper thread share the rows of
the exact prediction, and every map, target and mission is the same bits as
on one thread; the value is checked, and a forked child steps as its parent."""

from __future__ import annotations

import hashlib

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import uavsearch as us
from forked import in_forked_child
from uavsearch.env import parallel_env

TWO = {"maps.threads": 2}


def test_one_thread_is_the_default_and_the_value_is_checked():
    assert us.Scenario.paper().maps.threads == 1
    for bad in (0, 3, -1):
        with pytest.raises(Exception, match="maps.threads"):
            us.World(us.Scenario.paper().replace(**{"maps.threads": bad}), seed=0)


def _run(s: us.Scenario, seed: int, steps: int) -> list[bytes]:
    """Every map and target of `steps` steps of random legal moves."""
    w = us.World(s, seed=seed)
    rng = np.random.default_rng(seed)
    seen = []
    for _ in range(steps):
        moves = [int(rng.choice(w.legal_controls(i))) for i in range(len(w.uav_cells))]
        try:
            w.step(moves)
        except us.WorldError:  # two UAVs onto one cell: all stay instead
            w.step([8] * len(moves))
        seen += [a.tobytes() for a in (w.probability, w.certainty, w.response, w.target_positions)]
    return seen


@settings(max_examples=6, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), name=st.sampled_from(["paper", "coast", "6v3"]))
def test_two_threads_give_the_same_maps_and_targets(seed, name):
    s = us.load_scenario(name)
    assert _run(s.replace(**TWO), seed, 40) == _run(s, seed, 40)


def test_two_threads_give_the_same_missions_and_env_steps():
    fast = {"planner.horizon": 3, "igafa.n_p": 4, "igafa.n_it": 2}
    # Both evaluation modes: the horizon's shared maps, and each candidate's rollout.
    for mode in ("shared", "rollout"):
        s = us.Scenario.paper().replace(steps=6 if mode == "rollout" else 10, **fast, **{"planner.mode": mode})
        one = us.run_mission(s, "csmtpe", seed=2)
        two = us.run_mission(s.replace(**TWO), "csmtpe", seed=2)
        assert np.array_equal(one.trajectories, two.trajectories), mode
        assert one.found_step == two.found_step
    envs = [parallel_env(us.Scenario.paper()), parallel_env(us.Scenario.paper().replace(**TWO))]
    obs = [e.reset(seed=5)[0] for e in envs]
    actions = np.random.default_rng(5).integers(0, 9, size=(30, 3)).tolist()
    for a in actions:
        steps = [e.step(dict(zip(e.agents, a))) for e in envs]
        assert _bits(steps[0][0]) == _bits(steps[1][0])
        assert steps[0][1:4] == steps[1][1:4]  # rewards, terminations, truncations
    assert _bits(obs[0]) == _bits(obs[1])


def _bits(x):
    """Every value of an observation (nested dicts of arrays), as bytes."""
    if isinstance(x, dict):
        return [(k, _bits(v)) for k, v in sorted(x.items())]
    return np.asarray(x).tobytes()


def _digest(seen: list[bytes]) -> str:
    return hashlib.sha256(b"".join(seen)).hexdigest()


def _two_threads_digest() -> str:
    return _digest(_run(us.Scenario.paper().replace(**TWO), 1, 20))


def test_a_forked_child_steps_on_two_threads_as_its_parent():
    parent = _two_threads_digest()  # the parent's helper is running now
    assert in_forked_child(_two_threads_digest, hang="the forked child hung on Eq 10 on two threads") == parent
