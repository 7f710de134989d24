"""Mission records: one ``.npz`` file that carries a mission's metadata (the
scenario as TOML, the method, the seed, the options, the package version) and
its state at every step, from the start (step 0) to the last step run.

A record is written step by step as the mission runs (:class:`RecordWriter`):
each step's arrays are appended to raw files beside the output and packed into
the ``.npz`` when the mission ends, so memory stays flat however long the
mission. The result is a plain ``.npz``: ``np.load(path)["prob"]`` works.

Arrays (S = steps run + 1 frames, frame i is step i; cells are 0-based,
row-major, ``cell = row * N_x + col``, row 0 at y = 0):

========== ===================== ==========================================
name       shape, dtype          what
========== ===================== ==========================================
step       (S,) int64            the step of each frame (0 = the start)
prob       (S, M_y, M_x) f64     existence probability p (Eq 10-13), fine grid
certainty  (S, N_y, N_x) f64     certainty chi (Eq 14-15), mission grid
response   (S, N_y, N_x) f64     detection response psi (Eq 16-18)
uav_cells  (S, N_U) int64        each UAV's mission cell
targets    (S, N_T, 2) f64       true target positions, metres
planned    (S, N_U, N_K) int64   cells of the plan made at this step (-1 pad);
                                 planned[i] was planned at step i - 1
tracking   (S, N_U) int64        the target each UAV tracks, -1 searching
alarms     (S, N_U, gamma_D^2)   cells where each UAV's sensor raised an alarm
           int64                 at this step, -1 pad
false_locks (S, N_U) int64       the cell of a UAV's false lock at this step, -1
found      (S,) int64            targets found by this step
found_step (N_T,) int64          the step each target was found, -1 never
planning_ms (S,) f64             planning time of the step (0 at the start)
meta       () str                JSON: see :data:`FORMAT` and ``Record.meta``
========== ===================== ==========================================

With ``[comms]`` (each UAV keeps its own maps) a record also holds
``own_prob`` (S, N_U, M_y, M_x), ``own_certainty`` and ``own_response``
(S, N_U, N_y, N_x), each UAV's own maps, and ``links`` (S, N_U, N_U) bool,
the step's direct links (``links[k, i, j]``: UAV i's message reached j
directly; all false at the start). A record made since the viewer draws
the others where a UAV last heard of them also holds ``heard_cell`` and
``heard_step`` (S, N_U, N_U) int64: ``heard_cell[k, i, j]`` is the cell of
UAV j's last message that reached i by step k (as of i's settled step, so
``delay`` steps behind), ``heard_step[k, i, j]`` the step of that message
(-1: none yet, the cell is j's start); the diagonal is the UAV's own cell at
step k. An older record without them still opens.
"""

from __future__ import annotations

import json
import shutil
import tomllib
import zipfile
from zlib import error as zlib_error
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

import numpy as np

from .. import _core
from .._core import __version__
from ..files import atomic_path, temp_dir
from ..provenance import code_version, scenario_hash
from ..scenario import Scenario
from .check import check_arrays, check_meta, grid_meta, parse_meta

FORMAT = "uavsearch-record"
FORMAT_VERSION = 1
MAPS = ("prob", "certainty", "response")
#: Each UAV's own maps, with [comms].
OWN = ("own_prob", "own_certainty", "own_response")
#: Where each UAV last heard of the others, with [comms].
HEARD = ("heard_cell", "heard_step")


class RecordError(ValueError):
    """A file that is not a readable mission record."""


def _pad(rows, width: int) -> np.ndarray:
    out = np.full((len(rows), width), -1, dtype=np.int64)
    for i, r in enumerate(rows):
        r = np.asarray(r, dtype=np.int64).reshape(-1)[:width]
        out[i, : len(r)] = r
    return out


def _none_to_minus_one(values) -> np.ndarray:
    return np.array([-1 if v is None else int(v) for v in values], dtype=np.int64)


def frame_arrays(rec: dict, n_k: int, window: int, found: int) -> dict[str, np.ndarray]:
    """One step record of the binding (``_core.Mission.take_records``) as the
    record file's per-frame arrays."""
    return {
        "step": np.array(rec["step"], dtype=np.int64),
        "prob": np.asarray(rec["prob"], dtype=np.float64),
        "certainty": np.asarray(rec["certainty"], dtype=np.float64),
        "response": np.asarray(rec["response"], dtype=np.float64),
        "uav_cells": np.asarray(rec["uav_cells"], dtype=np.int64),
        "targets": np.asarray(rec["targets"], dtype=np.float64).reshape(-1, 2),
        "planned": _pad(rec["planned"], n_k),
        "tracking": _none_to_minus_one(rec["tracking"]),
        "alarms": _pad(rec.get("alarms", [[] for _ in rec["uav_cells"]]), window),
        "false_locks": _none_to_minus_one(rec.get("false_locks", [None] * len(rec["uav_cells"]))),
        "found": np.array(found, dtype=np.int64),
        **{k: np.asarray(rec[k], dtype=np.float64) for k in OWN if k in rec},
        **({"links": np.asarray(rec["links"], dtype=bool)} if "links" in rec else {}),
        **{k: np.asarray(rec[k], dtype=np.int64) for k in HEARD if k in rec},
    }


def make_meta(scenario, method: str, seed: int, options: dict | None, limit: int,
              made: dict | None = None) -> dict[str, Any]:
    """A record's metadata; ``made`` adds what made the run beyond the package
    (a Python planner's code version, its method text, arguments and fingerprint)."""
    extra = {k: v for k, v in (made or {}).items() if v is not None}
    return {"format": FORMAT, "format_version": FORMAT_VERSION, "package_version": __version__,
            "code_version": code_version(), "scenario_hash": scenario_hash(scenario.to_json()),
            "method": method, "seed": int(seed), "options": dict(options or {}),
            "scenario_name": scenario.name, "scenario_toml": scenario.to_toml(), "step_limit": int(limit),
            "grid": grid_meta(scenario), "n_uavs": scenario.n_uavs, "n_targets": scenario.n_targets,
            "created": datetime.now(timezone.utc).isoformat(timespec="seconds"), **extra}


class RecordWriter:
    """Streams a mission to ``path`` one frame at a time.

    ``add`` appends each array of a frame to a raw file in a temporary folder
    beside ``path``; ``close`` packs them into the ``.npz`` (written to a
    temporary name, then renamed, so a reader never sees half a file).
    Used as a context manager, an exception discards the partial record.
    """

    def __init__(self, path: str | Path, scenario, method: str, seed: int, options: dict | None = None,
                 limit: int | None = None, made: dict | None = None):
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.meta = make_meta(scenario, method, seed, options, scenario.steps if limit is None else limit, made)
        self.n_k = scenario.horizon
        self.window = scenario.max_window  # UAVs that differ: the largest window

        # Named for its writer: one left by a killed process is removed by the next writer of this record.
        self._dir = temp_dir(self.path)
        self._files: dict[str, Any] = {}
        self._layout: dict[str, tuple[np.dtype, tuple[int, ...]]] = {}
        self.frames = 0

    def add(self, rec: dict, found: int) -> None:
        """Append one step record (a dict from the binding) and the targets found by then."""
        arrays = frame_arrays(rec, self.n_k, self.window, found)
        for name, a in arrays.items():
            if name not in self._files:
                self._files[name] = open(self._dir / name, "wb")
                self._layout[name] = (a.dtype, a.shape)
            elif self._layout[name] != (a.dtype, a.shape):
                raise RecordError(f"record array {name}: shape {a.shape} differs from the first frame's "
                                  f"{self._layout[name][1]}")
            self._files[name].write(np.ascontiguousarray(a).tobytes())
        self.frames += 1

    def close(self, found_step, false_locks: int, steps_run: int, planning_ms=()) -> Path:
        """Pack the frames and the metadata into the ``.npz``; returns its path."""
        meta = dict(self.meta, found_step=[None if f is None else int(f) for f in found_step],
                    false_locks=int(false_locks), steps_run=int(steps_run), frames=self.frames)
        for f in self._files.values():
            f.close()
        try:
            with atomic_path(self.path) as tmp, \
                    zipfile.ZipFile(tmp, "w", compression=zipfile.ZIP_DEFLATED, allowZip64=True) as z:
                for name, (dtype, shape) in self._layout.items():
                    with z.open(name + ".npy", "w", force_zip64=True) as out, open(self._dir / name, "rb") as raw:
                        np.lib.format.write_array_header_2_0(out, {
                            "descr": np.lib.format.dtype_to_descr(dtype), "fortran_order": False,
                            "shape": (self.frames, *shape)})
                        shutil.copyfileobj(raw, out, 1 << 20)
                _write_small(z, "found_step", _none_to_minus_one(found_step))
                _write_small(z, "planning_ms", _planning(planning_ms, self.frames))
                _write_small(z, "meta", np.array(json.dumps(meta)))
        finally:
            self.discard()
        return self.path

    def discard(self) -> None:
        """Remove the temporary frames (after ``close``, or to abandon the record)."""
        for f in self._files.values():
            f.close()
        shutil.rmtree(self._dir, ignore_errors=True)

    def __enter__(self) -> "RecordWriter":
        return self

    def __exit__(self, kind, *_):
        if kind is not None:
            self.discard()


def _planning(planning_ms, frames: int) -> np.ndarray:
    """Planning time of each frame's step, 0 at the start."""
    out = np.zeros(frames)
    p = np.asarray(planning_ms, dtype=float)[: max(frames - 1, 0)]
    out[1 : 1 + len(p)] = p
    return out


def _write_small(z: zipfile.ZipFile, name: str, a: np.ndarray) -> None:
    with z.open(name + ".npy", "w", force_zip64=True) as out:
        np.lib.format.write_array(out, a, allow_pickle=False)


@dataclass
class Record:
    """A mission record in memory: the arrays of the module docstring and ``meta``."""

    meta: dict[str, Any]
    arrays: dict[str, np.ndarray]

    # --- construction -------------------------------------------------------
    @classmethod
    def load(cls, path: str | Path) -> "Record":
        """Read a record written by ``RecordWriter`` (``uavsearch run --record``),
        checked whole (:mod:`uavsearch.replay.check`): a damaged or forged record
        is a RecordError naming what is wrong. A record that would unpack to
        more than the memory budget (``UAVSEARCH_MEMORY_BUDGET``) is refused
        before it is unpacked."""
        path = Path(path)
        if not path.exists():
            raise FileNotFoundError(f"record not found: {path}")
        if not path.is_file():
            raise RecordError(f"{path}: not a mission record (not a regular file)")
        if not zipfile.is_zipfile(path):
            raise RecordError(f"{path}: not a mission record (a record is the .npz that uavsearch run --record writes)")

        def bad(why: str) -> RecordError:
            return RecordError(f"{path}: not a valid mission record: {why}")

        try:
            with zipfile.ZipFile(path) as z:
                unpacked = sum(i.file_size for i in z.infolist())
            budget = _core.memory_budget()
            if unpacked > budget:
                raise RecordError(f"{path}: unpacks to {unpacked / 2**30:.1f} GiB, more than the memory budget of "
                                  f"{budget / 2**30:.1f} GiB (raise it with UAVSEARCH_MEMORY_BUDGET=SIZE)")
            with np.load(path, allow_pickle=False) as data:
                if "meta" not in data.files:
                    raise RecordError(f"{path}: not a uavsearch mission record (no metadata); "
                                      "write one with uavsearch run --record FILE.npz")
                raw = data["meta"]
                if raw.dtype.kind not in "US" or raw.shape != ():
                    raise bad(f"metadata: {raw.dtype} of shape {raw.shape}, expected one string")
                meta = parse_meta(str(raw), bad)
                version = meta.get("format_version")
                if meta.get("format") != FORMAT or not isinstance(version, int) or isinstance(version, bool) \
                        or not 1 <= version <= FORMAT_VERSION:
                    raise RecordError(f"{path}: record format {meta.get('format')} v{meta.get('format_version')} "
                                      f"is not one this version reads ({FORMAT} v{FORMAT_VERSION})")
                sizes = check_meta(meta, bad)
                arrays = {k: data[k] for k in data.files if k != "meta"}
        except RecordError:
            raise
        except (zipfile.BadZipFile, OSError, EOFError, ValueError, KeyError, zlib_error) as e:
            raise RecordError(f"{path}: not a readable .npz record ({type(e).__name__}: "
                              f"{' '.join(str(e).split())[:160]})") from None
        check_arrays(meta, arrays, sizes, bad)
        return cls(meta, arrays)

    @classmethod
    def from_result(cls, result) -> "Record":
        """A record of a mission run with ``run_mission(..., record=True)``."""
        if not result.records or result.start_record is None:
            raise ValueError("a record needs a recorded mission (run_mission(..., record=True))")
        s = result.scenario
        n_k, window = s.horizon, s.max_window
        recs = [result.start_record, *result.records]
        frames = [frame_arrays(r, n_k, window, int(result.found_per_step[int(r["step"])])) for r in recs]
        arrays = {k: np.stack([f[k] for f in frames]) for k in frames[0]}
        arrays["found_step"] = _none_to_minus_one(result.found_step)
        arrays["planning_ms"] = _planning(result.planning_ms, len(frames))
        meta = make_meta(s, result.method, result.seed, getattr(result, "options", None), len(result.found_per_step) - 1)
        meta.update(found_step=list(result.found_step), false_locks=int(result.false_locks),
                    steps_run=int(result.steps_run), frames=len(frames))
        return cls(meta, arrays)

    def save(self, path: str | Path) -> Path:
        """Write this record to ``path`` (``.npz``, the same format as the writer's)."""
        path = Path(path)
        with atomic_path(path) as tmp:
            with open(tmp, "wb") as f:
                np.savez_compressed(f, meta=np.array(json.dumps(self.meta)), **self.arrays)
        return path

    # --- access -------------------------------------------------------------
    def __getitem__(self, name: str) -> np.ndarray:
        return self.arrays[name]

    def __len__(self) -> int:
        return len(self.arrays["step"])

    @property
    def method(self) -> str:
        return self.meta["method"]

    @property
    def seed(self) -> int:
        return int(self.meta["seed"])

    @property
    def steps_run(self) -> int:
        return int(self.meta["steps_run"])

    @property
    def grid(self) -> dict[str, Any]:
        return self.meta["grid"]

    @property
    def scenario(self):
        """The scenario of the mission (options applied), rebuilt from its TOML."""
        data = tomllib.loads(self.meta["scenario_toml"])
        # A record written before planner.lambda_g existed ran the paper's J.
        data.setdefault("planner", {}).setdefault("lambda_g", 0.0)
        return Scenario.from_dict(data)

    @property
    def found_step(self) -> list[int | None]:
        return [None if f < 0 else int(f) for f in self.arrays["found_step"]]

    def index(self, step: int) -> int:
        """The frame of ``step``."""
        hits = np.flatnonzero(self.arrays["step"] == step)
        if not len(hits):
            raise ValueError(f"step {step} is not in the record (steps {int(self['step'][0])} to {int(self['step'][-1])})")
        return int(hits[0])

    def cell_xy(self, cells) -> np.ndarray:
        """Mission cell centres in metres, shape (..., 2); cells < 0 give NaN."""
        g = self.grid
        cells = np.asarray(cells)
        xy = np.stack([(cells % g["nx"] + 0.5) * g["l_u"], (cells // g["nx"] + 0.5) * g["l_u"]], axis=-1).astype(float)
        xy[cells < 0] = np.nan
        return xy

    def uav_xy(self) -> np.ndarray:
        """UAV positions in metres at every frame, shape (S, N_U, 2)."""
        return self.cell_xy(self.arrays["uav_cells"])

    def found_by(self, step: int) -> list[bool]:
        """Whether each target was found by ``step``."""
        return [f is not None and f <= step for f in self.found_step]

    def map_range(self, name: str) -> tuple[float, float]:
        """(min, max) of a map over every frame, the min at most 0: the colour
        scale of that map over all steps (lo == hi: the map is constant)."""
        a = self.arrays[name]
        return float(min(0.0, a.min())), float(max(0.0, a.max()))

    def summary(self) -> str:
        n = sum(f is not None for f in self.found_step)
        return (f"{self.method} on {self.meta['scenario_name']}, seed {self.seed}: {n} of {len(self.found_step)} "
                f"targets found in {self.steps_run} steps")


def as_record(source) -> Record:
    """A :class:`Record` from a record, a path to one, or a recorded ``MissionResult``."""
    if isinstance(source, Record):
        return source
    if isinstance(source, (str, Path)):
        return Record.load(source)
    return Record.from_result(source)
