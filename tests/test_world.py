"""The stepping world: one full step against the numpy transcription, invariants, determinism."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import paper_eqs as eq
from uavsearch import Scenario, World, WorldError, model

SMALL = Scenario(
    area={"width": 1000.0, "height": 800.0},
    uavs=[[150.0, 150.0], [550.0, 450.0], [850.0, 650.0]],
    targets=[{"kind": "normal", "mean": [500.0, 400.0], "cov": [[40000.0, 10000.0], [10000.0, 30000.0]]}, {"kind": "uniform"}],
)


def _updates(p_pred, chi, psi, world, p_f, eta_h=0.95, eta_r1=0.67, eta_r2=0.9, false_alarm="per_uav",
             likelihood="paper"):
    """Eq 11-18 applied by hand from the world's reported alarms, UAV by UAV; Eq 11-12
    with the reading's likelihood (P(alarm | T) for p^D, P(alarm | no T) for p^F):
    as printed ("paper") or derived from the false-alarm model ("consistent")."""
    ny, nx = chi.shape
    gt = p_pred.shape[0] // ny
    p, chi, psi = p_pred.copy(), chi.copy(), psi.copy()
    seen = np.zeros_like(chi, dtype=bool)
    half = world.alarms.shape[1] // 2
    pd_win = np.array([[eq.eq6(100.0 * np.hypot(dr, dc)) for dc in range(-half, half + 1)] for dr in range(-half, half + 1)])
    for i, cell in enumerate(world.uav_cells):
        r0, c0 = divmod(int(cell), nx)
        n_inside = int((world.alarms[i] >= 0).sum())
        for wr in range(2 * half + 1):
            for wc in range(2 * half + 1):
                r, c = r0 + wr - half, c0 + wc - half
                if not (0 <= r < ny and 0 <= c < nx):
                    assert world.alarms[i, wr, wc] == -1
                    continue
                alarm = world.alarms[i, wr, wc] == 1
                p_d = pd_win[wr, wc]
                seen[r, c] = True
                block = p[r * gt:(r + 1) * gt, c * gt:(c + 1) * gt]
                hit, b = eq.reading(p_d, p_f, n_inside, likelihood=likelihood, model=false_alarm)
                block[:] = eq.eq11(block, hit, b) if alarm else eq.eq12(block, hit, b)
                chi[r, c] = eq.eq14(chi[r, c], p_d)
                psi[r, c] = eq.eq16(psi[r, c], p_d, eta_r1) if alarm else eq.eq17(psi[r, c], p_d, eta_r1)
    chi[~seen] *= eta_h
    psi[~seen] *= eta_r2
    return p, chi, psi


@pytest.mark.slow
@pytest.mark.parametrize("likelihood,p_filter", [("paper", None), ("paper", 0.07), ("consistent", None)])
@pytest.mark.parametrize("false_alarm", ["per_uav", "per_cell"])
def test_one_full_step_matches_the_transcription(false_alarm, likelihood, p_filter):
    w = World(SMALL.replace(**{"sensing.p_false": 0.6 if false_alarm == "per_uav" else 0.2,
                               "sensing.false_alarm": false_alarm, "sensing.likelihood": likelihood,
                               "sensing.p_filter": p_filter}), seed=5)
    s = w.scenario.sensing
    p_f = s.p_filter if likelihood == "paper" and s.p_filter is not None else s.p_false
    for controls in ([1, 7, 4], [0, 6, 5], [2, 8, 3], [4, 4, 4], [5, 5, 5]):
        p0, chi0, psi0 = w.probability, w.certainty, w.response
        w.step(controls)
        # Eq 10 from the UAVs' new positions and headings, then the updates.
        p_pred = eq.eq10(p0, w.uav_positions, w.headings)
        p, chi, psi = _updates(p_pred, chi0, psi0, w, p_f=p_f, false_alarm=false_alarm, likelihood=likelihood)
        np.testing.assert_allclose(w.probability, np.minimum(p, 1.0), rtol=1e-6, atol=1e-14)
        np.testing.assert_allclose(w.certainty, chi, rtol=1e-12)
        np.testing.assert_allclose(w.response, psi, rtol=1e-12, atol=1e-15)
    assert (w.alarms == 1).any(), "a false-alarm rate of 0.2 raises alarms"


def test_initial_maps():
    w = World(seed=0)
    assert w.probability.shape == (80, 80) and w.certainty.shape == (40, 40)
    assert np.all(w.certainty == 0) and np.all(w.response == 0)
    # p = 1 - prod_j (1 - P_j): close to the sum of the two priors' masses (2).
    assert 1.99 < w.probability.sum() < 2.0
    np.testing.assert_allclose(w.existence, model.cell_existence(w.probability, gamma_t=2))


def test_window_pd_is_eq6():
    w = World(seed=0)
    ref = [[eq.eq6(100.0 * np.hypot(r, c)) for c in range(-2, 3)] for r in range(-2, 3)]
    np.testing.assert_allclose(w.window_pd, ref)


def test_targets_and_uavs():
    w = World(seed=3)
    np.testing.assert_allclose(w.uav_positions, [[850, 850], [1850, 3550], [1250, 2250]])
    assert w.target_positions.shape == (2, 2)
    w.step([2, 8, 0])
    np.testing.assert_allclose(w.headings, [[0, 1], [0, 0], [1, 0]])
    np.testing.assert_allclose(w.uav_positions, [[850, 950], [1850, 3550], [1350, 2250]])


def test_bad_controls():
    w = World(SMALL.replace(uavs=[[50.0, 50.0], [150.0, 50.0]]), seed=1)
    with pytest.raises(WorldError, match="one control per UAV"):
        w.step([1])
    with pytest.raises(WorldError, match="out of range"):
        w.step([1, 9])
    with pytest.raises(WorldError, match="out of the mission grid"):
        w.step([5, 8])
    with pytest.raises(WorldError, match="share mission cell"):
        w.step([0, 8])


def test_same_seed_same_world():
    def run(seed):
        w = World(seed=seed)
        for k in range(15):
            w.step([k % 8, 6, 0])
        return w.target_positions, w.probability, w.alarms

    a, b, c = run(11), run(11), run(12)
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x, y)
    assert not np.array_equal(a[0], c[0])


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 10_000), st.lists(st.lists(st.integers(0, 8), min_size=3, max_size=3), min_size=1, max_size=12))
def test_invariants_under_random_legal_moves(seed, moves):
    w = World(SMALL, seed=seed)
    for mv in moves:
        controls = [8, 8, 8]
        for i, u in enumerate(mv):
            trial = controls.copy()
            trial[i] = u
            if _legal(w, trial):
                controls = trial
        w.step(controls)
        for m in (w.probability, w.certainty, w.response):
            assert np.all((m >= 0) & (m <= 1))
        assert len(set(w.uav_cells.tolist())) == 3
        assert len(set(w.target_cells.tolist())) == 2


def _legal(w, controls):
    nx = 10
    cells = []
    for cell, u in zip(w.uav_cells, controls):
        r, c = divmod(int(cell), nx)
        dc, dr = [(1, 0), (1, 1), (0, 1), (-1, 1), (-1, 0), (-1, -1), (0, -1), (1, -1), (0, 0)][u]
        if not (0 <= r + dr < 8 and 0 <= c + dc < nx):
            return False
        cells.append((r + dr) * nx + c + dc)
    return len(set(cells)) == len(cells)
