"""Issue 12: every user mistake on the command line is one line naming the
option or field, exit 2 (usage, input) or 1 (runtime); output paths are checked
before the mission runs; nothing hangs."""

import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from uavsearch.cli import main

FAST = ["--set", "planner.horizon=3", "--set", "igafa.n_p=4", "--set", "igafa.n_it=1"]


def one_line(argv, capsys, code=2, *needles):
    rc = main(argv)
    err = capsys.readouterr().err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert rc == code, (rc, err)
    assert len(lines) == 1 and lines[0].startswith("error: "), err
    for n in needles:
        assert n in lines[0], (n, lines[0])
    return lines[0]


@pytest.fixture
def afile(tmp_path):
    f = tmp_path / "afile"
    f.write_text("x")
    return f


@pytest.mark.parametrize("item, needle", [
    ("foo.bar=3", "foo"),
    ("igafa.n_p.x=3", "igafa.n_p"),
    ("igafa=3", "igafa"),
    ("steps=1000001", "steps"),
    ("steps=true", "steps"),
    ("motion.a_a=NaN", "motion.a_a"),
    ("motion.a_a=Infinity", "motion.a_a"),
    ("area.width=true", "area.width = true"),
    ("motion.max_resample=-1", "motion.max_resample"),
    ("igafa.n_p=100000000000000000000000", "igafa.n_p"),
    ("uavs=[]", "uavs"),
    ("targets=[]", "targets"),
    ("noequals", "--set"),
])
def test_bad_set_is_one_line_naming_the_field(item, needle, capsys):
    one_line(["run", "--steps", "1", "--set", item], capsys, 2, needle)


def test_a_directory_as_the_scenario(tmp_path, capsys):
    one_line(["run", str(tmp_path), "--steps", "1"], capsys, 2, str(tmp_path))
    one_line(["scenario", "show", str(tmp_path)], capsys, 2, str(tmp_path))


def test_an_unreadable_toml(tmp_path, capsys):
    f = tmp_path / "s.toml"
    f.write_bytes(b"\xff\xfe[[[")
    one_line(["scenario", "show", str(f)], capsys, 2, str(f))


@pytest.mark.parametrize("text, field", [
    ("[motion]\na_a = nan\n", "motion.a_a"),
    ("[area]\nwidth = inf\n", "area.width"),
    ("[area]\nwidth = true\n", "area.width = true"),
    ("steps = true\n", "steps"),
    ("[motion]\nmax_resample = -1\n", "motion.max_resample"),
    ("[igafa]\nn_p = 9223372036854775807\n", "igafa.n_p"),
    ("uavs = []\n", "uavs"),
    ("targets = []\n", "targets"),
    ("[[targets]]\nkind = \"normal\"\nmean = [nan, 1.0]\ncov = [[1.0, 0.0], [0.0, 1.0]]\n", "targets[0].mean"),
    ("[bogus]\nx = 1\n", "bogus"),
])
def test_bad_toml_values_name_their_field(tmp_path, capsys, text, field):
    f = tmp_path / "bad.toml"
    f.write_text(text)
    one_line(["scenario", "show", str(f)], capsys, 2, field)


def test_out_that_is_a_file(afile, capsys):
    one_line(["reproduce", "fig8", "--out", str(afile)], capsys, 2, "--out")
    one_line(["demo", "--out", str(afile)], capsys, 2, "--out")


@pytest.mark.parametrize("opt, name", [("--plot", "x.png"), ("--record", "x.npz")])
def test_outputs_under_a_file_are_refused_before_the_run(afile, capsys, opt, name):
    t0 = time.time()
    one_line(["run", "--steps", "50", opt, str(afile / name)], capsys, 2, opt)
    assert time.time() - t0 < 5, "refused before the mission ran"


def test_plot_into_a_directory_writes_a_picture_inside_it(tmp_path, capsys):
    assert main(["run", "--steps", "2", "--plot", str(tmp_path)] + FAST) == 0
    assert not tmp_path.with_suffix(".png").exists()
    assert list(tmp_path.glob("*.png")), "the picture lands inside the directory"


def test_plot_without_suffix_reports_the_file_written(tmp_path, capsys):
    assert main(["run", "--steps", "2", "--plot", str(tmp_path / "pic")] + FAST) == 0
    assert str(tmp_path / "pic.png") in capsys.readouterr().out
    assert (tmp_path / "pic.png").exists()


@pytest.mark.parametrize("argv, needle", [
    (["run", "--seed", str(2**64)], "seed"),
    (["run", "--seed", "-1"], "seed"),
    (["run", "--steps", "-1"], "steps"),
    (["bench", "--repeats", "100000000000000000000000"], "repeats"),
    (["run", "--steps", "2", "--plot-steps", "a,b", "--plot", "p.png"], "--plot-steps"),
    (["run", "--steps", "2", "--plot-steps", "0", "--plot", "p.png"], "--plot-steps"),
    (["run", "--steps", "2", "--plot-steps", "3", "--plot", "p.png"], "--plot-steps"),
    (["reproduce", "table4", "--runs", "0"], "runs"),
    (["reproduce", "table4", "--workers", "0"], "workers"),
    (["run", "--method", "nope"], "--method"),
    (["run", "--mode", "nope"], "--mode"),
])
def test_bad_numbers_are_one_line(argv, needle, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    t0 = time.time()
    one_line(argv, capsys, 2, needle)
    assert time.time() - t0 < 10


def cli(argv, cwd, timeout=60):
    """The CLI in a child process (aborts and hangs cannot take the test run down)."""
    try:
        r = subprocess.run([sys.executable, "-m", "uavsearch.cli", *argv], capture_output=True, text=True,
                           timeout=timeout, cwd=cwd)
    except subprocess.TimeoutExpired:
        pytest.fail(f"uavsearch {' '.join(argv)} still running after {timeout} s")
    return r.returncode, [ln for ln in r.stderr.splitlines() if ln.strip()]


@pytest.mark.parametrize("argv, needle", [
    (["run", "--steps", "4294967296", "--json"], "steps"),
    (["run", "--steps", "18446744073709551615", "--json"], "steps"),
    (["reproduce", "table4", "--runs", "99999999999999999999"], "runs"),
    (["reproduce", "table4", "--runs", "100000000"], "runs"),
    (["bench", "--repeats", "1000000000"], "repeats"),
    (["run", "--steps", "1000001"], "steps"),
    (["reproduce", "table4", "--steps", "1000001"], "steps"),
])
def test_no_abort_and_no_hang(argv, needle, tmp_path):
    rc, lines = cli(argv, tmp_path, timeout=60)
    assert rc == 2 and len(lines) == 1 and needle in lines[0], lines[-20:]


def test_an_unreachable_ray_cluster_fails_fast(tmp_path):
    pytest.importorskip("ray")
    t0 = time.time()
    r = subprocess.run([sys.executable, "-m", "uavsearch.cli", "reproduce", "fig12", "--runs", "1", "--steps", "1",
                        "--backend", "ray", "--address", "127.0.0.1:1", "--out", str(tmp_path)],
                       capture_output=True, text=True, timeout=240, env={**os.environ, "RAY_AUTH_MODE": "disabled"})
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    # The probe gives up after 5 s; the rest is starting Python and importing (slow on a loaded machine:
    # over a minute at a load of 15 on 2 cores). Ray's own connection retries would take minutes more.
    assert time.time() - t0 < 150
    assert r.returncode == 1 and len(lines) == 1 and "127.0.0.1:1" in lines[0], r.stderr[-800:]
