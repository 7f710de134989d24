"""The interactive replay: one self-contained HTML file (data, code and style
inline; nothing is fetched when it is viewed). One record, or up to six side by
side in step (a comparison: all drawn on the same colour scales).

Precision: each map is stored as float16 of value / M, where M is the map's
largest value over every frame of every record shown (the top of its colour
scale). float16 keeps 11 significant bits, so a value v >= 6.1e-5 M is kept
to a relative error of at most 2^-11 (0.049 %), and a smaller one to an
absolute error of at most 2^-24 M (6.0e-8 M). A stored 0 is an exact 0 (a
nonzero value too small for float16 is stored as its smallest step, 2^-24 M),
so "never seen" (certainty 0) and "cleared" (p = 0) read as they are.
Positions, plans, alarms and locks are exact (cells); target positions are
kept to 0.1 m.
"""

from __future__ import annotations

import base64
import html
import json
import zlib
from dataclasses import replace
from importlib import resources
from pathlib import Path

import numpy as np

from ..errors import MissingExtraError
from ..files import write_text
from ..geo import lon_lat
from ..plots.mission import CMAP, MAPS, UAV_COLOURS, map_scales
from .record import as_record

#: The bound of the relative error of a stored map value (values >= 2**-14 of
#: the map's maximum) and of the absolute error below that, as a fraction of the maximum.
REL_ERROR = 2.0**-11
ABS_ERROR = 2.0**-24
PRECISION = ("Maps are stored as float16 of value / M (M: the map's largest value over every frame shown): "
             "values from 6.1e-5 M up are kept to 0.049 % (relative), smaller ones to 6.0e-8 M (absolute); "
             "a 0 is an exact 0. Cells, plans, alarms and locks are exact; target positions are kept to 0.1 m.")
SHORT = {"prob": "p", "certainty": "\u03c7", "response": "\u03c8"}


def encode_map(values: np.ndarray, top: float) -> str:
    """float16 of ``values / top``, little-endian, deflated (zlib), base64.
    A nonzero value that float16 would round to 0 is stored as its smallest step."""
    scaled = np.asarray(values / top if top > 0 else values, dtype=np.float64)
    half = np.ascontiguousarray(scaled, dtype="<f2")
    tiny = (half == 0) & (scaled != 0)
    half[tiny] = np.copysign(2.0**-24, scaled[tiny])
    raw = half.tobytes()
    return base64.b64encode(zlib.compress(raw, 9)).decode("ascii")


def decode_map(text: str, top: float, shape) -> np.ndarray:
    """The inverse of :func:`encode_map` (what the viewer holds)."""
    raw = zlib.decompress(base64.b64decode(text))
    return np.frombuffer(raw, dtype="<f2").astype(np.float64).reshape(shape) * (top if top > 0 else 1.0)


def _ints(a: np.ndarray) -> list[int]:
    return np.asarray(a, dtype=np.int64).reshape(-1).tolist()


def _run(rec, label: str, scales) -> dict:
    meta = {k: rec.meta.get(k) for k in ("method", "seed", "scenario_name", "package_version", "options",
                                        "step_limit", "steps_run", "found_step", "false_locks", "created",
                                        "scenario_toml")}
    return {
        "label": label, "meta": meta,
        "n_uavs": int(rec["uav_cells"].shape[1]), "n_targets": int(rec["targets"].shape[1]),
        "n_k": int(rec["planned"].shape[2]), "window": int(rec["alarms"].shape[2]),
        "step": _ints(rec["step"]), "found": _ints(rec["found"]), "uav_cells": _ints(rec["uav_cells"]),
        "targets": np.round(rec["targets"], 1).reshape(-1).tolist(), "planned": _ints(rec["planned"]),
        "alarms": _ints(rec["alarms"]), "false_locks": _ints(rec["false_locks"]),
        "found_step": _ints(rec["found_step"]),
        "planning_ms": np.round(rec["planning_ms"], 1).tolist(),
        "maps": {key: encode_map(rec[key], scales[key].hi) for key, _ in MAPS},
        # With [comms]: the step's direct links, frame by frame, links[(i * N_U + a) * N_U + b] (a reached b).
        "links": _ints(rec["links"]) if "links" in rec.arrays else [],
        # With [comms] (records since the viewer draws it): where each UAV last heard of each other,
        # heard_cell / heard_step[(i * N_U + a) * N_U + b] (a's news of b; step -1: not heard yet).
        **{k: (_ints(rec[k]) if k in rec.arrays else []) for k in ("heard_cell", "heard_step")},
        # With [comms]: each UAV's own maps, own[key][u] (S, rows, cols) encoded as the shared maps, on their scales.
        "own": ({key: [encode_map(rec[f"own_{key}"][:, u], scales[key].hi) for u in range(rec["own_prob"].shape[1])]
                 for key, _ in MAPS} if "own_prob" in rec.arrays else None),
    }


def _scales(recs) -> dict:
    """The colour scale of each map over every record shown, each UAV's own maps included."""
    scales = map_scales(*recs)
    for key, s in scales.items():
        own = [r.arrays[f"own_{key}"] for r in recs if f"own_{key}" in r.arrays]
        if own:
            scales[key] = replace(s, lo=min(s.lo, *(float(a.min()) for a in own)),
                                  hi=max(s.hi, *(float(a.max()) for a in own)))
    return scales


def label_of(rec, i: int, recs) -> str:
    """A record's name on the page: A/B and the method, with the seed and the
    scenario where the records differ in them."""
    text = rec.method
    extra = [f"seed {rec.seed}" if len({r.seed for r in recs}) > 1 else "",
             rec.meta["scenario_name"] if len({r.meta["scenario_name"] for r in recs}) > 1 else ""]
    extra = [e for e in extra if e]
    if extra:
        text += f" ({', '.join(extra)})"
    return text if len(recs) == 1 else f"{chr(ord('A') + i)}: {text}"


#: The most records one page shows side by side.
MAX_RECORDS = 6
#: The viewer's script: these files of static/, joined in one scope (core.js first, viewer.js last: it starts).
SCRIPTS = ("core.js", "scales.js", "draw.js", "layout.js", "timeline.js", "export.js", "viewer.js")
#: Points per side of the lon/lat lattice the viewer interpolates in (bilinear; pyproj at each point).
GEO_LATTICE = 24


def geo_lattice(grid: dict) -> dict | None:
    """Longitude and latitude at a lattice of points over the area, for an area
    with a geographic reference (``area.geo``); None otherwise. Bilinear
    interpolation in it is within 1e-7 degrees of the projection for areas of
    tens of kilometres (``tests/test_viewer_browser.py``)."""
    geo = grid.get("geo")
    if not geo:
        return None
    n = GEO_LATTICE
    ys, xs = np.meshgrid(np.linspace(0, grid["height"], n + 1), np.linspace(0, grid["width"], n + 1), indexing="ij")
    try:
        lon, lat = lon_lat(geo, xs.ravel(), ys.ravel())
    except MissingExtraError:  # no pyproj here: the page shows metres only
        return None
    return {"n": [n, n], "lon": np.round(lon, 9).tolist(), "lat": np.round(lat, 9).tolist(),
            "centre": list(geo["centre"]), "origin": list(geo["origin"])}


def title_of(recs) -> str:
    if len(recs) == 1:
        return f"{recs[0].method} on {recs[0].meta['scenario_name']}, seed {recs[0].seed}"
    return (" vs ".join(r.method for r in recs) + f" on {', '.join(dict.fromkeys(r.meta['scenario_name'] for r in recs))}, "
            "seed " + ", ".join(sorted({str(r.seed) for r in recs})))


def payload(records, labels=None, scale: str = "all", maps: list[str] | None = None) -> dict:
    """The data block of the viewer for 1 to MAX_RECORDS records. ``scale``:
    the colour scales' mode at first ("all", "step" or "log"; each map's can be
    changed on the page); ``maps``: the maps shown at first (default: as many as
    fit at 280 px or more)."""
    import matplotlib
    from matplotlib.colors import to_hex

    from ..plots.mission import LOG_DECADES, SCALE_MODES

    recs = [as_record(r) for r in records]
    if not 1 <= len(recs) <= MAX_RECORDS:
        raise ValueError(f"the viewer shows 1 to {MAX_RECORDS} records side by side, not {len(recs)}")
    if len({json.dumps({k: v for k, v in r.grid.items() if k != "geo"}, sort_keys=True) for r in recs}) > 1:
        raise ValueError("records on different grids cannot be shown side by side")
    if scale not in SCALE_MODES:
        raise ValueError(f"scale {scale!r}: must be one of {', '.join(SCALE_MODES)}")
    if maps is not None and (not maps or set(maps) - {k for k, _ in MAPS}):
        raise ValueError(f"maps {maps}: must be some of {', '.join(k for k, _ in MAPS)}")
    if labels is None:
        labels = [label_of(r, i, recs) for i, r in enumerate(recs)]
    scales = _scales(recs)
    cmap = (matplotlib.colormaps[CMAP](np.linspace(0, 1, 256))[:, :3] * 255).round().astype(int)
    return {
        "format": 1, "title": title_of(recs), "grid": recs[0].grid, "geo": geo_lattice(recs[0].grid),
        "maps": [{"key": k, "title": t, "short": SHORT[k], "lo": scales[k].lo, "hi": scales[k].hi,
                  "gamma": scales[k].gamma, "grid": "fine" if k == "prob" else "mission"} for k, t in MAPS],
        "scale": scale, "log_decades": LOG_DECADES, "maps_shown": list(maps) if maps else None,
        "cmap": cmap.reshape(-1).tolist(), "uav_colours": [to_hex(c) for c in UAV_COLOURS],
        "precision": PRECISION, "runs": [_run(r, lab, scales) for r, lab in zip(recs, labels)],
    }


def _static(name: str) -> str:
    return resources.files(__package__).joinpath("static", name).read_text(encoding="utf-8")


#: What the HTML parser acts on inside a <script> block (``<!--``, ``<script``, ``</``, all starting with ``<``),
#: the characters HTML treats specially, and the line ends JavaScript once did not allow in strings: each
#: written as its JSON escape, which JSON.parse reads back as the same character.
_SCRIPT_ESCAPES = {"<": "\\u003c", ">": "\\u003e", "&": "\\u0026", "\u2028": "\\u2028", "\u2029": "\\u2029"}


def script_json(data) -> str:
    """``data`` as JSON safe to inline in a ``<script type="application/json">``
    block: nothing in it can end the block, open a comment or a script, or
    change how the page parses (every ``<``, ``>``, ``&`` escaped; the JSON
    value is unchanged)."""
    text = json.dumps(data, separators=(",", ":"), allow_nan=False)
    for ch, esc in _SCRIPT_ESCAPES.items():
        text = text.replace(ch, esc)
    return text


def _scripts() -> str:
    """The viewer's script files joined in one strict-mode scope."""
    return '"use strict";\n(function () {\n' + "\n".join(_static(n) for n in SCRIPTS) + "\n})();"


def render_html(records, labels=None, **options) -> str:
    """The viewer page for 1 to 6 records (side by side, in step); ``options``
    go to :func:`payload` (``scale``, ``maps``)."""
    data = payload(records if isinstance(records, (list, tuple)) else [records], labels, **options)
    text = script_json(data)
    page = _static("viewer.html")
    title = html.escape(data["title"], quote=True)
    # Replace the placeholders one at a time, so nothing in the data is mistaken for one.
    head, rest = page.split("/*__CSS__*/", 1)
    mid, tail = rest.split("__DATA__", 1)
    before_js, after_js = tail.split("/*__JS__*/", 1)
    return (head.replace("__TITLE__", title) + _static("viewer.css") + mid + text + before_js
            + _scripts() + after_js)


def write_html(records, path: str | Path, labels=None, **options) -> Path:
    """Write the self-contained viewer; returns its path."""
    return write_text(Path(path), render_html(records, labels, **options))
