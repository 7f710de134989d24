"""Issue 12: the run store under damage. A damaged file is one line naming the
file and the way out; bad rows are skipped, recomputed and reported; a
read-only store still reports; two writers share the work; killing the parent
leaves no worker behind."""

import json
import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest

from uavsearch.cli import main

TINY = ["--runs", "3", "--steps", "2", "--workers", "1", "--set", "planner.horizon=3", "--set", "igafa.n_p=4",
        "--set", "igafa.n_it=1"]


def reproduce(out, capsys, *extra):
    rc = main(["reproduce", "fig12", "--out", str(out), *TINY, *extra])
    cap = capsys.readouterr()
    return rc, cap.out, [ln for ln in cap.err.splitlines() if ln.strip().startswith(("error", "warning", "note"))]


@pytest.fixture
def complete(tmp_path, capsys):
    out = tmp_path / "out"
    rc, text, _ = reproduce(out, capsys)
    assert rc == 0
    return out, text


def _csv(out):
    return (out / "fig12" / "fig12.csv").read_text()


def truncate(db):
    data = db.read_bytes()
    db.write_bytes(data[: len(data) // 3])


def garbage(db):
    db.write_bytes(os.urandom(db.stat().st_size))


def garbage_in_the_middle(db):
    data = bytearray(db.read_bytes())
    mid = len(data) // 2
    data[mid: mid + 512] = os.urandom(512)
    db.write_bytes(bytes(data))


def foreign_table(db):
    db.unlink()
    with sqlite3.connect(db) as c:
        c.execute("CREATE TABLE people (name TEXT)")
        c.execute("INSERT INTO people VALUES ('ada')")


def directory(db):
    db.unlink()
    db.mkdir()


FILE_DAMAGE = [truncate, garbage, foreign_table, directory]


def _checkpoint(db):
    with sqlite3.connect(db) as c:
        c.execute("PRAGMA wal_checkpoint(TRUNCATE)")
        c.execute("PRAGMA journal_mode=DELETE")


@pytest.mark.parametrize("damage", FILE_DAMAGE, ids=lambda f: f.__name__)
def test_a_damaged_store_file_is_one_line_naming_the_file_and_the_way_out(complete, capsys, damage):
    out, _ = complete
    db = out / "runs.sqlite"
    _checkpoint(db)
    damage(db)
    rc, _, lines = reproduce(out, capsys)
    assert rc == 2 and len(lines) == 1, lines
    assert str(db) in lines[0] and "--rebuild" in lines[0], lines[0]
    # The way out works: the damaged file is kept aside and the report completes.
    rc, text, _ = reproduce(out, capsys, "--rebuild")
    assert rc == 0 and "fig12" in text
    assert list(out.glob("runs.sqlite.damaged*")), "the damaged store is moved aside, not deleted"


def test_garbage_in_the_middle_never_crashes(complete, capsys):
    out, _ = complete
    db = out / "runs.sqlite"
    before = _csv(out)
    _checkpoint(db)
    garbage_in_the_middle(db)
    rc, _, lines = reproduce(out, capsys)
    if rc == 2:  # the garbage hit the file's structure: one line naming the file, and the way out
        assert len(lines) == 1 and str(db) in lines[0] and "--rebuild" in lines[0], lines
        rc, _, lines = reproduce(out, capsys, "--rebuild")
    assert rc == 0
    assert _csv(out) == before


@pytest.mark.parametrize("bad", ["{}", "{\"found_per", "[1, 2]", "null", b"\xff\xfe\xfa"], ids=str)
def test_bad_rows_are_skipped_recomputed_and_reported(complete, capsys, bad):
    out, _ = complete
    before = _csv(out)
    db = out / "runs.sqlite"
    with sqlite3.connect(db) as c:
        (key,) = c.execute("SELECT key FROM runs ORDER BY key LIMIT 1").fetchone()
        if isinstance(bad, bytes):
            c.execute("UPDATE runs SET result = CAST(? AS TEXT) WHERE key = ?", (bad, key))
        else:
            c.execute("UPDATE runs SET result = ? WHERE key = ?", (bad, key))
    rc, text, lines = reproduce(out, capsys)
    assert rc == 0
    assert any("1 damaged row" in ln and str(db) in ln for ln in lines), lines
    assert _csv(out) == before, "the recomputed row gives the same report"
    rc, _, lines = reproduce(out, capsys)
    assert rc == 0 and not any("damaged" in ln for ln in lines), "the row was replaced"


def _readonly(path):
    """Make a directory read-only, for root too (a read-only bind mount)."""
    if os.geteuid() != 0:
        os.chmod(path, 0o555)
        return lambda: os.chmod(path, 0o755)
    ok = subprocess.run(["mount", "--bind", str(path), str(path)], capture_output=True).returncode == 0 and \
        subprocess.run(["mount", "-o", "remount,ro,bind", str(path)], capture_output=True).returncode == 0
    if not ok:
        subprocess.run(["umount", str(path)], capture_output=True)
        pytest.skip("cannot make a read-only directory here")
    return lambda: subprocess.run(["umount", "-l", str(path)], check=True)


def test_a_read_only_out_with_a_complete_store_still_reports(complete, capsys, tmp_path):
    out, _ = complete
    undo = _readonly(out)
    try:
        rc, text, lines = reproduce(out, capsys, "--reports", str(tmp_path / "reports"))
        assert rc == 0, lines
        assert (tmp_path / "reports" / "fig12" / "fig12.csv").read_text() == _csv(out)
        rc, text, lines = reproduce(out, capsys)
        assert rc == 0 and "fig12" in text, lines
        assert any("read-only" in ln for ln in lines), lines
    finally:
        undo()


def test_a_read_only_out_with_missing_runs_is_refused_before_running(complete, capsys):
    out, _ = complete
    undo = _readonly(out)
    try:
        rc = main(["reproduce", "fig12", "--out", str(out), *TINY[:0], "--runs", "5", *TINY[2:]])
        err = [ln for ln in capsys.readouterr().err.splitlines() if ln.strip()]
        assert rc == 2 and len(err) == 1 and "read-only" in err[0] and str(out) in err[0], err
    finally:
        undo()


WRITER = """
import json, sys, time
import uavsearch.montecarlo.backends as b
from uavsearch.montecarlo import RunSpec, run_sweep
real = b.execute
def counted(spec):
    with open(sys.argv[3], "a") as f:
        f.write(RunSpec.from_dict(spec).key + "\\n")
    return real(spec)
b.execute = counted
specs = [RunSpec.from_dict(d) for d in json.load(open(sys.argv[1]))]
res = run_sweep(specs, sys.argv[2], workers=1)
assert len(res) == len(specs) and all(r is not None for r in res.values())
"""


def test_two_concurrent_writers_do_not_both_compute_every_run(tmp_path):
    from uavsearch import Scenario
    from uavsearch.montecarlo import make_spec

    fast = {"planner.horizon": 4, "igafa.n_p": 6, "igafa.n_it": 2}
    specs = [make_spec(Scenario.paper(), "csmtpe", seed, steps=6, options=fast) for seed in range(8)]
    (tmp_path / "specs.json").write_text(json.dumps([s.to_dict() for s in specs]))
    (tmp_path / "w.py").write_text(WRITER)
    db = tmp_path / "runs.sqlite"
    logs = [tmp_path / "a.log", tmp_path / "b.log"]
    procs = [subprocess.Popen([sys.executable, str(tmp_path / "w.py"), str(tmp_path / "specs.json"), str(db), str(log)])
             for log in logs]
    assert [p.wait(timeout=300) for p in procs] == [0, 0]
    done = [log.read_text().split() if log.exists() else [] for log in logs]
    assert sorted(done[0] + done[1]) == sorted(s.key for s in specs), "each run computed exactly once"
    with sqlite3.connect(db) as c:
        assert c.execute("SELECT COUNT(*) FROM runs").fetchone()[0] == len(specs)


def _children(pid):
    out = set()
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            out.add(int(stat.parent.name))
    return out


def _alive(pid):
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGKILL], ids=["SIGTERM", "SIGKILL"])
def test_killing_the_parent_leaves_no_orphaned_workers(tmp_path, sig):
    argv = [sys.executable, "-m", "uavsearch.cli", "reproduce", "fig12", "--out", str(tmp_path), "--runs", "6",
            "--steps", "200", "--workers", "2"]
    parent = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    kids: set[int] = set()
    try:
        deadline = time.time() + 60
        while time.time() < deadline and len(kids) < 2:
            kids |= _children(parent.pid)
            time.sleep(0.2)
        time.sleep(1.0)
        kids |= _children(parent.pid)
        assert len(kids) >= 2, "the pool started its workers"
        parent.send_signal(sig)
        parent.wait(timeout=30)
        deadline = time.time() + 15
        while time.time() < deadline and any(_alive(k) for k in kids):
            time.sleep(0.2)
        assert not [k for k in kids if _alive(k)], "workers outlived their parent"
    finally:
        for k in kids | {parent.pid}:
            try:
                os.kill(k, signal.SIGKILL)
            except OSError:
                pass
