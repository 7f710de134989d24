"""Areas of any shape (issue 13): the mask against a numpy transcription of its
rule, the errors of bad shapes, and over random polygons and missions, for
every method, that no UAV or target ever stands in a masked cell and the maps
are 0 there."""

from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from matplotlib.path import Path as MplPath

import uavsearch as us
from uavsearch import Scenario, ScenarioError, World


def mask_numpy(s: Scenario) -> np.ndarray:
    """The rule of the issue: a mission cell is free when its centre lies inside
    the boundary (the rectangle when there is none) and outside every no-fly polygon."""
    a = s.area
    nx, ny = round(a.width / a.l_u), round(a.height / a.l_u)
    xs, ys = np.meshgrid((np.arange(nx) + 0.5) * a.l_u, (np.arange(ny) + 0.5) * a.l_u)
    pts = np.column_stack([xs.ravel(), ys.ravel()])
    free = np.ones(nx * ny, bool)
    if a.boundary:
        free &= MplPath(np.asarray(a.boundary)).contains_points(pts)
    for z in s.no_fly:
        free &= ~MplPath(np.asarray(z.polygon)).contains_points(pts)
    return free.reshape(ny, nx)


def test_coast_mask_is_the_rule_and_the_presets_load():
    s = us.load_scenario("coast")
    m = World(s).free_mask
    assert m.shape == (40, 50)
    np.testing.assert_array_equal(m, mask_numpy(s))
    assert 0 < m.sum() < m.size
    assert us.load_scenario("far-prior").planner.lambda_g == Scenario().planner.lambda_g > 0
    # The paper's presets keep the paper's J.
    for name in ("paper", "3v1", "3v2", "6v2", "6v3", "6v4", "3v1-noprior", "6v4-noprior"):
        assert us.load_scenario(name).planner.lambda_g == 0.0, name
    assert Scenario.paper().planner.lambda_g == 0.0


def _paper_presets() -> list[str]:
    """The paper's presets: paper, 3v1 ... 6v4 and their -noprior variants."""
    return [n for n in us.preset_names() if n == "paper" or n[:1] in "36"]


def test_the_paper_presets_keep_the_papers_horizon_and_user_scenarios_get_the_default():
    """N_K = 20 (Section 6.2) in every paper preset (the -noprior ones too) and Scenario.paper(); where a
    scenario does not set planner.horizon, planner.horizon_flat = 5 on a flat initial map (no prior) and the
    paper's 20 otherwise (issue 20, docs/assumptions.md); the presets docs/areas.md measured keep 20."""
    paper = _paper_presets()
    assert len(paper) == 11 and sum(n.endswith("-noprior") for n in paper) == 5
    for name in [*paper, "far-prior", "coast"]:
        s = us.load_scenario(name)
        assert s.planner.horizon == 20 and s.horizon == 20, name
    assert Scenario.paper().horizon == 20
    assert Scenario().planner.horizon is None and Scenario().horizon == 20
    assert us.load_scenario("mixed-sensors").horizon == 20
    suite = sorted((Path(us.__file__).parent / "scenarios" / "suite").glob("*.toml"))
    assert len(suite) == 12
    flat = {"s02-square-noprior", "s10-bay-noprior"}  # every target uniform
    for p in suite:
        s = us.load_scenario(p)
        assert s.planner.horizon is None and s.horizon == (5 if p.stem in flat else 20), p.name
    assert Scenario.from_dict({"planner": {"horizon": 20}}).horizon == 20  # written: kept
    assert Scenario.from_dict({}).horizon == 20
    for field in ("horizon", "horizon_flat"):
        with pytest.raises(ScenarioError, match=rf"planner\.{field}.*\[1, 200\]"):
            Scenario.from_dict({"planner": {field: 0}})


def test_a_flat_map_plans_at_horizon_flat_and_an_explicit_horizon_wins():
    """The Python view of N_K is the core's (Scenario::horizon), and it is what the planner plans over."""
    uniform = [{"kind": "uniform"}] * 2
    flat = Scenario.from_dict({"targets": uniform})
    assert flat.horizon == 5 and flat.planner.horizon is None
    assert Scenario().replace(**{"maps.prior": "uniform"}).horizon == 5  # a uniform belief, whatever the targets
    assert flat.replace(**{"planner.horizon_flat": 7}).horizon == 7
    assert Scenario().replace(**{"planner.horizon_flat": 7}).horizon == 20  # only a flat map reads it
    for s in (flat, Scenario(), flat.replace(**{"planner.horizon_flat": 7})):
        assert s.replace(**{"planner.horizon": 12}).horizon == 12  # explicit wins
    # Unset stays unset through the JSON, TOML and replace round trips, so a later prior still counts.
    assert "horizon =" not in flat.to_toml() and '"horizon":' not in flat.to_json()
    assert Scenario.from_dict(tomllib.loads(flat.to_toml())).horizon == 5
    assert flat.replace(targets=Scenario().targets).horizon == 20
    fast = {"igafa.n_p": 6, "igafa.n_it": 2, "steps": 2}
    for s, nk in ((flat, 5), (Scenario(), 20), (flat.replace(**{"planner.horizon": 3}), 3)):
        r = us.run_mission(s.replace(**fast), "csmtpe", seed=1, record=True)
        assert {len(p) for rec in r.records for p in rec["planned"] if len(p)} == {nk}, nk


def test_shapes_survive_the_toml_round_trip():
    s = us.load_scenario("coast")
    import tomllib

    back = Scenario.from_dict(tomllib.loads(s.to_toml()))
    assert back == s


BAD = [
    ("area.boundary", {"area.boundary": [[0, 0], [4000, 4000], [4000, 0], [0, 4000]]}, "intersects itself"),
    ("area.boundary[1]", {"area.boundary": [[0, 0], [5000, 0], [5000, 4000], [0, 4000]]}, "inside the area"),
    ("no_fly[0].polygon[0]", {"no_fly": [{"polygon": [[-100, 0], [100, 0], [100, 100]]}]}, "inside the area"),
    ("uavs[0]", {"no_fly": [{"polygon": [[700, 700], [1000, 700], [1000, 1000], [700, 1000]]}]}, "masked"),
    ("area.boundary", {"area.boundary": [[0, 0], [40, 0], [40, 40]]}, "no free mission cell"),
]


@pytest.mark.parametrize("field,change,why", BAD, ids=[b[2] for b in BAD])
def test_bad_shapes_name_the_field(field, change, why):
    with pytest.raises(ScenarioError) as e:
        Scenario.paper().replace(**change)
    assert str(e.value).startswith(field) and why in str(e.value)


def test_a_prior_with_no_mass_in_free_cells_is_refused():
    s = Scenario.paper().replace(**{
        "no_fly": [{"polygon": [[2000, 1000], [3000, 1000], [3000, 2000], [2000, 2000]]}],
        "targets": [{"kind": "normal", "mean": [2500, 1500], "cov": [[100, 0], [0, 100]]}]})
    with pytest.raises(ScenarioError, match=r"^targets\[0\]: the prior puts no mass in the free cells"):
        World(s)


SIDE = 1500.0


@st.composite
def areas(draw):
    """A star-shaped boundary around the middle, a no-fly
    rectangle, and UAVs and targets on free cells."""
    k = draw(st.integers(3, 9))
    angles = np.sort(np.array(draw(st.lists(st.floats(0, 2 * np.pi, exclude_max=True), min_size=k, max_size=k, unique=True))))
    # Sorted by angle around the middle with every gap below pi: a simple polygon.
    assume(np.diff(np.append(angles, angles[0] + 2 * np.pi)).max() < np.pi * 0.95)
    # Distinct angles can still round to one vertex (which validation refuses).
    assume(np.diff(angles).min(initial=1.0) > 1e-6)
    radii = np.array(draw(st.lists(st.floats(300, 740), min_size=k, max_size=k)))
    c = SIDE / 2
    boundary = [[c + r * np.cos(t), c + r * np.sin(t)] for r, t in zip(radii, angles)]
    # Angles 0 and 5e-324 with equal radii give one vertex twice, which validation rightly refuses.
    assume(min(np.hypot(*np.subtract(a, b)) for a, b in zip(boundary, boundary[1:] + boundary[:1])) > 1.0)
    x0, y0 = draw(st.floats(0, SIDE - 200)), draw(st.floats(0, SIDE - 200))
    w, h = draw(st.floats(100, 600)), draw(st.floats(100, 600))
    zone = [[x0, y0], [min(x0 + w, SIDE), y0], [min(x0 + w, SIDE), min(y0 + h, SIDE)], [x0, min(y0 + h, SIDE)]]
    return boundary, zone, draw(st.integers(0, 2**31)), draw(st.floats(0.0, 2.0)), draw(st.sampled_from(["shared", "rollout"]))


def edge_gap(polygons, centres: np.ndarray) -> float:
    """The least distance from a cell centre to a polygon edge (on an edge, inside
    or outside is a convention; the random cases keep clear of it)."""
    gap = np.inf
    for poly in polygons:
        p = np.asarray(poly, float)
        for a, b in zip(p, np.roll(p, -1, axis=0)):
            d = b - a
            t = np.clip(((centres - a) @ d) / max(d @ d, 1e-300), 0, 1)
            gap = min(gap, float(np.min(np.hypot(*(centres - (a + t[:, None] * d)).T))))
    return gap


CENTRES = np.array([[(c % 15 + 0.5) * 100.0, (c // 15 + 0.5) * 100.0] for c in range(225)])


def free_cells(boundary, zone) -> np.ndarray:
    a = us.AreaParams(width=SIDE, height=SIDE, boundary=boundary)
    from types import SimpleNamespace

    return np.flatnonzero(mask_numpy(SimpleNamespace(area=a, no_fly=[us.NoFlyZone(polygon=zone)])).ravel())


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(areas())
def test_no_uav_or_target_ever_stands_in_a_masked_cell(case):
    boundary, zone, pick, lambda_g, mode = case
    assume(edge_gap([boundary, zone], CENTRES) > 1e-6)
    free = free_cells(boundary, zone)
    if len(free) < 4:
        return  # validation refuses (or nearly) such masks; tested above
    rng = np.random.default_rng(pick)
    cells = rng.choice(free, size=2, replace=False)
    centre = lambda c: [(c % 15 + 0.5) * 100.0, (c // 15 + 0.5) * 100.0]  # noqa: E731
    t = centre(int(rng.choice(free)))
    s = Scenario(area={"width": SIDE, "height": SIDE, "boundary": boundary}, no_fly=[{"polygon": zone}],
                 uavs=[centre(int(c)) for c in cells],
                 targets=[{"kind": "normal", "mean": t, "cov": [[40000.0, 0.0], [0.0, 40000.0]]}, {"kind": "uniform"}],
                 planner={"horizon": 4, "lambda_g": lambda_g, "mode": mode}, igafa={"n_p": 8, "n_it": 3}, steps=8)
    mask = World(s).free_mask.ravel()
    np.testing.assert_array_equal(mask, np.isin(np.arange(225), free))
    fine_masked = np.kron(~mask.reshape(15, 15), np.ones((2, 2), bool))
    for method in us.methods():
        r = us.run_mission(s, method, seed=pick % 1000, record=True)
        assert mask[r.trajectories].all(), f"{method}: a UAV in a masked cell"
        tc = (r.target_trajectories // 100.0).astype(int)
        assert mask[tc[..., 1] * 15 + tc[..., 0]].all(), f"{method}: a target in a masked cell"
        for rec in r.records:
            assert (np.asarray(rec["prob"])[fine_masked] == 0).all(), f"{method}: mass in a masked cell"
            assert (np.asarray(rec["prob"]) >= 0).all()


def test_pictures_and_replays_draw_the_mask(tmp_path):
    from uavsearch.plots.mission import plot_map
    from uavsearch.replay import Record

    s = us.load_scenario("coast")
    r = us.run_mission(s, "greedy", 0, steps=2, record=True)
    rec = Record.from_result(r)
    free = World(s).free_mask
    assert rec.grid["masked"] == np.flatnonzero(~free.ravel()).tolist()
    fig = plot_map(r)
    ax = fig.axes[0]
    assert len(ax.images) == 2, "the map and the mask over it"
    rgba = ax.images[1].get_array()
    np.testing.assert_array_equal(rgba[..., 3] > 0, ~free)
    # The paper's square has no mask layer, and its records no "masked" entry.
    r0 = us.run_mission(Scenario.paper(), "greedy", 0, steps=1, record=True)
    assert "masked" not in Record.from_result(r0).grid
    assert len(plot_map(r0).axes[0].images) == 1
    # The viewer greys the masked cells it is given.
    from uavsearch.replay.html import _scripts

    assert "G.masked" in _scripts()
    path = rec.save(tmp_path / "coast.npz")
    assert Record.load(path).grid["masked"] == rec.grid["masked"]


def test_a_record_from_before_the_guidance_term_ran_the_papers_j():
    from uavsearch.replay import Record

    r = us.run_mission(Scenario().replace(steps=1), "greedy", 0, record=True)
    rec = Record.from_result(r)
    assert rec.scenario.planner.lambda_g == Scenario().planner.lambda_g  # written: kept
    rec.meta["scenario_toml"] = "\n".join(ln for ln in rec.meta["scenario_toml"].splitlines() if not ln.startswith("lambda_g"))
    assert rec.scenario.planner.lambda_g == 0.0


def test_the_warm_start_auto_resolves_to_hold_with_a_prior_and_off_on_a_flat_map():
    """Scenario.warm_start is the core's Scenario::warm_start (issue 20): auto, the default, is hold where the
    initial map has a prior and off where it is flat; the paper, its presets, coast and far-prior set off; a
    value set is the value used; and auto plans as the value it resolves to, mission for mission."""
    assert Scenario().planner.warm_start == "auto" and Scenario().warm_start == "hold"
    flat = Scenario.from_dict({"targets": [{"kind": "uniform"}] * 2})
    assert flat.warm_start == "off" and Scenario().replace(**{"maps.prior": "uniform"}).warm_start == "off"
    paper = _paper_presets()
    for name in [*paper, "far-prior", "coast"]:
        s = us.load_scenario(name)
        assert s.planner.warm_start == "off" == s.warm_start, name
    assert Scenario.paper().warm_start == "off"
    for w in ("off", "shifted", "greedy", "both", "hold"):
        assert flat.replace(**{"planner.warm_start": w}).warm_start == w
        assert Scenario().replace(**{"planner.warm_start": w}).warm_start == w
    fast = {"igafa.n_p": 6, "igafa.n_it": 2, "steps": 6, "planner.horizon": 5}

    def run(s):
        r = us.run_mission(s.replace(**fast), "csmtpe", seed=2)
        return r.trajectories.tolist(), [c.tolist() for c in r.convergence]

    for s in (Scenario(), flat):
        assert run(s) == run(s.replace(**{"planner.warm_start": s.warm_start}))
    assert run(Scenario()) != run(Scenario().replace(**{"planner.warm_start": "off"}))  # the seed is used
