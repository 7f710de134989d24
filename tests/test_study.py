"""The user guide's whole study, run as written there (3 seeds, 15 steps):
the custom scenario, the sweep, the comparison and the pandas code."""

import re
import shlex
import tomllib
from pathlib import Path

import pytest

pytest.importorskip("pandas")
pytest.importorskip("pyarrow")

from uavsearch.cli import main  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
GUIDE = (ROOT / "docs" / "user-guide.md").read_text()
SECTION = GUIDE[GUIDE.index("### The whole study"):GUIDE.index("## Provenance")]


def block(lang: str) -> str:
    (code,) = re.findall(rf"```{lang}\n(.*?)```", SECTION, flags=re.S)[:1]
    return code


def test_the_guide_shows_the_scenario_file():
    assert tomllib.loads(block("toml")) == tomllib.loads((ROOT / "docs/study/corridor.toml").read_text())


@pytest.mark.filterwarnings("ignore::uavsearch.stats.SmallSampleWarning")
def test_the_study_runs_as_written(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(ROOT)
    out = tmp_path / "study"
    commands = [ln for ln in block("bash").splitlines() if ln.startswith("uavsearch ")]
    assert [c.split()[1] for c in commands] == ["sweep", "compare"]
    for line in commands:
        argv = shlex.split(line.replace("out/study", str(out)))[1:]
        if argv[0] == "sweep":
            assert "--seeds 0:40" in line and "--methods csmtpe,greedy,parallel" in line and "--grid" in line
            argv = [a if a != "0:40" else "0:3" for a in argv] + ["--steps", "15", "--workers", "1"]
        assert main(argv) == 0, capsys.readouterr().err
    printed = capsys.readouterr().out
    assert "### corridor, sensing.p_false=0.15" in printed and (out / "compare.png").stat().st_size > 20_000
    code = block("python").replace('"out/study"', repr(str(out)))
    scope: dict = {}
    exec(compile(code, "user-guide.md", "exec"), scope)
    df, c = scope["df"], scope["c"]
    assert df.shape[0] == 3 * 3 * 2 and {"sensing.p_false", "found_15", "found_step_2"} <= set(df.columns)
    assert list(c.columns) == [0.05, 0.15] and len(c) == 3
