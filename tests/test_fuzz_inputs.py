"""Issue 18: fuzzers of the new surfaces, at sizes that keep `make test` fast
(UAVSEARCH_FUZZ_EXAMPLES=N for longer runs): GeoJSON documents, env actions
and seeds, a Python planner's return values, an outside optimizer's batches,
forged store results and damaged sweep tables. Each input is either used as
given or refused by one of the package's errors; a forged result is used only
where it is a possible run of its spec; nothing raises anything else."""

import json
import os
import sqlite3

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import uavsearch as us
from uavsearch.planners import PlanResult

EXAMPLES = int(os.environ.get("UAVSEARCH_FUZZ_EXAMPLES", "0"))
FAST = {"planner.horizon": 3, "igafa.n_p": 4, "igafa.n_it": 1}
FUZZ = settings(max_examples=max(EXAMPLES // 10, 40), deadline=None, suppress_health_check=list(HealthCheck))

junk = st.one_of(st.none(), st.booleans(), st.integers(-2**70, 2**70), st.floats(allow_nan=True),
                 st.text(max_size=6), st.just([]), st.just({}), st.just([1]), st.just([[1, 2]]), st.just(10**400))


@st.composite
def geojson_docs(draw):
    lon0, lat0 = draw(st.floats(-180, 180)), draw(st.floats(-80, 80))
    n = draw(st.integers(3, 7))
    pts = [[lon0 + draw(st.floats(-0.03, 0.03)), lat0 + draw(st.floats(-0.03, 0.03))] for _ in range(n)]
    ring = pts + [pts[0]]
    doc = {"type": "Feature", "properties": {"role": "boundary"}, "geometry": {"type": "Polygon",
                                                                              "coordinates": [ring]}}
    where = draw(st.sampled_from(["none", "properties", "coordinates", "vertex", "type", "geometry", "doc"]))
    if where == "properties":
        doc["properties"] = draw(junk)
    elif where == "coordinates":
        doc["geometry"]["coordinates"] = draw(junk)
    elif where == "vertex":
        ring[draw(st.integers(0, len(ring) - 1))] = draw(st.one_of(junk, st.lists(junk, max_size=3)))
    elif where == "type":
        doc["type"] = draw(junk)
    elif where == "geometry":
        doc["geometry"] = draw(junk)
    elif where == "doc":
        doc = draw(junk)
    return doc


@FUZZ
@given(geojson_docs())
def test_geojson_fuzz(doc):
    pytest.importorskip("pyproj")
    try:
        v = us.area_from_geojson(doc)
    except us.ScenarioError:
        return
    except FileNotFoundError:
        assert isinstance(doc, str)  # a string is a file name
        return
    import tomllib

    from uavsearch.geo import to_toml

    a = v["area"]  # accepted: as small as its ring (at most 0.06 degrees across), and its TOML reads back the same
    assert a["width"] <= 8000 and a["height"] <= 8000, a
    back = tomllib.loads(to_toml(v, source=json.dumps(doc)[:80]))
    assert set(back) == {"area", "no_fly"} and back["area"]["boundary"] == [list(p) for p in a["boundary"]]


actions = st.one_of(junk, st.lists(st.one_of(st.integers(-3, 12), st.booleans(), st.floats(0, 9), st.none()),
                                   max_size=5),
                    st.builds(lambda s: np.zeros(s, dtype=int), st.sampled_from([(3,), (3, 1), (1, 3), (2,), ()])),
                    st.builds(lambda d: np.array([0, 1, 8], dtype=d), st.sampled_from(["u1", "i8", "f4", "?"])))


@FUZZ
@given(actions, st.one_of(junk, st.integers(0, 2**64 - 1)))
def test_env_action_and_seed_fuzz(action, seed):
    from uavsearch.env import SearchEnv

    env = SearchEnv("paper", invalid_action="raise")
    try:
        env.reset(seed=seed)
    except us.UavSearchError:
        env.reset(seed=0)
    try:
        env.step(action)
    except us.UavSearchError:
        return
    a = np.asarray(action)  # accepted: three integer controls in [0, 8], applied as given where legal
    assert a.shape == (3,) and a.dtype.kind in "iu" and not any(isinstance(x, bool) for x in np.asarray(action).tolist())


plan_outputs = st.one_of(junk, st.lists(st.one_of(st.integers(-2**70, 2**70), st.booleans(), st.floats()), max_size=4),
                         st.builds(PlanResult, st.just([8, 8, 8]), st.one_of(st.none(), junk),
                                   st.one_of(st.integers(-5, 5), junk), st.one_of(st.just(()), st.lists(junk, max_size=3)),
                                   st.one_of(st.just(()), st.lists(junk, max_size=3))))


@FUZZ
@given(plan_outputs)
def test_planner_output_fuzz(out):
    class P:
        def plan(self, view):
            return out

    try:
        r = us.run_mission(us.Scenario.paper(), planner=P(), steps=1)
    except us.PlannerError:
        return
    assert r.steps_run == 1


batches = st.one_of(
    junk,
    st.tuples(st.sampled_from(["int64", "uint64", "float64", "float32", "bool", "complex128", "int8", "object"]),
              st.integers(0, 3), st.sampled_from([0, -1, 1]), st.one_of(st.integers(-2**64, 2**64), st.floats(allow_nan=True))))


@FUZZ
@given(batch=batches, encoding=st.sampled_from(["real", "priority"]))
def test_optimizer_batch_fuzz(batch, encoding):
    """An outside optimizer's ask() (uavsearch.optimize): any array, of any
    dtype, shape and value, is evaluated or refused by a PlannerError."""
    from uavsearch.optimize import OptimizerPlanner

    class Opt:
        def __init__(self, spec):
            self.spec = spec

        def ask(self):
            if not isinstance(batch, tuple):
                return batch
            dtype, rows, extra, value = batch
            a = np.full((rows, self.spec.n_var + extra), 0, dtype=dtype)
            try:
                with np.errstate(over="ignore", invalid="ignore"):  # a float beyond float32 is inf: fine, it is junk
                    a.flat[::3] = value
            except (OverflowError, ValueError, TypeError):  # numpy refuses the value for this dtype: keep the zeros
                pass
            return a

        def tell(self, x, f):
            assert len(f) == len(x) and np.isfinite(f).all()

    try:
        r = us.run_mission(us.Scenario.paper().replace(**FAST), planner=OptimizerPlanner(Opt, encoding=encoding, budget=4),
                           steps=1)
    except us.PlannerError:
        return
    assert r.steps_run == 1


@pytest.fixture(scope="module")
def store(tmp_path_factory):
    from uavsearch.montecarlo import make_spec, run_sweep

    d = tmp_path_factory.mktemp("st")
    specs = [make_spec(us.Scenario.paper(), "greedy", s, steps=5, options=FAST) for s in range(2)]
    honest = run_sweep(specs, d / "runs.sqlite", workers=1)
    return d, specs, honest


@FUZZ
@given(field=st.sampled_from(["found_per_step", "found_step", "false_locks", "steps_run", "planning_ms", "evaluations",
                              "covered_per_step", "final_uav_cells", "wall_s"]),
       value=st.one_of(junk, st.lists(st.one_of(st.integers(-3, 9), st.floats(-1, 3), st.none()), max_size=7)))
def test_a_forged_result_is_used_only_where_it_is_a_possible_run(store, tmp_path_factory, field, value):
    """A forged field is believed only where the row is still a possible run of
    its spec (store.check_row: a forgery such as false_locks = 1 where the run
    had none cannot be told from a run, as the store has nothing else to go
    by); a row that is not is set aside and the run computed again."""
    import shutil

    from uavsearch.montecarlo import run_sweep
    from uavsearch.montecarlo.store import check_row

    d, specs, honest = store
    db = tmp_path_factory.mktemp("f") / "runs.sqlite"
    shutil.copy(d / "runs.sqlite", db)
    key = specs[0].key
    with sqlite3.connect(db) as c:
        spec, version, raw = c.execute("SELECT spec, code_version, result FROM runs WHERE key = ?", (key,)).fetchone()
        r = json.loads(raw)
        r[field] = value
        forged = json.dumps(r)
        c.execute("UPDATE runs SET result = ? WHERE key = ?", (forged, key))
    possible = check_row(key, spec, version, forged)[0] is not None
    got = run_sweep(specs, db, workers=1)
    for f in ("found_per_step", "found_step", "false_locks", "steps_run", "evaluations", "final_uav_cells"):
        want = r[f] if possible else honest[key][f]
        assert got[key][f] == want, (field, value, possible)
    with sqlite3.connect(db) as c:
        assert c.execute("SELECT COUNT(*) FROM damaged_runs").fetchone()[0] == (0 if possible else 1)


@pytest.fixture(scope="module")
def table(tmp_path_factory):
    pytest.importorskip("pandas")
    from uavsearch.cli import main

    out = tmp_path_factory.mktemp("tab") / "sw"
    assert main(["sweep", "paper", "--methods", "greedy,random", "--seeds", "0:3", "--steps", "3", "--out", str(out),
                 "--workers", "1", *[a for k, v in FAST.items() for a in ("--set", f"{k}={v}")]]) == 0
    return (out / "results.csv").read_text().splitlines()


@FUZZ
@given(row=st.integers(1, 6), col=st.integers(0, 27), cell=st.sampled_from(["", "nan", "-1", "1e400", "x", "99", "0.5",
                                                                          "True", "inf", "2", "0", "1234567890"]))
def test_damaged_table_fuzz(table, tmp_path_factory, row, col, cell):
    """What `compare` computes (its picture aside): a damaged table is refused
    with a ValueError (exit 2 on the command line), or compared."""
    from uavsearch.montecarlo.compare import compare

    lines = list(table)
    cells = lines[row].split(",")
    cells[col % len(cells)] = cell
    lines[row] = ",".join(cells)
    d = tmp_path_factory.mktemp("t")
    (d / "results.csv").write_text("\n".join(lines) + "\n")
    try:
        cmp = compare(us.load_results(d), "greedy", [1, 3])
    except ValueError:  # InputError and compare's own refusals: one line, exit 2
        return
    assert all(0 <= iv.estimate <= 2 for iv in cmp.found.values())
