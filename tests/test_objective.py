"""The MPC objective (Eq 20-25) in both modes against the numpy transcription."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import paper_eqs as eq
from uavsearch import PlannerError, Scenario, World

SMALL = Scenario(
    area={"width": 1000.0, "height": 800.0},
    uavs=[[150.0, 150.0], [750.0, 550.0]],
    targets=[{"kind": "normal", "mean": [500.0, 400.0], "cov": [[40000.0, 10000.0], [10000.0, 30000.0]]}],
    sensing={"p_false": 0.05},
    planner={"horizon": 3, "lambda_g": 0.0},  # the paper's J (Eq 25), as reference/objective.py transcribes it
)


def _world(seed=4, moves=([1, 5], [0, 4])):
    w = World(SMALL, seed=seed)
    for m in moves:
        w.step(m)
    return w


@pytest.mark.parametrize("likelihood,false_alarm", [("paper", "per_uav"), ("consistent", "per_uav"),
                                                    ("consistent", "per_cell")])
@pytest.mark.slow
@pytest.mark.parametrize("mode", ["rollout", "shared"])
def test_objective_matches_transcription(mode, likelihood, false_alarm):
    w = World(SMALL.replace(**{"sensing.false_alarm": false_alarm, "sensing.likelihood": likelihood}), seed=4)
    for m in ([1, 5], [0, 4], [8, 8]):
        w.step(m)
    rng = np.random.default_rng(1)
    for _ in range(4):
        genes = rng.integers(0, 80, size=6)
        plan = w.decode_priority(genes)
        got = w.objective(plan, mode=mode)
        ref = eq.objective(w.probability, w.certainty, w.response, w.uav_cells, w.last_controls, [0, 1], plan.tolist(),
                           mode, nx=10, ny=8, p_f=0.05, false_alarm=false_alarm, likelihood=likelihood)
        assert got == pytest.approx(ref, rel=1e-6)


def test_objective_for_a_subset_of_uavs():
    w = _world()
    plan = w.decode_priority([33, 12], searching=[1])
    got = w.objective(plan, searching=[1], mode="rollout")
    ref = eq.objective(w.probability, w.certainty, w.response, w.uav_cells, w.last_controls, [1], plan.tolist(),
                       "rollout", nx=10, ny=8, p_f=0.05)
    assert got == pytest.approx(ref, rel=1e-6)


def test_modes_agree_without_motion_prediction():
    # Without Eq 10 the maps do not move, and Eq 12 as an odds factor is exact.
    w = World(SMALL.replace(**{"maps.predict": False, "planner.horizon": 6}), seed=2)
    w.step([1, 5])
    rng = np.random.default_rng(0)
    for _ in range(5):
        plan = w.decode_priority(rng.integers(0, 80, size=5))
        assert w.objective(plan, mode="shared") == pytest.approx(w.objective(plan, mode="rollout"), rel=1e-12)


def test_going_where_the_target_is_likely_scores_better():
    w = World(SMALL.replace(**{"planner.horizon": 4}), seed=0)
    towards = w.decode_priority([4 * 10 + 5, 3 * 10 + 4])  # towards the prior's mean
    away = w.decode_priority([0, 79])
    assert w.objective(towards) < w.objective(away)


def test_illegal_plans_are_refused():
    w = _world(moves=())
    with pytest.raises(PlannerError, match="illegal move"):
        w.objective([[5, 5, 5], [8, 8, 8]], mode="rollout")  # UAV 0 at (1, 1) flies off the grid
    with pytest.raises(PlannerError, match="searching"):
        w.objective([[8, 8, 8]], searching=[5])


@settings(max_examples=40, deadline=None)
@given(st.lists(st.integers(0, 79), min_size=0, max_size=8), st.integers(0, 50))
def test_decoded_paths_are_legal(genes, seed):
    w = World(SMALL.replace(**{"planner.horizon": 8}), seed=seed)
    plan = w.decode_priority(genes)
    cells = [int(c) for c in w.uav_cells]
    for q in range(plan.shape[1]):
        for s in range(2):
            dc, dr = eq.STEPS[plan[s, q]]
            r, c = divmod(cells[s], 10)
            assert 0 <= r + dr < 8 and 0 <= c + dc < 10
            cells[s] = (r + dr) * 10 + c + dc
            assert cells[0] != cells[1]


def test_the_guidance_term_changes_j_only_when_on():
    """lambda_g = 0 is the paper's J; on, J changes (J_G is tested in crates/uavsearch-core/src/objective/guidance.rs)."""
    w0 = World(SMALL, seed=4)
    w1 = World(SMALL.replace(**{"planner.lambda_g": 1.0}), seed=4)
    plan = [[1, 1, 1], [5, 5, 5]]
    assert w0.objective(plan, mode="shared") != w1.objective(plan, mode="shared")
    stay = [[8] * 3, [8] * 3]  # a plan that ends where it starts has J_G = 0
    assert w0.objective(stay, mode="shared") == w1.objective(stay, mode="shared")
