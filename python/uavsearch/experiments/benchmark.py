"""The benchmark suite and its leaderboard (issue 20): every method on every
scenario of a suite folder (``scenarios/suite/`` by default) over fixed seeds,
on the run store, then one table a paper can cite: targets found by steps 25,
50 and 100, the censored mean time to find, the share of missions that found
every target, and the planning time per step, each as a paired difference
(same seeds) from a named baseline with its 95% interval (uavsearch.stats).

A suite is a folder of scenario TOML files; each starts with one comment line
saying what it tests (``# Tests ...``), which the leaderboard quotes."""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..montecarlo import sweep as sw
from ..montecarlo.spec import RunSpec
from ..scenario import PRESET_DIR, Scenario
from ..stats import SMALL_N, Interval, mean_interval, paired_difference, stratified_difference, wilson
from .common import markdown_table

#: The suite that ships with the package.
SUITE_DIR = PRESET_DIR / "suite"
#: The files a benchmark writes in its folder (beside the sweep's store and tidy table).
DEFINITION, BOARD_MD, BOARD_CSV, BOARD_PNG = "benchmark.json", "leaderboard.md", "leaderboard.csv", "leaderboard.png"
DEFAULT_METHODS = ("csmtpe", "greedy", "parallel", "random")
DEFAULT_AT = (25, 50, 100)


# --- the suite ------------------------------------------------------------------------------

@dataclass(frozen=True)
class SuiteEntry:
    """One scenario of a suite: its file, the scenario, and what it tests."""

    path: Path
    scenario: Scenario
    tests: str


def purpose(path: Path) -> str:
    """The first comment line of a suite file, without its ``#``: what the scenario tests."""
    from ..files import LIMITS, read_text

    for line in read_text(path, LIMITS["toml"], "scenario TOML file").splitlines():
        s = line.strip()
        if not s:
            continue
        if s.startswith("#") and s.lstrip("#").strip():
            return s.lstrip("#").strip()
        break
    raise ValueError(f"{path}: a suite file starts with one comment line saying what it tests (# Tests ...)")


def load_suite(folder: str | Path | None = None) -> list[SuiteEntry]:
    """Every ``*.toml`` of ``folder`` (the packaged suite by default), in name
    order, each loaded and checked (values, memory); names must differ."""
    from .. import _core

    root = Path(folder) if folder is not None else SUITE_DIR
    if not root.is_dir():
        raise FileNotFoundError(f"--suite {root}: not a folder of scenario .toml files")
    files = sorted(root.glob("*.toml"))
    if not files:
        raise FileNotFoundError(f"--suite {root}: no .toml file in it")
    out, names = [], {}
    for f in files:
        s = Scenario.from_toml(f)
        if s.name in names:
            raise ValueError(f"--suite {root}: {f.name} and {names[s.name]} both name their scenario {s.name!r}")
        names[s.name] = f.name
        _core.check_resources(s.to_json())
        out.append(SuiteEntry(f, s, purpose(f)))
    return out


def parse_seeds_for(items: Sequence[str]) -> dict[str, range]:
    """``--seeds-for NAME=A:B`` (repeatable): other seeds for one scenario (fewer for a slow one)."""
    out: dict[str, range] = {}
    for item in items:
        name, sep, text = str(item).partition("=")
        if not sep or not name.strip():
            raise ValueError(f"--seeds-for {item!r}: expected NAME=A:B, e.g. s11-large-12uav=0:10")
        if name.strip() in out:
            raise ValueError(f"--seeds-for {name.strip()}: given twice")
        out[name.strip()] = sw.parse_seeds(text)
    return out


# --- the plan: one sweep per scenario, on one store ------------------------------------------

@dataclass
class Benchmark:
    """What a benchmark runs: every method on every suite scenario over its seeds."""

    methods: list[str]
    seeds: range
    baseline: str
    suite: Path | None = None
    steps: int | None = None
    seeds_for: dict[str, range] = field(default_factory=dict)
    sets: dict[str, Any] = field(default_factory=dict)
    at: tuple[int, ...] = DEFAULT_AT
    #: Only these scenarios of the suite, by name (None: all of them).
    scenarios: list[str] | None = None
    #: Constructor arguments of every Python planner of ``methods`` (``--planner-arg``).
    planner_args: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.baseline not in self.methods:
            raise ValueError(f"--baseline {self.baseline!r}: not one of --methods ({', '.join(self.methods)})")
        self.entries = load_suite(self.suite)
        names = {e.scenario.name for e in self.entries}
        if self.scenarios is not None:
            chosen = list(dict.fromkeys(self.scenarios))
            missing = [n for n in chosen if n not in names]
            if not chosen or missing:
                raise ValueError(f"--scenarios {(missing or [''])[0]!r}: no such scenario in the suite "
                                 f"({', '.join(sorted(names))})")
            self.entries = [e for e in self.entries if e.scenario.name in chosen]
            names = set(chosen)
        unknown = sorted(set(self.seeds_for) - names)
        if unknown:
            raise ValueError(f"--seeds-for {unknown[0]}: no such scenario in the suite ({', '.join(sorted(names))})")
        # Sweep checks the methods, builds every Python planner now and every override on every scenario.
        self.sweeps = [sw.Sweep([str(e.path)], list(self.methods), self.seeds_for.get(e.scenario.name, self.seeds),
                                steps=self.steps, sets=dict(self.sets), planner_args=dict(self.planner_args))
                       for e in self.entries]
        self._specs = [s.specs() for s in self.sweeps]

    def specs(self) -> list[RunSpec]:
        """Every run, seed by seed (every scenario and method of a seed before the next seed): a benchmark
        stopped part way has whole seeds, and resumed with fewer seeds it computes nothing more."""
        return sorted((x for group in self._specs for x in group), key=lambda x: x.seed)

    def describe(self) -> dict[str, Any]:
        from ..provenance import describe

        return {"format": "uavsearch-benchmark", "format_version": 1, "baseline": self.baseline,
                "methods": list(self.methods), "seeds": [self.seeds.start, self.seeds.stop],
                "seeds_for": {k: [v.start, v.stop] for k, v in self.seeds_for.items()}, "steps": self.steps,
                "set": self.sets, "at": list(self.at), "runs": len(self.specs()),
                "planner_args": self.planner_args,
                "suite": [{"file": e.path.name, "name": e.scenario.name, "tests": e.tests,
                           "values": json.loads(e.scenario.to_json())} for e in self.entries],
                "provenance": describe()}


def run(bench: Benchmark, out: str | Path, *, workers: int | None = None,
        progress: Callable[[int, int], None] | None = None, rebuild: bool = False,
        warn: Callable[[str], None] | None = None, tally: dict[str, int] | None = None,
        dpi: int = 110) -> "Leaderboard":
    """Run the benchmark on ``out/runs.sqlite`` (resumable; runs of another code
    version are never reused), write the tidy table (``results.parquet``,
    ``results.csv``), then the leaderboard (``leaderboard.md``, ``.csv``,
    ``.png``) and ``benchmark.json``; returns the leaderboard."""
    from ..files import write_text
    from ..montecarlo import run_sweep

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    specs = bench.specs()
    meta = bench.describe()
    results = run_sweep(specs, out / sw.STORE, progress=progress, rebuild=rebuild, warn=warn, tally=tally,
                        workers=workers)
    rows = benchmark_rows(specs, results)
    sw.write_table(out, rows, meta)
    board = leaderboard(rows, bench.baseline, bench.at, {e.scenario.name: e.tests for e in bench.entries})
    write(board, out, dpi=dpi)
    write_text(out / DEFINITION, json.dumps(meta, indent=1))
    return board


def benchmark_rows(specs: Sequence[RunSpec], results: dict[str, dict[str, Any]]) -> list[dict[str, Any]]:
    """The sweep's tidy rows, and the mean planning time of a step (``planning_ms_mean``)."""
    rows = sw.tidy_rows(specs, results, [])
    for row, spec in zip(rows, specs):
        ms = [float(v) for v in results[spec.key]["planning_ms"]]
        row["planning_ms_mean"] = float(np.mean(ms)) if ms else math.nan
    return rows


# --- the leaderboard -------------------------------------------------------------------------

@dataclass(frozen=True)
class Metric:
    key: str
    title: str
    #: +1 when more is better, -1 when less is.
    better: int
    digits: int
    percent: bool = False


def metrics(at: Sequence[int]) -> list[Metric]:
    return [*(Metric(f"found@{k}", f"targets found by step {k}", 1, 2) for k in at),
            Metric("time_to_find", "censored mean time to find (steps)", -1, 1),
            Metric("all_found", "missions that found every target by the step limit", 1, 0, True),
            Metric("planning_ms", "planning time per step (ms)", -1, 1)]


@dataclass
class Cell:
    """One method on one scenario: its value and the paired difference from the baseline."""

    value: Interval
    diff: Interval | None


@dataclass
class Leaderboard:
    baseline: str
    methods: list[str]
    scenarios: list[str]
    tests: dict[str, str]
    limits: dict[str, int]
    n_targets: dict[str, int]
    runs: dict[str, int]
    steps_at: dict[str, list[int]]
    metrics: list[Metric]
    cells: dict[tuple[str, str, str], Cell]
    overall: dict[tuple[str, str], Interval]
    tally: dict[tuple[str, str], tuple[int, int, int]]
    #: The geometric mean over scenarios of the ratio of mean planning times, method / baseline.
    ratio: dict[tuple[str, str], float]
    curves: dict[tuple[str, str], list[float]]
    notes: list[str]

    def verdict(self, scenario: str, method: str, metric: Metric) -> int:
        """+1 better than the baseline (interval excludes 0 on the good side), -1 worse, 0 not distinguishable."""
        c = self.cells.get((scenario, method, metric.key))
        if c is None or c.diff is None or not c.diff.excludes_zero():
            return 0
        return metric.better if c.diff.estimate > 0 else -metric.better


def _value_at(row: dict[str, Any], k: int) -> int:
    return int(row[f"found_{k}"])


def leaderboard(rows: Sequence[dict[str, Any]], baseline: str, at: Sequence[int] = DEFAULT_AT,
                tests: dict[str, str] | None = None) -> Leaderboard:
    """The leaderboard of a benchmark's rows (``benchmark_rows``, or a tidy
    table with ``planning_ms_mean``): per scenario and method, each metric's
    mean (95% t interval; Wilson for the all-found share) and its paired
    difference from ``baseline`` on the seeds every method has (95% t interval
    of the mean difference); per method, the mean over scenarios of each
    difference (found as a share of the scenario's targets; stratified, each
    scenario weighing the same) and how many scenarios are better, not
    distinguishable, or worse than the baseline."""
    notes: list[str] = []
    by: dict[str, dict[str, dict[int, dict[str, Any]]]] = {}
    for r in rows:
        runs = by.setdefault(str(r["scenario"]), {}).setdefault(str(r["method"]), {})
        if int(r["seed"]) in runs:
            raise ValueError(f"{r['scenario']}, {r['method']}: seed {r['seed']} twice in the rows")
        runs[int(r["seed"])] = r
    if not by:
        raise ValueError("no runs to rank")
    methods = list(dict.fromkeys(str(r["method"]) for r in rows))
    if baseline not in methods:
        raise ValueError(f"--baseline {baseline!r}: not a method of these runs ({', '.join(methods)})")
    ms = metrics(at)
    cells: dict[tuple[str, str, str], Cell] = {}
    limits, n_targets, n_runs, steps_at, curves = {}, {}, {}, {}, {}
    strata: dict[tuple[str, str], list[tuple[list[float], list[float]]]] = {}
    for scn, per in by.items():
        if baseline not in per:
            notes.append(f"{scn}: no {baseline} runs: no paired differences")
        seeds = sorted(set.intersection(*(set(v) for v in per.values())))
        dropped = sum(len(v) for v in per.values()) - len(seeds) * len(per)
        if dropped:
            notes.append(f"{scn}: {dropped} run(s) on seeds that not every method has are left out (seeds paired)")
        if not seeds:
            raise ValueError(f"{scn}: no seed has runs of every method: nothing to pair")
        first = per[next(iter(per))][seeds[0]]
        limit, nt = int(first["step_limit"]), int(first["n_targets"])
        limits[scn], n_targets[scn], n_runs[scn] = limit, nt, len(seeds)
        ks = [min(k, limit) for k in at]
        if any(k > limit for k in at):
            notes.append(f"{scn}: the step limit is {limit}: 'by step K' beyond it is read at step {limit}")
        steps_at[scn] = ks
        for m, runs in per.items():
            rs = [runs[s] for s in seeds]
            curves[(scn, m)] = [float(np.mean([_value_at(r, k) for r in rs])) for k in range(limit + 1)]
        base = [per[baseline][s] for s in seeds] if baseline in per else None
        for m, runs in per.items():
            rs = [runs[s] for s in seeds]
            for metric, k in zip(ms, [*ks, None, None, None]):
                a, b, lo, hi, value = _sample(metric.key, rs, base, k, nt, limit)
                diff = None
                if m != baseline and b is not None:
                    diff = paired_difference(a, b, lo, hi, warn=False)
                    share = (nt if metric.key.startswith("found@") else 1)
                    strata.setdefault((m, metric.key), []).append(([x / share for x in a], [y / share for y in b]))
                cells[(scn, m, metric.key)] = Cell(value, diff)
    overall, tally = {}, {}
    bounds = {"time_to_find": (0.0, None), "planning_ms": (0.0, None)}
    board = Leaderboard(baseline, methods, list(by), dict(tests or {}), limits, n_targets, n_runs, steps_at, ms,
                        cells, overall, tally, {}, curves, notes)
    for m in methods:
        if m == baseline:
            continue
        for metric in ms:
            pairs = strata.get((m, metric.key), [])
            lo, hi = bounds.get(metric.key, (0.0, 1.0))
            if metric.key != "planning_ms":  # planning times differ by orders of magnitude between scenarios
                overall[(m, metric.key)] = stratified_difference(pairs, lo, hi)
            else:
                logs = [math.log(np.mean(a) / np.mean(b)) for a, b in pairs if np.mean(a) > 0 and np.mean(b) > 0]
                if logs:
                    board.ratio[(m, metric.key)] = float(math.exp(np.mean(logs)))
            v = [board.verdict(s, m, metric) for s in by if (s, m, metric.key) in cells]
            tally[(m, metric.key)] = (v.count(1), v.count(0), v.count(-1))
    small = min(n_runs.values())
    if small < SMALL_N:
        notes.append(f"only {small} paired seed(s) in some scenario: intervals from fewer than {SMALL_N} are rough")
    return board


def _sample(key: str, rs: list[dict], base: list[dict] | None, k: int | None, nt: int, limit: int):
    """(method's values, baseline's values or None, low bound, high bound, the method's interval) of one metric."""
    if key.startswith("found@"):
        a = [_value_at(r, k) for r in rs]
        b = [_value_at(r, k) for r in base] if base is not None else None
        return a, b, 0, nt, mean_interval(a, 0, nt, warn=False)
    if key == "time_to_find":
        a = [float(r["time_to_find"]) for r in rs]
        b = [float(r["time_to_find"]) for r in base] if base is not None else None
        return a, b, 0, limit, mean_interval(a, 0, limit, warn=False)
    if key == "all_found":
        a = [1.0 if _truth(r["all_found"]) else 0.0 for r in rs]
        b = [1.0 if _truth(r["all_found"]) else 0.0 for r in base] if base is not None else None
        return a, b, 0, 1, wilson(int(sum(a)), len(a))
    a = [float(r["planning_ms_mean"]) for r in rs]
    b = [float(r["planning_ms_mean"]) for r in base] if base is not None else None
    return a, b, None, None, mean_interval(a, 0, None, warn=False)


def _truth(v: Any) -> bool:
    return v is True or v in (1, "True", "true") or (isinstance(v, (int, float, np.bool_)) and bool(v))


# --- text ------------------------------------------------------------------------------------

def _fmt(iv: Interval, metric: Metric, signed: bool = False) -> str:
    text = iv.fmt(metric.digits, percent=metric.percent)
    if text.startswith("-") and float(text.split()[0].rstrip("%")) == 0.0:
        text = text[1:]  # -0.0: a difference that rounds to zero has no sign
    if signed and iv.estimate > 0 and not text.startswith("+") and float(text.split()[0].rstrip("%")) != 0.0:
        text = "+" + text
    return text


def markdown(board: Leaderboard) -> str:
    """The leaderboard as markdown: the summary over scenarios, then one table per metric."""
    b = board.baseline
    others = [m for m in board.methods if m != b]
    out = [f"Every method on every scenario of the suite, seeds paired. Differences are the method minus {b} on the "
           f"same seeds (95% t interval of the mean paired difference; † the interval excludes 0). Shares of missions "
           f"that found every target have Wilson intervals; their differences are paired differences of 0/1 outcomes.\n"]
    head = ["method", *(m.title for m in board.metrics)]
    summary = []
    for m in others:
        row = [m]
        for metric in board.metrics:
            better, same, worse = board.tally[(m, metric.key)]
            iv = board.overall.get((m, metric.key))
            text = f"{better} / {same} / {worse}"
            if iv is not None:
                unit = metric.percent or metric.key.startswith("found@")
                shown = _fmt(iv, Metric(metric.key, "", metric.better, 0 if unit else 1, unit), signed=True)
                text += f"; {shown}" + (" †" if iv.excludes_zero() else "")
            elif (m, metric.key) in board.ratio:
                text += f"; x{board.ratio[(m, metric.key)]:.2f}"
            row.append(text)
        summary.append(row)
    out.append(f"## Summary against {b}\n\nScenarios where the method is better / not distinguishable / worse than "
               f"{b} (by the paired interval), and the mean over scenarios of the paired difference (each scenario "
               f"weighing the same; targets found as a share of the scenario's targets; stratified 95% interval, "
               f"Welch-Satterthwaite); for the planning time, the geometric mean over scenarios of the ratio of the "
               f"mean times (x1.00: as fast).\n\n" + markdown_table(head, summary))
    for metric in board.metrics:
        head = ["scenario", "seeds", f"{b}", *(f"{m} - {b}" for m in others)]
        table = []
        for scn in board.scenarios:
            c = board.cells.get((scn, b, metric.key))
            row = [scn, str(board.runs[scn]), _fmt(c.value, metric) if c else "-"]
            for m in others:
                d = board.cells.get((scn, m, metric.key))
                if d is None or d.diff is None:
                    row.append("-")
                else:
                    row.append(_fmt(d.diff, metric, signed=True) + (" †" if d.diff.excludes_zero() else ""))
            table.append(row)
        title = metric.title[0].upper() + metric.title[1:]
        out.append(f"## {title}\n\n" + markdown_table(head, table))
    absolute = []
    for scn in board.scenarios:
        for m in board.methods:
            absolute.append([scn, m, *(_fmt(board.cells[(scn, m, x.key)].value, x) if (scn, m, x.key) in board.cells
                                       else "-" for x in board.metrics)])
    out.append("## Every method's own values\n\nMeans with 95% t intervals (Wilson for the share).\n\n"
               + markdown_table(["scenario", "method", *(m.title for m in board.metrics)], absolute))
    if board.tests:
        out.append("## The scenarios\n\n" + markdown_table(
            ["scenario", "step limit", "targets", "what it tests"],
            [[s, str(board.limits[s]), str(board.n_targets[s]), board.tests.get(s, "")] for s in board.scenarios]))
    if board.notes:
        out.append("Notes:\n\n" + "\n".join(f"- {n}" for n in board.notes))
    return "\n\n".join(out) + "\n"


def csv_rows(board: Leaderboard) -> list[dict[str, Any]]:
    """One row per (scenario, method, metric): the value and the paired difference with their intervals."""
    out = []
    for (scn, m, key), c in board.cells.items():
        d = c.diff
        out.append({"scenario": scn, "method": m, "metric": key, "seeds": board.runs[scn],
                    "value": c.value.estimate, "value_low": c.value.low, "value_high": c.value.high,
                    "difference": d.estimate if d else math.nan, "difference_low": d.low if d else math.nan,
                    "difference_high": d.high if d else math.nan, "baseline": board.baseline})
    return out


def write(board: Leaderboard, out: Path, dpi: int = 110) -> list[Path]:
    """``leaderboard.md``, ``.csv`` and ``.png`` in ``out``: all made first, then each written atomically."""
    from ..files import write_bytes, write_text
    from ..plots import png_bytes
    from ..plots.benchmark import plot_benchmark
    from .common import write_csv

    text = "# Leaderboard\n\n" + markdown(board)
    png = png_bytes(plot_benchmark(board), dpi)
    out = Path(out)
    return [write_text(out / BOARD_MD, text), write_csv(out / BOARD_CSV, csv_rows(board)),
            write_bytes(out / BOARD_PNG, png)]
