"""Where the maps of a replay frame go: N records of K maps each on a grid,
the records in columns (a column of maps each) or in rows (a row each), or,
for one map per record (or one record), wrapped; the arrangement with the
largest maps wins. The viewer's layout.js applies the same rule to the window;
the GIF, MP4 and PNG frames apply it to their frame.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..plots.mission import MAPS

#: The maps' keys in the order they are shown and dropped.
MAP_KEYS = tuple(k for k, _ in MAPS)
#: Aliases a user may give for the maps (--maps p,chi).
MAP_ALIASES = {"p": "prob", "prob": "prob", "probability": "prob", "chi": "certainty", "certainty": "certainty",
               "psi": "response", "response": "response"}
#: The smallest map (pixels across) the default set of maps keeps.
MIN_MAP = 280


@dataclass(frozen=True)
class Arrangement:
    kind: str  # "columns", "rows" or "wrapped"
    cols: int
    rows: int
    size: float  # map width, pixels

    def cell(self, record: int, map_index: int, n_records: int, n_maps: int) -> tuple[int, int]:
        """(row, col) of a record's map."""
        if self.kind == "columns":
            return map_index, record
        if self.kind == "rows":
            return record, map_index
        i = record if n_maps == 1 else map_index
        return i // self.cols, i % self.cols


def arrangement(n_records: int, n_maps: int, width: float, height: float, ratio: float = 1.0, *,
                gap: float = 10.0, title: float = 16.0, kind: str = "auto") -> Arrangement:
    """The arrangement giving the largest maps (``ratio`` = height / width of the
    area) in ``width`` x ``height`` pixels, each map with a title line above it."""
    options = []
    if kind != "rows":
        options.append(("columns", n_records, n_maps))
    if kind != "columns":
        options.append(("rows", n_maps, n_records))
    if kind == "auto" and n_maps == 1 and n_records > 2:
        options += [("wrapped", c, math.ceil(n_records / c)) for c in range(2, n_records)]
    if kind == "auto" and n_records == 1 and n_maps > 2:
        options += [("wrapped", c, math.ceil(n_maps / c)) for c in range(2, n_maps)]
    best = None
    for name, cols, rows in options:
        s = min((width - (cols - 1) * gap) / cols, (height - rows * title - (rows - 1) * gap) / rows / ratio)
        if best is None or s > best.size:
            best = Arrangement(name, cols, rows, s)
    return best


def default_maps(n_records: int, width: float = 960, height: float = 620, ratio: float = 1.0) -> list[str]:
    """The maps shown first: p, then chi, then psi, as many as keep each map
    MIN_MAP pixels wide (one at least). For a 1280 x 720 frame or window: all
    three for one or two records, p and chi for three, p alone for four to six."""
    k = 1
    for n in range(2, len(MAP_KEYS) + 1):
        if arrangement(n_records, n, width, height, ratio).size >= MIN_MAP:
            k = n
    return list(MAP_KEYS[:k])


def parse_maps(text: str) -> list[str]:
    """--maps p,chi -> ["prob", "certainty"]; ValueError naming what is wrong."""
    out = []
    for part in (p.strip().lower() for p in text.split(",")):
        if part not in MAP_ALIASES:
            raise ValueError(f"--maps {text!r}: {part!r} is not a map; give some of p, chi, psi "
                             "(or prob, certainty, response), separated by commas")
        if MAP_ALIASES[part] not in out:
            out.append(MAP_ALIASES[part])
    return [k for k in MAP_KEYS if k in out]
