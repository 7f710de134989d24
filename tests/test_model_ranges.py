"""Property tests of every function of uavsearch.model over the whole range its
validation accepts (issue 12), mass conservation of Eq 10 included: strong
evasive forces (A_a, A_b up to 1e6), many UAVs, UAVs outside the map, L_Tmax up
to the cell side. Each is checked against the numpy transcription or its
invariants; arguments just outside the range are refused."""

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

import paper_eqs as eq
from uavsearch import ModelError, model

unit = st.floats(0.0, 1.0)
#: A force amplitude anywhere in [0, 1e6], log-spread so that 1e-3 and 1e6 both come up.
amplitude = st.one_of(st.just(0.0), st.just(1e6), st.floats(-3, 6).map(lambda e: 10.0**e))
length = st.floats(1.0, 5000.0)
coordinate = st.floats(-2000.0, 2500.0)


@given(arrays(float, 5, elements=st.floats(0, 1e7)), unit, unit, st.floats(0, 1e4), st.floats(0, 1e4))
def test_eq6_whole_range(d, p1, p2, a, b):
    assume(a != b)
    p_max, p_min, d_min, d_max = max(p1, p2), min(p1, p2), min(a, b), max(a, b)
    got = model.detection_probability(d, p_max=p_max, p_min=p_min, d_min=d_min, d_max=d_max)
    np.testing.assert_allclose(got, [eq.eq6(v, p_max, p_min, d_min, d_max) for v in d], rtol=1e-12, atol=1e-15)
    assert np.all((got >= p_min - 1e-15) & (got <= p_max + 1e-15))


@given(st.tuples(coordinate, coordinate), arrays(float, (4, 2), elements=coordinate),
       arrays(float, (4, 2), elements=st.sampled_from([-1.0, 0.0, 0.6, 1.0])), amplitude, amplitude, length, length, length)
def test_eq1_3_whole_range(target, uavs, headings, a_a, a_b, d_a, d_b1, d_b2):
    t = np.array(target)
    for u, h in zip(uavs, headings):
        r = t - u
        if np.linalg.norm(r) > 0 and np.linalg.norm(h) > 0:
            assume(abs(r @ h) > 1e-9 * np.linalg.norm(r) * np.linalg.norm(h))
    kw = dict(a_a=a_a, delta_a=d_a, a_b=a_b, delta_b1=d_b1, delta_b2=d_b2)
    got = model.evasive_force(t, uavs, headings, **kw)
    ref = eq.eq1_3(t, uavs, headings, **kw)
    np.testing.assert_allclose(got, ref, rtol=1e-12, atol=1e-15 * (a_a + a_b + 1))
    assert np.all(np.isfinite(got)) and np.linalg.norm(got) <= 4 * (a_a + a_b) * (1 + 1e-12)


@given(st.floats(0, 2 * np.pi), st.one_of(st.floats(0, 30), st.floats(-3, 7).map(lambda e: 10.0**e)), st.floats(0, 50))
def test_eq5_whole_range(angle, norm, l_tmax):
    f = norm * np.array([np.cos(angle), np.sin(angle)])
    shift, sigma = model.step_distribution(f, l_tmax=l_tmax)
    ref_shift, ref_sigma = eq.eq5(f, l_tmax)
    np.testing.assert_allclose(shift, ref_shift, rtol=1e-12, atol=1e-13)
    assert sigma == pytest.approx(ref_sigma, rel=1e-9, abs=1e-13)
    # Eq 5: the step stays within L_Tmax (the domain of Eq 8-9).
    assert np.linalg.norm(shift) + 3 * sigma <= l_tmax * (1 + 1e-12) + 1e-12


@given(st.floats(-1, 1), st.floats(-1, 1), st.floats(0, 1), st.floats(1.0, 500.0))
def test_eq8_9_whole_range(ux, uy, frac, cell):
    sigma = frac * cell / 3
    sx, sy = ux * (cell - 3 * sigma), uy * (cell - 3 * sigma)
    got = model.diffusion_stencil([sx, sy], sigma, cell=cell)
    assert got.sum() == pytest.approx(1.0, abs=1e-12) and np.all(got >= 0)
    np.testing.assert_allclose(got, eq.eq8_9([sx, sy], sigma, cell), rtol=1e-6, atol=1e-12)


def test_eq8_9_refuses_a_step_beyond_the_neighbourhood():
    for shift, sigma in (([50.1, 0.0], 0.0), ([40.0, 0.0], 4.0), ([0.0, 0.0], 16.7), ([np.inf, 0], 0.0)):
        with pytest.raises(ModelError, match="shift|sigma"):
            model.diffusion_stencil(shift, sigma)


maps = arrays(float, (7, 9), elements=st.one_of(st.just(0.0), st.floats(0, 1), st.floats(0, 1e-6)))


@settings(max_examples=40, deadline=None)
@given(maps, st.integers(1, 6).flatmap(lambda n: arrays(float, (n, 2), elements=st.floats(-300.0, 750.0))),
       st.sampled_from([0.0, 0.7071067811865476, 1.0, -1.0]), amplitude, amplitude, st.floats(0, 50), length)
def test_eq10_whole_range_conserves_mass_and_matches(p, uavs, hx, a_a, a_b, l_tmax, d_a):
    headings = np.tile([hx, np.sqrt(max(0.0, 1 - hx * hx))], (len(uavs), 1))
    kw = dict(a_a=a_a, a_b=a_b, delta_a=d_a, l_tmax=l_tmax)
    got = model.predict(p, uavs, headings, **kw)
    assert got.sum() == pytest.approx(p.sum(), rel=1e-12, abs=1e-15)
    assert np.all(got >= 0)
    ref = eq.eq10(p, uavs, headings, cell=50.0, l_tmax=l_tmax, a_a=a_a, a_b=a_b, delta_a=d_a)
    np.testing.assert_allclose(got, ref, rtol=1e-6, atol=1e-12 * max(p.max(), 1e-300))


def test_eq10_refuses_what_is_outside_its_range():
    p = np.full((4, 4), 0.1)
    for kw in (dict(l_tmax=50.1), dict(a_a=1.1e6), dict(a_b=-1.0), dict(delta_a=0.0), dict(cell=np.nan)):
        with pytest.raises(ModelError):
            model.predict(p, [[0.0, 0.0]], [[1.0, 0.0]], **kw)
    with pytest.raises(ModelError, match=r"p\["):
        model.predict(np.full((4, 4), 1.5), [[0.0, 0.0]], [[1.0, 0.0]])


@given(arrays(float, 6, elements=unit), arrays(float, 6, elements=unit), arrays(float, 6, elements=unit),
       arrays(bool, 6))
def test_eq11_12_whole_range(prior, p_d, p_f, alarm):
    got = model.bayes_update(prior, p_d, p_f, alarm)
    assert np.all((got >= 0) & (got <= 1))
    for g, x, d, f, a in zip(got, prior, p_d, p_f, alarm):
        den = d * x + f * (1 - x) if a else (1 - d) * x + (1 - f) * (1 - x)
        if den > 1e-12:
            ref = eq.eq11(x, d, f) if a else eq.eq12(x, d, f)
            # The transcription's denominator (1 - p_f + ...) cancels: its own error is about eps / den.
            assert g == pytest.approx(ref, rel=1e-9 + 4 * np.finfo(float).eps / den, abs=1e-12)


@given(arrays(float, 6, elements=unit), arrays(float, 6, elements=unit), arrays(bool, 6),
       st.floats(0, 1).filter(lambda v: v > 0), unit, unit)
def test_eq14_18_whole_range(x, p_d, alarm, eta_r1, eta_h, eta_r2):
    chi = model.certainty_visit(x, p_d)
    np.testing.assert_allclose(chi, eq.eq14(x, p_d), rtol=1e-12)
    psi = model.response_visit(x, p_d, alarm, eta_r1=eta_r1)
    ref = np.where(alarm, eq.eq16(x, p_d, eta_r1), eq.eq17(x, p_d, eta_r1))
    np.testing.assert_allclose(psi, ref, rtol=1e-12, atol=1e-15)
    for v in (chi, psi, model.certainty_decay(x, eta_h=eta_h), model.response_decay(x, eta_r2=eta_r2)):
        assert np.all((v >= 0) & (v <= 1))
    np.testing.assert_allclose(model.certainty_decay(x, eta_h=eta_h), eta_h * x)
    np.testing.assert_allclose(model.response_decay(x, eta_r2=eta_r2), eta_r2 * x)


@given(arrays(float, (6, 8), elements=unit), st.sampled_from([1, 2]))
def test_eq7_whole_range(p, gt):
    got = model.cell_existence(p, gamma_t=gt)
    np.testing.assert_allclose(got, eq.eq7(p, gt), rtol=1e-12, atol=1e-15)
    assert np.all((got >= 0) & (got <= 1))


@given(arrays(float, 4, elements=st.floats(0, 200)), st.floats(1, 200))
def test_eq21_whole_range(q, n_k):
    got = model.influence(q, n_k)
    np.testing.assert_allclose(got, [eq.eq21(v, n_k) for v in q], rtol=1e-14)
    assert np.all((got > 0) & (got <= 1))


@given(arrays(float, 5, elements=st.floats(0, 1, exclude_max=True)), st.integers(1, 100_000), st.floats(0, 1),
       st.integers(1, 100_000), st.floats(0, 1e6), st.floats(-700, 700))
def test_eq26_29_whole_range(xi, n_it, frac, n_l, a_it, b_it):
    t = frac * n_it
    got = model.gene_location(xi, t, n_it, n_l, a_it=a_it, b_it=b_it)
    assert np.all((got >= 0) & (got < n_l))


def test_eq26_29_refuses_what_is_outside_its_range():
    for kw in (dict(n_l=0), dict(n_l=100_001), dict(n_l=True), dict(n_l=2.5), dict(a_it=-1.0), dict(b_it=701.0)):
        args = dict(xi=[0.5], t=1, n_it=10, n_l=5) | kw
        with pytest.raises(ModelError):
            model.gene_location(args.pop("xi"), args.pop("t"), args.pop("n_it"), args.pop("n_l"), **args)


@given(st.integers(0, 10**6), st.integers(0, 10**6), st.integers(1, 10**4))
def test_eq38_whole_range(a, b, n_x):
    got = model.shift_cell(a, b, n_x)
    ra, ca, rb, cb, rg, cg = a // n_x, a % n_x, b // n_x, b % n_x, got // n_x, got % n_x
    assert max(abs(rg - ra), abs(cg - ca)) <= 1
    assert max(abs(rb - rg), abs(cb - cg)) <= max(abs(rb - ra), abs(cb - ca))


def test_eq10_a_full_cell_step_out_of_the_map_keeps_the_mass_in_place():
    """L_Tmax = L_T and a saturated force pointing out of the map: the border
    cell's whole step leaves the neighbourhood inside; the mass stays (the limit
    of shorter steps), and nothing is lost."""
    p = np.zeros((4, 5))
    p[1, 4] = 0.6  # the east border column
    p[2, 2] = 0.3
    uav, head = [[-1e4, 75.0]], [[1.0, 0.0]]
    out = model.predict(p, uav, head, l_tmax=50.0, a_a=1e6, delta_a=1e6)
    assert out.sum() == pytest.approx(0.9, abs=1e-15)
    assert out[:, 4].sum() == pytest.approx(0.6, abs=1e-12)  # kept in its column
    assert out[:, 3].sum() == pytest.approx(0.3, abs=1e-4)  # moved (all but 1e-5 of it) one cell east
    np.testing.assert_allclose(out, eq.eq10(p, uav, head, cell=50.0, l_tmax=50.0, a_a=1e6, delta_a=1e6), atol=1e-12)
