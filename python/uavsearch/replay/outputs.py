"""The replay files a command writes (``--gif``, ``--mp4``, ``--html``,
``--png``, ``--geojson``): checked before the long work starts, then written
from records."""

from __future__ import annotations

import os
from pathlib import Path

SUFFIXES = {"gif": (".gif",), "mp4": (".mp4",), "html": (".html", ".htm"), "png": (".png",),
            "geojson": (".geojson", ".json")}


def check_outputs(**paths: Path | None) -> None:
    """Refuse a replay output before any work: a wrong suffix, a folder that
    cannot be written, or an MP4 without ffmpeg. Raises ``ValueError``."""
    for kind, path in paths.items():
        if path is None:
            continue
        path = Path(path)
        if path.suffix.lower() not in SUFFIXES[kind]:
            raise ValueError(f"--{kind} {path}: the file name must end in {' or '.join(SUFFIXES[kind])}")
        if path.is_dir():
            raise ValueError(f"--{kind} {path}: is a folder; give a file name")
        parent = path.parent
        while not parent.exists():
            parent = parent.parent
        if not os.access(parent, os.W_OK):
            raise ValueError(f"--{kind} {path}: cannot write in {parent}")
    if paths.get("mp4") is not None:
        from .animate import ffmpeg_path

        if ffmpeg_path() is None:
            raise ValueError("--mp4 needs ffmpeg, which is not installed (on Debian: apt-get install ffmpeg); "
                             "--gif and --html need nothing more")


def write_outputs(records, gif=None, mp4=None, html=None, fps: float = 6.0, progress=None, *, png=None, png_at=(),
                  geojson=None, maps=None, scale: str = "all") -> list[tuple[str, Path]]:
    """Write the replays asked for; returns (kind, path) of each file written.
    ``png``/``png_at``: PNG frames at those steps; ``maps``, ``scale``: the maps
    of each record and the colour scales of the frames (and the viewer's first
    view). ``progress(kind, done, total)`` is called as frames are drawn."""
    from .animate import write_gif, write_mp4, write_png
    from .geojson import write_geojson
    from .html import write_html
    from .record import as_record

    recs = [as_record(r) for r in records]
    tick = (lambda kind: (lambda d, t: progress(kind, d, t))) if progress else (lambda kind: None)
    done = []
    if html is not None:
        done.append(("html", write_html(recs, html, scale=scale, maps=maps)))
    if geojson is not None:
        done.append(("geojson", write_geojson(recs, geojson)))
    if png is not None:
        done += [("png", f) for f in write_png(recs, png, list(png_at), maps=maps, scale=scale, progress=tick("png"))]
    if gif is not None:
        done.append(("gif", write_gif(recs, gif, fps=fps, maps=maps, scale=scale, progress=tick("gif"))))
    if mp4 is not None:
        done.append(("mp4", write_mp4(recs, mp4, fps=fps, maps=maps, scale=scale, progress=tick("mp4"))))
    return done


def describe(kind: str, path: Path) -> str:
    size = Path(path).stat().st_size
    return f"{kind}: {path} ({size / 1e6:.1f} MB)" if size >= 1e5 else f"{kind}: {path} ({size / 1e3:.0f} kB)"
