"""Issue 18, half-written files and limits: every output is written atomically
(a failure or a full disk leaves the old file or none, and no temporary),
what a killed writer left is removed by the next one, ffmpeg cannot hang a
replay, every file read has a size limit and must be a regular file, and
sizes from the user are checked against the memory budget before anything
is allocated."""

import errno
import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest
from limits import file_size_limit

import uavsearch as us
from uavsearch.cli import main

FAST = {"planner.horizon": 3, "igafa.n_p": 4, "igafa.n_it": 1}
FAST_ARGS = [a for k, v in FAST.items() for a in ("--set", f"{k}={v}")]
CLI = [sys.executable, "-m", "uavsearch.cli"]


def leftovers(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if ".partial" in p.name or ".frames" in p.name)


@pytest.fixture(scope="module")
def record(tmp_path_factory):
    d = tmp_path_factory.mktemp("rec")
    return us.run_mission(us.Scenario.paper(), "greedy", 0, steps=3, options=FAST, record_to=d / "r.npz").record_path


@pytest.mark.parametrize("kind", ["html", "gif", "record", "plot"])
def test_a_full_disk_leaves_no_half_written_output(record, tmp_path, kind):
    out = tmp_path / "o"
    out.mkdir()
    target = out / {"html": "v.html", "gif": "v.gif", "record": "r.npz", "plot": "p.png"}[kind]
    limit = 20_000
    if kind in ("html", "gif"):
        argv = [*CLI, "replay", str(record), f"--{kind}", str(target)]
    elif kind == "record":
        argv = [*CLI, "run", "paper", "--steps", "3", *FAST_ARGS, "--record", str(target)]
    else:  # the record (51 kB of frames at step 0) fits, the picture (about 100 kB) does not
        argv, limit = [*CLI, "run", "paper", "--steps", "0", "--plot", str(target)], 80_000
    for existed in (False, True):
        if existed:  # an older output of that name is kept whole
            target.write_bytes(b"OLD")
        p = subprocess.run(argv, capture_output=True, text=True, timeout=300, **file_size_limit(limit))
        lines = [ln for ln in p.stderr.splitlines() if ln.strip()]
        assert p.returncode == 1 and len(lines) == 1 and lines[0].startswith("error: "), p.stderr[-400:]
        assert "internal error" not in lines[0]
        assert (target.read_bytes() == b"OLD") if existed else not target.exists()
        assert leftovers(out) == [], sorted(os.listdir(out))


def test_a_failed_write_keeps_the_old_file(record, tmp_path, monkeypatch):
    from uavsearch import files
    from uavsearch.replay import write_html

    target = tmp_path / "v.html"
    target.write_text("OLD")

    def full(fd):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(files.os, "fsync", full)
    with pytest.raises(OSError):
        write_html(record, target)
    assert target.read_text() == "OLD" and leftovers(tmp_path) == []
    with pytest.raises(ZeroDivisionError):
        with files.atomic_path(target) as tmp:
            tmp.write_text("half")
            1 / 0
    assert target.read_text() == "OLD" and leftovers(tmp_path) == []


def test_compare_makes_its_picture_before_it_writes_a_file(tmp_path, capsys, monkeypatch):
    pytest.importorskip("pandas")
    out = tmp_path / "sw"
    assert main(["sweep", "paper", "--methods", "greedy,random", "--seeds", "0:2", "--steps", "2", "--out", str(out),
                 "--workers", "1", *FAST_ARGS]) == 0
    from uavsearch.plots import compare as plots_compare

    def broken(cmp):
        raise RuntimeError("the picture failed")

    monkeypatch.setattr(plots_compare, "plot_comparison", broken)
    with pytest.raises(RuntimeError):
        from uavsearch.montecarlo import compare as cp

        cp.write(cp.compare(us.load_results(out), "greedy", [2]), out)
    assert not any(p.name.startswith("compare") for p in out.iterdir())


def _dead_pid() -> int:
    p = subprocess.Popen(["true"])
    p.wait()
    return p.pid


def test_what_a_killed_writer_left_is_removed_by_the_next(tmp_path):
    from uavsearch.files import _host

    dead, host = _dead_pid(), _host()
    stale = [tmp_path / f".r.npz.{host}-{dead}-abcdef.frames", tmp_path / f".r.npz.{host}-{dead}-012345.partial.npz"]
    stale[0].mkdir()
    (stale[0] / "prob").write_bytes(b"x" * 100)
    stale[1].write_bytes(b"half a zip")
    live = tmp_path / f".r.npz.{host}-{os.getpid()}-fedcba.frames"
    live.mkdir()
    us.run_mission(us.Scenario.paper(), "greedy", 0, steps=2, record_to=tmp_path / "r.npz")
    assert not any(p.exists() for p in stale) and live.exists()
    assert us.replay.Record.load(tmp_path / "r.npz").steps_run == 2


SLOW = """
import time
class Slow:
    def plan(self, view):
        time.sleep(0.05)
        return [8] * len(view.searching)
"""


def test_kill_9_during_a_record_then_a_new_record_leaves_nothing_behind(tmp_path):
    (tmp_path / "slow_planner_k9.py").write_text(SLOW)
    out = tmp_path / "k"
    p = subprocess.Popen([*CLI, "run", "paper", "--method", "slow_planner_k9:Slow", "--steps", "400", "--record",
                          str(out / "r.npz")], cwd=tmp_path, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    end = time.time() + 120
    while time.time() < end and not (out.exists() and leftovers(out)):
        time.sleep(0.05)
    time.sleep(0.3)
    p.send_signal(signal.SIGKILL)
    p.wait()
    assert leftovers(out), "the killed writer left nothing to clean up"
    assert main(["run", "paper", "--steps", "1", *FAST_ARGS, "--record", str(out / "r.npz")]) == 0
    assert leftovers(out) == [] and sorted(os.listdir(out)) == ["r.npz"]


FAKE_FFMPEG = """#!/bin/sh
echo $$ > "{d}/shell.pid"
sleep 100000 &
echo $! > "{d}/child.pid"
wait
"""


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    with open(f"/proc/{pid}/stat") as f:
        return f.read().rsplit(")", 1)[1].split()[0] != "Z"


def test_an_ffmpeg_that_hangs_is_stopped(record, tmp_path):
    fake = tmp_path / "bin"
    fake.mkdir()
    (fake / "ffmpeg").write_text(FAKE_FFMPEG.format(d=tmp_path))
    (fake / "ffmpeg").chmod(0o755)
    code = textwrap.dedent(f"""
        import time
        from uavsearch.replay import ReplayError, write_mp4
        t = time.time()
        try:
            write_mp4({str(record)!r}, {str(tmp_path / 'v.mp4')!r}, timeout=1.5)
        except ReplayError as e:
            print("ReplayError", round(time.time() - t), e)
    """)
    env = dict(os.environ, PATH=f"{fake}:{os.environ['PATH']}")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=90, env=env)
    assert p.stdout.startswith("ReplayError") and "did not take a frame within 2 s" in p.stdout, p.stdout + p.stderr
    assert int(p.stdout.split()[1]) < 30
    assert not (tmp_path / "v.mp4").exists() and leftovers(tmp_path) == []
    time.sleep(0.2)
    for f in ("shell.pid", "child.pid"):
        assert not _alive(int((tmp_path / f).read_text())), f"the fake ffmpeg's {f} still runs"


def test_an_ffmpeg_that_fails_is_one_line(record, tmp_path, capsys, monkeypatch):
    fake = tmp_path / "bin"
    fake.mkdir()
    (fake / "ffmpeg").write_text("#!/bin/sh\ncat > /dev/null\necho 'Unknown encoder libx264' >&2\nexit 1\n")
    (fake / "ffmpeg").chmod(0o755)
    monkeypatch.setenv("PATH", f"{fake}:{os.environ['PATH']}")
    assert main(["replay", str(record), "--mp4", str(tmp_path / "v.mp4")]) == 1
    lines = [ln for ln in capsys.readouterr().err.splitlines() if ln.strip()]
    assert len(lines) == 1 and "ffmpeg failed" in lines[0] and "Unknown encoder" in lines[0]
    assert not (tmp_path / "v.mp4").exists() and leftovers(tmp_path) == []


def test_files_that_are_not_regular_or_too_large_are_refused_unread(tmp_path):
    fifo = tmp_path / "s.toml"
    os.mkfifo(fifo)
    big = tmp_path / "big.toml"
    big.write_text("# " + "x" * (17 << 20) + "\n")
    geo_fifo = tmp_path / "a.geojson"
    os.mkfifo(geo_fifo)
    for argv, needle in ((["scenario", "show", "/dev/zero"], "not a regular file"),
                         (["scenario", "show", str(fifo)], "not a regular file"),
                         (["run", str(fifo), "--steps", "1"], "not a regular file"),
                         (["scenario", "show", str(big)], "MiB"),
                         (["scenario", "from-geojson", str(geo_fifo)], "not a regular file"),
                         (["replay", "/dev/zero", "--html", str(tmp_path / "x.html")], "not a mission record")):
        t0 = time.time()
        p = subprocess.run([*CLI, *argv], capture_output=True, text=True, timeout=60)
        lines = [ln for ln in p.stderr.splitlines() if ln.strip()]
        assert p.returncode == 2 and len(lines) == 1 and needle in lines[0], (argv, p.stderr[-300:])
        assert time.time() - t0 < 30


MEMORY_PROBE = r'''
import json, resource, sys
resource.setrlimit(resource.RLIMIT_AS, (6 << 30, 6 << 30))  # a regression fails here instead of taking the machine
import uavsearch as us
from uavsearch.env import VectorSearchEnv, parallel_env
from uavsearch.cli import main
out = {}
def probe(name, f):
    try:
        f()
        out[name] = "no error"
    except Exception as e:
        out[name] = f"{type(e).__name__}: {e}"
probe("population", lambda: us.run_mission(us.Scenario.paper(), "csmtpe", 0, steps=1,
      options={"igafa.n_p": 100000, "igafa.n_l": 100000, "igafa.n_it": 1}))
probe("pso", lambda: us.run_mission(us.Scenario.paper(), "pe-pso", 0, steps=1,
      options={"igafa.n_p": 100000, "igafa.n_l": 30000, "igafa.n_it": 1}))
probe("vector", lambda: VectorSearchEnv(100000, "paper"))
probe("window", lambda: parallel_env("paper", window=10**6))
probe("big window", lambda: parallel_env(us.Scenario.paper().replace(**{"area.l_u": 10.0, "area.l_t": 10.0,
      "motion.l_tmax": 10.0, "sensing.d_min": 10.0, "sensing.d_max": 40.0}), window=400))
out["cli"] = main(["run", "paper", "--steps", "1", "--set", "igafa.n_p=100000", "--set", "igafa.n_l=100000",
                   "--set", "igafa.n_it=1"])
print(json.dumps(out))
'''


def test_sizes_from_the_user_are_checked_before_anything_is_allocated():
    p = subprocess.run([sys.executable, "-c", MEMORY_PROBE], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr[-500:]
    out = json.loads(p.stdout.splitlines()[-1])
    assert out["population"].startswith("ScenarioError") and "igafa.n_p" in out["population"], out
    assert "memory budget" in out["pso"], out
    assert "num_envs" in out["vector"] and "memory budget" in out["vector"], out
    assert out["window"].startswith("EnvError") and "window = 1000000" in out["window"], out
    assert "memory budget" in out["big window"] or "no error" == out["big window"], out
    assert out["cli"] == 2
    lines = [ln for ln in p.stderr.splitlines() if ln.startswith("error")]
    assert len(lines) == 1 and "igafa.n_p" in lines[0]


def test_the_memory_estimate_covers_a_measured_population():
    """The estimate is at least the measured peak (RSS over the base run) at N_P = N_L = 2000 (PE-PSO, the largest)."""
    code = textwrap.dedent("""
        import sys
        import uavsearch as us
        opts = {"igafa.n_p": int(sys.argv[1]), "igafa.n_l": int(sys.argv[1]), "igafa.n_it": 1}
        us.run_mission(us.Scenario.paper(), "pe-pso", 0, steps=1, options=opts)
        # This process's peak (VmHWM; ru_maxrss would carry the parent's over fork and exec).
        print(int(next(ln for ln in open("/proc/self/status") if ln.startswith("VmHWM")).split()[1]) * 1024)
    """)
    peak = {n: int(subprocess.run([sys.executable, "-c", code, str(n)], capture_output=True, text=True, timeout=300,
                                  check=True).stdout.split()[-1]) for n in (4, 1500)}
    measured = peak[1500] - peak[4]
    assert measured > 50e6, peak
    s = us.Scenario.paper().replace(**{"igafa.n_p": 1500, "igafa.n_l": 1500})
    estimate = us._core.check_resources  # the estimate itself is in the core; compare through the budget:
    os.environ["UAVSEARCH_MEMORY_BUDGET"] = str(int(measured))
    try:
        with pytest.raises(us.ScenarioError, match="igafa"):
            estimate(s.to_json())
    finally:
        del os.environ["UAVSEARCH_MEMORY_BUDGET"]
