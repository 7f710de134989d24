"""uavsearch.model against direct numpy transcriptions of the equations."""

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

import paper_eqs as eq
from uavsearch import ModelError, model

unit = st.floats(0.0, 1.0)


def test_eq6_detection_probability():
    d = np.array([0.0, 50.0, 99.9, 100.0, 141.4, 200.0, 283.0, 399.9, 400.0, 1e4])
    np.testing.assert_allclose(model.detection_probability(d), [eq.eq6(v) for v in d], rtol=1e-14)
    kw = dict(p_max=0.9, p_min=0.1, d_min=50.0, d_max=250.0)
    np.testing.assert_allclose(model.detection_probability(d, **kw), [eq.eq6(v, 0.9, 0.1, 50.0, 250.0) for v in d])
    assert model.detection_probability(150.0) == pytest.approx(eq.eq6(150.0))
    with pytest.raises(ModelError, match="d_min"):
        model.detection_probability(d, d_min=500.0, d_max=400.0)


@given(
    target=arrays(float, 2, elements=st.floats(0, 4000)),
    uavs=arrays(float, (3, 2), elements=st.floats(0, 4000)),
    headings=arrays(float, (3, 2), elements=st.sampled_from([-1.0, -0.5, 0.0, 0.5, 1.0])),
)
def test_eq1_3_evasive_force(target, uavs, headings):
    # Skip the measure-zero boundary e_ia . e_i = 0 of Eq 2, where rounding decides.
    for u, h in zip(uavs, headings):
        r = target - u
        if np.linalg.norm(r) > 0 and np.linalg.norm(h) > 0:
            assume(abs(r @ h) > 1e-9 * np.linalg.norm(r) * np.linalg.norm(h))
    got = model.evasive_force(target, uavs, headings)
    assert got.shape == (2,)
    np.testing.assert_allclose(got, eq.eq1_3(target, uavs, headings), rtol=1e-12, atol=1e-15)


def test_eq1_3_special_cases():
    # Distance 0 adds no force; a zero heading no force B; on the path, the left perpendicular.
    assert np.all(model.evasive_force([5.0, 5.0], [[5.0, 5.0]], [[1.0, 0.0]]) == 0)
    only_a = model.evasive_force([100.0, 0.0], [[0.0, 0.0]], [[0.0, 0.0]])
    np.testing.assert_allclose(only_a, [np.exp(-0.5), 0.0])
    on_path = model.evasive_force([100.0, 0.0], [[0.0, 0.0]], [[1.0, 0.0]], a_a=0.0)
    np.testing.assert_allclose(on_path, [0.0, 0.8 * np.exp(-0.6)], atol=1e-16)
    params = dict(a_a=2.0, delta_a=300.0, a_b=1.5, delta_b1=200.0, delta_b2=100.0)
    t, u, h = [310.0, 250.0], [[200.0, 200.0], [400.0, 300.0]], [[1.0, 1.0], [0.0, -1.0]]
    np.testing.assert_allclose(model.evasive_force(t, u, h, **params), eq.eq1_3(t, u, h, **params), rtol=1e-12)


@given(arrays(float, 2, elements=st.floats(-5, 5)), st.floats(0, 50))
def test_eq5_step_distribution(force, l_tmax):
    shift, sigma = model.step_distribution(force, l_tmax=l_tmax)
    ref_shift, ref_sigma = eq.eq5(force, l_tmax)
    np.testing.assert_allclose(shift, ref_shift, rtol=1e-12, atol=1e-14)
    assert sigma == pytest.approx(ref_sigma, rel=1e-12, abs=1e-14)
    assert np.linalg.norm(shift) + 3 * sigma <= l_tmax + 1e-9


@given(st.floats(-1, 1), st.floats(-1, 1), st.floats(0, 50 / 3))
def test_eq8_9_stencil(ux, uy, sigma):
    # The whole accepted range: max(|shift_x|, |shift_y|) + 3 sigma <= L_T = 50 (Eq 5 with L_Tmax <= L_T).
    sx, sy = ux * (50 - 3 * sigma), uy * (50 - 3 * sigma)
    got = model.diffusion_stencil([sx, sy], sigma)
    assert got.shape == (3, 3)
    assert got.sum() == pytest.approx(1.0, abs=1e-12)
    assert np.all(got >= 0)
    np.testing.assert_allclose(got, eq.eq8_9([sx, sy], sigma, 50.0), rtol=1e-6, atol=1e-12)


def test_eq8_9_vanishing_sigma_is_the_overlap():
    got = model.diffusion_stencil([12.5, -25.0], 0.0)
    np.testing.assert_allclose(got, np.outer([0.5, 0.5, 0.0], [0.0, 0.75, 0.25]), atol=1e-12)
    np.testing.assert_allclose(model.diffusion_stencil([12.5, -25.0], 1e-9), got, atol=1e-8)


def test_eq10_predict_matches_transcription():
    rng = np.random.default_rng(3)
    p = rng.random((12, 14)) * 0.1
    p[3, 4] = 0.9
    uavs = np.array([[210.0, 160.0], [600.0, 420.0]])
    headings = np.array([[1.0, 0.0], [-np.sqrt(0.5), np.sqrt(0.5)]])
    got = model.predict(p, uavs, headings)
    ref = eq.eq10(p, uavs, headings)
    np.testing.assert_allclose(got, ref, rtol=1e-6, atol=1e-15)
    assert got.sum() == pytest.approx(p.sum(), rel=1e-12)
    # Other parameters are honoured too.
    kw = dict(cell=40.0, l_tmax=30.0, a_a=3.0, delta_a=200.0, a_b=2.0, delta_b1=150.0, delta_b2=80.0)
    fkw = {k: v for k, v in kw.items() if k not in ("cell", "l_tmax")}
    ref = eq.eq10(p, uavs * 0.8, headings, cell=40.0, l_tmax=30.0, **fkw)
    np.testing.assert_allclose(model.predict(p, uavs * 0.8, headings, **kw), ref, rtol=1e-6, atol=1e-15)


@given(
    p=arrays(float, (9, 11), elements=st.one_of(st.just(0.0), st.floats(0, 1), st.floats(0, 1e-8))),
    uav=arrays(float, (2, 2), elements=st.floats(0, 550)),
    heading=arrays(float, (2, 2), elements=st.sampled_from([-1.0, 0.0, 1.0])),
)
def test_predict_conserves_mass_and_stays_non_negative(p, uav, heading):
    out = model.predict(p, uav, heading)
    assert abs(out.sum() - p.sum()) <= 1e-9 * max(p.sum(), 1.0)
    assert np.all(out >= 0)


def test_eq7_cell_existence():
    rng = np.random.default_rng(0)
    p = rng.random((8, 6)) * 0.3
    np.testing.assert_allclose(model.cell_existence(p, gamma_t=2), eq.eq7(p, 2), rtol=1e-12, atol=1e-16)
    np.testing.assert_allclose(model.cell_existence(p, gamma_t=1), p, rtol=1e-12, atol=1e-16)
    with pytest.raises(ModelError, match="gamma_t"):
        model.cell_existence(p, gamma_t=4)


@given(unit, unit, st.floats(0, 0.5), st.booleans())
def test_eq11_12_bayes(prior, p_d, p_f, alarm):
    got = model.bayes_update(prior, p_d, p_f, alarm)
    assert 0.0 <= got <= 1.0
    f = eq.eq11 if alarm else eq.eq12
    den = (p_d - p_f) * prior + p_f if alarm else 1 + (p_f - p_d) * prior - p_f
    if abs(den) < 1e-12:
        # An observation of (nearly) zero probability under the model.
        assert 0.0 <= got <= 1.0
        return
    ref = f(prior, p_d, p_f)
    # The transcription's denominator cancels: its own error grows as 1 / den.
    assert got == pytest.approx(min(max(ref, 0.0), 1.0), rel=1e-12 + 1e-15 / abs(den), abs=1e-15)


def test_eq11_12_broadcast():
    prior = np.linspace(0, 1, 7)
    got = model.bayes_update(prior, 0.8, 0.01, [True, False, True, False, True, False, True])
    ref = [eq.eq11(v, 0.8, 0.01) if k % 2 == 0 else eq.eq12(v, 0.8, 0.01) for k, v in enumerate(prior)]
    np.testing.assert_allclose(got, ref, rtol=1e-12)


@given(unit, unit, st.booleans(), st.floats(0.05, 1.0))
def test_eq14_16_17_visits(x, p_d, alarm, eta_r1):
    chi = model.certainty_visit(x, p_d)
    assert chi == pytest.approx(eq.eq14(x, p_d)) and 0 <= chi <= 1
    psi = model.response_visit(x, p_d, alarm, eta_r1=eta_r1)
    ref = eq.eq16(x, p_d, eta_r1) if alarm else eq.eq17(x, p_d, eta_r1)
    assert psi == pytest.approx(ref, rel=1e-12, abs=1e-15) and 0 <= psi <= 1


def test_eq15_18_decay():
    np.testing.assert_allclose(model.certainty_decay([0.5, 1.0]), [0.475, 0.95])
    np.testing.assert_allclose(model.response_decay([0.5, 1.0]), [0.45, 0.9])


def test_eq21_influence():
    q = np.arange(1, 11)
    np.testing.assert_allclose(model.influence(q, 10), [eq.eq21(v, 10) for v in q], rtol=1e-15)


@given(st.floats(0, 0.999999), st.integers(1, 40), st.integers(1, 60), st.floats(0.1, 3), st.floats(-2, 3))
def test_eq26_29_gene_location(xi, n_it, n_l, a_it, b_it):
    t = max(1, n_it // 2)
    got = model.gene_location(xi, t, n_it, n_l, a_it=a_it, b_it=b_it)
    assert got + 1 == min(eq.eq26_29(xi, t, n_it, n_l, a_it, b_it), n_l)
    assert 0 <= got < n_l


def test_eq26_29_concentrates_on_the_head_late():
    xi = np.linspace(0, 0.999, 2000)
    early = model.gene_location(xi, 1, 50, 20, a_it=1.0, b_it=5.0)
    late = model.gene_location(xi, 50, 50, 20, a_it=5.0, b_it=5.0)
    assert late.mean() < early.mean()


@given(st.integers(0, 1599), st.integers(0, 1599))
def test_eq38_shift_cell(a, b):
    got = model.shift_cell(a, b, 40)
    assert got == eq.eq38(a + 1, b + 1, 40) - 1
    ra, ca, rb, cb, rg, cg = a // 40, a % 40, b // 40, b % 40, got // 40, got % 40
    assert max(abs(rg - ra), abs(cg - ca)) <= 1
    assert max(abs(rb - rg), abs(cb - cg)) <= max(abs(rb - ra), abs(cb - ca))
