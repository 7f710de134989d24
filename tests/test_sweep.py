"""Issue 11: `uavsearch sweep` (settings x methods x seeds on the store, a tidy
table), `uavsearch compare` (paired differences, Wilson shares, a plot) and
`uavsearch.load_results`."""

import json
import math

import numpy as np
import pytest

pd = pytest.importorskip("pandas")
pytest.importorskip("pyarrow")

import uavsearch as us  # noqa: E402
from uavsearch.cli import main  # noqa: E402
from uavsearch.montecarlo.sweep import Sweep, parse_grid, parse_seeds  # noqa: E402

# One worker runs this module (pytest-xdist --dist loadgroup): its module fixtures are computed once.
pytestmark = pytest.mark.xdist_group("sweep")

FAST = ["--set", "planner.horizon=4", "--set", "igafa.n_p=6"]
STEPS = 12


def sweep(tmp_path, capsys, *extra, name="sw"):
    out = tmp_path / name
    argv = ["sweep", "paper", "--methods", "csmtpe,greedy", "--seeds", "0:3", "--steps", str(STEPS), *FAST,
            "--grid", "igafa.n_it=1,2", "--out", str(out), "--workers", "1", *extra]
    rc = main(argv)
    cap = capsys.readouterr()
    assert rc == 0, cap.err
    return out, cap


@pytest.fixture(scope="module")
def swept(tmp_path_factory):
    """One small sweep, shared by the read-only tests below."""
    out = tmp_path_factory.mktemp("study") / "sw"
    argv = ["sweep", "paper", "--methods", "csmtpe,greedy", "--seeds", "0:3", "--steps", str(STEPS), *FAST,
            "--grid", "igafa.n_it=1,2", "--out", str(out), "--workers", "1"]
    assert main(argv) == 0
    return out


def test_seeds_and_grid_parse():
    assert parse_seeds("3:7") == range(3, 7)
    for bad in ("5", "7:3", "a:b", "-1:3", "0:10001"):
        with pytest.raises((ValueError, us.ScenarioError), match="--seeds"):
            parse_seeds(bad)
    g = parse_grid(["igafa.n_p=20,40", "planner.mode=shared,rollout", "uavs=[[[100, 100]], [[200, 200]]]"])
    assert g == {"igafa.n_p": [20, 40], "planner.mode": ["shared", "rollout"], "uavs": [[[100, 100]], [[200, 200]]]}
    with pytest.raises(ValueError):
        parse_grid(["igafa.n_p=20,20"])


def test_the_grid_is_a_product_and_every_setting_is_checked_first():
    s = Sweep(["paper", "3v1"], ["greedy", "random"], range(0, 2), sets={"igafa.n_p": 6},
              grid={"igafa.n_it": [1, 2, 3], "planner.horizon": [4, 5]})
    specs = s.specs()
    assert len(specs) == 2 * 3 * 2 * 2 * 2
    assert len({sp.key for sp in specs}) == len(specs)
    assert {tuple(sorted(sp.label["overrides"].items())) for sp in specs} == {
        (("igafa.n_it", a), ("igafa.n_p", 6), ("planner.horizon", b)) for a in (1, 2, 3) for b in (4, 5)}
    with pytest.raises(us.ScenarioError, match="igafa.n_p"):
        Sweep(["paper"], ["greedy"], range(2), grid={"igafa.n_p": [6, 1]})


def test_the_table_has_every_column_of_the_issue(swept):
    df = us.load_results(swept)
    assert len(df) == 2 * 2 * 3
    for col in ("scenario", "scenario_hash", "planner.horizon", "igafa.n_p", "igafa.n_it", "method", "seed",
                "found_step_0", "found_step_1", "time_to_find", "false_locks", "planning_ms_median",
                "planning_ms_total", "evaluations", "code_version", *(f"found_{k}" for k in range(STEPS + 1))):
        assert col in df.columns, col
    assert f"found_{STEPS + 1}" not in df.columns
    assert set(df["igafa.n_it"]) == {1, 2} and set(df["igafa.n_p"]) == {6}
    assert set(df["code_version"]) == {us.provenance.code_version()}
    assert df["scenario_hash"].nunique() == 2  # one per setting: the hash covers the full values
    meta = df.attrs["sweep"]
    assert meta["grid"] == {"igafa.n_it": [1, 2]} and meta["seeds"] == [0, 3]
    assert meta["scenarios"][0]["values"]["area"]["width"] == 4000.0
    # The found counts are the store's results, step by step.
    from uavsearch.montecarlo import Store

    with Store(swept / "runs.sqlite") as st:
        for _, row in df.iterrows():
            r = st.results([row["run_key"]])[row["run_key"]]
            assert [int(row[f"found_{k}"]) for k in range(STEPS + 1)] == r["found_per_step"]
            assert [None if pd.isna(row[f"found_step_{i}"]) else int(row[f"found_step_{i}"]) for i in range(2)] \
                == r["found_step"]
            assert row["evaluations"] == sum(r["evaluations"])
            assert row["time_to_find"] == pytest.approx(np.mean([STEPS if f is None else f for f in r["found_step"]]))


def test_csv_and_parquet_hold_the_same_rows(swept):
    a = us.load_results(swept / "results.parquet")
    b = us.load_results(swept / "results.csv")
    assert list(a.columns) == list(b.columns)
    pd.testing.assert_frame_equal(a.reset_index(drop=True), b.reset_index(drop=True), check_dtype=False)
    assert b.attrs["sweep"]["methods"] == ["csmtpe", "greedy"]


def test_a_rerun_resumes_on_the_store(tmp_path, capsys):
    out, cap = sweep(tmp_path, capsys)
    assert "12 computed, 0 from the store" in cap.out
    assert "eta" in cap.err  # the progress bar
    first = us.load_results(out).drop(columns=["wall_s"])
    out, cap = sweep(tmp_path, capsys)
    assert "0 computed, 12 from the store" in cap.out
    pd.testing.assert_frame_equal(first, us.load_results(out).drop(columns=["wall_s"]))
    # One more seed: only its runs are computed.
    argv = ["sweep", "paper", "--methods", "csmtpe,greedy", "--seeds", "0:4", "--steps", str(STEPS), *FAST,
            "--grid", "igafa.n_it=1,2", "--out", str(out), "--workers", "1"]
    assert main(argv) == 0
    assert "4 computed, 12 from the store" in capsys.readouterr().out


@pytest.mark.parametrize("argv, needle", [
    (["--methods", "csmtpe,nope"], "nope"),
    (["--methods", "greedy,greedy"], "twice"),
    (["--seeds", "4:2"], "--seeds"),
    (["--seeds", "0:20000"], "--seeds"),
    (["--steps", "-1"], "steps"),
    (["--grid", "igafa.n_p=1,4"], "igafa.n_p"),
    (["--grid", "igafa.bogus=1,2"], "igafa.bogus"),
    (["--grid", "noequals"], "--grid"),
    (["--set", "igafa.n_p=4", "--grid", "igafa.n_p=4,6"], "both"),
    (["--address", "127.0.0.1:1"], "--backend ray"),
    (["--workers", "0"], "workers"),
    (["--backend", "dask"], "--backend"),
])
def test_bad_sweeps_fail_in_one_line_before_any_run(tmp_path, capsys, argv, needle):
    base = {"--methods": "greedy", "--seeds": "0:2"}
    for i in range(0, len(argv), 2):
        base.pop(argv[i], None)
    args = ["sweep", "paper", "--out", str(tmp_path / "o"), *[x for kv in base.items() for x in kv], *argv]
    assert main(args) == 2
    err = [ln for ln in capsys.readouterr().err.splitlines() if ln.strip()]
    assert len(err) == 1 and err[0].startswith("error: ") and needle in err[0], err
    assert not (tmp_path / "o" / "runs.sqlite").exists()


def test_an_output_that_is_a_file_fails_first(tmp_path, capsys):
    f = tmp_path / "f"
    f.write_text("x")
    assert main(["sweep", "paper", "--methods", "greedy", "--seeds", "0:2", "--out", str(f)]) == 2
    assert "--out" in capsys.readouterr().err


def wilson_numpy(k, n, z=1.959963984540054):
    """The Wilson score interval, transcribed."""
    p = k / n
    mid = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return mid - half, mid + half


def test_compare_pairs_seeds_and_matches_direct_statistics(swept, tmp_path, capsys):
    from scipy import stats

    out = tmp_path / "cmp"
    assert main(["compare", str(swept), "--at", "4,8,12", "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "difference from csmtpe (paired)" in printed and "all found (Wilson)" in printed
    rows = pd.read_csv(out / "compare.csv")
    df = us.load_results(swept)
    for _, r in rows.iterrows():
        n_it = int(r["setting"].split("igafa.n_it=")[1])
        g = df[df["igafa.n_it"] == n_it].sort_values("seed")
        mine = g[g.method == r["method"]][f"found_{r['step']}"].to_numpy(float)
        base = g[g.method == "csmtpe"][f"found_{r['step']}"].to_numpy(float)
        assert r["found"] == pytest.approx(mine.mean())
        k = int((mine >= 2).sum())
        assert (r["all_found_low"], r["all_found_high"]) == pytest.approx(wilson_numpy(k, len(mine)), abs=1e-9)
        if r["method"] == "csmtpe":
            assert math.isnan(r["difference"])
            continue
        d = mine - base
        assert r["difference"] == pytest.approx(d.mean())
        if d.std() > 0:
            ci = stats.ttest_rel(mine, base).confidence_interval(0.95)
            assert r["difference_low"] == pytest.approx(max(ci.low, -2.0))
            assert r["difference_high"] == pytest.approx(min(ci.high, 2.0))
    png = out / "compare.png"
    assert png.exists() and png.stat().st_size > 20_000
    assert (out / "compare.md").read_text().count("### paper, igafa.n_it=") == 2


def test_compare_errors_are_one_line(swept, tmp_path, capsys):
    for argv, needle in ((["--baseline", "pe-ga"], "pe-ga"), (["--at", "x"], "--at"),
                         (["--at", "-3"], "--at")):
        assert main(["compare", str(swept), "--out", str(tmp_path), *argv]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and needle in err[0], err
    assert main(["compare", str(tmp_path / "nothing")]) == 2
    assert "not found" in capsys.readouterr().err
    (tmp_path / "empty").mkdir()
    assert main(["compare", str(tmp_path / "empty")]) == 2
    assert "no results.parquet" in capsys.readouterr().err


def test_compare_says_when_the_results_are_from_another_version(swept, tmp_path, capsys):
    import pyarrow as pa
    import pyarrow.parquet as pq

    t = pq.read_table(swept / "results.parquet")
    old = t.set_column(t.schema.get_field_index("code_version"), "code_version",
                       pa.array(["0.0.1+000000000000"] * len(t)))
    d = tmp_path / "old"
    d.mkdir()
    pq.write_table(old, d / "results.parquet")
    assert main(["compare", str(d), "--at", "12"]) == 0
    assert "0.0.1+000000000000" in capsys.readouterr().err

