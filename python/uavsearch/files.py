"""The files the tool writes and reads, under three rules:

- every output is written atomically: to a temporary name in the same folder,
  then renamed over the target (``os.replace``), so that a reader never sees
  half a file, and a failure (a full disk, an error, Ctrl-C) leaves the old
  file or none; temporary files and folders left by a killed process
  (``kill -9``) are removed the next time that output is written;
- every input is read with a size limit, and only from a regular file (not
  ``/dev/zero``, a FIFO or a folder);
- a default output name made from user text (a scenario name, a method) is
  sanitised (:func:`safe_name`), so that it never leaves the folder given.
"""

from __future__ import annotations

import hashlib
import os
import re
import secrets
import shutil
import socket
import stat
import time
import unicodedata
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from .errors import InputError

#: The mark of a temporary output: ``.NAME.HOST-PID-RANDOM.partial[SUFFIX]``.
PARTIAL = ".partial"
#: A temporary output older than this is removed whoever made it (a week).
STALE_S = 7 * 24 * 3600.0

MiB = 1 << 20
#: Size limits of the files the tool reads (bytes).
LIMITS = {"toml": 16 * MiB, "geojson": 256 * MiB, "json": 64 * MiB, "table": 2048 * MiB}


def _host() -> str:
    return hashlib.sha256(socket.gethostname().encode()).hexdigest()[:6]


def temp_name(path: Path, kind: str = "") -> Path:
    """A temporary name beside ``path`` that keeps its suffix (matplotlib,
    Pillow and ffmpeg choose the format by it) and names its writer."""
    tag = f"{_host()}-{os.getpid()}-{secrets.token_hex(3)}"
    return path.with_name(f".{path.name}.{tag}{kind or PARTIAL}{path.suffix}")


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError):
        return True
    return True


_TEMP = re.compile(r"^\.(?P<name>.+)\.(?P<host>[0-9a-f]{6})-(?P<pid>\d+)-[0-9a-f]{6}\.(partial|frames)")


def clean_stale(path: Path) -> list[Path]:
    """Remove the temporary files and folders of ``path`` that a dead process
    of this host (or anyone, a week ago) left; returns what was removed."""
    gone = []
    folder = path.parent if str(path.parent) else Path(".")
    try:
        entries = list(folder.iterdir())
    except OSError:
        return gone
    host, now = _host(), time.time()
    for e in entries:
        m = _TEMP.match(e.name)
        if m is None or m.group("name") != path.name:
            continue
        try:
            old = now - e.lstat().st_mtime > STALE_S
        except OSError:
            continue
        if old or (m.group("host") == host and not _pid_alive(int(m.group("pid")))):
            if _remove(e):
                gone.append(e)
    return gone


def _remove(path: Path) -> bool:
    """Remove a file or a folder (not what a symlink points to); False if it could not be removed."""
    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path, ignore_errors=True)
        return True
    try:
        path.unlink()
    except FileNotFoundError:
        return True
    except OSError:
        return False
    return True


@contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """A temporary path beside ``path`` to write the whole output to; renamed
    over ``path`` when the block ends, removed if it raises (or if nothing was
    written). The folder is created."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    clean_stale(path)
    tmp = temp_name(path)
    try:
        yield tmp
        if not tmp.exists():
            raise FileNotFoundError(f"{path}: nothing was written")
        os.replace(tmp, path)
    finally:
        _remove(tmp)


def write_bytes(path: str | Path, data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically (flushed to disk before the rename)."""
    path = Path(path)
    with atomic_path(path) as tmp:
        with open(tmp, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
    return path


def write_text(path: str | Path, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically."""
    return write_bytes(path, text.encode("utf-8"))


def temp_dir(path: Path) -> Path:
    """A temporary folder beside ``path`` (for the pieces of an output made
    over a long time); :func:`clean_stale` removes it once its writer is dead."""
    path.parent.mkdir(parents=True, exist_ok=True)
    clean_stale(path)
    d = temp_name(path, ".frames")
    d.mkdir()
    return d


def read_bytes(path: str | Path, limit: int, what: str = "file", error: type[Exception] = InputError) -> bytes:
    """The bytes of a regular file of at most ``limit`` bytes; anything else
    (missing, a folder, a device, a FIFO, larger) is ``error`` naming the file."""
    path = Path(path)
    try:
        st = path.stat()
    except FileNotFoundError:
        raise FileNotFoundError(f"{what} not found: {path}") from None
    except OSError as e:
        raise error(f"{path}: cannot be read: {e.strerror or e}") from None
    if stat.S_ISDIR(st.st_mode):
        raise error(f"{path} is a folder: give a {what}")
    if not stat.S_ISREG(st.st_mode):
        raise error(f"{path} is not a regular file (a device, a pipe or a socket): give a {what}")
    if st.st_size > limit:
        raise error(f"{path}: {st.st_size / MiB:.1f} MiB is more than a {what} may be ({limit / MiB:.0f} MiB)")
    try:
        with open(path, "rb") as f:
            data = f.read(limit + 1)
    except OSError as e:
        raise error(f"{path}: cannot be read: {e.strerror or e}") from None
    if len(data) > limit:
        raise error(f"{path}: more than a {what} may be ({limit / MiB:.0f} MiB)")
    return data


def read_text(path: str | Path, limit: int, what: str = "file", error: type[Exception] = InputError) -> str:
    """:func:`read_bytes` decoded as UTF-8 (an error naming the file if it is not)."""
    data = read_bytes(path, limit, what, error)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        raise error(f"{path}: not a {what}: it is not UTF-8 text") from None


_UNSAFE = re.compile(r"[^\w.+-]+")


def safe_name(text: str, fallback: str = "run", max_len: int = 80) -> str:
    """``text`` as one file name: letters, digits, ``. _ - +`` kept, every run
    of anything else (``/``, ``\\``, spaces, control characters) one ``_``; no
    leading dot or dash (never ``..``, never hidden, never an option); at
    most ``max_len`` characters; ``fallback`` when nothing is left."""
    t = unicodedata.normalize("NFKC", str(text))
    t = _UNSAFE.sub("_", t).lstrip("._-+")
    t = t[:max_len].rstrip("._-+")
    return t or fallback


def save_figure(fig, path: str | Path, **kwargs) -> Path:
    """``fig.savefig`` atomically, in the format of ``path``'s suffix."""
    path = Path(path)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format=path.suffix[1:].lower() or None, **kwargs)
    return path
