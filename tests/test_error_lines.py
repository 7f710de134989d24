"""Issue 18, errors that explain: each case below printed "internal error ...
please report it" or failed late. Each is now one line on stderr naming the
file, field, planner or option, exit 2 for input and 1 at runtime, given
before any work (or, for a user's own planner, naming the planner, the step
and the run)."""

import json
import os
import shutil
from pathlib import Path

import pytest

import uavsearch as us
from uavsearch.cli import main

FAST = ["--set", "planner.horizon=3", "--set", "igafa.n_p=4", "--set", "igafa.n_it=1"]
SQUARE = [[10, 50], [10.03, 50], [10.03, 50.02], [10, 50.02], [10, 50]]


def one_line(argv, capsys, code, *needles):
    rc = main(argv)
    err = capsys.readouterr().err
    lines = [ln for ln in err.splitlines() if ln.strip() and not ln.startswith(("warning", "note"))]
    assert rc == code, (rc, err)
    assert len(lines) == 1 and lines[0].startswith("error: "), err
    assert "internal error" not in lines[0] and "please report" not in lines[0]
    for n in needles:
        assert n in lines[0], (n, lines[0])
    return lines[0]


@pytest.fixture(scope="module")
def sweep_dir(tmp_path_factory):
    pytest.importorskip("pandas")
    out = tmp_path_factory.mktemp("sw") / "good"
    assert main(["sweep", "paper", "--methods", "greedy,random", "--seeds", "0:3", "--steps", "3", "--out", str(out),
                 "--workers", "1", *FAST]) == 0
    return out


def _table_variant(sweep_dir, tmp_path, change):
    d = tmp_path / "t"
    d.mkdir()
    text = change((sweep_dir / "results.csv").read_text())
    (d / "results.csv").write_text(text)
    return d


@pytest.mark.parametrize("change, needle", [
    (lambda t: "a,b\n1,2\n", "no column"),
    (lambda t: t.replace(",0,0,0,0,", ",nan,nan,nan,nan,", 1), "found_"),
    (lambda t: t.replace(",0,0,0,0,", ",0,3,1,0,", 1), "never decreases"),
    (lambda t: t.replace(",0,0,0,0,", ",0,9,9,9,", 1), "n_targets"),
    (lambda t: t.replace("greedy,0,3,", "greedy,-4,3,", 1), "seed"),
    (lambda t: t.replace("greedy,0,3,", "greedy,0,3000000,", 1), "step_limit"),
    (lambda t: t.replace("greedy,0,3,", "greedy,x,3,", 1), "seed"),
    (lambda t: "", "not a sweep's table"),
    (lambda t: "\x00\x01\x02" * 50, "not a sweep's table"),
])
def test_foreign_or_damaged_tables_are_one_line(sweep_dir, tmp_path, capsys, change, needle):
    d = _table_variant(sweep_dir, tmp_path, change)
    one_line(["compare", str(d), "--baseline", "greedy", "--at", "3"], capsys, 2, needle)
    with pytest.raises(us.UavSearchError):
        us.load_results(d)


@pytest.mark.parametrize("meta", ["[1, 2]", '"x"', "{bad json", '{"grid": NaN}'])
def test_a_sweep_json_that_is_not_an_object(sweep_dir, tmp_path, capsys, meta):
    d = _table_variant(sweep_dir, tmp_path, lambda t: t)
    (d / "sweep.json").write_text(meta)
    one_line(["compare", str(d), "--baseline", "greedy", "--at", "3"], capsys, 2, "results.csv")


@pytest.mark.parametrize("doc, needle", [
    ({"type": "Feature", "properties": [1], "geometry": {"type": "Polygon", "coordinates": [SQUARE]}}, "properties"),
    ({"type": "Feature", "properties": "boundary", "geometry": {"type": "Polygon", "coordinates": [SQUARE]}},
     "properties"),
    ({"type": "Feature", "properties": None, "geometry": {"type": "Polygon", "coordinates": [
        [[10 ** 400, 50]] + SQUARE[1:]]}}, "out of range"),
    ({"type": "Feature", "properties": None, "geometry": {"type": "Polygon", "coordinates": [
        [[10, -(10 ** 400)]] + SQUARE[1:]]}}, "out of range"),
])
def test_geojson_damage_is_one_line(tmp_path, capsys, doc, needle):
    pytest.importorskip("pyproj")
    f = tmp_path / "a.geojson"
    f.write_text(json.dumps(doc))
    one_line(["scenario", "from-geojson", str(f)], capsys, 2, needle)


def test_geojson_with_a_bare_nan_is_one_line(tmp_path, capsys):
    pytest.importorskip("pyproj")
    f = tmp_path / "a.geojson"
    f.write_text('{"type": "Feature", "properties": null, "geometry": {"type": "Polygon", "coordinates": '
                 '[[[NaN, 50], [10.03, 50], [10.03, 50.02], [10, 50]]]}}')
    one_line(["scenario", "from-geojson", str(f)], capsys, 2, "not valid JSON")


def _feature(ring, role="boundary"):
    return {"type": "Feature", "properties": {"role": role}, "geometry": {"type": "Polygon", "coordinates": [ring]}}


@pytest.mark.parametrize("features, needle", [
    ([_feature([[10, 50], [10.03, 50.02], [10.03, 50], [10, 50.02], [10, 50]])], "intersects itself"),
    ([_feature(SQUARE), _feature([[11, 51], [11.01, 51], [11.01, 51.01], [11, 51]], "no_fly")], "features[1]"),
    ([_feature([[10, 50], [10.03, 50], [10.06, 50], [10, 50]])], "features[0]"),
    ([_feature([[10 + 0.01 * (i % 2) * 1e-3 + 0.01 * __import__("math").cos(i / 2e4 * 6.283185307),
                 50 + 0.01 * __import__("math").sin(i / 2e4 * 6.283185307)] for i in range(20000)] + [[10.01, 50]])],
     "vertices"),
])
def test_geojson_that_would_not_load_is_refused_and_nothing_written(tmp_path, capsys, features, needle):
    pytest.importorskip("pyproj")
    f = tmp_path / "a.geojson"
    f.write_text(json.dumps({"type": "FeatureCollection", "features": features}))
    one_line(["scenario", "from-geojson", str(f), "--out", str(tmp_path / "a.toml")], capsys, 2, needle)
    assert not (tmp_path / "a.toml").exists()


def test_geojson_across_the_antimeridian_keeps_its_size(tmp_path):
    pytest.importorskip("pyproj")
    ring = [[179.99, 0], [-179.99, 0], [-179.99, 0.02], [179.99, 0.02], [179.99, 0]]
    v = us.area_from_geojson({"type": "Feature", "properties": None, "geometry": {"type": "Polygon",
                                                                                   "coordinates": [ring]}})
    a = v["area"]
    assert 2100 <= a["width"] <= 2300 and 2100 <= a["height"] <= 2300, a  # 2.2 km, not 653 km
    xs = [p[0] for p in a["boundary"]]
    assert max(xs) - min(xs) == pytest.approx(2226.4, abs=2.0)  # 0.02 degrees at the equator
    assert -180 <= v["origin"][0] <= 180
    wide = [[-170, 0], [170, 0], [170, 1], [-170, 1], [-170, 0]]  # 340 degrees the short way round is 20 wide
    assert us.area_from_geojson({"type": "Feature", "properties": None, "geometry": {
        "type": "Polygon", "coordinates": [wide]}}, l_u=5000.0)["area"]["width"] < 2.3e6


def test_integers_beyond_64_bits_name_the_field_and_its_range(tmp_path, capsys):
    big = "1" + "0" * 400
    f = tmp_path / "s.toml"
    f.write_text(f"steps = {big}\n")
    one_line(["scenario", "show", str(f)], capsys, 2, "steps", "[0, 1000000]", "401 digits")
    one_line(["run", "paper", "--set", f"igafa.n_p={big}", "--steps", "1"], capsys, 2, "igafa.n_p", "100000")
    one_line(["run", "paper", "--set", f"sensing.gamma_d={big}", "--steps", "1"], capsys, 2, "sensing.gamma_d")


PLANNERS = '''
class InPlan:
    name = "in-plan"
    def plan(self, view):
        if view.step == 1:
            return {}["x"]
        return [8] * len(view.searching)

class InReset:
    name = "in-reset"
    def reset(self, scenario, seed):
        raise RuntimeError("nope")
    def plan(self, view):
        return [8] * len(view.searching)

class InInit:
    def __init__(self):
        raise ValueError("bad init")
'''


@pytest.mark.parametrize("cls, needles", [
    ("InPlan", ["planner in-plan", "KeyError", "step 1", "'paper'", "seed 0"]),
    ("InReset", ["planner in-reset", "RuntimeError: nope", "reset()", "seed 0"]),
    ("InInit", ["planner my_bad_planners:InInit", "ValueError: bad init"]),
])
def test_errors_in_the_user_s_planner_name_it_the_step_and_the_run(tmp_path, monkeypatch, capsys, cls, needles):
    (tmp_path / "my_bad_planners.py").write_text(PLANNERS)
    monkeypatch.chdir(tmp_path)
    one_line(["run", "paper", "--method", f"my_bad_planners:{cls}", "--steps", "3"], capsys, 1, *needles)
    if cls == "InPlan":
        pytest.importorskip("pandas")
        one_line(["sweep", "paper", "--methods", f"my_bad_planners:{cls}", "--seeds", "0:2", "--steps", "3",
                  "--out", str(tmp_path / "sw"), "--workers", "1"], capsys, 1, *needles)


def test_an_error_in_a_user_s_optimizer_names_the_planner():
    from uavsearch.optimize import OptimizerPlanner

    class Broken:
        def __init__(self, spec):
            pass

        def ask(self):
            raise IndexError("no candidates")

        def tell(self, x, f):
            pass

    with pytest.raises(us.PlannerError, match="planner my-opt raised IndexError: no candidates in plan.. at step 0"):
        us.run_mission(us.Scenario.paper(), planner=OptimizerPlanner(Broken, name="my-opt"), steps=1)


def test_dollars_in_names_are_drawn_literally(tmp_path, capsys):
    pytest.importorskip("pandas")
    f = tmp_path / "d.toml"
    f.write_text('name = "$x^$ and $\\\\frac{$"\n')
    out = tmp_path / "sw"
    assert main(["sweep", str(f), "--methods", "greedy,random", "--seeds", "0:2", "--steps", "2", "--out", str(out),
                 "--workers", "1", *FAST]) == 0
    assert main(["compare", str(out), "--baseline", "greedy", "--at", "2"]) == 0
    assert all((out / n).stat().st_size > 0 for n in ("compare.md", "compare.csv", "compare.png"))
    assert main(["run", str(f), "--steps", "2", *FAST, "--plot", str(tmp_path / "p.png"), "--gif",
                 str(tmp_path / "p.gif")]) == 0
    assert (tmp_path / "p.png").stat().st_size > 0 and (tmp_path / "p.gif").stat().st_size > 0
    capsys.readouterr()


NO_MASS = """
uavs = [[3050.0, 3050.0], [3250.0, 3050.0], [3450.0, 3050.0]]
[[no_fly]]
polygon = [[0.0, 0.0], [2000.0, 0.0], [2000.0, 2000.0], [0.0, 2000.0]]
[[targets]]
kind = "normal"
mean = [1000.0, 1000.0]
cov = [[100.0, 0.0], [0.0, 100.0]]
"""


def test_a_prior_with_no_mass_in_the_free_cells_is_refused_before_any_run(tmp_path, capsys):
    f = tmp_path / "nomass.toml"
    f.write_text(NO_MASS)
    one_line(["scenario", "show", str(f)], capsys, 2, "targets[0]", "no mass")
    pytest.importorskip("pandas")
    one_line(["sweep", str(f), "--methods", "greedy", "--seeds", "0:2", "--steps", "1", "--out", str(tmp_path / "sw"),
              "--workers", "2"], capsys, 2, "targets[0]", "no mass")
    assert not (tmp_path / "sw" / "runs.sqlite").exists() or _rows(tmp_path / "sw" / "runs.sqlite") == 0


def _rows(db):
    import sqlite3

    with sqlite3.connect(db) as c:
        return c.execute("SELECT COUNT(*) FROM runs").fetchone()[0]


def test_names_print_as_themselves(tmp_path, capsys):
    f = tmp_path / "e.toml"
    f.write_text('name = "😀 ünï \\"q\\""\n')
    assert main(["scenario", "show", str(f)]) == 0
    values = [line for line in capsys.readouterr().out.splitlines() if not line.startswith("#")]  # not the N_K comment
    assert values[0] == 'name = "😀 ünï \\"q\\""'


def test_htm_is_a_viewer_file(tmp_path, capsys):
    assert main(["run", "paper", "--steps", "1", *FAST, "--html", str(tmp_path / "v.htm")]) == 0
    assert (tmp_path / "v.htm").read_text().startswith("<!DOCTYPE html>")
    assert main(["run", "paper", "--steps", "1", *FAST, "--html", str(tmp_path)]) == 0  # a folder: a name inside
    assert (tmp_path / "paper-csmtpe-seed0.html").exists()
    capsys.readouterr()
