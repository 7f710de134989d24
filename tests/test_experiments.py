"""Each experiment of Section 6 at a tiny size produces its files."""

import contextlib
import io

import pytest

from uavsearch.cli import main
from uavsearch.experiments import EXPERIMENTS, GROUPS, SECTION6

# One worker runs this module, so that the groups below run once.
pytestmark = pytest.mark.xdist_group("experiments")

TINY = ["--runs", "2", "--steps", "3", "--workers", "1", "--set", "planner.horizon=4", "--set", "igafa.n_p=6",
        "--set", "igafa.n_it=2"]
# Every experiment writes a picture, Section 6 and ablations alike.
PICTURES = set(EXPERIMENTS)


@pytest.fixture(scope="module")
def groups(tmp_path_factory):
    """`reproduce all`, `ablations` and `comms` at the tiny size, once each (every experiment
    is in one of them): group -> (exit code, its --out folder, what it printed). A group runs
    its experiments through the same loop as a single name (cli/reproduce.py)."""
    out = {}
    for group in ("all", "ablations", "comms"):
        folder, printed = tmp_path_factory.mktemp(group), io.StringIO()
        with contextlib.redirect_stdout(printed):
            code = main(["reproduce", group, "--out", str(folder)] + TINY)
        out[group] = (code, folder, printed.getvalue())
    return out


def test_the_groups_hold_every_experiment_once():
    names = [n for g in ("all", "ablations", "comms") for n in GROUPS[g]]
    assert sorted(names) == sorted(EXPERIMENTS)


@pytest.mark.parametrize("name", list(EXPERIMENTS))
def test_each_experiment_writes_its_files(name, groups):
    code, root, printed = groups[next(g for g in ("all", "ablations", "comms") if name in GROUPS[g])]
    assert code == 0
    folder = root / name
    md = folder / f"{name}.md"
    assert md.exists() and "|" in md.read_text()
    if name not in ("fig8", "fig11"):
        csv = folder / f"{name}.csv"
        assert csv.exists() and len(csv.read_text().splitlines()) >= 2
    if name in PICTURES:
        assert (folder / f"{name}.png").stat().st_size > 10_000
    if name == "table7":
        assert (folder / "fig16.png").exists()
    assert name in printed


@pytest.mark.slow
def test_all_writes_the_summary(groups):
    code, tmp_path, _ = groups["all"]
    assert code == 0
    text = (tmp_path / "reproduction.md").read_text()
    assert "uavsearch reproduce all --runs 2" in text
    for name in SECTION6:
        assert (tmp_path / name).is_dir()
    assert not any((tmp_path / name).exists() for name in GROUPS["ablations"])


@pytest.mark.slow
def test_ablations_write_their_summary(groups):
    code, tmp_path, _ = groups["ablations"]
    assert code == 0
    text = (tmp_path / "ablations.md").read_text()
    for name in GROUPS["ablations"]:
        assert (tmp_path / name / f"{name}.csv").exists()
        assert "(paired)" in text


def test_unknown_experiment(capsys):
    assert main(["reproduce", "fig99"]) == 2
    assert "unknown experiment" in capsys.readouterr().err


def test_the_docs_are_assembled_from_the_outputs(tmp_path):
    from uavsearch.experiments.assemble import assemble

    out = tmp_path / "out"
    assert main(["reproduce", "table4", "--out", str(out)] + TINY) == 0
    template = tmp_path / "r.in.md"
    template.write_text("# title\n\nprose\n\n{{table4}}\n\nmore prose\n")
    text = assemble(out, template, tmp_path / "docs" / "r.md")
    table = (out / "table4" / "table4.md").read_text()
    assert "prose" in text and "more prose" in text and "{{" not in text
    assert table.splitlines()[2] in text  # the command's own table, verbatim
    assert "![table4](r/table4.png)" in text and (tmp_path / "docs" / "r" / "table4.png").exists()


def test_comms_writes_its_summary_and_pictures(groups):
    code, tmp_path, _ = groups["comms"]
    assert code == 0
    text = (tmp_path / "comms.md").read_text()
    assert "uavsearch reproduce comms --runs 2" in text and "(paired)" in text
    for name in GROUPS["comms"]:
        assert (tmp_path / name / f"{name}.png").stat().st_size > 10_000
    assert (tmp_path / "comms-links" / "comms-links-range.png").stat().st_size > 10_000
    rows = (tmp_path / "comms-links" / "comms-links.csv").read_text().splitlines()
    assert len(rows) == 1 + 2 * 9 * 2  # 3:2 and 6:4, nine settings, two seeds
    # The range curve on 6:4 (ideal links and five ranges) and the loss axis (250 m, 1 km and full links, with
    # and without loss), each with its table of paired differences and its slope.
    for name, settings in (("comms-range", 6), ("comms-range-loss", 6)):
        assert len((tmp_path / name / f"{name}.csv").read_text().splitlines()) == 1 + settings * 2
        curve = (tmp_path / name / f"{name}-curve.md").read_text()
        assert "minus ideal links (paired)" in curve and "slope of found at step 3" in curve
        assert (tmp_path / name / f"{name}-curve.png").stat().st_size > 10_000
    assert "decentralised, range 100 m" in (tmp_path / "comms-range" / "comms-range-curve.md").read_text()
