"""False alarms per UAV per step (Section 2.3) against p^F, both models, edges included."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.stats import binomtest

import paper_eqs as eq

from uavsearch import ModelError, Scenario, World, model

# No target anywhere near: every alarm is a false one. The UAVs sit at the
# centre, on an edge and in a corner (windows of 25, 15 and 9 cells).
FAR = Scenario(targets=[{"kind": "normal", "mean": [3950.0, 3950.0], "cov": [[100.0, 0.0], [0.0, 100.0]]}],
               uavs=[[2050.0, 2050.0], [50.0, 2050.0], [50.0, 50.0]])


def _count(scenario, steps=3000, seed=0):
    w = World(scenario, seed=seed)
    per_uav = np.zeros((steps, 3), dtype=int)
    for k in range(steps):
        w.step([8, 8, 8])
        per_uav[k] = (w.alarms == 1).sum(axis=(1, 2))
    return per_uav


@pytest.mark.parametrize("p_f", [0.01, 0.2])
def test_per_uav_false_alarms_come_at_rate_p_f_at_most_one_a_step(p_f):
    n = _count(FAR.replace(**{"sensing.p_false": p_f}))
    assert n.max() <= 1
    for uav in range(3):
        k = int(n[:, uav].sum())
        assert binomtest(k, len(n), p_f).pvalue > 1e-3, (uav, k)


def test_per_uav_lost_edge_loses_the_places_outside():
    n = _count(FAR.replace(**{"sensing.p_false": 0.3, "sensing.false_alarm_edge": "lost"}))
    for uav, inside in enumerate((25, 15, 9)):
        assert binomtest(int(n[:, uav].sum()), len(n), 0.3 * inside / 25).pvalue > 1e-3


def test_per_cell_false_alarms_come_at_p_f_per_cell():
    n = _count(FAR.replace(**{"sensing.p_false": 0.01, "sensing.false_alarm": "per_cell"}), steps=2000)
    for uav, inside in enumerate((25, 15, 9)):
        assert binomtest(int(n[:, uav].sum()), len(n) * inside, 0.01).pvalue > 1e-3


def test_sensing_noise_is_aligned_across_paths():
    # Two worlds on one seed, with UAVs on different paths, draw the same false alarms.
    a, b = World(FAR, seed=3), World(FAR, seed=3)
    hits_a, hits_b = [], []
    for _ in range(400):
        a.step([8, 8, 8])
        b.step([2, 0, 2])  # north, east, north: windows move, some cut by the edge
        hits_a.append((a.alarms == 1).sum(axis=(1, 2)) > 0)
        hits_b.append((b.alarms == 1).sum(axis=(1, 2)) > 0)
        if b.uav_cells.max() >= 39 * 40:
            break
    np.testing.assert_array_equal(np.array(hits_a), np.array(hits_b))


@settings(max_examples=200, deadline=None)
@given(st.floats(0, 1), st.floats(0, 1), st.sampled_from(["per_uav", "per_cell"]), st.sampled_from(["inside", "lost"]),
       st.integers(1, 99).map(lambda h: 2 * (h // 2) + 1), st.data())
def test_consistent_likelihood_matches_the_transcription(p_d, p_f, false_alarm, edge, side, data):
    n_window = side * side
    n_inside = data.draw(st.integers(1, n_window))
    hit, b = model.alarm_likelihood(p_d, p_f, likelihood="consistent", false_alarm=false_alarm, edge=edge,
                                    n_inside=n_inside, n_window=n_window)
    b_ref = eq.cell_false_alarm(p_f, n_inside, n_window, model=false_alarm, edge=edge)
    hit_ref, _ = eq.alarm_likelihood(p_d, b_ref)
    assert b == pytest.approx(b_ref, rel=1e-15, abs=1e-300)
    assert hit == pytest.approx(hit_ref, rel=1e-12, abs=1e-15)
    assert 0 <= b <= hit <= 1


@settings(max_examples=200, deadline=None)
@given(st.floats(0, 1), st.floats(0, 1), st.sampled_from(["per_uav", "per_cell"]), st.integers(1, 25),
       st.floats(0, 1), st.booleans())
def test_paper_likelihood_is_eq_11_12_as_printed(p_d, p_f, false_alarm, n_inside, prior, alarm):
    # The default: P(alarm | T) = p^D and P(alarm | no T) = p^F, whatever the false-alarm model and window.
    assert model.alarm_likelihood(p_d, p_f, false_alarm=false_alarm, n_inside=n_inside) == (p_d, p_f)
    # Eq 11 and 12 as printed, against the core's update (one fine cell).
    den = (p_d - p_f) * prior + p_f if alarm else 1 + (p_f - p_d) * prior - p_f
    got = model.bayes_update(np.array([prior]), np.array([p_d]), np.array([p_f]), np.array([alarm]))[0]
    if den > 1e-9:
        want = eq.eq11(prior, p_d, p_f) if alarm else eq.eq12(prior, p_d, p_f)
        assert got == pytest.approx(want, rel=1e-9, abs=1e-12)
    assert 0 <= got <= 1


def test_alarm_likelihood_refuses_bad_arguments():
    with pytest.raises(ModelError, match="likelihood"):
        model.alarm_likelihood(0.9, 0.01, likelihood="literal")
    with pytest.raises(ModelError, match="false_alarm"):
        model.alarm_likelihood(0.9, 0.01, false_alarm="sometimes")
    with pytest.raises(ModelError, match="n_inside"):
        model.alarm_likelihood(0.9, 0.01, n_inside=26)
    with pytest.raises(ModelError, match="p_f"):
        model.alarm_likelihood(0.9, 1.5)
