"""Issue 19: what a Python planner reads is part of its runs' key, its method
label is one everywhere, and a second sweep into a folder adds to its results."""

import json
import re
import shlex
from pathlib import Path

import pytest

pytest.importorskip("pandas")
pytest.importorskip("pyarrow")

import uavsearch as us  # noqa: E402
from uavsearch import provenance  # noqa: E402
from uavsearch.cli import main  # noqa: E402

FAST = ["--steps", "3", "--workers", "1"]

ROOT = Path(__file__).resolve().parents[1]
GUIDE = (ROOT / "docs" / "user-guide.md").read_text()
_SECTION = GUIDE[GUIDE.index("**What a planner reads is part of its runs' key.**"):]
#: The user guide's planner that reads a "checkpoint" (the control every UAV repeats) and says so in fingerprint().
CHECKPOINT_PLANNER = re.search(r"```python\n(.*?)```", _SECTION, flags=re.S).group(1)
#: The guide's command that sweeps it.
CHECKPOINT_SWEEP = re.search(r"```bash\n(uavsearch sweep .*?)\n```", _SECTION, flags=re.S).group(1)

#: A planner whose constructor arguments are seen in what it does and in its name.
ARG_PLANNER = '''
class Mover:
    def __init__(self, control=8, tag="x"):
        self.control, self.tag = control, tag
        self.name = "mover"

    def plan(self, view):
        return [self.control if self.control in view.legal_controls(u) else 8 for u in view.searching]
'''


def _counts(text: str) -> str:
    return text[text.index(" runs ("):].split(")")[0] + ")"


@pytest.mark.parametrize("form", ["guide", "module"])
def test_a_rerun_with_another_checkpoint_is_computed_again(form, tmp_path, monkeypatch, capsys):
    """The silent-reuse case: the planner reads the same path, whose content changed: the guide's
    command (a file, with --planner-arg), and the module form without arguments (as the issue found it)."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "ckpt_planner.py").write_text(CHECKPOINT_PLANNER)
    (tmp_path / "model.json").write_text(json.dumps({"control": 8}))
    argv = shlex.split(CHECKPOINT_SWEEP)[1:] + FAST
    assert "--planner-arg" in argv and "0:10" in argv and "--out" in argv
    if form == "module":
        argv = ["sweep", "paper", "--methods", "ckpt_planner:FromCheckpoint", "--seeds", "0:10", "--out", "out/ckpt",
                *FAST]
    assert main(argv) == 0
    assert "10 computed, 0 from the store" in capsys.readouterr().out
    first = us.load_results(tmp_path / "out" / "ckpt")
    (tmp_path / "model.json").write_text(json.dumps({"control": 0}))
    assert main(argv) == 0
    cap = capsys.readouterr()
    assert "10 computed, 0 from the store" in cap.out, _counts(cap.out)
    assert "stale" in cap.err  # the runs of the first checkpoint are kept, and said to be so
    second = us.load_results(tmp_path / "out" / "ckpt")
    assert len(second) == 10 and set(second["run_key"]).isdisjoint(first["run_key"])
    assert second["planner_fingerprint"].nunique() == 1
    assert second["planner_fingerprint"].iloc[0] != first["planner_fingerprint"].iloc[0]
    assert main(argv) == 0  # the same checkpoint again: nothing to compute
    assert "0 computed, 10 from the store" in capsys.readouterr().out


def test_a_second_sweep_into_the_same_folder_adds_to_its_results(tmp_path, capsys):
    """The overwrite case: results.parquet is rebuilt from the whole store."""
    out = str(tmp_path / "sw")
    assert main(["sweep", "paper", "--methods", "greedy", "--seeds", "0:3", "--out", out, *FAST]) == 0
    assert main(["sweep", "paper", "--methods", "random", "--seeds", "0:3", "--out", out, *FAST]) == 0
    capsys.readouterr()
    for table in ("results.parquet", "results.csv"):
        df = us.load_results(tmp_path / "sw" / table)
        assert sorted(df["method"].unique()) == ["greedy", "random"] and len(df) == 6, table
    assert main(["compare", out, "--baseline", "greedy", "--at", "3"]) == 0, capsys.readouterr().err
    assert "difference from greedy" in capsys.readouterr().out


def test_the_path_form_of_method(tmp_path, monkeypatch, capsys):
    (tmp_path / "study").mkdir()
    (tmp_path / "study" / "mover.py").write_text(ARG_PLANNER)
    monkeypatch.chdir(tmp_path)
    assert main(["run", "paper", "--method", "study/mover.py:Mover", "--steps", "2", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["method"] == "mover"
    out = str(tmp_path / "sw")
    assert main(["sweep", "paper", "--methods", "greedy,study/mover.py:Mover", "--seeds", "0:2", "--out", out,
                 *FAST]) == 0
    df = us.load_results(out)
    assert sorted(df["method"].unique()) == ["greedy", "mover"]
    assert set(df[df.method == "mover"]["code_version"]) == {provenance.run_version("study/mover.py:Mover")}
    (tmp_path / "study" / "mover.py").write_text(ARG_PLANNER + "\n# an edit, and a size of its own\n")
    assert provenance.run_version("study/mover.py:Mover") not in set(df["code_version"])  # no cache to clear
    capsys.readouterr()
    assert main(["run", "paper", "--method", "study/nope.py:Mover", "--steps", "2"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "study/nope.py" in err[0]


def test_planner_args_reach_the_constructor_and_the_key(tmp_path, monkeypatch, capsys):
    (tmp_path / "mover_args.py").write_text(ARG_PLANNER)
    monkeypatch.chdir(tmp_path)
    capsys.readouterr()
    assert main(["run", "paper", "--method", "mover_args:Mover", "--planner-arg", "control=0", "--planner-arg",
                 "tag=east", "--steps", "2", "--json"]) == 0
    r = json.loads(capsys.readouterr().out)
    assert r["method"] == "mover(control=0,tag=east)"
    east = r["trajectories"]
    assert main(["run", "paper", "--method", "mover_args:Mover", "--steps", "2", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["trajectories"] != east  # the arguments reached the planner
    out = str(tmp_path / "sw")
    base = ["sweep", "paper", "--methods", "mover_args:Mover", "--seeds", "0:2", "--out", out, *FAST]
    assert main(base + ["--planner-arg", "control=0"]) == 0
    assert main(base + ["--planner-arg", "control=2"]) == 0
    assert "2 computed, 0 from the store" in capsys.readouterr().out  # other arguments: other runs
    df = us.load_results(out)
    assert sorted(df["method"].unique()) == ["mover(control=0)", "mover(control=2)"]
    assert df["run_key"].nunique() == 4
    assert sorted(set(df["planner_args"])) == ['{"control":0}', '{"control":2}']
    assert main(base + ["--planner-arg", "control=2"]) == 0
    assert "0 computed, 2 from the store" in capsys.readouterr().out
    assert main(base + ["--planner-arg", "nope"]) == 2
    assert "--planner-arg" in capsys.readouterr().err
    assert main(base + ["--planner-arg", "speed=3"]) == 1  # the constructor refuses it: the planner's error
    assert "speed" in capsys.readouterr().err


def test_planner_args_in_the_python_api(tmp_path, monkeypatch):
    from uavsearch.montecarlo import sweep as sw

    (tmp_path / "mover_api.py").write_text(ARG_PLANNER)
    monkeypatch.chdir(tmp_path)
    r = us.run_mission(us.Scenario.paper(), "mover_api:Mover", 0, steps=2, planner_args={"control": 0})
    assert r.method == "mover(control=0)"
    plan = sw.Sweep(scenarios=["paper"], methods=["greedy", ("mover_api:Mover", {"control": 0}),
                                                   ("mover_api:Mover", {"control": 2, "tag": "two words"})],
                    seeds=range(2), steps=2)
    df = sw.run(plan, tmp_path / "api", workers=1)
    assert sorted(df["method"].unique()) == ['greedy', 'mover(control=0)', 'mover(control=2,tag="two words")']
    with pytest.raises(ValueError, match="twice"):
        sw.Sweep(scenarios=["paper"], methods=[("mover_api:Mover", {"control": 0})] * 2, seeds=range(2))


def test_one_method_label_in_records_sweeps_comparisons_and_tables(tmp_path, monkeypatch, capsys):
    from uavsearch.replay import Record

    (tmp_path / "mover_label.py").write_text(ARG_PLANNER)
    monkeypatch.chdir(tmp_path)
    label = "mover(control=0)"
    args = ["--method", "mover_label:Mover", "--planner-arg", "control=0"]
    assert main(["run", "paper", *args, "--steps", "2", "--record", "m.npz"]) == 0
    assert Record.load(tmp_path / "m.npz").method == label
    assert label in capsys.readouterr().out  # the summary's title
    out = str(tmp_path / "sw")
    assert main(["sweep", "paper", "--methods", "greedy,mover_label:Mover", "--planner-arg", "control=0",
                 "--seeds", "0:2", "--out", out, *FAST]) == 0
    assert set(us.load_results(out)["method"]) == {"greedy", label}
    assert main(["compare", out, "--baseline", label, "--at", "3"]) == 0, capsys.readouterr().err
    rows = (tmp_path / "sw" / "compare.csv").read_text()
    assert label in rows and "mover_label:Mover" not in rows


def test_compare_refuses_to_pair_runs_of_different_code_versions(tmp_path, monkeypatch, capsys):
    (tmp_path / "mover_mixed.py").write_text(ARG_PLANNER)
    monkeypatch.chdir(tmp_path)
    out = str(tmp_path / "sw")
    argv = ["sweep", "paper", "--methods", "greedy,mover_mixed:Mover", "--seeds", "0:4", "--out", out, *FAST]
    assert main(argv) == 0
    (tmp_path / "mover_mixed.py").write_text(ARG_PLANNER + "\n# edited\n")
    provenance.run_version.cache_clear()
    assert main(argv[:5] + ["0:2"] + argv[6:]) == 0  # seeds 0, 1 again with the edited planner
    capsys.readouterr()
    assert main(["compare", out, "--baseline", "greedy", "--at", "3"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--mixed-versions" in err[0] and "mover" in err[0]
    assert main(["compare", out, "--baseline", "greedy", "--at", "3", "--mixed-versions"]) == 0
    assert "mixes code versions" in capsys.readouterr().err


def test_compare_refuses_methods_of_different_package_versions(tmp_path, capsys):
    from uavsearch.montecarlo import compare as cp

    out = str(tmp_path / "sw")
    assert main(["sweep", "paper", "--methods", "greedy,random", "--seeds", "0:3", "--out", out, *FAST]) == 0
    df = us.load_results(out)
    df.loc[df.method == "random", "code_version"] = "0.0.9+000000000000"  # as if run by another build
    with pytest.raises(ValueError, match=r"random: 0\.0\.9\+000000000000.*--mixed-versions"):
        cp.compare(df, "greedy", [3])
    c = cp.compare(df, "greedy", [3], mixed_versions=True)
    assert any("mixes code versions" in n and "0.0.9+000000000000" in n for n in c.notes)
    # One version of the package, a planner's own parts beside it: paired without a word.
    df.loc[df.method == "random", "code_version"] = provenance.code_version() + "+p12345678+fabcdef01"
    assert not any("mixes" in n for n in cp.compare(df, "greedy", [3]).notes)


def test_two_planners_with_one_label_are_refused(tmp_path, monkeypatch):
    from uavsearch.montecarlo import sweep as sw

    for mod in ("same_a", "same_b"):
        (tmp_path / f"{mod}.py").write_text(ARG_PLANNER)
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ValueError, match="same_a:Mover and same_b:Mover have one label, 'mover'"):
        sw.Sweep(scenarios=["paper"], methods=["same_a:Mover", "same_b:Mover"], seeds=range(1))
    with pytest.raises(ValueError, match="--planner-arg: no Python planner"):
        sw.Sweep(scenarios=["paper"], methods=["greedy"], seeds=range(1), planner_args={"control": 1})
    with pytest.raises(ValueError, match="takes no arguments"):
        us.run_mission(us.Scenario.paper(), "greedy", 0, steps=1, planner_args={"control": 1})


def test_planner_labels_never_collide():
    from uavsearch import planner_ref as ref

    sets = [{"a": "x,b=y"}, {"a": "x", "b": "y"}, {"a": 1}, {"a": "1"}, {"a": "true"}, {"a": True}, {"a": [1, 2]},
            {"a": "[1, 2]"}, {"a": "two words"}, {"a": None}, {"a": "null"}, {"a": ""}, {}, {"a": "a)"}]
    labels = [ref.label("p", s) for s in sets]
    assert len(set(labels)) == len(sets), labels
    # A label's arguments read back through --planner-arg give the arguments.
    for s in sets:
        inside = ref.label("p", s)[2:-1]
        items = [f"{k}={v}" for k, v in (x.split("=", 1) for x in _split_top(inside))] if inside else []
        assert ref.parse_args(items) == s, (s, items)
    with pytest.raises(ValueError, match="identifier"):
        ref.check_args({"not a name": 1})


def _split_top(text: str) -> list[str]:
    """Split a label's arguments at the commas outside JSON strings and brackets."""
    out, depth, quoted, cur = [], 0, False, ""
    for i, ch in enumerate(text):
        if ch == '"' and (i == 0 or text[i - 1] != "\\"):
            quoted = not quoted
        elif not quoted and ch in "[{":
            depth += 1
        elif not quoted and ch in "]}":
            depth -= 1
        if ch == "," and not quoted and depth == 0:
            out.append(cur)
            cur = ""
        else:
            cur += ch
    return out + [cur]


def test_a_fingerprint_that_differs_in_a_worker_is_refused(tmp_path, monkeypatch, capsys):
    (tmp_path / "drifting.py").write_text(ARG_PLANNER + '''

class Drifting(Mover):
    built = 0

    def __init__(self):
        super().__init__()
        Drifting.built += 1
        self.n = Drifting.built

    def fingerprint(self):
        return f"instance {self.n}"  # not a function of what it reads: each instance says another thing
''')
    monkeypatch.chdir(tmp_path)
    assert main(["sweep", "paper", "--methods", "drifting.py:Drifting", "--seeds", "0:1", "--out", "sw", *FAST]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert "fingerprint() in a worker" in err[-1] and "must depend only on what the planner reads" in err[-1]


def test_a_folder_from_before_sweeps_were_recorded_keeps_its_runs(tmp_path, monkeypatch, capsys):
    """A store made before this: no record of its sweeps, planner runs labelled module:Class."""
    import sqlite3

    (tmp_path / "mover_legacy.py").write_text(ARG_PLANNER)
    monkeypatch.chdir(tmp_path)
    argv = ["sweep", "paper", "--methods", "greedy,mover_legacy:Mover", "--seeds", "0:2", "--out", "sw", *FAST]
    assert main(argv) == 0
    with sqlite3.connect(tmp_path / "sw" / "runs.sqlite") as c:
        for key, spec in c.execute("SELECT key, spec FROM runs").fetchall():
            old = {k: v for k, v in json.loads(spec).items() if k != "method_label"}
            c.execute("UPDATE runs SET spec = ? WHERE key = ?", (json.dumps(old), key))
        c.execute("DROP TABLE sweep_runs")
        c.execute("DROP TABLE sweeps")
    assert main(["sweep", "paper", "--methods", "random", "--seeds", "0:2", "--out", "sw", *FAST]) == 0
    df = us.load_results(tmp_path / "sw")  # the earlier sweep's runs are adopted: its labels as they were
    assert sorted(df["method"].unique()) == ["greedy", "mover_legacy:Mover", "random"] and len(df) == 6
    capsys.readouterr()
    assert main(argv) == 0  # the same planner swept today: its stored runs, under today's label
    assert "0 computed, 4 from the store" in capsys.readouterr().out
    assert sorted(us.load_results(tmp_path / "sw")["method"].unique()) == ["greedy", "mover", "random"]
