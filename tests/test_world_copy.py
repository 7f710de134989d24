"""World.clone() and pickling of World and Scenario: copies step exactly as
the original, are independent of it, and cross process boundaries."""

import copy
import multiprocessing as mp
import pickle

import numpy as np
import pytest

from uavsearch import Scenario, World, WorldError, load_scenario

MOVES = [[0, 2, 4], [1, 8, 3], [0, 0, 5], [7, 6, 4]]


def _state(w: World):
    return (w.probability, w.certainty, w.response, w.uav_cells, w.target_positions, w.alarms, w.step_count)


def _assert_same(a: World, b: World):
    for x, y in zip(_state(a), _state(b)):
        np.testing.assert_array_equal(x, y)


def _advance(w: World, moves):
    for m in moves:
        w.step(m)
    return w


def test_a_clone_steps_as_the_original_and_is_independent():
    w = _advance(World(Scenario.paper(), seed=3), MOVES)
    c = w.clone()
    _assert_same(w, c)
    _advance(c, MOVES[::-1])
    assert c.step_count == 8 and w.step_count == 4
    _advance(w, MOVES[::-1])
    _assert_same(w, c)
    assert isinstance(copy.deepcopy(w), World)


@pytest.mark.parametrize("preset", ["paper", "6v4-noprior"])
def test_a_pickled_world_steps_as_the_original(preset):
    w = _advance(World(load_scenario(preset), seed=11), [m + [8] * (load_scenario(preset).n_uavs - 3) for m in MOVES])
    u = pickle.loads(pickle.dumps(w))
    assert u.scenario == w.scenario and u.seed == w.seed
    _assert_same(w, u)
    more = [[8] * w.scenario.n_uavs, [2] * w.scenario.n_uavs]
    _advance(w, more)
    _advance(u, more)
    _assert_same(w, u)


def test_a_scenario_pickles():
    s = load_scenario("6v3").replace(**{"igafa.n_p": 12, "sensing.p_false": 0.05})
    t = pickle.loads(pickle.dumps(s))
    assert t == s and t.to_json() == s.to_json()


def _far_side(w: World) -> list:
    _advance(w, MOVES)
    return [w.probability.sum(), w.target_positions.tolist()]


def test_a_world_crosses_a_process_boundary():
    w = _advance(World(Scenario.paper(), seed=5), MOVES[:2])
    with mp.get_context("spawn").Pool(1) as pool:
        there = pool.apply(_far_side, (w,))
    here = _far_side(w.clone())
    assert there == here


def test_a_damaged_state_is_refused():
    from uavsearch import _core

    with pytest.raises(WorldError, match="state"):
        _core.World.from_state("{}")
    w = World(Scenario.paper(), seed=1)
    state = w.__getstate__()
    other = load_scenario("6v2").to_json()
    import json

    s = json.loads(state["state"])
    s["scenario"] = other
    with pytest.raises(WorldError, match="sizes match"):
        _core.World.from_state(json.dumps(s))
