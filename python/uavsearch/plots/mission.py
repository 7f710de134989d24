"""Pictures of one mission in the style of Fig 11: the three maps with the UAV
paths, the planned paths, the targets, the alarms and the false locks, at
chosen steps. The same painter draws the frames of the GIF and MP4 replays.

Every function returns a matplotlib ``Figure`` (created without pyplot, so no
backend is chosen here and nothing is left open); give ``path`` to save it too.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from matplotlib.colors import LogNorm, Normalize, PowerNorm
from matplotlib.figure import Figure

from . import literal_text
from matplotlib.lines import Line2D

UAV_COLOURS = ("tab:red", "tab:orange", "tab:pink", "tab:cyan", "tab:olive", "tab:purple", "tab:brown", "tab:gray")
MAPS = (("prob", "probability p (Eq 10-13)"), ("certainty", "certainty \u03c7 (Eq 14-15)"),
        ("response", "detection response \u03c8 (Eq 16-18)"))
#: What a frame can show besides the map.
LAYERS = ("paths", "planned", "targets", "alarms")
#: Colour-scale exponent per map (value -> ((v - lo) / (hi - lo)) ** gamma). The
#: probability map spends most of a mission two orders of magnitude below its
#: peak (a target about to be locked), so it is drawn on a square-root scale.
GAMMA = {"prob": 0.5, "certainty": 1.0, "response": 1.0}
CMAP = "viridis"


#: How a colour scale spans a map: over all steps (the default: brightness means
#: the same at every step), each step's own range (the shape at that step), or
#: log10 over LOG_DECADES decades below the top of all steps (the faint tails).
SCALE_MODES = ("all", "step", "log")
LOG_DECADES = 4
CURVES = {1.0: "linear", 0.5: "square root"}


@dataclass(frozen=True)
class Scale:
    """One colour scale of a map (shared by all records compared): from ``lo``
    to ``hi``, with the exponent ``gamma`` ("all" and "step"), or log10 from
    ``hi * 10**-LOG_DECADES`` to ``hi`` ("log"). ``hi == lo``: the map is constant."""

    lo: float
    hi: float
    gamma: float = 1.0
    mode: str = "all"

    @property
    def constant(self) -> bool:
        return not self.hi > self.lo

    @property
    def floor(self) -> float:
        """The bottom of a log scale (values at or below it take the bottom colour)."""
        return self.hi * 10.0**-LOG_DECADES

    @property
    def log(self) -> bool:
        return self.mode == "log" and self.hi > 0 and not self.constant

    def norm(self):
        if self.constant:
            return Normalize(self.lo, self.lo + 1.0, clip=True)  # every value at the bottom colour
        if self.log:
            return LogNorm(self.floor, self.hi, clip=True)
        if self.gamma == 1.0:
            return Normalize(self.lo, self.hi, clip=True)
        return PowerNorm(self.gamma, self.lo, self.hi, clip=True)

    def kind(self, short: str = "") -> str:
        """What the scale is, as written on its colour bar."""
        when = "this step" if self.mode == "step" else "every step"
        if self.constant:
            return f"{short + ' ' if short else ''}= {self.lo:g} at {when}"
        if self.log:
            return f"log10, {LOG_DECADES} decades below the top of all steps"
        curve = CURVES.get(self.gamma, f"power {self.gamma:g}")
        return f"{curve}, " + ("this step's range" if self.mode == "step" else "over all steps")

    def at(self, lo: float, hi: float) -> "Scale":
        """The same kind of scale on another range (a step's own)."""
        return Scale(float(lo), float(hi), self.gamma, self.mode)


def map_scales(*records, mode: str = "all") -> dict[str, Scale]:
    """The colour scale of each map: from 0 (or the lowest value) to the largest
    value over every frame of every record given (``mode`` "step": move it to
    each step's range with :func:`step_scales`)."""
    if mode not in SCALE_MODES:
        raise ValueError(f"scale {mode!r}: must be one of {', '.join(SCALE_MODES)}")
    out = {}
    for key, _ in MAPS:
        lo = min(r.map_range(key)[0] for r in records)
        hi = max(r.map_range(key)[1] for r in records)
        out[key] = Scale(lo, hi, GAMMA[key], mode)
    return out


def step_scales(records, step: int, scales: dict[str, Scale]) -> dict[str, Scale]:
    """The scales at ``step``: each "step" scale moved to the range of that
    step's maps over the records (a record that ended early: its last step)."""
    out = dict(scales)
    for key, s in scales.items():
        if s.mode == "step":
            frames = [r[key][min(step, len(r) - 1)] for r in records]
            out[key] = s.at(min(0.0, min(float(f.min()) for f in frames)), max(float(f.max()) for f in frames))
    return out


def colour_map():
    """The maps' colour map; a value off a log scale (0 or below its floor) takes the bottom colour."""
    import matplotlib

    base = matplotlib.colormaps[CMAP]
    return base.with_extremes(bad=base(0.0), under=base(0.0))


def default_steps(source) -> list[int]:
    """The paper's k = 1, 19, 40 where the mission ran that long, and always the last step."""
    n = source.steps_run
    if n >= 40:
        return sorted({1, 19, 40, n})
    return sorted({1, max(1, n // 2), n})


class MapPainter:
    """One map of a record on one Axes. Built once; :meth:`show` moves it to
    any frame by changing the artists' data (fast enough for animations)."""

    def __init__(self, ax, record, key: str, scale: Scale, layers=LAYERS, title: str | None = None, *,
                 fontsize: float = 9, loc: str = "center", step: bool = True):
        g = record.grid
        self.ax, self.record, self.key, self.layers = ax, record, key, set(layers)
        self.title = title if title is not None else dict(MAPS)[key]
        self.title_style = {"fontsize": fontsize, "loc": loc}
        self.title_step = step
        self.xy = record.uav_xy()
        extent = (0, g["width"], 0, g["height"])
        self.image = ax.imshow(record[key][0], origin="lower", extent=extent, cmap=colour_map(), norm=scale.norm(),
                               interpolation="nearest")
        self.paths, self.planned, self.heads = [], [], []
        for u in range(self.xy.shape[1]):
            c = UAV_COLOURS[u % len(UAV_COLOURS)]
            self.paths.append(ax.plot([], [], "-", color=c, lw=1.5)[0])
            self.planned.append(ax.plot([], [], "--", color=c, lw=1.1, alpha=0.95)[0])
            self.heads.append(ax.plot([], [], "^", color=c, ms=8, mec="white", mew=0.8)[0])
        self.alarms = ax.plot([], [], "s", ms=4.5, mfc="none", mec="white", mew=0.9, ls="none")[0]
        self.false_locks = ax.plot([], [], "X", ms=9, color="red", mec="white", mew=0.8, ls="none")[0]
        self.unfound = ax.plot([], [], "*", ms=13, mfc="none", mec="white", mew=1.3, ls="none")[0]
        self.found = ax.plot([], [], "*", ms=14, color="gold", mec="black", mew=0.9, ls="none")[0]
        draw_mask(ax, g)
        ax.set_xlim(0, g["width"])
        ax.set_ylim(0, g["height"])
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")

    def show(self, i: int) -> list:
        """Draw frame ``i`` (step ``record['step'][i]``); returns the artists changed."""
        rec, xy, on = self.record, self.xy, self.layers
        k = int(rec["step"][i])
        self.image.set_data(rec[self.key][i])
        for u in range(xy.shape[1]):
            seen = xy[: i + 1, u] if "paths" in on else xy[:0, u]
            self.paths[u].set_data(seen[:, 0], seen[:, 1])
            self.heads[u].set_data([xy[i, u, 0]], [xy[i, u, 1]])
            cells = rec["planned"][i, u]
            cells = cells[cells >= 0]
            if "planned" in on and len(cells) and i > 0:
                p = np.vstack([xy[i - 1, u], rec.cell_xy(cells)])
                self.planned[u].set_data(p[:, 0], p[:, 1])
            else:
                self.planned[u].set_data([], [])
        if "alarms" in on:
            a = rec.cell_xy(rec["alarms"][i][rec["alarms"][i] >= 0])
            fl = rec["false_locks"][: i + 1]
            f = rec.cell_xy(fl[fl >= 0])
        else:
            a = f = np.zeros((0, 2))
        self.alarms.set_data(a[:, 0], a[:, 1])
        self.false_locks.set_data(f[:, 0], f[:, 1])
        t = rec["targets"][i] if "targets" in on else np.zeros((0, 2))
        hit = np.array(rec.found_by(k)[: len(t)], dtype=bool)
        self.found.set_data(t[hit, 0], t[hit, 1])
        self.unfound.set_data(t[~hit, 0], t[~hit, 1])
        self.ax.set_title(f"{self.title}, k = {k}" if self.title_step else self.title, **self.title_style)
        return [self.image, *self.paths, *self.planned, *self.heads, self.alarms, self.false_locks, self.found,
                self.unfound]


def draw_mask(ax, grid: dict) -> None:
    """Grey the masked mission cells (outside area.boundary or inside a no-fly
    zone) of a record's grid; nothing when every cell is free."""
    masked = grid.get("masked") or []
    if not masked:
        return
    rgba = np.zeros((grid["ny"], grid["nx"], 4))
    rgba.reshape(-1, 4)[np.asarray(masked)] = (0.6, 0.6, 0.6, 0.92)
    ax.imshow(rgba, origin="lower", extent=(0, grid["width"], 0, grid["height"]), interpolation="nearest", zorder=1.5)


def legend_handles(n_uavs: int, layers=LAYERS) -> list:
    """Legend entries for the UAVs, their plans, the targets, alarms and false locks."""
    h = [Line2D([], [], color=UAV_COLOURS[u % len(UAV_COLOURS)], marker="^", mec="white", label=f"UAV {u}")
         for u in range(n_uavs)]
    if "planned" in layers:
        h.append(Line2D([], [], color="0.3", ls="--", label="planned path"))
    if "targets" in layers:
        h.append(Line2D([], [], marker="*", ms=12, mfc="none", mec="0.2", ls="none", label="target, not found"))
        h.append(Line2D([], [], marker="*", ms=12, color="gold", mec="black", ls="none", label="target, found"))
    if "alarms" in layers:
        h.append(Line2D([], [], marker="s", ms=5, mfc="none", mec="0.2", ls="none", label="alarm (this step)"))
        h.append(Line2D([], [], marker="X", ms=8, color="red", ls="none", label="false lock (so far)"))
    return h


@literal_text
def plot_mission(source, path: str | Path | None = None, steps: list[int] | None = None, *, axes=None,
                 layers=LAYERS, dpi: int = 100) -> Figure:
    """Fig 11: rows are the three maps (one colour scale per row, over the whole
    mission), columns the chosen steps (default: 1, 19, 40 and the last step).

    ``source`` is a record (``uavsearch.replay.Record`` or a path to one) or a
    ``MissionResult`` run with ``record=True``. ``axes`` (3 x len(steps)) draws
    into an existing figure.
    """
    from ..replay.record import as_record

    rec = as_record(source)
    wanted = steps or default_steps(rec)
    steps = [k for k in wanted if k in set(rec["step"].tolist())]
    if not steps:
        raise ValueError(f"none of the steps {wanted} is in the record (steps 0 to {rec.steps_run})")
    if axes is None:
        fig = Figure(figsize=(3.9 * len(steps) + 2.2, 11.2), layout="constrained")
        axes = fig.subplots(3, len(steps), squeeze=False)
    else:
        axes = np.asarray(axes).reshape(3, len(steps))
        fig = axes[0, 0].figure
    scales = map_scales(rec)
    for i, (key, _) in enumerate(MAPS):
        for j, k in enumerate(steps):
            painter = MapPainter(axes[i, j], rec, key, scales[key], layers)
            painter.show(rec.index(k))
        colorbar(fig, painter.image, scales[key], ax=list(axes[i, :]), shrink=0.85, label=dict(MAPS)[key])
    fig.suptitle(title_of(rec))
    fig.legend(handles=legend_handles(rec.uav_xy().shape[1], layers), loc="outside lower center",
               ncol=min(9, rec.uav_xy().shape[1] + 5), fontsize=9)
    if path is not None:
        _save(fig, path, dpi)
    return fig


@literal_text
def plot_map(source, step: int | None = None, key: str = "prob", *, ax=None, layers=LAYERS) -> Figure:
    """One map of a record at one step (default: the last), with the mission drawn on it."""
    from ..replay.record import as_record

    rec = as_record(source)
    if ax is None:
        fig = Figure(figsize=(5.6, 4.6), layout="constrained")
        ax = fig.subplots()
    fig = ax.figure
    painter = MapPainter(ax, rec, key, map_scales(rec)[key], layers)
    painter.show(rec.index(rec.steps_run if step is None else step))
    colorbar(fig, painter.image, map_scales(rec)[key], ax=ax, shrink=0.85, label=dict(MAPS)[key])
    return fig


def scale_ticks(scale: Scale) -> list[float]:
    """Round ticks inside a scale (none crowding its ends): decades on a log scale."""
    from matplotlib.ticker import MaxNLocator

    if scale.constant:
        return [scale.lo]
    if scale.log:
        e0, e1 = np.ceil(np.log10(scale.floor) - 1e-9), np.floor(np.log10(scale.hi) + 1e-9)
        return [float(10.0**e) for e in np.arange(e0, e1 + 1)]
    ticks = MaxNLocator(5).tick_values(scale.lo, scale.hi)
    ticks = ticks[(ticks >= scale.lo) & (ticks <= scale.hi)]
    if scale.gamma != 1.0:  # a power scale squeezes the low ticks: keep the upper ones and 0
        ticks = [t for t in ticks if t == scale.lo or ((t - scale.lo) / (scale.hi - scale.lo)) ** scale.gamma > 0.3]
    return [float(t) for t in ticks]


def colour_label(name: str, scale: Scale) -> str:
    """A colour bar's label: the map's name and the kind of its scale."""
    return f"{name}\n{scale.kind()}" if name else scale.kind()


def colorbar(fig: Figure, image, scale: Scale, label: str = "", **kw):
    """A colour bar with round ticks inside the scale, labelled with the map and
    the kind of scale (linear, square root or log; over all steps or this step's)."""
    return fig.colorbar(image, ticks=scale_ticks(scale), label=colour_label(label, scale), **kw)


def title_of(rec) -> str:
    """Method, scenario, seed and when each target was found."""
    found = ", ".join(f"target {j} {'not found' if f is None else f'found at step {f}'}"
                      for j, f in enumerate(rec.found_step))
    return f"{rec.method} on {rec.meta['scenario_name']}, seed {rec.seed}: {found}"


def _save(fig: Figure, path: str | Path, dpi: int) -> Path:
    from ..files import save_figure

    return save_figure(fig, path, dpi=dpi)


def save_record(result, path: str | Path) -> Path:
    """Write a mission run with ``record=True`` to a record file (see :mod:`uavsearch.replay`)."""
    return result.record().save(path)
