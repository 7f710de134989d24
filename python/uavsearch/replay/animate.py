"""GIF and MP4 replays: one frame per step, the three maps of each record in a
row (two records: two rows, in step), drawn by the Fig 11 painter.

The colour scale of each map is fixed over all frames (and shared by the two
records of a comparison), so that brightness means the same at every step.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from ..plots import literal_text
from ..plots.mission import LAYERS, MAPS, MapPainter, colorbar, legend_handles, map_scales
from .._core import UavSearchError
from .record import as_record


class ReplayError(UavSearchError, RuntimeError):
    """A replay that cannot be written (no ffmpeg for an MP4, an ffmpeg that
    fails or hangs); the command line exits 1."""

    exit_code = 1


def _frames_of(records) -> list[int]:
    """Steps of the replay: 0 to the longest record's last step."""
    return list(range(max(int(r["step"][-1]) for r in records) + 1))


class ReplayFigure:
    """The figure of a replay; :meth:`show` draws step ``k`` of every record."""

    @literal_text
    def __init__(self, records, layers=LAYERS, width: float = 13.5):
        self.records = [as_record(r) for r in records]
        n = len(self.records)
        self.fig = Figure(figsize=(width, 4.0 * n + 1.1), layout="constrained")
        axes = self.fig.subplots(n, len(MAPS), squeeze=False)
        scales = map_scales(*self.records)
        self.painters = []
        for r, rec in enumerate(self.records):
            row = [MapPainter(axes[r, j], rec, key, scales[key], layers, title=f"{rec.method}: {title.split(' (')[0]}")
                   for j, (key, title) in enumerate(MAPS)]
            self.painters.append(row)
        for j, (key, title) in enumerate(MAPS):
            colorbar(self.fig, self.painters[-1][j].image, scales[key], ax=list(axes[:, j]), location="right",
                     shrink=0.8, aspect=25 * n, pad=0.01, label=title.split(" (")[0])
        n_u = max(rec.uav_xy().shape[1] for rec in self.records)
        self.fig.legend(handles=legend_handles(n_u, layers), loc="outside lower center", ncol=min(9, n_u + 5),
                        fontsize=8)
        self.title = self.fig.suptitle("")
        self.canvas = FigureCanvasAgg(self.fig)
        self._laid_out = False

    def show(self, k: int) -> None:
        parts = []
        for rec, row in zip(self.records, self.painters):
            i = min(k, len(rec) - 1)
            for p in row:
                p.show(i)
            found = int(rec["found"][i])
            ended = f", ended at step {int(rec['step'][i])}" if k > int(rec["step"][-1]) else ""
            parts.append(f"{rec.method}: {found} of {len(rec.found_step)} found, "
                         f"{int((rec['false_locks'][: i + 1] >= 0).sum())} false locks{ended}")
        rec0 = self.records[0]
        self.title.set_text(f"{rec0.meta['scenario_name']}, seed {rec0.seed}, step {k}    " + "    ".join(parts))

    def rgb(self, dpi: int) -> np.ndarray:
        """The current frame as an (H, W, 3) uint8 image."""
        self.fig.set_dpi(dpi)
        self.canvas.draw()
        if not self._laid_out:  # lay out once (on the first frame), not at every frame
            self.fig.set_layout_engine("none")
            self._laid_out = True
        return np.asarray(self.canvas.buffer_rgba())[..., :3].copy()


def frame_figure(records, step: int | None = None, layers=LAYERS) -> Figure:
    """One frame of a replay as a figure: step ``step`` (default: the last) of
    one record, or of several side by side."""
    rf = ReplayFigure(_as_list(records), layers)
    rf.show(_frames_of(rf.records)[-1] if step is None else int(step))
    return rf.fig


def write_gif(records, path: str | Path, *, fps: float = 6, dpi: int = 72, layers=LAYERS, progress=None) -> Path:
    """An animated GIF of one record or of several side by side (rows), in step."""
    from PIL import Image

    rf = ReplayFigure(_as_list(records), layers)
    path = _out(path)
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
    from ..files import atomic_path

    with atomic_path(path) as tmp:
        frames[0].save(tmp, format="GIF", save_all=True, append_images=frames[1:], duration=hold, loop=0,
                       optimize=False)
    return path


def _palette():
    """One palette for every frame: the colour map, the UAV and marker colours, greys."""
    import matplotlib
    from matplotlib.colors import to_rgb
    from PIL import Image

    from ..plots.mission import CMAP, UAV_COLOURS

    cmap = matplotlib.colormaps[CMAP](np.linspace(0, 1, 176))[:, :3]
    marks = [to_rgb(c) for c in (*UAV_COLOURS, "gold", "red", "white", "black")]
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


def write_mp4(records, path: str | Path, *, fps: float = 6, dpi: int = 100, layers=LAYERS, progress=None,
              timeout: float = FFMPEG_TIMEOUT_S) -> Path:
    """An H.264 MP4 of one record or of several side by side; needs ffmpeg.

    Frames are piped to ffmpeg; an ffmpeg that accepts no frame (or does not
    finish) for ``timeout`` seconds is stopped and the replay is a
    :class:`ReplayError`. The file is written atomically."""
    from ..files import atomic_path

    exe = ffmpeg_path()
    if exe is None:
        raise ReplayError("--mp4 needs ffmpeg, which is not installed (on Debian: apt-get install ffmpeg); "
                          "--gif and --html need nothing more")
    rf = ReplayFigure(_as_list(records), layers)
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
