"""Compare the methods of a sweep with a baseline, seeds paired: the
statistics of ``reproduce`` (uavsearch.stats and the detail table of
uavsearch.experiments.report) on any sweep's tidy table."""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..experiments.common import markdown_table
from ..provenance import package_version
from ..experiments.report import detail_table
from ..stats import SMALL_N, Interval, mean_interval, paired_difference, wilson


def parse_at(text: str) -> list[int]:
    """``--at 25,50,100``: the steps to compare at."""
    try:
        steps = sorted({int(v) for v in str(text).split(",") if v.strip()})
    except ValueError:
        steps = []
    if not steps or steps[0] < 0:
        raise ValueError(f"--at {text!r}: expected step numbers separated by commas, e.g. 25,50,100")
    return steps


@dataclass
class Setting:
    """One (scenario, overrides) of a sweep, with its runs by method."""

    label: str
    limit: int
    n_targets: int
    runs: dict[str, list[dict[str, Any]]] = field(default_factory=dict)


@dataclass
class Comparison:
    """What ``compare`` computed: intervals by (setting, method, step), the
    tables as markdown, the CSV rows, and notes (missing baseline seeds ...)."""

    baseline: str
    at: dict[str, list[int]]
    settings: dict[str, Setting]
    found: dict[tuple[str, str, int], Interval]
    diff: dict[tuple[str, str, int], Interval]
    share: dict[tuple[str, str, int], Interval]
    curves: dict[tuple[str, str], list[float]]
    markdown: str
    rows: list[dict[str, Any]]
    notes: list[str]


def _settings(df) -> dict[str, Setting]:
    meta = df.attrs.get("sweep", {}) or {}
    varying = [k for k in meta.get("grid", {}) if k in df.columns]
    fixed = [k for k in meta.get("set", {}) if k in df.columns]
    keys = ["scenario", "scenario_hash", *varying, *fixed]
    # Two scenarios of one name (two files) with the same overrides: told apart by their hash.
    same = ["scenario", *varying, *fixed]
    clash = {k for k, n in df.groupby(same, sort=False, dropna=False)["scenario_hash"].nunique().items() if n > 1}
    out: dict[str, Setting] = {}
    for values, g in df.groupby(keys, sort=False, dropna=False):
        values = dict(zip(keys, values if isinstance(values, tuple) else (values,)))
        label = str(values["scenario"])
        ident = tuple(values[k] for k in same)
        if (ident if len(same) > 1 else ident[0]) in clash:
            label += f" ({values['scenario_hash'][:6]})"
        if varying:
            label += ", " + ", ".join(f"{k}={values[k]}" for k in varying)
        limits = sorted(set(int(v) for v in g["step_limit"]))
        if len(limits) > 1:
            raise ValueError(f"{label}: runs with different step limits ({limits}) in one setting")
        s = Setting(label, limits[0], int(g["n_targets"].max()))
        for method, rows in g.groupby("method", sort=False):
            s.runs[str(method)] = sorted(rows.to_dict("records"), key=lambda r: int(r["seed"]))
        out[label] = s
    return out


def _common_seeds(s: Setting) -> int:
    """Keep, in every method of a setting, the runs on the seeds all methods
    have (a sweep runs every method on every seed; a filtered table may not).
    Returns how many runs were left out."""
    seeds = set.intersection(*({int(r["seed"]) for r in runs} for runs in s.runs.values()))
    dropped = 0
    for m, runs in s.runs.items():
        kept = [r for r in runs if int(r["seed"]) in seeds]
        dropped += len(runs) - len(kept)
        s.runs[m] = kept
    return dropped


def _mixed(s: Setting) -> str:
    """The code versions a setting's runs mix ("" if none): a method's runs of
    more than one version (its planner's sources or fingerprint changed), or
    methods whose runs come from different versions of the package."""
    versions = {m: sorted({str(r.get("code_version")) for r in runs}) for m, runs in s.runs.items()}
    packages = {package_version(v) for vs in versions.values() for v in vs}
    if len(packages) < 2 and all(len(vs) < 2 for vs in versions.values()):
        return ""
    return "; ".join(f"{m}: {', '.join(vs)}" for m, vs in versions.items())


def compare(df, baseline: str = "csmtpe", at: Sequence[int] = (25, 50, 100), *,
            mixed_versions: bool = False) -> Comparison:
    """Every method against ``baseline`` in every setting of a sweep's table
    (``load_results``): targets found by each step of ``at`` (mean, 95% t
    interval), the paired difference from the baseline on the same seeds, the
    share of missions that found every target by then (Wilson), and the
    detail table of ``reproduce`` at the step limit.

    Runs of different code versions (``code_version``: the package's, a
    planner's sources and fingerprint) are not paired: a setting that mixes
    them is a ValueError saying which, unless ``mixed_versions`` (then a note
    says which)."""
    if df.empty:
        raise ValueError("the sweep's table has no runs")
    notes: list[str] = []
    if "run_key" in df.columns:  # a run counts once, however often a table lists it
        twice = int(df["run_key"].duplicated().sum())
        if twice:
            attrs = dict(df.attrs)
            df = df.drop_duplicates("run_key").reset_index(drop=True)
            df.attrs.update(attrs)
            notes.append(f"{twice} row(s) repeat a run listed before (the same run_key): each run counted once")
    methods = list(dict.fromkeys(df["method"]))
    if baseline not in methods:
        raise ValueError(f"--baseline {baseline!r}: not a method of this sweep ({', '.join(methods)})")
    settings = _settings(df)
    found, diff, share, curves, steps_at = {}, {}, {}, {}, {}
    rows: list[dict[str, Any]] = []
    md: list[str] = []
    for label, s in settings.items():
        ks = [k for k in at if k <= s.limit] or [s.limit]
        if len(ks) < len(at):
            notes.append(f"{label}: the step limit is {s.limit}: compared at {', '.join(map(str, ks))}")
        steps_at[label] = ks
        dropped = _common_seeds(s)
        if not next(iter(s.runs.values())):
            raise ValueError(f"{label}: no seed has runs of every method ({', '.join(s.runs)}): nothing to pair")
        if dropped:
            notes.append(f"{label}: {dropped} run(s) on seeds that not every method has are left out (seeds paired)")
        mixed = _mixed(s) if "code_version" in df.columns else ""
        if mixed and not mixed_versions:
            raise ValueError(f"{label}: the runs mix code versions ({mixed}): runs of different code versions are "
                             "not paired; run the sweep again to bring them to one, or pass --mixed-versions")
        if mixed:
            notes.append(f"{label}: mixes code versions ({mixed})")
        has_base = baseline in s.runs
        if not has_base:
            notes.append(f"{label}: no {baseline} runs: no paired differences")
        base = s.runs.get(baseline, [])
        table = []
        for method, runs in s.runs.items():
            n = len(runs)
            curves[(label, method)] = [float(sum(int(r[f"found_{k}"]) for r in runs)) / max(n, 1)
                                       for k in range(s.limit + 1)]
            for k in ks:
                col = f"found_{k}"
                f = mean_interval([int(r[col]) for r in runs], 0, s.n_targets, warn=False)
                w = wilson(sum(int(r[col]) >= int(r["n_targets"]) for r in runs), n)
                d = None
                if method != baseline and has_base:
                    d = paired_difference([int(r[col]) for r in runs], [int(r[col]) for r in base], 0, s.n_targets,
                                          warn=False)
                    diff[(label, method, k)] = d
                found[(label, method, k)], share[(label, method, k)] = f, w
                rows.append({"setting": label, "method": method, "step": k, "runs": n, "found": f.estimate,
                             "found_low": f.low, "found_high": f.high,
                             "difference": d.estimate if d else math.nan, "difference_low": d.low if d else math.nan,
                             "difference_high": d.high if d else math.nan,
                             "all_found": w.estimate, "all_found_low": w.low, "all_found_high": w.high})
                table.append([method, str(k), str(n), f.fmt(), "-" if d is None else
                              d.fmt() + (" †" if d.excludes_zero() else ""), w.fmt(0, percent=True)])
        md.append(f"### {label}\n\n" + markdown_table(
            ["method", "step", "runs", "targets found", f"difference from {baseline} (paired)",
             "all found (Wilson)"], table))
        baselines = {m: (baseline if has_base and m != baseline else None) for m in s.runs}
        text, _ = detail_table(s.runs, baselines, {m: s.n_targets for m in s.runs}, s.limit, baseline)
        md.append(f"\nAt the step limit ({s.limit}):\n\n" + text)
    small = min(len(r) for s in settings.values() for r in s.runs.values())
    if small < SMALL_N:
        notes.append(f"only {small} run(s) in some setting: intervals from fewer than {SMALL_N} are rough")
    header = (f"Targets found by each step (mean, 95% t interval), the paired difference from {baseline} on the same "
              f"seeds (95% t interval of the mean difference; † the interval excludes 0), and the share of missions "
              f"that found every target by then (Wilson 95% interval).\n\n")
    return Comparison(baseline, steps_at, settings, found, diff, share, curves, header + "\n".join(md), rows, notes)


def write(cmp: Comparison, out: Path, dpi: int = 110) -> list[Path]:
    """``compare.md``, ``compare.csv`` and ``compare.png`` in ``out`` (and
    ``compare.json``): every file is made first (the picture too), then each is
    written atomically, so that a failure leaves none of them half-made or
    out of step with the others."""
    from ..experiments.common import write_csv
    from ..files import write_bytes, write_text
    from ..plots import png_bytes
    from ..plots.compare import plot_comparison

    png = png_bytes(plot_comparison(cmp), dpi)
    text = "# Comparison\n\n" + cmp.markdown + ("\n" + "\n".join(f"- {n}" for n in cmp.notes) + "\n"
                                                 if cmp.notes else "")
    md = write_text(out / "compare.md", text)
    csv = write_csv(out / "compare.csv", cmp.rows)
    pic = write_bytes(out / "compare.png", png)
    write_text(out / "compare.json", json.dumps({"baseline": cmp.baseline, "at": cmp.at, "notes": cmp.notes}))
    return [md, csv, pic]
