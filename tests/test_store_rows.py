"""Issue 18, the run store and the sweep: stored rows are checked against
their run when read (a forged or damaged row is set aside, reported and
recomputed, never used), a run is stored and counted once however a sweep
names it, 64-bit seeds are stored, a full disk is one line that keeps the
rows stored so far, a claim of a reused PID is taken over, and two sweeps on
one store say which runs each computed."""

import json
import os
import socket
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest
from limits import file_size_limit

import uavsearch as us
from uavsearch.cli import main
from uavsearch.montecarlo import Store, make_spec, run_sweep

pytest.importorskip("pandas")

FAST = {"planner.horizon": 3, "igafa.n_p": 4, "igafa.n_it": 1}
FAST_ARGS = [a for k, v in FAST.items() for a in ("--set", f"{k}={v}")]
STEPS = 4


def specs(n=2, method="greedy"):
    return [make_spec(us.Scenario.paper(), method, seed, steps=STEPS, options=FAST) for seed in range(n)]


@pytest.fixture
def stored(tmp_path):
    db = tmp_path / "runs.sqlite"
    sp = specs()
    honest = run_sweep(sp, db, workers=1)
    return db, sp, honest


def _edit(db, key, change):
    with sqlite3.connect(db) as c:
        r = json.loads(c.execute("SELECT result FROM runs WHERE key = ?", (key,)).fetchone()[0])
        text = change(r)
        c.execute("UPDATE runs SET result = ? WHERE key = ?", (text if isinstance(text, str) else json.dumps(r), key))


def _set(field, value):
    def change(r):
        r[field] = value
    return change


FORGERIES = {
    "found beyond the targets": _set("found_per_step", [0, 5, 9, 9, 9]),
    "negative steps run": _set("steps_run", -7),
    "steps beyond the limit": _set("steps_run", STEPS + 3),
    "found counts that decrease": _set("found_per_step", [0, 1, 0, 0, 0]),
    "found counts against found_step": _set("found_per_step", [0, 0, 0, 1, 1]),
    "found_step beyond steps run": _set("found_step", [99, None]),
    "found_step of another target count": _set("found_step", [None]),
    "short found_per_step": _set("found_per_step", [0, 0]),
    "planning times per step": _set("planning_ms", [1.0]),
    "a negative planning time": lambda r: r.update(planning_ms=[-1.0] * r["steps_run"]),
    "a planning time beyond any float": lambda r: r.update(planning_ms=[10**400] * r["steps_run"]),
    "negative evaluations": lambda r: r.update(evaluations=[-5] * r["steps_run"]),
    "negative false locks": _set("false_locks", -1),
    "a bare NaN": lambda r: json.dumps(r).replace('"wall_s": ', '"wall_s": NaN, "x": '),
    "coverage above 1": lambda r: r.update(covered_per_step=[2.0] * (r["steps_run"] + 1)),
    "a UAV outside the grid": lambda r: r.update(final_uav_cells=[10**9] * 3),
    "two UAVs in one cell": lambda r: r.update(final_uav_cells=[r["final_uav_cells"][0]] * 3),
    "an early end without every target": lambda r: r.update(steps_run=1, planning_ms=[1.0], evaluations=[1]),
}


@pytest.mark.parametrize("forge", list(FORGERIES), ids=list(FORGERIES))
def test_a_forged_row_is_set_aside_and_recomputed(stored, forge):
    db, sp, honest = stored
    _edit(db, sp[0].key, FORGERIES[forge])
    warned = []
    again = run_sweep(sp, db, workers=1, warn=warned.append)
    same = ("found_per_step", "found_step", "steps_run", "false_locks", "evaluations", "final_uav_cells")
    assert {k: [v[f] for f in same] for k, v in again.items()} == {k: [v[f] for f in same] for k, v in honest.items()}
    assert any("damaged row(s) skipped and recomputed" in w for w in warned), warned
    with sqlite3.connect(db) as c:
        assert c.execute("SELECT COUNT(*) FROM damaged_runs").fetchone()[0] == 1


def test_a_row_whose_spec_is_not_its_key_is_set_aside(stored):
    db, sp, honest = stored
    with sqlite3.connect(db) as c:
        spec = json.loads(c.execute("SELECT spec FROM runs WHERE key = ?", (sp[0].key,)).fetchone()[0])
        spec["seed"] = 12345
        c.execute("UPDATE runs SET spec = ? WHERE key = ?", (json.dumps(spec), sp[0].key))
    warned = []
    run_sweep(sp, db, workers=1, warn=warned.append)
    assert any("not the run its key names" in w for w in warned), warned


def test_a_forged_row_never_reaches_the_table(tmp_path, capsys):
    out = tmp_path / "sw"
    argv = ["sweep", "paper", "--methods", "greedy", "--seeds", "0:2", "--steps", str(STEPS), "--out", str(out),
            "--workers", "1", *FAST_ARGS]
    assert main(argv) == 0
    honest = us.load_results(out)
    key = honest["run_key"][0]
    _edit(out / "runs.sqlite", key, _set("found_per_step", [0, 5, 9, 9, 9]))
    _edit(out / "runs.sqlite", key, _set("steps_run", -7))
    capsys.readouterr()
    assert main(argv) == 0
    cap = capsys.readouterr()
    assert "1 computed, 1 from the store" in cap.out and "damaged" in cap.err
    df = us.load_results(out)
    cols = ["seed", "steps_run", "n_found"] + [f"found_{k}" for k in range(STEPS + 1)]
    assert df[cols].equals(honest[cols])


def test_a_run_named_twice_is_one_run(tmp_path, capsys):
    preset = Path(us.scenario.PRESET_DIR) / "paper.toml"
    out = tmp_path / "sw"
    assert main(["sweep", "paper", "paper", str(preset), "--methods", "greedy,random", "--seeds", "0:3", "--steps", "2",
                 "--out", str(out), "--workers", "1", *FAST_ARGS, "--grid", "sensing.p_false=1,1.0"]) == 0
    cap = capsys.readouterr()
    assert "6 runs (6 computed" in cap.out and "counted once" in cap.err
    df = us.load_results(out)
    assert len(df) == 6 and df["run_key"].is_unique
    assert json.loads((out / "sweep.json").read_text())["runs"] == 6
    assert main(["compare", str(out), "--baseline", "greedy", "--at", "2"]) == 0
    import pandas as pd

    runs = pd.read_csv(out / "compare.csv")["runs"]
    assert len(runs) and (runs == 3).all()  # 3 seeds, not 6 or 9


def test_compare_counts_a_run_listed_twice_once(tmp_path, capsys):
    import pandas as pd

    out = tmp_path / "sw"
    assert main(["sweep", "paper", "--methods", "greedy,random", "--seeds", "0:3", "--steps", "2", "--out", str(out),
                 "--workers", "1", *FAST_ARGS]) == 0
    df = pd.read_csv(out / "results.csv")
    pd.concat([df, df]).to_csv(out / "results.csv", index=False)
    (out / "results.parquet").unlink()
    capsys.readouterr()
    assert main(["compare", str(out), "--baseline", "greedy", "--at", "2"]) == 0
    cap = capsys.readouterr()
    assert "repeat a run" in cap.err
    assert (pd.read_csv(out / "compare.csv")["runs"] == 3).all()


def test_seeds_beyond_63_bits_are_stored_and_read_back(tmp_path, capsys):
    out = tmp_path / "sw"
    lo = 2**64 - 3
    assert main(["sweep", "paper", "--methods", "greedy", "--seeds", f"{lo}:{2**64}", "--steps", "1",
                 "--out", str(out), "--workers", "1", *FAST_ARGS]) == 0
    df = us.load_results(out)
    assert sorted(int(s) for s in df["seed"]) == [lo, lo + 1, lo + 2]
    capsys.readouterr()
    assert main(["sweep", "paper", "--methods", "greedy", "--seeds", f"{lo}:{2**64}", "--steps", "1",
                 "--out", str(out), "--workers", "1", *FAST_ARGS]) == 0
    assert "0 computed, 3 from the store" in capsys.readouterr().out


def test_a_full_disk_during_a_sweep_is_one_line_and_keeps_the_rows(tmp_path):
    out = tmp_path / "sw"
    argv = [sys.executable, "-m", "uavsearch.cli", "sweep", "paper", "--methods", "greedy", "--seeds", "0:400",
            "--steps", "2", "--out", str(out), "--workers", "1", *FAST_ARGS]
    p = subprocess.run(argv, capture_output=True, text=True, timeout=300, **file_size_limit(150_000))
    lines = [ln for ln in p.stderr.splitlines() if ln.startswith("error")]
    assert p.returncode == 1 and len(lines) == 1 and "internal error" not in lines[0], p.stderr[-500:]
    assert "cannot write the run store" in lines[0] or "File too large" in lines[0], lines
    with sqlite3.connect(out / "runs.sqlite") as c:
        kept = c.execute("SELECT COUNT(*) FROM runs").fetchone()[0]
    assert 0 < kept < 400
    # The runs kept (seeds 0 ... kept - 1: one worker) are resumed, not computed again.
    p = subprocess.run(argv[:8] + [f"0:{kept}"] + argv[9:], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0 and f"0 computed, {kept} from the store" in p.stdout, p.stderr[-300:]


def test_a_claim_of_a_reused_pid_is_taken_over(tmp_path):
    db = tmp_path / "runs.sqlite"
    sp = specs(1)
    with Store(db) as s:
        # A claim by this host's live process 1 (init), recorded as started at another time: its PID was reused.
        s._db.execute("INSERT INTO claims (key, owner, host, pid, at, started) VALUES (?, ?, ?, ?, ?, ?)",
                      (sp[0].key, "gone:1:x", socket.gethostname(), 1, time.time(), "another-boot:1"))
    t0 = time.time()
    got = run_sweep(sp, db, workers=1)
    assert sp[0].key in got and time.time() - t0 < 60
    with Store(db) as s, Store(db) as other:
        # A live claim with its true start is respected.
        key = specs(2)[1].key
        assert other.claim(key) and not s.claim(key)


COUNTER = r'''
import sys
import uavsearch as us
from uavsearch.montecarlo import make_spec, run_sweep
fast = {"planner.horizon": 3, "igafa.n_p": 4, "igafa.n_it": 1}
sp = [make_spec(us.Scenario.paper(), m, s, steps=3, options=fast) for m in ("csmtpe", "greedy") for s in range(8)]
tally = {}
run_sweep(sp, sys.argv[1], workers=1, tally=tally)
print(tally["computed"], tally["others"], tally["stored"])
'''


def test_two_sweeps_on_one_store_say_what_each_computed(tmp_path):
    db = str(tmp_path / "runs.sqlite")
    procs = [subprocess.Popen([sys.executable, "-c", COUNTER, db], stdout=subprocess.PIPE, text=True) for _ in range(2)]
    outs = [p.communicate(timeout=300)[0].split() for p in procs]
    assert all(p.returncode == 0 for p in procs)
    computed = [int(o[0]) for o in outs]
    assert sum(computed) == 16, outs
    for o in outs:
        assert int(o[0]) + int(o[1]) + int(o[2]) == 16
    with sqlite3.connect(db) as c:
        assert c.execute("SELECT COUNT(*) FROM runs").fetchone()[0] == 16
