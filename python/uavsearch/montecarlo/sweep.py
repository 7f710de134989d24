"""A sweep: scenarios x settings (``--set`` and the product of ``--grid``) x
methods x seeds, run on the store, written as a tidy table (one row per run)."""

from __future__ import annotations

import itertools
import json
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .. import _core, planner_ref
from ..scenario import load_scenario
from .spec import Method, RunSpec, make_spec
from ..files import write_text
from .store import Store
from .table import CSV, META, STORE, TABLE, TIMING_COLUMNS, frame, load_results, store_table, tidy_rows, write_table

__all__ = ["CSV", "META", "STORE", "TABLE", "TIMING_COLUMNS", "Sweep", "load_results", "parse_grid", "parse_seeds",
           "run"]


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
    """What a sweep runs. ``scenarios`` are preset names or TOML files;
    ``methods`` built-in names, Python planners as ``package.module:Class`` or
    ``path/to/file.py:Class`` (each given ``planner_args``), or (planner,
    {arguments}) pairs (one planner with several sets of arguments)."""

    scenarios: list[str]
    methods: list[Any]
    seeds: range
    steps: int | None = None
    sets: dict[str, Any] = field(default_factory=dict)
    grid: dict[str, list[Any]] = field(default_factory=dict)
    #: Constructor arguments of every Python planner given as text (``--planner-arg``).
    planner_args: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        from ..mission import methods as known

        if not self.scenarios:
            raise ValueError("a sweep needs a scenario (a preset name or a .toml file)")
        if not self.methods:
            raise ValueError("--methods: give at least one method")
        for m in self.methods:
            text = m.method if isinstance(m, Method) else m[0] if isinstance(m, (tuple, list)) and m else m
            if not isinstance(text, str) or (text not in known() and not planner_ref.is_planner(text)):
                raise ValueError(f"--methods: {text!r} is not known: choose among {', '.join(known())}, "
                                 f"or a Python planner as {planner_ref.FORMS}")
        self.planner_args = planner_ref.check_args(self.planner_args, "--planner-arg")
        texts = [m for m in self.methods if isinstance(m, str)]
        if self.planner_args and not any(planner_ref.is_planner(m) for m in texts):
            raise ValueError("--planner-arg: no Python planner in --methods to give it to")
        both = set(self.sets) & set(self.grid)
        if both:
            raise ValueError(f"{sorted(both)[0]}: given with both --set and --grid")
        if self.steps is not None:
            self.steps = int(_core.check_int("steps", self.steps, "--steps"))
        self._base = [load_scenario(s) for s in self.scenarios]
        # Every planner is imported and built now (not in a worker): its label, arguments and fingerprint.
        self.resolved = [Method.resolve(m, self.planner_args if isinstance(m, str) and planner_ref.is_planner(m)
                                        else None, self._base[0]) for m in self.methods]
        seen: dict[str, Method] = {}
        for m in self.resolved:
            other = seen.setdefault(m.label, m)
            if other is not m:
                same = (other.method, other.args_json) == (m.method, m.args_json)
                raise ValueError(f"--methods: {m.label!r} is listed twice" if same else
                                 f"--methods: {other.method} and {m.method} have one label, {m.label!r}: "
                                 "give one of them another name")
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
            for method in self.resolved:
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
            "methods": [m.label for m in self.resolved],
            "planners": [{"label": m.label, "method": m.method, "planner_args": m.args, "code_version": m.version,
                          "fingerprint": m.fingerprint} for m in self.resolved if planner_ref.is_planner(m.method)],
            "seeds": [self.seeds.start, self.seeds.stop], "steps": self.steps,
            "set": self.sets, "grid": self.grid, "runs": len(self.specs()),
            "provenance": describe(),
        }


def run(sweep: Sweep, out: Path, *, backend: str = "local", workers: int | None = None, address: str | None = None,
        runtime_env: dict | None = None, progress: Callable[[int, int], None] | None = None, rebuild: bool = False,
        warn: Callable[[str], None] | None = None, note: Callable[[str], None] | None = None,
        tally: dict[str, int] | None = None):
    """Run a sweep on ``out/runs.sqlite`` (resumable) and write the folder's
    tidy table: the runs of every sweep run into ``out``, this one's and the
    earlier ones' (:func:`~uavsearch.montecarlo.table.store_table`), so that
    a second sweep into a folder adds to its results. Returns this sweep's
    runs as a DataFrame (``load_results(out)`` reads the whole table)."""
    from . import run_sweep

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    specs = sweep.specs()
    meta = sweep.describe()
    results = run_sweep(specs, out / STORE, backend=backend, workers=workers, address=address,
                        ray_temp_dir=out / "ray", runtime_env=runtime_env, progress=progress, rebuild=rebuild,
                        warn=warn, note=note, tally=tally, definition=meta)
    with Store(out / STORE) as store:
        rows, whole = store_table(store, meta)
    if not rows:  # a read-only store made before sweeps were recorded on it
        rows, whole = tidy_rows(specs, results, sweep.overridden), meta
    write_table(out, rows, whole)
    write_text(out / META, json.dumps(whole, indent=1))
    return frame(tidy_rows(specs, results, sweep.overridden))
