"""The replay files a command writes (``--gif``, ``--mp4``, ``--html``):
checked before the long work starts, then written from records."""

from __future__ import annotations

import os
from pathlib import Path

SUFFIXES = {"gif": (".gif",), "mp4": (".mp4",), "html": (".html", ".htm")}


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


def write_outputs(records, gif=None, mp4=None, html=None, fps: float = 6.0, progress=None) -> list[tuple[str, Path]]:
    """Write the replays asked for; returns (kind, path) of each file written.
    ``progress(kind, done, total)`` is called as animation frames are drawn."""
    from .animate import write_gif, write_mp4
    from .html import write_html
    from .record import as_record

    recs = [as_record(r) for r in records]
    done = []
    if html is not None:
        done.append(("html", write_html(recs, html)))
    if gif is not None:
        tick = (lambda d, t: progress("gif", d, t)) if progress else None
        done.append(("gif", write_gif(recs, gif, fps=fps, progress=tick)))
    if mp4 is not None:
        tick = (lambda d, t: progress("mp4", d, t)) if progress else None
        done.append(("mp4", write_mp4(recs, mp4, fps=fps, progress=tick)))
    return done


def describe(kind: str, path: Path) -> str:
    size = Path(path).stat().st_size
    return f"{kind}: {path} ({size / 1e6:.1f} MB)" if size >= 1e5 else f"{kind}: {path} ({size / 1e3:.0f} kB)"
