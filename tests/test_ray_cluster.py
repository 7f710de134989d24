"""Issue 11: a sweep on a real Ray cluster. The cluster is `ray start --head`
as separate processes (not ray.init in this process), with its files in a
folder inside build/; the sweep joins it with --address, its workers get the
package through a runtime_env (--ray-package ship), and its rows equal the
local backend's. The test stops the processes it started (its own process
group), never other Ray clusters on the machine."""

import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytest.importorskip("ray")
pd = pytest.importorskip("pandas")

import uavsearch as us  # noqa: E402
from uavsearch.cli import main  # noqa: E402
from uavsearch.montecarlo.sweep import TIMING_COLUMNS  # noqa: E402

pytestmark = [pytest.mark.cluster, pytest.mark.slow]
BUILD = Path(__file__).resolve().parents[1] / "build"
RAY = Path(sys.executable).with_name("ray")
ARGS = ["sweep", "paper", "--methods", "csmtpe,greedy", "--seeds", "0:3", "--steps", "8", "--set", "planner.horizon=4",
        "--set", "igafa.n_p=6", "--grid", "igafa.n_it=1,2"]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _ours(temp: Path) -> list[int]:
    """Processes whose command line names this test's cluster folder (they are the test's own)."""
    pids = []
    for p in Path("/proc").iterdir():
        if p.name.isdigit():
            try:
                if str(temp).encode() in (p / "cmdline").read_bytes():
                    pids.append(int(p.name))
            except OSError:
                pass
    return pids


@pytest.fixture
def cluster(tmp_path):
    temp = BUILD / "rc"  # short: Ray's socket paths must stay under 107 bytes
    subprocess.run(["rm", "-rf", str(temp)], check=True)
    temp.mkdir(parents=True)
    home = tmp_path / "home"
    home.mkdir()
    port = _free_port()
    env = dict(os.environ, RAY_AUTH_MODE="disabled", HOME=str(home), RAY_USAGE_STATS_ENABLED="0")
    log = open(tmp_path / "ray-start.log", "w")
    head = subprocess.Popen([str(RAY), "start", "--head", "--block", f"--port={port}", "--node-ip-address=127.0.0.1",
                             f"--temp-dir={temp}", "--num-cpus=2", "--include-dashboard=false",
                             "--disable-usage-stats"], stdout=log, stderr=subprocess.STDOUT, env=env,
                            start_new_session=True)
    try:
        deadline = time.time() + 120
        while "Ray runtime started" not in (tmp_path / "ray-start.log").read_text():
            assert head.poll() is None, (tmp_path / "ray-start.log").read_text()[-2000:]
            assert time.time() < deadline, "the head did not start in 120 s"
            time.sleep(0.5)
        yield {"address": f"127.0.0.1:{port}", "env": env, "temp": temp, "home": home, "port": port}
    finally:
        # Stop exactly what this test started: the head's process group, then any straggler naming its folder.
        try:
            os.killpg(head.pid, signal.SIGTERM)
        except ProcessLookupError:
            pass
        # A few seconds to exit on SIGTERM; Ray's processes that outlast them are
        # killed (waiting longer only held the test: 15 s went by every run).
        deadline = time.time() + 3
        while time.time() < deadline and _ours(temp):
            time.sleep(0.5)
        try:
            os.killpg(head.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        for pid in _ours(temp):
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        head.wait(timeout=30)
        log.close()


def test_a_sweep_on_a_started_cluster_gives_the_local_rows(cluster, tmp_path, capsys):
    remote_out, local_out = tmp_path / "ray", tmp_path / "local"
    argv = [sys.executable, "-m", "uavsearch", *ARGS, "--out", str(remote_out), "--backend", "ray",
            "--address", cluster["address"], "--workers", "2", "--ray-package", "ship"]
    p = subprocess.run(argv, env=cluster["env"], capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr[-3000:]
    # --workers with --address: the runs in flight on the cluster, said in one line.
    assert f"the Ray cluster at {cluster['address']}: 2 run(s) at a time (2 CPU(s) in the cluster)" in p.stderr
    assert main([*ARGS, "--out", str(local_out), "--workers", "1"]) == 0
    capsys.readouterr()
    a = us.load_results(remote_out).drop(columns=list(TIMING_COLUMNS))
    b = us.load_results(local_out).drop(columns=list(TIMING_COLUMNS))
    assert len(a) == 12
    pd.testing.assert_frame_equal(a, b)
    # The workers imported the package the driver shipped (a runtime_env), not an installed copy.
    shipped = list(cluster["temp"].glob("session_*/runtime_resources/py_modules_files/*/uavsearch/__init__.py"))
    assert shipped, "the shipped package is in the cluster's runtime resources"
    # Ray wrote into the cluster's folder, nothing under the home directory (no ~/.ray/auth_token).
    assert list(cluster["home"].iterdir()) == []
    assert list(cluster["temp"].glob("session_*/logs"))


def test_an_unreachable_cluster_is_a_runtime_failure(tmp_path, capsys):
    port = _free_port()  # nothing listens there
    rc = main([*ARGS, "--out", str(tmp_path / "o"), "--backend", "ray", "--address", f"127.0.0.1:{port}"])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 1 and len(err) == 1 and "cannot reach a Ray cluster" in err[-1], err


LOCAL_RAY = """
import json, os, sys
import uavsearch as us
from uavsearch.montecarlo.backends import ray_backend
spec = us.montecarlo.make_spec(us.Scenario.paper(), "greedy", 0, steps=3, options={"igafa.n_p": 6}).to_dict()
notes = []
(got,) = list(ray_backend([spec], workers=1, temp_dir=sys.argv[1], note=notes.append))
print(json.dumps({"steps_run": got[1]["steps_run"], "notes": notes, "env": os.environ.get("RAY_AUTH_TOKEN_PATH")}))
"""


def test_a_local_ray_keeps_its_files_and_token_in_the_sweep_folder(tmp_path):
    """Without --address: a local Ray (token authentication on, as Ray's default), its session files and its
    token in OUT/ray, nothing under the home directory. A fresh process: Ray reads its auth mode once."""
    import json

    from uavsearch.montecarlo.backends import ray_temp_dir

    home = tmp_path / "home"
    home.mkdir()
    temp = BUILD / "rl"
    subprocess.run(["rm", "-rf", str(temp)], check=True)
    env = {k: v for k, v in os.environ.items() if not k.startswith("RAY_AUTH")}
    env.update(HOME=str(home), RAY_USAGE_STATS_ENABLED="0")
    p = subprocess.run([sys.executable, "-c", LOCAL_RAY, str(temp)], env=env, capture_output=True, text=True,
                       timeout=300)
    assert p.returncode == 0, p.stderr[-3000:]
    got = json.loads(p.stdout.strip().splitlines()[-1])
    assert got["steps_run"] == 3 and "a local Ray: 1 run(s) at a time" in got["notes"][-1]
    assert got["env"] is None  # the token path was set for the local Ray only
    assert (temp / "auth_token").stat().st_mode & 0o077 == 0 and list(temp.glob("session_*"))
    assert list(home.iterdir()) == []
    long = tmp_path / ("x" * 80)
    where, why = ray_temp_dir(long)
    assert len(str(where)) <= 41 and str(long) in why
