"""The benchmark suite and ``uavsearch benchmark`` (issue 20): every suite file
loads and says what it tests, the suite spans what the issue lists, the
leaderboard's paired differences equal a direct computation from the stored
runs, a second run computes nothing, and the command's errors are one line."""

import json
import math
import shutil
import sqlite3
from pathlib import Path

import numpy as np
import pytest
from scipy import stats as st

pytest.importorskip("pandas")
pytest.importorskip("pyarrow")

from uavsearch import Scenario  # noqa: E402
from uavsearch.cli import main  # noqa: E402
from uavsearch.experiments import benchmark as bm  # noqa: E402
from uavsearch.stats import paired_difference, restricted_mean_time, stratified_difference  # noqa: E402

pytestmark = pytest.mark.filterwarnings("ignore::uavsearch.stats.SmallSampleWarning")

# --- the suite ---------------------------------------------------------------------------------


def test_every_suite_file_loads_and_says_what_it_tests():
    entries = bm.load_suite()
    assert len(entries) >= 10
    for e in entries:
        first = e.path.read_text().splitlines()[0]
        assert first.startswith("# Tests ") and e.tests == first[2:], e.path.name
        assert e.scenario.name == e.path.stem  # the leaderboard's names are the files'
        assert e.scenario.steps >= 100, e.path.name  # found by step 100 is read at step 100
        assert Scenario.from_toml(e.path) == e.scenario


def test_the_suite_spans_what_the_issue_lists():
    ss = [e.scenario for e in bm.load_suite()]
    sides = [max(s.area.width, s.area.height) for s in ss]
    assert min(sides) <= 1000 and max(sides) >= 10000
    assert min(s.n_uavs for s in ss) == 2 and max(s.n_uavs for s in ss) == 12
    assert {s.n_targets for s in ss} >= {1, 2, 3, 6}
    assert min(s.motion.l_tmax for s in ss) < 40 < max(s.motion.l_tmax for s in ss)  # slow and fast targets
    assert min(s.motion.a_a for s in ss) < 1.0 < max(s.motion.a_a for s in ss)  # weak and strong evasion
    kinds = [{t.kind for t in s.targets} for s in ss]
    assert {"uniform"} in kinds and {"normal"} in kinds and {"normal", "uniform"} in kinds
    irregular = [s for s in ss if s.area.boundary and s.no_fly]
    assert len(irregular) >= 2
    large = [s for s in ss if min(s.area.width, s.area.height) >= 10000 and s.n_uavs == 12]
    assert len(large) == 1
    # A far prior: every UAV starts more than 5 km (50 cells, 2.5 horizons) from every prior mean.
    def far(s):
        means = [t.mean for t in s.targets if t.kind == "normal"]
        return means and min(math.dist(s.uav_position(i), m) for i in range(s.n_uavs) for m in means) > 5000
    assert any(far(s) for s in ss)


def test_a_suite_file_without_its_comment_is_refused(tmp_path):
    (tmp_path / "a.toml").write_text('name = "a"\n')
    with pytest.raises(ValueError, match="comment line saying what it tests"):
        bm.load_suite(tmp_path)
    (tmp_path / "a.toml").write_text('# Tests a.\nname = "x"\n')
    (tmp_path / "b.toml").write_text('# Tests b.\nname = "x"\n')
    with pytest.raises(ValueError, match="both name their scenario 'x'"):
        bm.load_suite(tmp_path)


# --- the statistics ------------------------------------------------------------------------------


def test_stratified_difference_against_a_direct_computation():
    rng = np.random.default_rng(3)
    strata = [(rng.normal(1, 1, n), rng.normal(0, 2, n)) for n in (5, 9, 14)]
    got = stratified_difference(strata)
    d = [a - b for a, b in strata]
    m = np.mean([x.mean() for x in d])
    v = [x.var(ddof=1) / x.size for x in d]
    se = math.sqrt(sum(v)) / 3
    df = sum(v) ** 2 / sum(vi**2 / (x.size - 1) for vi, x in zip(v, d))
    half = st.t.ppf(0.975, df) * se
    assert got.estimate == pytest.approx(m) and got.low == pytest.approx(m - half) and got.high == pytest.approx(m + half)
    assert got.n == 28
    # One stratum: the paired t interval itself.
    one = stratified_difference(strata[:1])
    ref = paired_difference(*strata[0], warn=False)
    assert (one.estimate, one.low, one.high) == pytest.approx((ref.estimate, ref.low, ref.high))
    assert stratified_difference([([1, 1], [0, 0])], 0, 1).width == 0


# --- a tiny suite, run ------------------------------------------------------------------------

TINY = {
    "t1": '# Tests a tiny square.\nname = "t1"\nuavs = [[150.0, 150.0], [850.0, 850.0]]\nsteps = 12\n'
          '[area]\nwidth = 1000.0\nheight = 1000.0\n[[targets]]\nkind = "normal"\nmean = [500.0, 500.0]\n'
          'cov = [[40000.0, 0.0], [0.0, 40000.0]]\n[igafa]\nn_p = 8\nn_it = 4\n[planner]\nhorizon = 5\n',
    "t2": '# Tests a tiny coast.\nname = "t2"\nuavs = [[150.0, 150.0]]\nsteps = 10\n'
          '[area]\nwidth = 1200.0\nheight = 1000.0\nboundary = [[0.0, 0.0], [1200.0, 0.0], [800.0, 1000.0], [0.0, 1000.0]]\n'
          '[[no_fly]]\npolygon = [[400.0, 400.0], [600.0, 400.0], [600.0, 600.0], [400.0, 600.0]]\n'
          '[[targets]]\nkind = "uniform"\n[[targets]]\nkind = "uniform"\n[igafa]\nn_p = 8\nn_it = 4\n[planner]\nhorizon = 5\n',
}


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    root = tmp_path_factory.mktemp("bench")
    suite = root / "suite"
    suite.mkdir()
    for name, text in TINY.items():
        (suite / f"{name}.toml").write_text(text)
    plan = bm.Benchmark(["csmtpe", "greedy", "random"], range(0, 4), "greedy", suite=suite, at=(5, 8, 50))
    counts: dict = {}
    board = bm.run(plan, root / "out", workers=1, tally=counts)
    return suite, root / "out", plan, board, counts


def _stored(out: Path) -> dict:
    """Every stored run: (scenario, method, seed) -> its result, read from the store itself."""
    con = sqlite3.connect(out / "runs.sqlite")
    try:
        rows = con.execute("SELECT spec, result FROM runs").fetchall()
    finally:
        con.close()
    got = {}
    for spec, result in rows:
        s, r = json.loads(spec), json.loads(result)
        got[(s["scenario"]["name"], s["method"], int(s["seed"]))] = (s, r)
    return got


def test_the_leaderboard_pairs_seeds_as_a_direct_computation_does(tiny):
    suite, out, plan, board, counts = tiny
    assert counts["computed"] == 2 * 3 * 4 and counts["stored"] == 0
    runs = _stored(out)
    assert len(runs) == 24
    for scn, limit in (("t1", 12), ("t2", 10)):
        for m in ("csmtpe", "random"):
            for k in (5, 8, 50):
                kk = min(k, limit)
                a = [sum(f is not None and f <= kk for f in runs[(scn, m, s)][1]["found_step"]) for s in range(4)]
                b = [sum(f is not None and f <= kk for f in runs[(scn, "greedy", s)][1]["found_step"]) for s in range(4)]
                d = np.subtract(a, b, dtype=float)
                cell = board.cells[(scn, m, f"found@{k}")].diff
                assert cell.estimate == pytest.approx(d.mean())
                if d.std() > 0:
                    half = st.t.ppf(0.975, 3) * d.std(ddof=1) / 2
                    nt = len(runs[(scn, m, 0)][1]["found_step"])
                    assert cell.low == pytest.approx(max(d.mean() - half, -nt))
                    assert cell.high == pytest.approx(min(d.mean() + half, nt))
            t = [restricted_mean_time(runs[(scn, m, s)][1]["found_step"], limit)
                 - restricted_mean_time(runs[(scn, "greedy", s)][1]["found_step"], limit) for s in range(4)]
            assert board.cells[(scn, m, "time_to_find")].diff.estimate == pytest.approx(np.mean(t))
            p = [np.mean(runs[(scn, m, s)][1]["planning_ms"]) - np.mean(runs[(scn, "greedy", s)][1]["planning_ms"])
                 for s in range(4)]
            assert board.cells[(scn, m, "planning_ms")].diff.estimate == pytest.approx(np.mean(p))
        assert board.cells[(scn, "greedy", "found@5")].diff is None
    assert board.steps_at["t2"] == [5, 8, 10] and any("step limit is 10" in n for n in board.notes)
    # The summary over scenarios: found as a share of each scenario's targets, stratified; planning as a ratio.
    for m in ("csmtpe", "random"):
        shares = []
        for scn, limit in (("t1", 12), ("t2", 10)):
            nt = len(runs[(scn, m, 0)][1]["found_step"])
            f = [[sum(x is not None and x <= 8 for x in runs[(scn, mm, s)][1]["found_step"]) / nt for s in range(4)]
                 for mm in (m, "greedy")]
            shares.append((f[0], f[1]))
        ref = stratified_difference(shares, 0, 1)
        got = board.overall[(m, "found@8")]
        assert (got.estimate, got.low, got.high) == pytest.approx((ref.estimate, ref.low, ref.high), nan_ok=True)
        r = [np.mean([np.mean(runs[(scn, m, s)][1]["planning_ms"]) for s in range(4)])
             / np.mean([np.mean(runs[(scn, "greedy", s)][1]["planning_ms"]) for s in range(4)]) for scn in ("t1", "t2")]
        assert board.ratio[(m, "planning_ms")] == pytest.approx(math.sqrt(r[0] * r[1]))
    # The summary's tally agrees with the cells.
    for m in ("csmtpe", "random"):
        for metric in board.metrics:
            v = [board.verdict(s, m, metric) for s in ("t1", "t2")]
            assert board.tally[(m, metric.key)] == (v.count(1), v.count(0), v.count(-1))


def test_the_files_are_written(tiny):
    suite, out, plan, board, counts = tiny
    md = (out / bm.BOARD_MD).read_text()
    assert "## Summary against greedy" in md and "| t2 | 4 |" in md and "Tests a tiny coast." in md
    assert (out / bm.BOARD_PNG).stat().st_size > 20_000
    import pandas as pd

    rows = pd.read_csv(out / bm.BOARD_CSV)
    assert len(rows) == 2 * 3 * 6 and set(rows["metric"]) == {"found@5", "found@8", "found@50", "time_to_find",
                                                               "all_found", "planning_ms"}
    meta = json.loads((out / bm.DEFINITION).read_text())
    assert meta["baseline"] == "greedy" and [e["name"] for e in meta["suite"]] == ["t1", "t2"]
    from uavsearch import load_results

    assert len(load_results(out)) == 24


def test_a_second_run_computes_nothing_and_a_new_method_only_its_runs(tiny, tmp_path):
    suite, out, plan, board, _ = tiny
    copy = tmp_path / "out"
    shutil.copytree(out, copy)
    counts: dict = {}
    again = bm.run(plan, copy, workers=1, tally=counts)
    assert counts == {"stored": 24, "computed": 0, "others": 0}
    assert bm.markdown(again) == bm.markdown(board)
    more = bm.Benchmark(["csmtpe", "greedy", "random", "parallel"], range(0, 4), "greedy", suite=suite, at=(5, 8, 50),
                        seeds_for={"t2": range(0, 2)})
    counts = {}
    board3 = bm.run(more, copy, workers=1, tally=counts)
    assert counts["computed"] == 4 + 2 and counts["stored"] == 12 + 6
    assert board3.runs == {"t1": 4, "t2": 2}


def test_leaderboard_drops_unpaired_seeds_and_says_so():
    def row(m, seed, found):
        return {"scenario": "x", "method": m, "seed": seed, "step_limit": 4, "n_targets": 2,
                **{f"found_{k}": min(found, k) for k in range(5)}, "time_to_find": 4.0 - found,
                "all_found": found == 2, "planning_ms_mean": 1.0 + seed}
    rows = [row("a", s, s % 3) for s in range(5)] + [row("b", s, 2) for s in range(1, 5)]
    board = bm.leaderboard(rows, "b", at=(2, 4))
    assert board.runs["x"] == 4 and any("1 run(s) on seeds" in n for n in board.notes)
    a = np.array([min(s % 3, 4) for s in range(1, 5)], dtype=float)
    assert board.cells[("x", "a", "found@4")].diff.estimate == pytest.approx((a - 2).mean())
    assert board.cells[("x", "a", "planning_ms")].diff.estimate == 0.0
    assert board.cells[("x", "a", "all_found")].diff.estimate == pytest.approx(-0.75)
    with pytest.raises(ValueError, match="--baseline 'c'"):
        bm.leaderboard(rows, "c")


# --- the command ------------------------------------------------------------------------------


def test_the_command_runs_and_resumes(tiny, tmp_path, capsys):
    suite = tiny[0]
    argv = ["benchmark", "--suite", str(suite), "--methods", "greedy,random,uavsearch.examples.planners:Frontier",
            "--seeds", "0:2", "--baseline", "greedy", "--steps", "6", "--at", "3,6", "--out", str(tmp_path / "b"),
            "--workers", "1"]
    assert main(argv) == 0, capsys.readouterr().err
    printed = capsys.readouterr().out
    assert "## Summary against greedy" in printed and "12 runs (12 computed, 0 from the store)" in printed
    assert main(argv) == 0
    assert "12 runs (0 computed, 12 from the store)" in capsys.readouterr().out


def test_the_command_checks_before_any_run(tiny, tmp_path, capsys):
    suite = tiny[0]
    blocker = tmp_path / "file"
    blocker.write_text("x")
    cases = [
        (["--out", str(blocker)], "is a file, not a folder"),
        (["--baseline", "parallel"], "--baseline 'parallel': not one of --methods"),
        (["--methods", "greedy,nope"], "--methods: 'nope' is not known"),
        (["--seeds-for", "zz=0:2"], "--seeds-for zz: no such scenario"),
        (["--seeds", "3:1"], "B must exceed A"),
        (["--suite", str(tmp_path / "none")], "not a folder of scenario .toml files"),
        (["--set", "igafa.n_q=3"], "igafa.n_q"),
    ]
    for extra, message in cases:
        argv = ["benchmark", "--suite", str(suite), "--methods", "greedy,random", "--baseline", "greedy",
                "--out", str(tmp_path / "o"), "--seeds", "0:2", *extra]
        assert main(argv) == 2
        err = capsys.readouterr().err.strip()
        assert err.count("\n") == 0 and message in err, (extra, err)
    assert not (tmp_path / "o" / "runs.sqlite").exists()


def test_help_says_how_to_add_ones_own_planner(capsys):
    assert main(["benchmark", "--help"]) == 0
    text = capsys.readouterr().out
    assert "package.module:Class" in text and "plan(view)" in text and "--suite" in text


def test_an_ablation_pairs_a_sweeps_settings_with_the_benchmarks_runs(tiny, tmp_path):
    from uavsearch.experiments.diagnose import ablation
    from uavsearch.montecarlo import sweep as sw

    suite, out, plan, board, _ = tiny
    plan2 = sw.Sweep([str(suite / "t1.toml")], ["csmtpe"], range(0, 4), grid={"planner.warm_start": ["auto", "both"]})
    sw.run(plan2, tmp_path / "abl", workers=1)
    ab = ablation([str(tmp_path / "abl")], benchmark=str(out), others=("greedy",), at=(5, 8, 50))
    assert ab.methods == ["csmtpe[warm_start=auto]", "csmtpe[warm_start=both]", "greedy"]
    assert ab.scenarios == ["t1"] and ab.baseline == "csmtpe[warm_start=auto]"
    # warm_start = auto (the default) is the benchmark's CSMTPE, mission for mission: the same values against greedy.
    for k in ("found@5", "found@8", "time_to_find"):
        a, b = ab.cells[("t1", "greedy", k)].diff, board.cells[("t1", "csmtpe", k)].diff
        assert a.estimate == pytest.approx(-b.estimate)
        assert ab.cells[("t1", "csmtpe[warm_start=auto]", k)].value == board.cells[("t1", "csmtpe", k)].value


def test_the_tally_counts_only_the_scenarios_a_method_ran_on():
    def row(scn, m, seed, found):
        return {"scenario": scn, "method": m, "seed": seed, "step_limit": 4, "n_targets": 1,
                **{f"found_{k}": int(found and k >= 2) for k in range(5)}, "time_to_find": 2.0 if found else 4.0,
                "all_found": bool(found), "planning_ms_mean": 1.0}
    rows = [row(scn, "b", s, 0) for scn in ("x", "y") for s in range(6)] + [row("x", "a", s, 1) for s in range(6)]
    rows[0]["found_4"] = rows[0]["found_3"] = rows[0]["found_2"] = 1  # b not constant: a real interval
    board = bm.leaderboard(rows, "b", at=(4,))
    assert board.tally[("a", "found@4")] == (1, 0, 0)
    assert ("y", "a", "found@4") not in board.cells


def test_scenarios_and_planner_args_select_and_reach_the_planner(tiny, tmp_path, capsys):
    """--scenarios runs only the named suite scenarios; --planner-arg reaches every Python planner's constructor,
    is part of the runs' key (another value computes again) and of the method's label."""
    suite = tiny[0]
    base = ["benchmark", "--suite", str(suite), "--methods", "greedy,uavsearch.examples.planners:Frontier",
            "--seeds", "0:2", "--baseline", "greedy", "--steps", "5", "--at", "3,5", "--out", str(tmp_path / "b"),
            "--workers", "1", "--scenarios", "t2"]
    assert main(base + ["--planner-arg", "reach=2"]) == 0, capsys.readouterr().err
    assert "4 runs (4 computed, 0 from the store)" in capsys.readouterr().out
    got = _stored(tmp_path / "b")
    assert {k[0] for k in got} == {"t2"}
    frontier = [s for (_, m, _), (s, _) in got.items() if m != "greedy"]
    assert frontier and all(s["planner_args"] == {"reach": 2} for s in frontier)
    assert main(base + ["--planner-arg", "reach=3"]) == 0
    assert "4 runs (2 computed, 2 from the store)" in capsys.readouterr().out
    assert main(base[:-1] + ["t1,zz"]) == 2
    assert "--scenarios 'zz': no such scenario" in capsys.readouterr().err
