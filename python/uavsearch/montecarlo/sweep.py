"""A sweep: scenarios x settings (``--set`` and the product of ``--grid``) x
methods x seeds, run on the store, written as a tidy table (one row per run)."""

from __future__ import annotations

import io
import itertools
import json
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .. import _core
from ..scenario import Scenario, load_scenario
from .spec import RunSpec, make_spec

#: The files a sweep writes in its folder.
STORE, TABLE, CSV, META = "runs.sqlite", "results.parquet", "results.csv", "sweep.json"


def parse_seeds(text: str) -> range:
    """``A:B`` -> A, A+1, ..., B-1 (the seeds checked against the core's range;
    their count against the runs per setting)."""
    a, sep, b = str(text).partition(":")
    try:
        lo, hi = int(a), int(b)
    except ValueError:
        raise ValueError(f"--seeds {text!r}: expected A:B (seeds A, A+1, ..., B-1), e.g. 0:40") from None
    if not sep:
        raise ValueError(f"--seeds {text!r}: expected A:B (seeds A, A+1, ..., B-1), e.g. 0:40")
    _core.check_int("seed", lo, "--seeds")
    _core.check_int("seed", hi - 1 if hi > lo else hi, "--seeds")
    if hi <= lo:
        raise ValueError(f"--seeds {text!r}: B must exceed A (seeds A, A+1, ..., B-1)")
    _core.check_int("runs", hi - lo, "--seeds (B - A)")
    return range(lo, hi)


def _value(text: str) -> Any:
    try:
        return json.loads(text)
    except json.JSONDecodeError:
        return text


def parse_grid(items: Sequence[str]) -> dict[str, list[Any]]:
    """``--grid KEY=v1,v2`` (or ``KEY=[v1, v2]`` in JSON): the values of each key;
    the sweep runs their product."""
    grid: dict[str, list[Any]] = {}
    for item in items:
        if "=" not in item:
            raise ValueError(f"--grid {item!r}: expected KEY=V1,V2, e.g. igafa.n_p=20,40")
        key, text = (x.strip() for x in item.split("=", 1))
        if text.startswith("["):
            values = _value(text)
            if not isinstance(values, list):
                raise ValueError(f"--grid {item!r}: {text!r} is not a JSON list")
        else:
            values = [_value(v.strip()) for v in text.split(",") if v.strip()]
        if not values:
            raise ValueError(f"--grid {item!r}: no values")
        if key in grid:
            raise ValueError(f"--grid {key}: given twice (list every value in one --grid)")
        if len({json.dumps(v, sort_keys=True) for v in values}) < len(values):
            raise ValueError(f"--grid {item!r}: a value is listed twice")
        grid[key] = values
    return grid


@dataclass
class Sweep:
    """What a sweep runs. ``scenarios`` are preset names or TOML files."""

    scenarios: list[str]
    methods: list[str]
    seeds: range
    steps: int | None = None
    sets: dict[str, Any] = field(default_factory=dict)
    grid: dict[str, list[Any]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        from ..mission import methods as known

        if not self.scenarios:
            raise ValueError("a sweep needs a scenario (a preset name or a .toml file)")
        if not self.methods:
            raise ValueError("--methods: give at least one method")
        for m in self.methods:
            if m not in known() and ":" not in m:
                raise ValueError(f"--methods: {m!r} is not known: choose among {', '.join(known())}, "
                                 "or a Python planner as package.module:Class")
        if len(set(self.methods)) < len(self.methods):
            raise ValueError("--methods: a method is listed twice")
        both = set(self.sets) & set(self.grid)
        if both:
            raise ValueError(f"{sorted(both)[0]}: given with both --set and --grid")
        if self.steps is not None:
            self.steps = int(_core.check_int("steps", self.steps, "--steps"))
        self._base = [load_scenario(s) for s in self.scenarios]
        for m in self.methods:
            if ":" in m:  # a Python planner: importable and built now, not in a worker
                from ..planners import load_planner

                load_planner(m, self._base[0])
        # Every setting of every scenario is built now: a bad value fails before any run.
        self._specs: list[RunSpec] | None = None  # made once, by specs()
        self._settings = [(i, opts, base.replace(**opts) if opts else base)
                          for i, base in enumerate(self._base) for opts in self.settings()]

    def settings(self) -> list[dict[str, Any]]:
        """The overrides of each setting: ``--set`` and one point of the grid's product."""
        keys = list(self.grid)
        return [{**self.sets, **dict(zip(keys, point))} for point in itertools.product(*(self.grid[k] for k in keys))]

    @property
    def overridden(self) -> list[str]:
        """The overridden fields, each a column of the table."""
        return [*self.sets, *self.grid]

    def specs(self) -> list[RunSpec]:
        """One spec per distinct run, in order: a setting that repeats another's
        runs (the same scenario twice, a preset and its file, ``--grid
        x=1,1.0``) adds none; :attr:`repeated` names it."""
        if self._specs is not None:
            return list(self._specs)
        out: dict[str, RunSpec] = {}
        self.repeated: list[str] = []
        for i, opts, s in self._settings:
            label = {"source": self.scenarios[i], "overrides": opts}
            new = 0
            for method in self.methods:
                for seed in self.seeds:
                    spec = make_spec(s, method, seed, steps=self.steps, label=label)
                    if spec.key not in out:
                        out[spec.key] = spec
                        new += 1
            if not new:
                shown = ", ".join(f"{k}={json.dumps(v)}" for k, v in opts.items())
                self.repeated.append(self.scenarios[i] + (f" ({shown})" if shown else ""))
        self._specs = list(out.values())
        return list(self._specs)

    def describe(self) -> dict[str, Any]:
        """The sweep's definition, for ``sweep.json``: every scenario's full values."""
        from ..provenance import describe, scenario_hash

        return {
            "format": "uavsearch-sweep", "format_version": 1,
            "scenarios": [{"source": src, "name": s.name, "hash": scenario_hash(s.to_json()),
                           "values": json.loads(s.to_json())} for src, s in zip(self.scenarios, self._base)],
            "methods": self.methods, "seeds": [self.seeds.start, self.seeds.stop], "steps": self.steps,
            "set": self.sets, "grid": self.grid, "runs": len(self.specs()),
            "provenance": describe(),
        }


# --- the tidy table -------------------------------------------------------------------------

#: Columns whose values depend on the machine, not only on the run.
TIMING_COLUMNS = ("planning_ms_median", "planning_ms_total", "wall_s")


def _cell(v: Any) -> Any:
    """An override's value as a table cell: lists and tables as JSON text."""
    return json.dumps(v) if isinstance(v, (list, tuple, dict)) else v


def tidy_rows(specs: Sequence[RunSpec], results: dict[str, dict[str, Any]], overridden: Sequence[str]) -> list[dict]:
    """One flat row per run: the columns of ``load_results`` (see docs/user-guide.md)."""
    import numpy as np

    from ..experiments.report import run_metrics

    limits = []
    for s in specs:
        sc = json.loads(s.scenario_json)
        limits.append((sc, s.steps if s.steps is not None else int(sc["steps"])))
    top = max((lim for _, lim in limits), default=0)
    n_t = max((len(sc["targets"]) for sc, _ in limits), default=0)
    rows = []
    for spec, (sc, limit) in zip(specs, limits):
        r = results[spec.key]
        opts = spec.label.get("overrides", {})
        m = run_metrics(r, limit, range(limit + 1))
        found = {f"found_{k}": m.pop(f"found_{k}") for k in range(limit + 1)}
        fs = list(r["found_step"])
        planning = [float(v) for v in r["planning_ms"]]
        row: dict[str, Any] = {"scenario": sc["name"], "scenario_hash": spec.scenario_hash}
        row.update({k: _cell(opts.get(k)) for k in overridden})
        row.update(method=spec.method, seed=spec.seed, step_limit=limit, n_targets=len(fs),
                   n_found=sum(f is not None for f in fs), all_found=bool(m["all_found"]),
                   time_to_find=m["time_to_find"], time_to_all=m["time_to_all"],
                   false_locks=m["false_locks"], steps_run=m["steps_run"], coverage=m["coverage"],
                   planning_ms_median=float(np.median(planning)) if planning else math.nan,
                   planning_ms_total=float(sum(planning)),
                   evaluations=int(sum(r["evaluations"])))
        row.update({f"found_step_{i}": (fs[i] if i < len(fs) else None) for i in range(n_t)})
        row.update({f"found_{k}": found.get(f"found_{k}") for k in range(top + 1)})
        row.update(code_version=spec.code_version, run_key=spec.key, wall_s=r.get("wall_s"))
        rows.append(row)
    return rows


def frame(rows: list[dict]):
    """The rows as a DataFrame with nullable integers where a cell may be missing."""
    import pandas as pd

    df = pd.DataFrame(rows)
    for c in df.columns:
        if c.startswith("found_"):
            df[c] = df[c].astype("Int64")
    return df


def write_table(out: Path, rows: list[dict], meta: dict[str, Any]) -> tuple[Path, Path]:
    """``results.parquet`` (the sweep's definition in its metadata) and ``results.csv``."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    df = frame(rows)
    table = pa.Table.from_pandas(df, preserve_index=False)
    table = table.replace_schema_metadata({**(table.schema.metadata or {}), b"uavsearch": json.dumps(meta).encode()})
    from ..files import atomic_path

    parquet, csv = out / TABLE, out / CSV
    for path, write in ((parquet, lambda p: pq.write_table(table, p)), (csv, lambda p: df.to_csv(p, index=False))):
        with atomic_path(path) as tmp:
            write(tmp)
    return parquet, csv


def load_results(path: str | Path):
    """A sweep's tidy table as a pandas DataFrame (one row per run).

    ``path`` is the sweep's ``--out`` folder, or its ``results.parquet`` or
    ``results.csv``. ``df.attrs["sweep"]`` holds the sweep's definition
    (scenarios with their full values, methods, seeds, overrides, code version).
    The table is checked as it is read (:func:`check_table`): a file that is
    not a sweep's table, or a row whose values no run could have, is an
    ``InputError`` naming the file, the row and the column.
    """
    import pandas as pd

    from ..errors import InputError
    from ..files import LIMITS, read_bytes

    p = Path(path)
    if p.is_dir():
        if (p / TABLE).exists():
            p = p / TABLE
        elif (p / CSV).exists():
            p = p / CSV
        else:
            hint = " (its sweep has not finished: run it again to resume)" if (p / STORE).exists() else ""
            raise FileNotFoundError(f"{path}: no {TABLE} or {CSV} here{hint}; write one with uavsearch sweep --out {path}")
    if not p.exists():
        raise FileNotFoundError(f"results not found: {p} (give a sweep's --out folder)")
    meta: Any = {}
    data = read_bytes(p, LIMITS["table"], "sweep table")
    try:
        if p.suffix == ".parquet":
            import pyarrow as pa
            import pyarrow.parquet as pq

            table = pq.read_table(pa.BufferReader(data))
            raw = (table.schema.metadata or {}).get(b"uavsearch")
            meta = json.loads(raw, parse_constant=_no_constant) if raw else {}
            df = table.to_pandas()
        elif p.suffix == ".csv":
            text_columns = {c: str for c in TEXT_COLUMNS}  # a hash or a method that looks like a number stays text
            df = frame(pd.read_csv(io.BytesIO(data), dtype=text_columns).to_dict("records"))
            side = p.with_name(META)
            if side.exists():
                from ..files import read_text

                meta = json.loads(read_text(side, LIMITS["json"], "sweep.json"), parse_constant=_no_constant)
        else:
            raise InputError(f"{p}: expected a sweep folder, a .parquet or a .csv file")
    except InputError:
        raise
    except Exception as e:  # noqa: BLE001 - pandas, pyarrow and json raise many kinds on a foreign file
        raise InputError(f"{p}: not a sweep's table ({type(e).__name__}: {' '.join(str(e).split())[:160]})") from None
    if not isinstance(meta, dict):
        raise InputError(f"{p}: the sweep's definition ({META} or the Parquet metadata) is a "
                         f"{type(meta).__name__}, not an object")
    check_table(df, p)
    df.attrs["sweep"] = meta
    return df


def _no_constant(name: str):
    raise ValueError(f"{name} is not a JSON number")


#: The columns every sweep table has (beside found_0 ... found_LIMIT).
TABLE_COLUMNS = ("scenario", "scenario_hash", "method", "seed", "step_limit", "n_targets", "n_found")
#: The columns that hold text, whatever they look like.
TEXT_COLUMNS = ("scenario", "scenario_hash", "method", "code_version", "run_key")


def check_table(df, where: Path | str = "the table") -> None:
    """Refuse a table that is not a sweep's, or a row that no run could have
    made: InputError naming the row (1-based, as a spreadsheet shows it) and
    the column. Checks: the columns, integer seeds >= 0, step limits in the
    core's range, target counts >= 1, and found_0 ... found_LIMIT whole counts in
    [0, n_targets] that never decrease and end at n_found."""
    import numpy as np
    import pandas as pd

    from .. import _core
    from ..errors import InputError

    missing = [c for c in TABLE_COLUMNS if c not in df.columns]
    if missing:
        raise InputError(f"{where}: not a sweep's table: no column {', '.join(missing)}")
    if df.empty:
        return

    def ints(col: str, lo: int, hi: int | None = None):
        v = pd.to_numeric(df[col], errors="coerce").astype("float64")
        bad = ~np.isfinite(v) | (v != np.floor(v)) | (v < lo) | ((v > hi) if hi is not None else False)
        if bad.any():
            i = int(np.flatnonzero(bad.to_numpy())[0])
            rng = f"[{lo}, {hi}]" if hi is not None else f">= {lo}"
            raise InputError(f"{where}: row {i + 1}, column {col} = {df[col].iloc[i]!r}: must be an integer {rng}")
        return v.astype("float64").to_numpy()

    lo, hi, _ = next((a, b, w) for n, a, b, w in _core.int_ranges() if n == "steps")
    ints("seed", 0)
    limit = ints("step_limit", int(lo), int(hi)).astype(np.int64)
    n_t = ints("n_targets", 1).astype(np.int64)
    n_found = ints("n_found", 0)
    for col in (*TEXT_COLUMNS[:3], *(c for c in TEXT_COLUMNS[3:] if c in df.columns)):
        bad = df[col].map(lambda v: not isinstance(v, str) or not v.strip())
        if bad.any():
            i = int(np.flatnonzero(bad.to_numpy())[0])
            raise InputError(f"{where}: row {i + 1}, column {col} = {df[col].iloc[i]!r}: must be text")
    def numbers(col: str, whole: bool, top, nan_ok: bool = False, what: str = ""):
        if col not in df.columns:
            return
        v = pd.to_numeric(df[col], errors="coerce").astype("float64").to_numpy()
        ok = np.isfinite(v) & (v >= 0) & (v <= top) & ((v == np.floor(v)) if whole else True)
        if nan_ok:
            ok |= np.isnan(v)
        if not ok.all():
            i = int(np.flatnonzero(~ok)[0])
            raise InputError(f"{where}: row {i + 1}, column {col} = {df[col].iloc[i]!r}: must be {what}")

    for col in ("time_to_find", "time_to_all"):
        numbers(col, False, limit, what="a time in [0, step_limit]")
    numbers("steps_run", True, limit, what="an integer in [0, step_limit]")
    numbers("false_locks", True, np.inf, what="an integer >= 0")
    numbers("coverage", False, 1.0, nan_ok=True, what="a share in [0, 1]")
    if "all_found" in df.columns:
        v = df["all_found"].map(lambda x: {True: 1, False: 0, "True": 1, "False": 0, 1: 1, 0: 0}.get(x, -1)
                                if not isinstance(x, float) or x in (0.0, 1.0) else -1)
        bad = v.to_numpy() < 0
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise InputError(f"{where}: row {i + 1}, column all_found = {df['all_found'].iloc[i]!r}: must be True or False")
    top = int(limit.max())
    absent = [f"found_{k}" for k in range(top + 1) if f"found_{k}" not in df.columns]
    if absent:
        raise InputError(f"{where}: not a sweep's table: no column {absent[0]} (the step limit is {top})")
    prev = np.zeros(len(df))
    for k in range(top + 1):
        col = f"found_{k}"
        v = pd.to_numeric(df[col], errors="coerce").astype("float64").to_numpy()
        need = k <= limit
        bad = need & (np.isnan(v) | (v != np.floor(v)) | (v < 0) | (v > n_t) | (v < prev))
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise InputError(f"{where}: row {i + 1}, column {col} = {df[col].iloc[i]!r}: must be a count of targets "
                             f"in [0, n_targets = {n_t[i]}] that never decreases with the step")
        prev = np.where(need, v, prev)
    bad = prev != n_found
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise InputError(f"{where}: row {i + 1}: n_found = {n_found[i]:g} but found_{limit[i]} = {prev[i]:g}")


def run(sweep: Sweep, out: Path, *, backend: str = "local", workers: int | None = None, address: str | None = None,
        runtime_env: dict | None = None, progress: Callable[[int, int], None] | None = None, rebuild: bool = False,
        warn: Callable[[str], None] | None = None, note: Callable[[str], None] | None = None,
        tally: dict[str, int] | None = None):
    """Run a sweep on ``out/runs.sqlite`` (resumable) and write its tidy table;
    returns the DataFrame."""
    from . import run_sweep

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    specs = sweep.specs()
    meta = sweep.describe()
    from ..files import write_text

    write_text(out / META, json.dumps(meta, indent=1))
    results = run_sweep(specs, out / STORE, backend=backend, workers=workers, address=address,
                        ray_temp_dir=out / "ray", runtime_env=runtime_env, progress=progress, rebuild=rebuild,
                        warn=warn, note=note, tally=tally)
    rows = tidy_rows(specs, results, sweep.overridden)
    write_table(out, rows, meta)
    return frame(rows)
