"""The one validator of a mission record: everything a replay draws is checked
when the record is read, so that a damaged or forged record is one line
(``RecordError``, exit 2) naming the field or array, never a picture of
wrong values or a failure half-way through.

Checked: the metadata is strict JSON (no bare ``NaN`` or ``Infinity``) with
the fields and types a writer puts there; its scenario TOML loads and is the
scenario its hash names, on the grid the metadata gives; every array is
there, with its dtype and the shape that grid, the UAVs, the targets, the
horizon and the frames give; frame ``i`` is step ``i`` up to ``steps_run``
(never beyond the step limit); maps are finite, in [0, 1]; cells are mission
cells (or -1 where the format pads) and a UAV moves at most one cell a step;
targets lie in the area; found counts never decrease and agree with the steps
the targets were found at. A value inside its range (a planning time, a
cell) cannot be told from the real one: records are checked, not signed.
"""

from __future__ import annotations

import json
import tomllib
from typing import Any

import numpy as np

from .. import _core
from ..provenance import scenario_hash
from ..scenario import Scenario

#: Record arrays: (dtype kind, shape of one frame as names, or None for a per-record array).
ARRAYS = {
    "step": ("i", ()), "prob": ("f", ("my", "mx")), "certainty": ("f", ("ny", "nx")),
    "response": ("f", ("ny", "nx")), "uav_cells": ("i", ("n_u",)), "targets": ("f", ("n_t", 2)),
    "planned": ("i", ("n_u", "n_k")), "tracking": ("i", ("n_u",)), "alarms": ("i", ("n_u", "window")),
    "false_locks": ("i", ("n_u",)), "found": ("i", ()), "planning_ms": ("f", ()),
}
#: The arrays of a record with [comms] (all four or none): each UAV's own maps and the links.
COMMS_ARRAYS = {
    "own_prob": ("f", ("n_u", "my", "mx")), "own_certainty": ("f", ("n_u", "ny", "nx")),
    "own_response": ("f", ("n_u", "ny", "nx")), "links": ("b", ("n_u", "n_u")),
}
#: Where each UAV last heard of the others (both or none; only with COMMS_ARRAYS; older comms records lack them).
HEARD_ARRAYS = {"heard_cell": ("i", ("n_u", "n_u")), "heard_step": ("i", ("n_u", "n_u"))}
META_TYPES = {"format": str, "method": str, "scenario_name": str, "scenario_toml": str, "grid": dict,
              "options": dict, "seed": int, "step_limit": int, "steps_run": int, "n_uavs": int, "n_targets": int,
              "found_step": list, "false_locks": int}


def grid_meta(scenario) -> dict[str, Any]:
    """A record's "grid" metadata: the area and grid sizes of `scenario` (what a record is checked against)."""
    a, s = scenario.area, scenario.sensing
    return {"width": a.width, "height": a.height, "l_u": a.l_u, "l_t": a.l_t,
            "nx": int(round(a.width / a.l_u)), "ny": int(round(a.height / a.l_u)),
            "mx": int(round(a.width / a.l_t)), "my": int(round(a.height / a.l_t)), "gamma_d": int(s.gamma_d),
            **_masked_meta(scenario), **({"geo": a.geo.model_dump(mode="json")} if a.geo is not None else {})}


def _masked_meta(scenario) -> dict[str, Any]:
    """The masked mission cells (row-major, row 0 at y = 0) of an area with a
    boundary or no-fly zones, under "masked"; nothing for the paper's square."""
    if not scenario.area.boundary and not scenario.no_fly:
        return {}
    free = _core.free_mask(scenario.to_json())
    return {"masked": np.flatnonzero(~free.ravel()).tolist()}


def _no_constant(name: str):
    raise ValueError(f"bare {name} is not JSON")


def parse_meta(text: str, bad) -> dict[str, Any]:
    """The metadata JSON, strictly: an object, no NaN or Infinity."""
    try:
        meta = json.loads(text, parse_constant=_no_constant)
    except ValueError as e:
        raise bad(f"metadata: not valid JSON ({e})") from None
    if not isinstance(meta, dict):
        raise bad(f"metadata: a JSON {type(meta).__name__}, not an object")
    return meta


def check_meta(meta: dict[str, Any], bad) -> dict[str, Any]:
    """The metadata's fields and their types; returns the grid sizes used by :func:`check_arrays`."""
    for k, t in META_TYPES.items():
        v = meta.get(k)
        if not isinstance(v, t) or (t is int and isinstance(v, bool)):
            raise bad(f"metadata: {k} = {json.dumps(v)[:60]}: must be {'an' if t is int else 'a'} {t.__name__}")
    seed_lo, seed_hi = next((lo, hi) for n, lo, hi, _ in _core.int_ranges() if n == "seed")
    steps_lo, steps_hi = next((lo, hi) for n, lo, hi, _ in _core.int_ranges() if n == "steps")
    if not seed_lo <= meta["seed"] <= seed_hi:
        raise bad(f"metadata: seed = {meta['seed']} is out of range: must be an integer in [{seed_lo}, {seed_hi}]")
    if not steps_lo <= meta["step_limit"] <= steps_hi:
        raise bad(f"metadata: step_limit = {meta['step_limit']} is out of range: must be in [{steps_lo}, {steps_hi}]")
    if not 0 <= meta["steps_run"] <= meta["step_limit"]:
        raise bad(f"metadata: steps_run = {meta['steps_run']} is out of range: must be in [0, step_limit = "
                  f"{meta['step_limit']}]")
    if meta["false_locks"] < 0:
        raise bad(f"metadata: false_locks = {meta['false_locks']}: must be >= 0")
    try:
        values = tomllib.loads(meta["scenario_toml"])
    except tomllib.TOMLDecodeError as e:
        raise bad(f"metadata: scenario_toml is not valid TOML ({e})") from None
    if "scenario_hash" in meta and scenario_hash(values) != meta["scenario_hash"]:
        raise bad(f"metadata: scenario_toml is not the scenario {meta['scenario_hash']} the record names "
                  "(its values were changed or swapped)")
    # A record written before planner.lambda_g existed ran the paper's J.
    values.setdefault("planner", {}).setdefault("lambda_g", 0.0)
    try:
        scenario = Scenario.from_dict(values)
    except (ValueError, TypeError) as e:  # ScenarioError is a ValueError
        raise bad(f"metadata: scenario_toml does not load: {e}") from None
    grid = grid_meta(scenario)
    if {k: meta["grid"].get(k) for k in grid} != grid or set(meta["grid"]) - set(grid):
        raise bad("metadata: grid is not the grid of its scenario_toml")
    for k, v in (("n_uavs", scenario.n_uavs), ("n_targets", scenario.n_targets)):
        if meta[k] != v:
            raise bad(f"metadata: {k} = {meta[k]}, but its scenario has {v}")
    fs = meta["found_step"]
    if len(fs) != scenario.n_targets or not all(f is None or (isinstance(f, int) and not isinstance(f, bool)
                                                               and 1 <= f <= meta["steps_run"]) for f in fs):
        raise bad(f"metadata: found_step must be {scenario.n_targets} steps in [1, steps_run = {meta['steps_run']}] "
                  "or null")
    return {"nx": grid["nx"], "ny": grid["ny"], "mx": grid["mx"], "my": grid["my"], "n_u": scenario.n_uavs,
            "n_t": scenario.n_targets, "n_k": scenario.horizon, "window": scenario.max_window,
            "halves": np.array([scenario.uav_gamma_d(i) // 2 for i in range(scenario.n_uavs)]),
            "width": grid["width"], "height": grid["height"], "masked": set(grid.get("masked", ())),
            "l_tmax": float(scenario.motion.l_tmax)}


def check_arrays(meta: dict[str, Any], arrays: dict[str, np.ndarray], sizes: dict[str, Any], bad) -> None:
    """Every array: there, its dtype, its shape, its values."""
    missing = [k for k in (*ARRAYS, "found_step") if k not in arrays]
    if missing:
        raise bad(f"array {missing[0]} is missing")
    frames = meta["steps_run"] + 1
    if "frames" in meta and meta["frames"] != frames:
        raise bad(f"metadata: frames = {meta['frames']}, but steps_run + 1 = {frames}")
    comms = [k for k in COMMS_ARRAYS if k in arrays]
    if comms and len(comms) != len(COMMS_ARRAYS):
        raise bad(f"array {next(k for k in COMMS_ARRAYS if k not in arrays)} is missing (a record with "
                  f"{comms[0]} holds {', '.join(COMMS_ARRAYS)})")
    heard = [k for k in HEARD_ARRAYS if k in arrays]
    if heard and not comms:
        raise bad(f"array {heard[0]}: only a record with [comms] ({', '.join(COMMS_ARRAYS)}) holds it")
    if heard and len(heard) != len(HEARD_ARRAYS):
        raise bad(f"array {next(k for k in HEARD_ARRAYS if k not in arrays)} is missing (a record with "
                  f"{heard[0]} holds {', '.join(HEARD_ARRAYS)})")
    expected = {**ARRAYS, **(COMMS_ARRAYS if comms else {}), **(HEARD_ARRAYS if heard else {})}
    for name, (kind, per) in expected.items():
        a = arrays[name]
        want = (frames, *(sizes[d] if isinstance(d, str) else d for d in per))
        kinds = {"i": ("i", "u"), "f": ("f",), "b": ("b",)}[kind]
        if a.dtype.kind not in kinds:
            what = {"i": "integers", "f": "floats", "b": "booleans"}[kind]
            raise bad(f"array {name}: dtype {a.dtype}, expected {what}")
        if a.shape != want:
            raise bad(f"array {name}: shape {a.shape}, expected {want} (frames = steps_run + 1 = {frames})")
        if kind == "f" and not np.isfinite(a).all():
            raise bad(f"array {name}: holds NaN or infinite values")
    fs = arrays["found_step"]
    if fs.dtype.kind not in "iu" or fs.shape != (sizes["n_t"],):
        raise bad(f"array found_step: {fs.dtype} of shape {fs.shape}, expected {sizes['n_t']} integers")
    if not ((fs == -1) | ((fs >= 1) & (fs <= meta["steps_run"]))).all():
        raise bad(f"array found_step: values must be -1 (never found) or steps in [1, steps_run = {meta['steps_run']}]")
    if [None if int(f) < 0 else int(f) for f in fs] != meta["found_step"]:
        raise bad("array found_step disagrees with the metadata's found_step")
    if not np.array_equal(arrays["step"], np.arange(frames)):
        raise bad(f"array step: frame i must be step i, 0 to steps_run = {meta['steps_run']}, in order")
    for name in ("prob", "certainty", "response", *(k for k in comms if k != "links")):
        a = arrays[name]
        if a.size and (a.min() < 0.0 or a.max() > 1.0 + 1e-9):
            raise bad(f"array {name}: values in [{a.min():.3g}, {a.max():.3g}], expected [0, 1]")
    if comms and arrays["links"][:, np.arange(sizes["n_u"]), np.arange(sizes["n_u"])].any():
        raise bad("array links: a UAV linked to itself (the diagonal must be false)")
    cells = sizes["nx"] * sizes["ny"]
    if heard:
        _in(arrays["heard_cell"], 0, cells - 1, "heard_cell", f"mission cells in [0, {cells - 1}]", bad)
        hs = arrays["heard_step"]
        if hs.size and ((hs < -1) | (hs > arrays["step"][:, None, None])).any():
            raise bad("array heard_step: values must be -1 (not heard yet) or a step no later than the frame's")
        diag = np.arange(sizes["n_u"])
        if not np.array_equal(arrays["heard_cell"][:, diag, diag], arrays["uav_cells"]):
            raise bad("array heard_cell: the diagonal must be each UAV's own cell (uav_cells)")
    _in(arrays["uav_cells"], 0, cells - 1, "uav_cells", f"mission cells in [0, {cells - 1}]", bad)
    for name in ("planned", "alarms", "false_locks"):
        _in(arrays[name], -1, cells - 1, name, f"mission cells in [0, {cells - 1}] or -1", bad)
    _in(arrays["tracking"], -1, sizes["n_t"] - 1, "tracking", f"targets in [0, {sizes['n_t'] - 1}] or -1", bad)
    cells_t = arrays["uav_cells"]
    if len(cells_t) > 1:  # a UAV moves at most one cell a step (a tracker follows a target that does too)
        rows, cols = cells_t // sizes["nx"], cells_t % sizes["nx"]
        jump = np.maximum(np.abs(np.diff(rows, axis=0)), np.abs(np.diff(cols, axis=0)))
        if jump.max() > 1:
            k, u = map(int, np.argwhere(jump > 1)[0])
            raise bad(f"array uav_cells: UAV {u} moves {int(jump[k, u])} cells between steps {k} and {k + 1} "
                      "(at most one a step)")
    planned = arrays["planned"]
    if len(planned) > 1:  # the plan made at step i - 1: a path of moves from the UAV's cell then
        nx = sizes["nx"]
        path = np.concatenate([cells_t[:-1, :, None], planned[1:]], axis=2)
        a, b = path[..., :-1], path[..., 1:]
        both = (a >= 0) & (b >= 0)
        far = both & (np.maximum(np.abs(a // nx - b // nx), np.abs(a % nx - b % nx)) > 1)
        gap = (a < 0) & (b >= 0)  # a cell after the padding
        if far.any() or gap.any():
            k, u, _ = map(int, np.argwhere(far | gap)[0])
            raise bad(f"array planned: the plan of UAV {u} made at step {k} is not a path of moves from its cell")
    t = arrays["targets"]
    if len(t) > 1:  # a target moves at most motion.l_tmax a step (Eq 9)
        step = np.linalg.norm(np.diff(t, axis=0), axis=-1)
        if step.max() > sizes["l_tmax"] * (1 + 1e-9) + 1e-6:
            k, j = map(int, np.argwhere(step == step.max())[0])
            raise bad(f"array targets: target {j} moves {step.max():.1f} m between steps {k} and {k + 1} "
                      f"(at most motion.l_tmax = {sizes['l_tmax']} m)")
    half = sizes["halves"][None, :, None]  # each UAV's own window (UAVs that differ)
    for name in ("alarms", "false_locks"):  # a reading and a lock lie in the UAV's detection window
        a = arrays[name].reshape(frames, sizes["n_u"], -1)
        where = a >= 0
        if where.any():
            ur, uc = (cells_t // sizes["nx"])[..., None], (cells_t % sizes["nx"])[..., None]
            far = where & (np.maximum(np.abs(a // sizes["nx"] - ur), np.abs(a % sizes["nx"] - uc)) > half)
            if far.any():
                k, u, _ = map(int, np.argwhere(far)[0])
                raise bad(f"array {name}: a cell of UAV {u} at step {k} outside its detection window "
                          f"(gamma_D = {2 * int(sizes['halves'][u]) + 1})")
    if sizes["masked"]:
        on = sorted(set(np.unique(arrays["uav_cells"]).tolist()) & sizes["masked"])
        if on:
            raise bad(f"array uav_cells: a UAV stands on masked cell {on[0]}")
    t = arrays["targets"]
    if t.size and (t[..., 0].min() < 0 or t[..., 0].max() > sizes["width"] or t[..., 1].min() < 0
                   or t[..., 1].max() > sizes["height"]):
        raise bad(f"array targets: a position outside the area (x in [0, {sizes['width']}], "
                  f"y in [0, {sizes['height']}] m)")
    found = arrays["found"]
    expect = np.array([sum(f is not None and f <= k for f in meta["found_step"]) for k in range(frames)])
    if not np.array_equal(found, expect):
        raise bad("array found: the targets found by each step disagree with found_step")
    p = arrays["planning_ms"]
    if p.size and p.min() < 0:
        raise bad("array planning_ms: a negative time")


def _in(a: np.ndarray, lo: int, hi: int, name: str, what: str, bad) -> None:
    if a.size and (int(a.min()) < lo or int(a.max()) > hi):
        v = int(a.min()) if int(a.min()) < lo else int(a.max())
        raise bad(f"array {name}: value {v}: expected {what}")

