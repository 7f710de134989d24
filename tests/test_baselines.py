"""Every search method on every preset, budgets, determinism and legality."""

import numpy as np
import pytest

from uavsearch import World, load_scenario, methods, preset_names, run_mission

TINY = {"planner.horizon": 4, "igafa.n_p": 6, "igafa.n_it": 2}
MPC = ["csmtpe", "pe-ga", "me-ga", "me-pso", "pe-pso", "pe-de", "pe-abc"]


def test_the_method_list():
    assert set(MPC + ["greedy", "parallel", "random"]) == set(methods())


@pytest.mark.parametrize("preset", preset_names())
@pytest.mark.parametrize("method", methods())
def test_every_method_runs_on_every_preset(method, preset):
    s = load_scenario(preset)
    r = run_mission(s, method, seed=3, steps=3, options=TINY)
    assert r.steps_run == 3 or r.n_found == s.n_targets
    nx = round(s.area.width / s.area.l_u)
    free = World(s).free_mask.ravel()
    assert free[r.trajectories].all(), "a UAV in a masked cell"
    for a, b in zip(r.trajectories[:-1], r.trajectories[1:]):
        # Legal moves: one cell at most, and never two UAVs in one cell.
        assert len(set(b.tolist())) == s.n_uavs
        assert np.all(np.maximum(abs(a // nx - b // nx), abs(a % nx - b % nx)) <= 1)
    if method in MPC:
        # IGAFA's budget (Table 1 with N_P = 6, N_IT = 2: 6 + 2 * 8), the same for all.
        assert np.all(r.evaluations == 22)


@pytest.mark.parametrize("method", methods())
def test_each_method_is_deterministic(method):
    a = run_mission(seed=8, steps=6, method=method, options=TINY)
    b = run_mission(seed=8, steps=6, method=method, options=TINY)
    np.testing.assert_array_equal(a.trajectories, b.trajectories)
    assert a.found_step == b.found_step


def test_greedy_never_puts_two_uavs_in_one_cell():
    s = load_scenario("6v4")
    r = run_mission(s, "greedy", seed=1, steps=40)
    assert all(len(set(row.tolist())) == 6 for row in r.trajectories)


def test_parallel_sweeps_its_strips():
    r = run_mission(load_scenario("3v2"), "parallel", seed=0, steps=100)
    cols = r.trajectories % 40
    # UAVs sorted by start column take the west, middle and east strips.
    order = np.argsort(cols[0])
    for k, uav in enumerate(order):
        late = cols[30:, uav]
        assert late.min() >= k * 40 // 3 and late.max() < (k + 1) * 40 // 3


def test_optimizer_parameters_pass_through():
    a = run_mission(seed=2, steps=2, method="pe-de", options={**TINY, "baselines.de_f": 0.9})
    b = run_mission(seed=2, steps=2, method="pe-de", options={**TINY, "baselines.de_f": 0.1})
    assert a.convergence[0][-1] != b.convergence[0][-1] or not np.array_equal(a.trajectories, b.trajectories)


@pytest.mark.parametrize("preset", ["3v2", "3v2-noprior", "6v4"])
def test_greedy_uavs_leave_their_start_cells(preset):
    # With the default C a step in place is never free, so even far from every
    # prior (where J barely varies) a greedy UAV moves off.
    s = load_scenario(preset)
    for seed in range(3):
        r = run_mission(s, "greedy", seed=seed, steps=15)
        moved = (r.trajectories != r.trajectories[0]).any(axis=0)
        assert moved.all(), f"seed {seed}: UAVs {np.flatnonzero(~moved).tolist()} never left their start cells"


def test_with_a_free_stay_greedy_uavs_sit_still():
    # The old C (a stay after a stay free, a start charged) makes "stay" absorbing
    # at N_K = 1: the reason the default changed (docs/assumptions.md).
    c = np.full((9, 9), 0.5)
    ang = np.arctan2(*np.array([(0, 1), (1, 1), (1, 0), (1, -1), (0, -1), (-1, -1), (-1, 0), (-1, 1)]).T)
    d = np.abs(ang[:, None] - ang[None, :])
    c[:8, :8] = np.round(np.minimum(d, 2 * np.pi - d) / np.pi * 4) / 4
    c[8, 8] = 0.0
    s = load_scenario("3v2")
    still = 0
    for seed in range(3):
        r = run_mission(s, "greedy", seed=seed, steps=15, options={"planner.motion_cost": c.tolist()})
        still += int((r.trajectories == r.trajectories[0]).all(axis=0).sum())
    assert still >= 3
