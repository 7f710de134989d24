"""A sweep's tidy table (one row per run): made from the runs of the store,
written as ``results.parquet`` and ``results.csv``, read back and checked
(``load_results``)."""

from __future__ import annotations

import io
import json
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from .. import planner_ref
from .spec import RunSpec

#: The files a sweep writes in its folder.
STORE, TABLE, CSV, META = "runs.sqlite", "results.parquet", "results.csv", "sweep.json"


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
        row.update(method=spec.label_text, seed=spec.seed, step_limit=limit, n_targets=len(fs),
                   n_found=sum(f is not None for f in fs), all_found=bool(m["all_found"]),
                   time_to_find=m["time_to_find"], time_to_all=m["time_to_all"],
                   false_locks=m["false_locks"], steps_run=m["steps_run"], coverage=m["coverage"],
                   planning_ms_median=float(np.median(planning)) if planning else math.nan,
                   planning_ms_total=float(sum(planning)),
                   evaluations=int(sum(r["evaluations"])))
        row.update({f"found_step_{i}": (fs[i] if i < len(fs) else None) for i in range(n_t)})
        row.update({f"found_{k}": found.get(f"found_{k}") for k in range(top + 1)})
        planner = planner_ref.is_planner(spec.method)
        row.update(code_version=spec.code_version, planner=spec.method if planner else None,
                   planner_args=planner_ref.args_json(spec.planner_args) if planner else None,
                   planner_fingerprint=spec.fingerprint, run_key=spec.key, wall_s=r.get("wall_s"))
        rows.append(row)
    return rows


def _identity(spec: RunSpec) -> tuple:
    """What a run is a run of, in the table: its scenario's values, step limit, method label and seed."""
    return spec.scenario_hash, spec.steps, spec.label_text, spec.seed


def store_table(store, current: dict[str, Any]) -> tuple[list[dict], dict[str, Any]]:
    """The rows and the definition of a folder's table, made from every run of
    every sweep recorded on its ``store`` (``Store.registered``): for each
    setting, method and seed, the run of the latest sweep (a run it replaced,
    of another code version or fingerprint, stays in the store). ``current``
    is the latest sweep's definition; its grid and set are merged with the
    earlier sweeps' (a field set to different values is a grid's)."""
    runs, sweeps = store.registered()
    latest: dict[tuple, tuple[RunSpec, dict]] = {}
    for spec, r in runs:
        latest.pop(_identity(spec), None)
        latest[_identity(spec)] = (spec, r)
    specs = [s for s, _ in latest.values()]
    overridden = list(dict.fromkeys(k for s in specs for k in s.label.get("overrides", {})))
    rows = tidy_rows(specs, {s.key: r for s, r in latest.values()}, overridden)
    grid: dict[str, list] = {}
    sets: dict[str, list] = {}
    scenarios: dict[str, dict] = {}
    for d in [*sweeps, current]:  # the scenarios' values: the current sweep's, and every run's own
        for k, values in (d.get("grid") or {}).items():
            grid.setdefault(k, [])
            grid[k] += [v for v in values if v not in grid[k]]
        for k, v in (d.get("set") or {}).items():
            sets.setdefault(k, [])
            sets[k] += [v] if v not in sets[k] else []
        for sc in d.get("scenarios") or []:
            if "values" in sc or sc.get("hash") not in scenarios:
                scenarios[sc.get("hash")] = sc
    for k, values in sets.items():
        if k in grid or len(values) > 1:
            grid[k] = grid.get(k, []) + [v for v in values if v not in grid.get(k, [])]
    meta = {**current, "grid": grid, "set": {k: v[0] for k, v in sets.items() if k not in grid},
            "scenarios": list(scenarios.values()), "methods": list(dict.fromkeys(r["method"] for r in rows)),
            "runs": len(rows), "sweeps": len(sweeps) or 1}
    return rows, meta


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
            text_columns = {c: str for c in (*TEXT_COLUMNS, *PLANNER_COLUMNS)}  # a hash or a method that looks like a number stays text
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
    for c in PLANNER_COLUMNS:  # a built-in method's cell: None in both files (a CSV reads it as NaN)
        if c in df.columns:
            df[c] = df[c].astype(object).where(df[c].notna(), None)
    df.attrs["sweep"] = meta
    return df


def _no_constant(name: str):
    raise ValueError(f"{name} is not a JSON number")


#: The columns every sweep table has (beside found_0 ... found_LIMIT).
TABLE_COLUMNS = ("scenario", "scenario_hash", "method", "seed", "step_limit", "n_targets", "n_found")
#: The columns that hold text, whatever they look like.
TEXT_COLUMNS = ("scenario", "scenario_hash", "method", "code_version", "run_key")
#: The columns that hold text when a row has them (a Python planner's).
PLANNER_COLUMNS = ("planner", "planner_args", "planner_fingerprint")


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
