"""GIF, MP4 and PNG frames of replays: one frame per step, drawn by the Fig 11
painter, laid out as the viewer lays out a 1280 x 720 window: the maps of 1 to
6 records on a grid (replay/layout.py), and beside them a panel with the step,
each record's finds and false locks, the colour bars (the kind of each scale
written on it) and the legend.

A frame is 12.8 x 7.2 inches: 1280 x 720 pixels at the default 100 dpi (GIF
and MP4), 2560 x 1440 at 200 dpi (PNG frames). Colour scales are those of the
viewer: over all steps (the default; brightness means the same at every step),
each step's own range, or log, each shared by the records compared.
"""

from __future__ import annotations

import shutil
import textwrap
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Rectangle

from .._core import UavSearchError
from ..files import atomic_path
from ..plots import literal_text
from ..plots.mission import (LAYERS, MAPS, MapPainter, colour_label, legend_handles, map_scales, scale_ticks,
                             step_scales)
from .html import label_of
from .layout import arrangement, default_maps
from .record import as_record

#: The frame, inches (pixels at 100 dpi / 100), and what surrounds the maps, pixels at 100 dpi.
FRAME = (12.8, 7.2)
SIDE, MARGIN, AXIS_Y, AXIS_X, TITLE, GAP = 300, 12, 52, 36, 20, 12
RUN_COLOURS = ("#1f5fbf", "#1e8f3a", "#8e44ad", "#222222", "#b8860b", "#0a8a8a")  # as viewer.js


class ReplayError(UavSearchError, RuntimeError):
    """A replay that cannot be written (no ffmpeg for an MP4, an ffmpeg that
    fails or hangs); the command line exits 1."""

    exit_code = 1


def _frames_of(records) -> list[int]:
    """Steps of the replay: 0 to the longest record's last step."""
    return list(range(max(int(r["step"][-1]) for r in records) + 1))


class ReplayFigure:
    """The figure of a replay; :meth:`show` draws step ``k`` of every record.

    ``maps``: the maps of each record (default: as many as stay 280 px wide in
    the frame, as the viewer chooses); ``scale``: "all", "step" or "log"."""

    @literal_text
    def __init__(self, records, layers=LAYERS, maps=None, scale: str = "all", blit: bool = True):
        self.records = [as_record(r) for r in records]
        if not 1 <= len(self.records) <= 6:
            raise ValueError(f"a replay shows 1 to 6 records side by side, not {len(self.records)}")
        n, g = len(self.records), self.records[0].grid
        ratio = g["height"] / g["width"]
        W, H = FRAME[0] * 100, FRAME[1] * 100
        area_w, area_h = W - SIDE - 2 * MARGIN - AXIS_Y, H - 2 * MARGIN - AXIS_X
        self.keys = list(maps) if maps else default_maps(n, area_w, area_h, ratio)
        k = len(self.keys)
        a = arrangement(n, k, area_w, area_h, ratio, gap=GAP, title=TITLE)
        s, sh = a.size, a.size * ratio
        used_w = a.cols * s + (a.cols - 1) * GAP
        shift = max(0.0, (area_w - used_w) / 2)  # the maps and the side panel, centred together
        x0 = MARGIN + AXIS_Y + shift
        self.fig = Figure(figsize=FRAME, dpi=100)
        self.base = map_scales(*self.records, mode=scale)
        self.scales = step_scales(self.records, 0, self.base)
        self.norms = {key: self.scales[key].norm() for key in self.keys}
        self.painters, taken, placed = [], set(), []
        for r, rec in enumerate(self.records):
            row_painters = []
            for j, key in enumerate(self.keys):
                row, col = a.cell(r, j, n, k)
                left, top = x0 + col * (s + GAP), MARGIN + TITLE + row * (TITLE + sh + GAP)
                ax = self.fig.add_axes((left / W, 1 - (top + sh) / H, s / W, sh / H))
                title = f"\u2007\u2007{label_of(rec, r, self.records)} \u00b7 {dict(MAPS)[key].split(' (')[0]}"
                p = MapPainter(ax, rec, key, self.scales[key], layers, title=title, fontsize=11, loc="left", step=False)
                p.image.set_norm(self.norms[key])
                self.fig.patches.append(Rectangle(((left + 1) / W, 1 - (top - 5) / H), 10 / W, 10 / H,
                                                  transform=self.fig.transFigure, color=RUN_COLOURS[r % 6]))
                _scale_bar(ax, g["width"])
                row_painters.append(p)
                taken.add((row, col))
                placed.append((ax, row, col))
            self.painters.append(row_painters)
        for ax, row, col in placed:  # tick labels on the outer edges only
            ax.tick_params(labelsize=9)
            if col != 0:
                ax.set_ylabel("")
                ax.tick_params(labelleft=False)
            if (row + 1, col) in taken:
                ax.set_xlabel("")
                ax.tick_params(labelbottom=False)
            if (row, col + 1) in taken:  # the right end's label would run into the next map's 0
                ax.set_xticks([t for t in ax.get_xticks() if 0 <= t < 0.97 * g["width"]])
        self._side(W, H, x0 + used_w + 2 * MARGIN)
        self.canvas = FigureCanvasAgg(self.fig)
        # What changes from frame to frame: drawn over a cached background (blit), the rest drawn once.
        self.blit, self._background, self._dpi = blit, None, None
        self.dynamic = [(ax, sorted([*ax.images, *ax.lines, *ax.texts], key=lambda a: a.get_zorder()), list(ax.spines.values()))
                        for ax, _, _ in placed]
        self.fig_dynamic = [self.step_text, *self.status] + ([b.ax for b in self.bars.values()] if scale == "step" else [])

    def _side(self, W: float, H: float, left: float) -> None:
        """The panel right of the maps (from ``left`` pixels): step, records, colour bars, legend."""
        x = left / W
        rec0 = self.records[0]
        names = ", ".join(dict.fromkeys(r.meta["scenario_name"] for r in self.records))
        seeds = ", ".join(dict.fromkeys(str(r.seed) for r in self.records))
        self.fig.text(x, 1 - 14 / H, f"{names}, seed {seeds}", fontsize=12, va="top", color="0.35")
        self.step_text = self.fig.text(x, 1 - 34 / H, "", fontsize=18, weight="bold", va="top")
        self.status = []
        y = 70
        for r, rec in enumerate(self.records):
            self.fig.patches.append(Rectangle((x, 1 - (y + 11) / H), 10 / W, 10 / H, transform=self.fig.transFigure,
                                              color=RUN_COLOURS[r % 6]))
            self.fig.text(x + 15 / W, 1 - y / H, label_of(rec, r, self.records), fontsize=11, weight="bold", va="top")
            self.status.append(self.fig.text(x + 15 / W, 1 - (y + 17) / H, "", fontsize=10, va="top", color="0.25"))
            y += 40
        self.bars = {}
        y += 4
        for key in self.keys:
            cax = self.fig.add_axes((x, 1 - (y + 30) / H, (SIDE - 30) / W, 13 / H))
            painter = next(p for p in self.painters[0] if p.key == key)
            self.bars[key] = self.fig.colorbar(painter.image, cax=cax, orientation="horizontal")
            self.bars[key].ax.tick_params(labelsize=9)
            self.bars[key].ax.set_title(dict(MAPS)[key], fontsize=10, loc="left", pad=3)
            self.bars[key].ax.xaxis.set_label_position("bottom")
            y += 80
        self._update_bars()
        n_u = max(rec.uav_xy().shape[1] for rec in self.records)
        self.fig.legend(handles=legend_handles(n_u, {"planned", "targets", "alarms"}), loc="upper left",
                        bbox_to_anchor=(x - 6 / W, 1 - (y - 6) / H), fontsize=10, frameon=False, ncol=1,
                        handlelength=1.6, borderaxespad=0)

    def _update_bars(self) -> None:
        for key, cb in self.bars.items():
            s = self.scales[key]
            cb.set_ticks(scale_ticks(s))
            cb.set_label("\n".join(textwrap.wrap(colour_label("", s), 50)), fontsize=9)

    def show(self, k: int) -> None:
        new = step_scales(self.records, k, self.base)
        if any(new[key] != self.scales[key] for key in self.keys):
            self.scales = new
            for key in self.keys:
                fresh = new[key].norm()
                self.norms[key].vmin, self.norms[key].vmax = fresh.vmin, fresh.vmax
            self._update_bars()
        for rec, row, text in zip(self.records, self.painters, self.status):
            i = min(k, len(rec) - 1)
            for p in row:
                p.show(i)
            found = int(rec["found"][i])
            locks = int((rec["false_locks"][: i + 1] >= 0).sum())
            at = [f for f in rec.found_step if f is not None and f <= int(rec["step"][i])]
            ended = f"; ended at step {int(rec['step'][-1])}" if k > int(rec["step"][-1]) else ""
            text.set_text(f"{found} of {len(rec.found_step)} found" + (f" (step {', '.join(map(str, at))})" if at else "")
                          + f", {locks} false lock{'s' if locks != 1 else ''}{ended}")
        self.step_text.set_text(f"step {k} of {_frames_of(self.records)[-1]}")

    def rgb(self, dpi: int) -> np.ndarray:
        """The current frame as an (H, W, 3) uint8 image. With ``blit``, what
        stays the same (axes, ticks, labels, legend) is drawn once and kept."""
        if not self.blit:
            self.fig.set_dpi(dpi)
            self.canvas.draw()
            return np.asarray(self.canvas.buffer_rgba())[..., :3].copy()
        if self._background is None or dpi != self._dpi:
            for artist in self._animated():
                artist.set_animated(True)
            self.fig.set_dpi(dpi)
            self.canvas.draw()
            self._background, self._dpi = self.canvas.copy_from_bbox(self.fig.bbox), dpi
        self.canvas.restore_region(self._background)
        for ax, artists, spines in self.dynamic:
            for a in (*artists, *spines):
                ax.draw_artist(a)
        for a in self.fig_dynamic:
            self.fig.draw_artist(a)
        return np.asarray(self.canvas.buffer_rgba())[..., :3].copy()

    def _animated(self):
        for _, artists, _ in self.dynamic:
            yield from artists
        yield from self.fig_dynamic


def _scale_bar(ax, width: float) -> None:
    """A white bar of a round length, bottom left, its length above it."""
    from matplotlib.patheffects import withStroke

    raw = width / 4
    p = 10 ** np.floor(np.log10(raw))
    length = next(k * p for k in (5, 2, 1) if k * p <= raw)
    text = f"{length / 1000:g} km" if length >= 1000 else f"{length:g} m"
    x0, y0 = 0.03 * width, 0.035 * width
    ax.plot([x0, x0 + length], [y0, y0], color="white", lw=3, solid_capstyle="butt", zorder=5,
            path_effects=[withStroke(linewidth=5, foreground=(0, 0, 0, 0.6))])
    ax.text(x0, y0 + 0.02 * width, text, color="white", fontsize=9, weight="bold", zorder=5,
            path_effects=[withStroke(linewidth=2.5, foreground=(0, 0, 0, 0.7))])


def frame_figure(records, step: int | None = None, layers=LAYERS, maps=None, scale: str = "all") -> Figure:
    """One frame of a replay as a figure: step ``step`` (default: the last) of
    one record, or of several side by side."""
    rf = ReplayFigure(_as_list(records), layers, maps, scale, blit=False)
    rf.show(_frames_of(rf.records)[-1] if step is None else int(step))
    return rf.fig


def write_png(records, path: str | Path, steps, *, dpi: int = 200, layers=LAYERS, maps=None, scale: str = "all",
              progress=None) -> list[Path]:
    """PNG frames at ``steps`` (2560 x 1440 at the default 200 dpi): ``path``
    itself for one step, ``path`` with ``-stepK`` before its suffix for several."""
    from PIL import Image

    rf = ReplayFigure(_as_list(records), layers, maps, scale)
    path, last, out = Path(path), _frames_of(rf.records)[-1], []
    for n, k in enumerate(steps):
        if not 0 <= int(k) <= last:
            raise ValueError(f"step {k} is not in the replay (steps 0 to {last})")
        rf.show(int(k))
        target = path if len(steps) == 1 else path.with_name(f"{path.stem}-step{int(k)}{path.suffix}")
        Image.fromarray(rf.rgb(dpi)).save(_out(target), format="PNG", optimize=True)
        out.append(target)
        if progress:
            progress(n + 1, len(steps))
    return out


def write_gif(records, path: str | Path, *, fps: float = 6, dpi: int = 100, layers=LAYERS, maps=None, scale: str = "all",
              progress=None) -> Path:
    """An animated GIF of one record or of several side by side, in step (1280 x 720 at the default 100 dpi)."""
    from PIL import Image

    rf = ReplayFigure(_as_list(records), layers, maps, scale)
    palette = _palette()
    frames = []
    steps = _frames_of(rf.records)
    for n, k in enumerate(steps):
        rf.show(k)
        frames.append(Image.fromarray(rf.rgb(dpi)).quantize(palette=palette, dither=Image.Dither.NONE))
        if progress:
            progress(n + 1, len(steps))
    hold = [1000.0 / fps] * len(frames)
    hold[-1] = 2500.0  # rest on the last frame before the loop starts again
    path = _out(path)
    with atomic_path(path) as tmp:
        frames[0].save(tmp, format="GIF", save_all=True, append_images=frames[1:], duration=hold, loop=0,
                       optimize=False)
    return path


def _palette():
    """One palette for every frame: the colour map, the UAV, record and marker colours, greys."""
    import matplotlib
    from matplotlib.colors import to_rgb
    from PIL import Image

    from ..plots.mission import CMAP, UAV_COLOURS

    cmap = matplotlib.colormaps[CMAP](np.linspace(0, 1, 160))[:, :3]
    marks = [to_rgb(c) for c in (*UAV_COLOURS, *RUN_COLOURS, "gold", "red", "white", "black")]
    greys = np.linspace(0, 1, 256 - len(cmap) - len(marks))[:, None].repeat(3, axis=1)
    colours = (np.vstack([cmap, marks, greys]) * 255).round().astype(np.uint8)
    pal = Image.new("P", (1, 1))
    pal.putpalette(colours.reshape(-1).tolist())
    return pal


def ffmpeg_path() -> str | None:
    """The ffmpeg that matplotlib would use, if it is installed."""
    import matplotlib

    return shutil.which(matplotlib.rcParams["animation.ffmpeg_path"]) or shutil.which("ffmpeg")


#: Seconds ffmpeg may take to accept a frame or to finish the file before it is stopped.
FFMPEG_TIMEOUT_S = 120.0


def write_mp4(records, path: str | Path, *, fps: float = 6, dpi: int = 100, layers=LAYERS, maps=None, scale: str = "all",
              progress=None, timeout: float = FFMPEG_TIMEOUT_S) -> Path:
    """An H.264 MP4 of one record or of several side by side (1280 x 720 at the
    default 100 dpi); needs ffmpeg.

    Frames are piped to ffmpeg; an ffmpeg that accepts no frame (or does not
    finish) for ``timeout`` seconds is stopped and the replay is a
    :class:`ReplayError`. The file is written atomically."""
    exe = ffmpeg_path()
    if exe is None:
        raise ReplayError("--mp4 needs ffmpeg, which is not installed (on Debian: apt-get install ffmpeg); "
                          "--gif and --html need nothing more")
    rf = ReplayFigure(_as_list(records), layers, maps, scale)
    path = _out(path)
    steps = _frames_of(rf.records)
    with atomic_path(path) as tmp:
        pipe = None
        try:
            for n, k in enumerate(steps):
                rf.show(k)
                frame = rf.rgb(dpi)
                if pipe is None:
                    pipe = _FFmpeg(exe, tmp, frame.shape, fps, timeout)
                pipe.write(frame)
                if progress:
                    progress(n + 1, len(steps))
            if pipe is not None:
                pipe.finish()
        finally:
            if pipe is not None:
                pipe.stop()
    return path


class _FFmpeg:
    """ffmpeg reading raw RGB frames on its stdin, watched: a write or the end
    that takes longer than ``timeout`` seconds kills it (ReplayError)."""

    def __init__(self, exe: str, out: Path, shape, fps: float, timeout: float):
        import subprocess
        import tempfile
        import threading

        h, w = int(shape[0]), int(shape[1])
        self.shape, self.timeout, self.killed = tuple(shape), float(timeout), False
        self.log = tempfile.TemporaryFile()
        cmd = [exe, "-nostdin", "-hide_banner", "-loglevel", "error", "-y", "-f", "rawvideo", "-pix_fmt", "rgb24",
               "-s", f"{w}x{h}", "-framerate", f"{fps}", "-i", "pipe:0", "-vcodec", "libx264", "-pix_fmt", "yuv420p",
               "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-f", "mp4", str(out)]
        try:
            # A session of its own: stopping it stops whatever it started too (a wrapper script's children).
            self.proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.DEVNULL, stderr=self.log,
                                         start_new_session=True)
        except OSError as e:
            raise ReplayError(f"--mp4: cannot start ffmpeg ({exe}): {e.strerror or e}") from None
        self.busy_since: float | None = None
        self.done = threading.Event()
        self.watch = threading.Thread(target=self._watch, daemon=True)
        self.watch.start()

    def _watch(self) -> None:
        import time

        while not self.done.wait(0.1):
            t = self.busy_since
            if t is not None and time.monotonic() - t > self.timeout:
                self.killed = True
                self._kill()
                return

    def _kill(self) -> None:
        import os
        import signal

        try:
            os.killpg(self.proc.pid, signal.SIGKILL)
        except (ProcessLookupError, PermissionError):
            pass

    def _failed(self, what: str) -> ReplayError:
        if self.killed:
            return ReplayError(f"--mp4: ffmpeg did not {what} within {self.timeout:.0f} s and was stopped")
        self.log.seek(0)
        last = [ln for ln in self.log.read().decode("utf-8", "replace").splitlines() if ln.strip()][-1:]
        return ReplayError(f"--mp4: ffmpeg failed (exit {self.proc.poll()})" + (f": {last[0][:200]}" if last else ""))

    def write(self, frame: np.ndarray) -> None:
        import time

        if frame.shape != self.shape:
            raise ReplayError(f"--mp4: a frame of shape {frame.shape} after frames of {self.shape}")
        self.busy_since = time.monotonic()
        try:
            self.proc.stdin.write(np.ascontiguousarray(frame, dtype=np.uint8).tobytes())
        except (BrokenPipeError, OSError, ValueError):
            raise self._failed("take a frame") from None
        finally:
            self.busy_since = None

    def finish(self) -> None:
        import subprocess
        import time

        self.busy_since = time.monotonic()
        try:
            self.proc.stdin.close()
            code = self.proc.wait(timeout=self.timeout)
        except (BrokenPipeError, OSError):
            code = self.proc.wait(timeout=self.timeout)
        except subprocess.TimeoutExpired:
            self.killed = True
            self._kill()
            raise self._failed("finish the file") from None
        if code != 0:
            raise self._failed("finish the file")

    def stop(self) -> None:
        """Stop the watch and the process (if it still runs)."""
        self.done.set()
        if self.proc.poll() is None:
            self._kill()  # the session: ffmpeg, or a wrapper and what it started
        self.proc.wait()
        self.log.close()


def _as_list(records) -> list:
    return list(records) if isinstance(records, (list, tuple)) else [records]


def _out(path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    return path
