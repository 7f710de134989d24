"""uavsearch.legacy: the options that give an older commit's missions, which
tests/test_golden.py checks against the missions main gave before issue 17,
and which `bench --against` gives this build so that both builds time the
same problems."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from uavsearch import bench_side
from uavsearch.legacy import DEFAULTS_MOVED, old_defaults, options_as_of

ROOT = Path(__file__).resolve().parents[1]


def _has(commit: str) -> bool:
    return subprocess.run(["git", "-C", str(ROOT), "cat-file", "-e", f"{commit}^{{commit}}"]).returncode == 0


@pytest.mark.skipif(not (ROOT / ".git").exists(), reason="needs the git checkout")
def test_a_base_before_issue_17_gets_the_old_defaults_and_a_later_one_none():
    head = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "HEAD"], capture_output=True, text=True).stdout.strip()
    assert _has(DEFAULTS_MOVED)
    assert options_as_of(head, ["paper"], ROOT) == {}
    assert options_as_of(DEFAULTS_MOVED, ["paper"], ROOT) == {}
    parent = subprocess.run(["git", "-C", str(ROOT), "rev-parse", f"{DEFAULTS_MOVED}^"], capture_output=True,
                            text=True).stdout.strip()
    got = options_as_of(parent, ["paper", "6v3-noprior"], ROOT)
    assert got == {"paper": old_defaults("paper"), "6v3-noprior": old_defaults("6v3-noprior")}
    assert got["6v3-noprior"]["maps.prior"] == "targets" and "maps.prior" not in got["paper"]


def test_the_side_script_loads_each_preset_with_its_options():
    code = ("import json; from uavsearch import bench_side as b; "
            "print(json.dumps([b._preset('3v2').sensing.p_false, b._preset('paper').sensing.p_false]))")
    env = {"UAVSEARCH_BENCH_OPTIONS": json.dumps({"3v2": {"sensing.p_false": 0.01}}), "PATH": "/usr/bin:/bin"}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=120)
    assert out.returncode == 0, out.stderr
    p3, paper = json.loads(out.stdout)
    assert p3 == 0.01 and paper == bench_side._preset("paper").sensing.p_false != 0.01
    assert set(bench_side.PRESETS) >= {"paper", "3v2", "6v2", "6v4", "coast", "6v3-noprior"}


def test_against_reports_the_paired_ratios_median_with_its_interval(monkeypatch):
    """bench --against's rows: the rounds' old/new ratios paired by round, their
    median and the order statistics of the sign test's interval (stand-in builds)."""
    import itertools
    from pathlib import Path

    from uavsearch import bench_against as against

    old = [3.0, 2.0, 2.4, 9.0, 2.2, 2.1, 2.6]  # one slow round of the older build
    new = [1.0, 1.0, 1.0, 1.0, 1.0, 1.1, 1.0]
    times = {"old": iter(old), "new": iter(new)}
    monkeypatch.setattr(against, "resolve", lambda c: "f" * 40)
    monkeypatch.setattr(against, "base_python", lambda c, log=None: Path("/old/python"))
    monkeypatch.setattr(against, "options_as_of", lambda *a: None)

    class FakeSide:
        def __init__(self, python, options=None):
            self.side = "old" if str(python) == "/old/python" else "new"

        def run(self, args):
            return {"seconds": next(times[self.side]), "steps": 1, "cpu_seconds": 1.0}

        def __enter__(self):
            return self

        def __exit__(self, *exc):
            pass

    monkeypatch.setattr(against, "Side", FakeSide)
    r = against.bench_against("x", rounds=7, cases=(("World.step", ["world", "1"], "step"),), check_missions=False)
    row = r["rows"][0]
    ratios = sorted(o / n for o, n in zip(old, new))
    assert row["ratio_paired"] == ratios[3]
    # n = 7: no pair inside [min, max] reaches 95%, so the interval is [min, max] at 1 - 2 / 2^7.
    assert (row["ratio_paired_low"], row["ratio_paired_high"]) == (ratios[0], ratios[-1])
    assert row["ratio_paired_level"] == 1 - 2 / 2**7
    assert list(itertools.islice(times["old"], 1)) == []  # every round ran once per build
    # One round: a median but no interval (None, not NaN, in the JSON).
    times.update(old=iter([2.0]), new=iter([1.0]))
    r = against.bench_against("x", rounds=1, cases=(("World.step", ["world", "1"], "step"),), check_missions=False)
    row = r["rows"][0]
    assert row["ratio_paired"] == 2.0 and row["ratio_paired_low"] is None and row["ratio_paired_high"] is None
    json.dumps(r, allow_nan=False)


def test_a_side_serves_measurements_in_one_process_and_fails_in_one_line(tmp_path):
    """bench_base.Side: bench_side's serve mode answers each request with the
    JSON line its command line gives, from one process; a failing request is
    a RuntimeError naming it, with the side's last line of stderr."""
    from uavsearch.bench_base import Side

    with Side(Path(sys.executable)) as side:
        a = side.run(["world", "30"])
        b = side.run(["world", "40"])
        pid = side._proc.pid
        assert a["steps"] == 30 and b["steps"] == 40 and a["seconds"] > 0 and b["cpu_seconds"] > 0
        assert side._proc.poll() is None and side._proc.pid == pid  # the same process served both
        with pytest.raises(RuntimeError, match=r"nosuchcase.*KeyError"):
            side.run(["nosuchcase"])
    assert side._proc.poll() is not None  # closed on leaving the block


def test_a_side_that_does_not_answer_is_stopped_with_one_line(tmp_path):
    from uavsearch.bench_base import Side

    with Side(Path(sys.executable)) as side:
        with pytest.raises(RuntimeError, match=r"world 100000000: no answer in 0.5 s"):
            side.run(["world", "100000000"], timeout=0.5)
        side._proc.wait(timeout=10)
        assert side._proc.returncode is not None
