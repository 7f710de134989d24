"""The Monte Carlo engine: the store survives a kill, re-runs skip finished
runs, and the Ray backend gives the same rows as local processes."""

import json
import os
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest

from uavsearch import Scenario
from uavsearch.montecarlo import Store, make_spec, run_sweep

BUILD = Path(__file__).resolve().parents[1] / "build"
FAST = {"planner.horizon": 5, "igafa.n_p": 8, "igafa.n_it": 3}
TIMING = ("wall_s", "planning_ms")


def specs(n, steps=8):
    return [make_spec(Scenario.paper(), "csmtpe", seed, steps=steps, options=FAST) for seed in range(n)]


def strip(results):
    return {k: {f: v for f, v in r.items() if f not in TIMING} for k, r in results.items()}


def test_rerun_skips_finished_runs(tmp_path):
    db = tmp_path / "runs.sqlite"
    seen = []
    first = run_sweep(specs(3), db, workers=1, progress=lambda d, t: seen.append((d, t)))
    assert seen[0] == (0, 3) and seen[-1] == (3, 3)
    seen.clear()
    again = run_sweep(specs(3), db, workers=1, progress=lambda d, t: seen.append((d, t)))
    assert seen == [(3, 3)]
    assert again == first


def test_resume_after_a_kill_loses_and_duplicates_nothing(tmp_path):
    db = tmp_path / "runs.sqlite"
    todo = specs(8, steps=30)
    script = tmp_path / "sweep.py"
    script.write_text(
        "import sys, json\n"
        "from uavsearch.montecarlo import RunSpec, run_sweep\n"
        "specs = [RunSpec.from_dict(d) for d in json.load(open(sys.argv[1]))]\n"
        "run_sweep(specs, sys.argv[2], workers=1)\n"
    )
    spec_file = tmp_path / "specs.json"
    spec_file.write_text(json.dumps([s.to_dict() for s in todo]))
    proc = subprocess.Popen([sys.executable, str(script), str(spec_file), str(db)])
    try:
        deadline = time.time() + 120
        while time.time() < deadline:
            if db.exists():
                try:
                    with sqlite3.connect(db, timeout=5) as c:
                        n = c.execute("SELECT COUNT(*) FROM runs").fetchone()[0]
                except sqlite3.OperationalError:
                    n = 0
                if n >= 2:
                    break
            time.sleep(0.05)
        proc.kill()
        proc.wait()
    finally:
        if proc.poll() is None:
            proc.kill()
    with Store(db) as s:
        partial = s.count()
    assert 2 <= partial < len(todo), "the kill came mid-sweep"
    resumed = run_sweep(todo, db, workers=1)
    with Store(db) as s:
        assert s.count() == len(todo)
        keys = [row[0] for row in s.rows()]
    assert len(keys) == len(set(keys)) == len(todo)
    fresh = run_sweep(todo, tmp_path / "fresh.sqlite", workers=1)
    assert strip(resumed) == strip(fresh)


def test_local_processes_match_one_process(tmp_path):
    a = run_sweep(specs(4), tmp_path / "a.sqlite", workers=1)
    b = run_sweep(specs(4), tmp_path / "b.sqlite", workers=2)
    assert strip(a) == strip(b)


@pytest.mark.slow
def test_ray_backend_gives_the_same_rows_as_local(tmp_path):
    pytest.importorskip("ray")
    os.environ.setdefault("RAY_AUTH_MODE", "disabled")
    temp = BUILD / "ray-test"
    temp.mkdir(parents=True, exist_ok=True)
    local = run_sweep(specs(3), tmp_path / "local.sqlite", workers=1)
    remote = run_sweep(specs(3), tmp_path / "ray.sqlite", backend="ray", workers=2, ray_temp_dir=temp)
    assert strip(local) == strip(remote)
    with Store(tmp_path / "ray.sqlite") as s:
        assert s.count() == 3
