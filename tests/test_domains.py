"""Issue 12: model functions inside their domain, the world's inputs checked,
and no silent wrong result (mass conservation under strong evasive force)."""

import numpy as np
import pytest

import uavsearch as u
from uavsearch import ModelError, Scenario, ScenarioError, UavSearchError, World, WorldError, model


# --- the fast prediction under strong force (silent mass loss) ------------------------------

@pytest.mark.parametrize("a", [5.0, 18.0, 20.0, 50.0, 100.0, 1e3, 1e6])
def test_predict_conserves_mass_under_strong_force(a):
    p = np.full((10, 10), 0.01)
    out = model.predict(p, [[260.0, 240.0]], [[1.0, 0.0]], a_a=a, a_b=a)
    assert out.sum() == pytest.approx(1.0, abs=1e-12)


def test_predict_matches_the_closed_form_chain_under_strong_force():
    """predict against the package's own evasive_force -> step_distribution -> diffusion_stencil."""
    p = np.full((10, 10), 0.01)
    uav, head, kw = [[260.0, 240.0]], [[1.0, 0.0]], dict(a_a=50.0, a_b=50.0)
    ref = np.zeros_like(p)
    for r in range(10):
        for c in range(10):
            f = model.evasive_force([(c + 0.5) * 50, (r + 0.5) * 50], uav, head, **kw)
            shift, sigma = model.step_distribution(f)
            st = model.diffusion_stencil(shift, sigma)
            for dy in range(3):
                for dx in range(3):
                    rr, cc = r + dy - 1, c + dx - 1
                    if 0 <= rr < 10 and 0 <= cc < 10:
                        ref[rr, cc] += p[r, c] * st[dy, dx]
    # The closed form does not renormalise at the border: compare away from it.
    got = model.predict(p, uav, head, **kw)
    np.testing.assert_allclose(got[2:-2, 2:-2], ref[2:-2, 2:-2], atol=1e-13)


def test_world_keeps_mass_without_sensing_under_strong_force():
    s = Scenario.paper().replace(**{"sensing.p_max": 0.0, "sensing.p_min": 0.0, "sensing.p_false": 0.0,
                                    "motion.a_a": 100.0, "motion.a_b": 100.0})
    w = World(s, seed=0)
    m0 = w.probability.sum()
    for _ in range(5):
        w.step([1, 7, 0])
    assert w.probability.sum() == pytest.approx(m0, rel=1e-12)


def test_many_clustered_uavs_keep_mass_at_the_paper_defaults():
    """80 UAVs just outside the map, at the paper's force amplitudes: |F| reaches 80."""
    p = np.full((10, 10), 0.01)
    uavs = np.array([[-10.0 - 0.1 * i, 240.0] for i in range(80)])
    out = model.predict(p, uavs, np.tile([1.0, 0.0], (80, 1)))
    assert out.sum() == pytest.approx(1.0, abs=1e-12)


# --- model functions refuse arguments outside their domain --------------------------------

@pytest.mark.parametrize("call, arg", [
    (lambda: model.diffusion_stencil([np.nan, 0.0], 10.0), "shift"),
    (lambda: model.diffusion_stencil([200.0, 0.0], 1.0), "shift"),
    (lambda: model.diffusion_stencil([0.0, 0.0], np.inf), "sigma"),
    (lambda: model.detection_probability(np.nan), "d"),
    (lambda: model.detection_probability(-50.0), "d"),
    (lambda: model.certainty_visit(0.5, 1.5), "p_d"),
    (lambda: model.certainty_visit(1.5, 0.5), "chi"),
    (lambda: model.certainty_decay(0.5, eta_h=2.0), "eta_h"),
    (lambda: model.response_decay(0.5, eta_r2=-1.0), "eta_r2"),
    (lambda: model.response_visit(0.5, 2.0, True), "p_d"),
    (lambda: model.bayes_update(0.5, 1.5, 0.1, True), "p_d"),
    (lambda: model.bayes_update(np.nan, 0.5, 0.1, True), "prior"),
    (lambda: model.predict(np.full((4, 4), 0.1), [[0.0, 0.0]], [[1.0, 0.0]], l_tmax=200.0), "l_tmax"),
    (lambda: model.predict(np.full((4, 4), np.nan), [[0.0, 0.0]], [[1.0, 0.0]]), "p"),
    (lambda: model.predict(np.full((4, 4), 0.1), [[np.nan, 0.0]], [[1.0, 0.0]]), "uavs"),
    (lambda: model.predict(np.full((4, 4), 0.1), [[0.0, 0.0]], [[1.0, 0.0]], a_a=1e300), "a_a"),
    (lambda: model.evasive_force([np.inf, 0.0], [[0.0, 0.0]], [[1.0, 0.0]]), "target"),
    (lambda: model.step_distribution([np.nan, 0.0]), "force"),
    (lambda: model.gene_location([0.5], 1, 30, 10**15), "n_l"),
    (lambda: model.gene_location([0.5], 1, 30, 12, a_it=np.nan), "a_it"),
    (lambda: model.influence([np.nan], 20), "q"),
    (lambda: model.cell_existence(np.full((4, 4), 2.0), gamma_t=2), "p"),
    (lambda: model.shift_cell([0], [2**40], 10**12), "n_x"),
])
def test_model_functions_refuse_values_outside_their_domain(call, arg):
    with pytest.raises(ValueError) as info:
        call()
    assert isinstance(info.value, ModelError) and isinstance(info.value, UavSearchError)
    msg = str(info.value)
    assert msg.startswith(arg + " ") or msg.startswith(arg + "[") or msg.startswith(arg + ":"), msg
    assert "must be" in msg or "expected" in msg, msg


# --- the world's inputs ------------------------------------------------------------------

def test_set_targets_refuses_a_wrong_shape():
    w = World(Scenario.paper(), seed=0)
    before = w.target_positions.copy()
    for bad in ([[1.0, 2.0, 3.0]], [1.0, 2.0], [[[1.0, 2.0]]], [[1.0, 2.0]] * 3):
        with pytest.raises(WorldError, match=r"\(N_T, 2\)|shape"):
            w.set_targets(bad)
    np.testing.assert_array_equal(w.target_positions, before)


@pytest.mark.parametrize("bad", [[1.9, 0, 0], ["1", 0, 0], [True, 0, 0], [None, 0, 0], [2**70, 0, 0]])
def test_step_refuses_what_is_not_an_integer_control(bad):
    w = World(Scenario.paper(), seed=0)
    with pytest.raises(WorldError, match=r"controls\[0\]"):
        w.step(bad)
    assert w.step_count == 0


def test_step_accepts_numpy_integers():
    w = World(Scenario.paper(), seed=0)
    w.step(np.array([1, 7, 0], dtype=np.int32))
    assert w.step_count == 1


@pytest.mark.parametrize("call, field", [
    (lambda: World(seed=-1), "seed"),
    (lambda: World(seed=2**64), "seed"),
    (lambda: World(seed=True), "seed"),
    (lambda: World(seed=1.5), "seed"),
    (lambda: u.run_mission(steps=-1), "steps"),
    (lambda: u.run_mission(steps=1_000_001), "steps"),
    (lambda: u.run_mission(steps=2**64 - 1), "steps"),
    (lambda: u.run_mission(seed=-3, steps=1), "seed"),
    (lambda: u.run_mission(steps=True), "steps"),
])
def test_python_int_arguments_are_range_checked(call, field):
    with pytest.raises(ScenarioError) as info:
        call()
    assert str(info.value).startswith(field + " = "), str(info.value)


# --- target placement: exact truncated sampling, the same for every seed ------------------

def test_a_prior_with_little_mass_inside_places_for_every_seed():
    s = Scenario(targets=[{"kind": "normal", "mean": [-275.0, -275.0], "cov": [[1e4, 0.0], [0.0, 1e4]]}])
    pts = np.array([World(s, seed).target_positions[0] for seed in range(12)])
    assert np.all(pts >= 0) and np.all(pts < 4000)
