"""Issue 11, provenance: the store key holds the code version; runs of another
version are kept, reported as stale and never reused; the store's spec is one
JSON object; `run --json` and records say what made them."""

import json
import shutil
import sqlite3

import numpy as np
import pytest

import uavsearch as us
from uavsearch import provenance
from uavsearch.cli import main
from uavsearch.errors import BackendError
from uavsearch.montecarlo import RunSpec, Store, make_spec, run_sweep

FAST = {"planner.horizon": 4, "igafa.n_p": 6, "igafa.n_it": 2}


def spec(seed=0, version=None):
    s = make_spec(us.Scenario.paper(), "greedy", seed, steps=6, options=FAST)
    if version is None:
        return s
    return RunSpec(s.scenario_json, s.method, s.seed, s.steps, s.keep_convergence, s.label, version)


def test_the_code_version_is_the_package_version_and_a_source_hash():
    v = provenance.code_version()
    assert v.startswith(us.__version__ + "+") and len(v.split("+")[1]) == 12
    assert len(us._core.source_hash) == 64 and int(us._core.source_hash, 16) >= 0
    assert provenance.code_hash().startswith(v.split("+")[1])


def _package_copy(tmp_path, monkeypatch):
    """A copy of the run modules that the code version is taken from (provenance.PACKAGE_DIR points at it)."""
    copy = tmp_path / "pkg"
    for name in provenance.run_modules():
        (copy / name).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(provenance.PACKAGE_DIR / name, copy / name)
    monkeypatch.setattr(provenance, "PACKAGE_DIR", copy)
    return copy


def test_the_code_version_follows_the_run_modules(tmp_path, monkeypatch):
    """An edit to a module on the run path changes the code version."""
    copy = _package_copy(tmp_path, monkeypatch)
    same = provenance.code_hash.__wrapped__()
    assert same == provenance.code_hash()
    with (copy / "montecarlo/worker.py").open("a") as f:
        f.write("\n# an edit\n")
    assert provenance.code_hash.__wrapped__() != same


def test_the_key_includes_the_code_version_and_the_run_id_does_not():
    a, b = spec(version="0.1.0+aaaaaaaaaaaa"), spec(version="0.1.0+bbbbbbbbbbbb")
    assert a.run_id == b.run_id and a.key != b.key
    assert spec().code_version == provenance.code_version()
    assert spec(seed=1).run_id != a.run_id


def test_runs_of_another_version_are_kept_reported_and_not_reused(tmp_path):
    db = tmp_path / "runs.sqlite"
    old = spec(version="0.0.9+000000000000")
    fake = {"found_per_step": [2] * 7, "found_step": [1, 1], "false_locks": 0, "steps_run": 1, "planning_ms": [1.0],
            "evaluations": [1], "code_version": "0.0.9+000000000000"}
    with Store(db) as st:
        st.put(old, fake)
    lines = []
    got = run_sweep([spec()], db, workers=1, warn=lines.append)
    assert len(lines) == 1 and "stale" in lines[0] and "0.0.9+000000000000" in lines[0] and "not reused" in lines[0]
    (r,) = got.values()
    assert r["found_per_step"] != fake["found_per_step"] and r["code_version"] == provenance.code_version()
    with Store(db) as st:
        assert st.count() == 2  # the old run is kept
        assert st.stale([spec()]) == {"0.0.9+000000000000": 1}


OLD_SCHEMA = """CREATE TABLE runs (key TEXT PRIMARY KEY, scenario TEXT NOT NULL, method TEXT NOT NULL,
seed INTEGER NOT NULL, steps INTEGER, spec TEXT NOT NULL, result TEXT NOT NULL, wall_s REAL, finished_at REAL);
CREATE TABLE claims (key TEXT PRIMARY KEY, owner TEXT NOT NULL, host TEXT, pid INTEGER, at REAL);
CREATE TABLE damaged_runs (key TEXT, raw BLOB, reason TEXT, at REAL);"""


def test_a_store_from_before_the_code_version_migrates_and_its_runs_are_stale(tmp_path):
    db = tmp_path / "runs.sqlite"
    s = spec()
    result = {"found_per_step": [0] * 7, "found_step": [None, None], "false_locks": 0, "steps_run": 6,
              "planning_ms": [1.0] * 6, "evaluations": [1] * 6}
    with sqlite3.connect(db) as c:
        c.executescript(OLD_SCHEMA)
        # The old layout: keyed by the run alone, the spec's scenario a JSON string inside JSON.
        old_spec = {"scenario_json": s.scenario_json, "method": s.method, "seed": s.seed, "steps": s.steps,
                    "keep_convergence": False, "label": {}}
        c.execute("INSERT INTO runs VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)",
                  (s.run_id, "paper", "greedy", 0, 6, json.dumps(old_spec), json.dumps(result), 0.1, 0.0))
    lines = []
    run_sweep([s], db, workers=1, warn=lines.append)
    assert any("1 stored run(s) of this sweep are stale (1 from unknown" in ln for ln in lines), lines
    with Store(db) as st:
        assert st.count() == 2
        back = st.stored_spec(s.run_id)  # the old row reads back, with its version unknown
        assert back.run_id == s.run_id and back.code_version == "unknown"


def test_the_spec_column_is_one_json_object(tmp_path):
    db = tmp_path / "runs.sqlite"
    s = spec()
    run_sweep([s], db, workers=1)
    with sqlite3.connect(db) as c:
        raw, version, run_id, shash = c.execute(
            "SELECT spec, code_version, run_id, scenario_hash FROM runs").fetchone()
    d = json.loads(raw)
    assert isinstance(d["scenario"], dict) and d["scenario"]["igafa"]["n_p"] == 6
    assert not any(isinstance(v, str) and v.lstrip().startswith("{") for v in d.values())
    assert version == provenance.code_version() and run_id == s.run_id and shash == s.scenario_hash
    with Store(db) as st:
        assert st.stored_spec(s.key) == s and st.stored_spec(s.key).key == s.key


def test_a_worker_of_another_version_is_refused(tmp_path, monkeypatch):
    import uavsearch.montecarlo.worker as worker

    real = worker.execute

    def elsewhere(d):
        r = real(d)
        r["code_version"] = "9.9.9+ffffffffffff"
        return r

    monkeypatch.setattr("uavsearch.montecarlo.backends.execute", elsewhere)
    with pytest.raises(BackendError, match="9.9.9"):
        run_sweep([spec()], tmp_path / "runs.sqlite", workers=1)
    with Store(tmp_path / "runs.sqlite") as st:
        assert st.count() == 0


def test_run_json_has_the_full_scenario_and_the_overrides(capsys):
    assert main(["run", "--method", "greedy", "--steps", "3", "--set", "igafa.n_p=6", "--mode", "rollout",
                 "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["options"] == {"igafa.n_p": 6, "planner.mode": "rollout"}
    values = d["scenario_values"]
    assert values["igafa"]["n_p"] == 6 and values["planner"]["mode"] == "rollout"
    assert us.Scenario.from_dict(values) == us.Scenario.paper().replace(**d["options"])
    assert d["scenario_hash"] == provenance.scenario_hash(json.dumps(values))
    assert d["code_version"] == provenance.code_version() and d["step_limit"] == 3


def test_records_carry_the_code_version(tmp_path):
    from uavsearch.replay import Record

    r = us.run_mission(us.Scenario.paper(), "greedy", 0, steps=2, record_to=tmp_path / "m.npz",
                       options={"igafa.n_p": 6})
    rec = Record.load(r.record_path)
    assert rec.meta["code_version"] == provenance.code_version()
    assert rec.meta["scenario_hash"] == provenance.scenario_hash(r.scenario.to_json())
    assert rec.meta["options"] == {"igafa.n_p": 6} and rec.scenario == r.scenario
    assert np.array_equal(rec["uav_cells"], r.trajectories)


PLANNER = '''
class Stay:
    name = "stay"

    def plan(self, view):
        return [8] * len(view.searching)  # VERSION
'''


def test_a_python_planner_is_swept_and_an_edit_to_it_makes_its_runs_stale(tmp_path, monkeypatch, capsys):
    pytest.importorskip("pandas")
    monkeypatch.chdir(tmp_path)
    (tmp_path / "my_planner_mod.py").write_text(PLANNER.replace("VERSION", "one"))
    argv = ["sweep", "paper", "--methods", "greedy,my_planner_mod:Stay", "--seeds", "0:2", "--steps", "3",
            "--out", str(tmp_path / "sw"), "--workers", "1"]
    assert main(argv) == 0
    df = us.load_results(tmp_path / "sw")
    v = df.set_index("method")["code_version"].to_dict()
    assert v["greedy"] == provenance.code_version() and v["stay"].startswith(v["greedy"] + "+p")  # its name
    assert (df[df.method == "stay"]["n_found"] == 0).all() and set(df["planner"]) == {None, "my_planner_mod:Stay"}
    capsys.readouterr()
    (tmp_path / "my_planner_mod.py").write_text(PLANNER.replace("VERSION", "two"))
    provenance.run_version.cache_clear()
    assert main(["compare", str(tmp_path / "sw"), "--baseline", "greedy", "--at", "3"]) == 0
    assert "run the sweep again" in capsys.readouterr().err
    assert main(argv) == 0
    cap = capsys.readouterr()
    assert "2 computed, 2 from the store" in cap.out and "stale" in cap.err


# --- Issue 18: the code version hashes every module a run executes, and a planner's own imports -------

RUN_PROBE = r'''
import json, sys
import uavsearch as us
from uavsearch.montecarlo.spec import make_spec
from uavsearch.montecarlo.worker import execute
from uavsearch.optimize import OptimizerPlanner
fast = {"planner.horizon": 3, "igafa.n_p": 4, "igafa.n_it": 1}
for method in sys.argv[1:]:
    execute(make_spec(us.Scenario.paper(), method, 0, steps=2, options=fast).to_dict())
files = sorted({m.__file__ for m in list(sys.modules.values()) if getattr(m, "__file__", None)})
print(json.dumps(files))
'''


def test_every_package_module_a_run_executes_is_in_the_code_version():
    import subprocess
    import sys
    from pathlib import Path

    methods = ["csmtpe", "greedy", "pe-pso", "uavsearch.examples.planners:Frontier"]
    out = subprocess.run([sys.executable, "-c", RUN_PROBE, *methods], capture_output=True, text=True, timeout=300,
                         check=True).stdout
    ran = {Path(f).resolve() for f in json.loads(out.splitlines()[-1])}
    package = {p for p in ran if provenance.PACKAGE_DIR in p.parents and p.suffix == ".py"}
    hashed = {(provenance.PACKAGE_DIR / n).resolve() for n in provenance.run_modules()}
    planner = set(provenance.planner_sources("uavsearch.examples.planners").values())
    assert package - hashed - planner == set(), sorted(map(str, package - hashed - planner))
    for name in ("planners.py", "optimize.py", "world.py", "mission.py", "scenario.py", "montecarlo/worker.py"):
        assert name in provenance.run_modules()
    assert (provenance.PACKAGE_DIR / "examples/planners.py").resolve() in planner


@pytest.mark.parametrize("module", ["planners.py", "optimize.py", "world.py"])
def test_an_edit_to_a_run_module_changes_the_code_version(tmp_path, monkeypatch, module):
    copy = _package_copy(tmp_path, monkeypatch)
    same = provenance.code_hash.__wrapped__()
    with (copy / module).open("a") as f:
        f.write("\n# an edit\n")
    assert provenance.code_hash.__wrapped__() != same


def test_a_planner_s_version_follows_the_modules_it_imports(tmp_path, monkeypatch):
    pkg = tmp_path / "proj" / "plan_pkg_v"
    pkg.mkdir(parents=True)
    lib = tmp_path / "libdir"
    lib.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "main.py").write_text("import numpy as np\nfrom .helpers import stay\nclass P:\n"
                                 "    def plan(self, view):\n        return [stay()] * len(view.searching)\n")
    (pkg / "helpers.py").write_text("import my_outside_helper_v\ndef stay():\n    return my_outside_helper_v.STAY\n")
    (pkg / "unused.py").write_text("X = 1\n")
    (lib / "my_outside_helper_v.py").write_text("STAY = 8\n")
    monkeypatch.chdir(tmp_path / "proj")
    monkeypatch.syspath_prepend(str(lib))
    method = "plan_pkg_v.main:P"

    def version():
        provenance.run_version.cache_clear()
        return provenance.run_version(method)

    v0 = version()
    names = provenance.planner_sources("plan_pkg_v.main")
    assert {"plan_pkg_v.main", "plan_pkg_v.helpers", "plan_pkg_v", "my_outside_helper_v"} <= set(names)
    assert "numpy" not in names  # site-packages: not hashed
    (pkg / "unused.py").write_text("X = 2\n")
    assert version() == v0
    (pkg / "helpers.py").write_text((pkg / "helpers.py").read_text() + "# edited\n")
    v1 = version()
    assert v1 != v0
    (lib / "my_outside_helper_v.py").write_text("STAY = 8  # edited\n")
    assert version() != v1
    provenance.run_version.cache_clear()
