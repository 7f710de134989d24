"""What every experiment shares: its configuration, its intervals (from
uavsearch.stats), and the CSV, markdown and PNG files it writes."""

from __future__ import annotations

import csv
import io
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..montecarlo import RunSpec, make_spec, run_sweep
from ..scenario import Scenario, load_scenario
from ..stats import SMALL_N, Interval, mean_interval


@dataclass
class Config:
    """How to run an experiment."""

    out: Path
    runs: int = 40
    #: Override the step limit (tests use a few steps).
    steps: int | None = None
    backend: str = "local"
    workers: int | None = None
    address: str | None = None
    #: Scenario overrides applied to every run (e.g. a smaller N_P in tests).
    options: dict[str, Any] = field(default_factory=dict)
    progress: Callable[[str, int, int], None] | None = None
    #: Where the run store lives (default: `out`); reports go to `out`.
    store_dir: Path | None = None
    #: Move a damaged store aside and start a new one (salvaging readable runs).
    rebuild: bool = False
    #: One-line notes about the store (damaged rows recomputed, read-only).
    warn: Callable[[str], None] | None = None

    @property
    def store(self) -> Path:
        return (self.store_dir or self.out) / "runs.sqlite"

    @property
    def seeds(self) -> range:
        return range(self.runs)

    def scenario(self, name: str) -> Scenario:
        s = load_scenario(name)
        return s.replace(**self.options) if self.options else s

    def spec(self, preset: str, method: str, seed: int, *, options: dict | None = None, **kw) -> RunSpec:
        return make_spec(self.scenario(preset), method, seed, steps=kw.pop("steps", self.steps), options=options, **kw)

    def sweep(self, name: str, specs: list[RunSpec]) -> dict[str, dict]:
        cb = (lambda d, t: self.progress(name, d, t)) if self.progress else None
        rebuild, self.rebuild = self.rebuild, False  # once per invocation
        return run_sweep(specs, self.store, backend=self.backend, workers=self.workers, address=self.address,
                         ray_temp_dir=self.out / "ray", progress=cb, rebuild=rebuild, warn=self.warn)


@dataclass
class Outputs:
    """The files an experiment wrote, and its markdown table."""

    name: str
    files: list[Path] = field(default_factory=list)
    markdown: str = ""
    #: (what, our interval, paper) where the paper's value lies outside our interval.
    differences: list[tuple[str, Interval, float]] = field(default_factory=list)


def interval(values: Iterable[float], lo: float | None = None, hi: float | None = None) -> Interval:
    """The mean and its 95% interval, as every table and figure shows it (uavsearch.stats)."""
    return mean_interval(values, lo, hi, warn=False)


def found_at(result: dict, step: int) -> int:
    f = result["found_per_step"]
    return f[min(step, len(f) - 1)]


def write_csv(path: Path, rows: list[dict[str, Any]]) -> Path:
    from ..files import write_text

    f = io.StringIO(newline="")
    if rows:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    return write_text(path, f.getvalue())


def markdown_table(header: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines) + "\n"


def write_markdown(path: Path, title: str, body: str, note: str = "") -> Path:
    from ..files import write_text

    text = f"## {title}\n\n{body}"
    if note:
        text += f"\n{note}\n"
    return write_text(path, text)


def compare(out: Outputs, what: str, values: list[float], paper: float | None, lo: float | None = 0.0,
            hi: float | None = None) -> str:
    """The cell 'ours ± CI (paper)', noting a difference larger than the CI
    (never for a zero-width interval: uavsearch.stats)."""
    iv = interval(values, lo, hi)
    cell = iv.fmt()
    if paper is None:
        return cell
    if iv.differs_from(paper):
        out.differences.append((what, iv, paper))
        cell += " *"
    return f"{cell} ({paper:.2f})"


def small_n_note(cfg: Config) -> str:
    """A warning for the markdown when there are few runs."""
    return (f"**Only {cfg.runs} runs per setting: intervals from fewer than {SMALL_N} are rough.**\n\n"
            if cfg.runs < SMALL_N else "")


STEPS = (25, 50, 100)
