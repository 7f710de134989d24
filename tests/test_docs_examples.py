"""The user guide's runnable examples run (with few seeds and steps)."""

import importlib.util
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "docs" / "examples"


def _load(name):
    spec = importlib.util.spec_from_file_location(f"example_{name}", EXAMPLES / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_random_agent(capsys):
    info = _load("random_agent").main(seed=1, steps=12)
    assert info["step"] <= 12 and "targets found" in capsys.readouterr().out


def test_planner_vs_csmtpe(capsys):
    rows = _load("planner_vs_csmtpe").main(seeds=2, steps=26, workers=1)
    assert set(rows) == {25}
    assert "frontier" in capsys.readouterr().out


def test_bridge_vs_igafa(capsys):
    _load("bridge_vs_igafa").main(seeds=2, steps=3, workers=1)
    out = capsys.readouterr().out
    assert "candidates per planning step: [1240] (equal budgets)" in out and "best J" in out
