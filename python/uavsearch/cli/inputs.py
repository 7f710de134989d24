"""Checks of the command line's inputs and output paths, made before any long
work: integers against the core's ranges, output files and folders, and
``--set KEY=VALUE`` overrides."""

from __future__ import annotations

import json
from pathlib import Path

from .app import CliError


def _int(name: str, value, option: str | None = None) -> int:
    """An integer option checked against the core's range of that name (limits.rs)."""
    from .._core import check_int

    return int(check_int(name, value, option))


#: Picture formats matplotlib writes.
PICTURES = {".png", ".pdf", ".svg", ".svgz", ".jpg", ".jpeg", ".eps", ".ps", ".tif", ".tiff", ".webp"}


def _writable_folder(folder: Path, option: str, shown: Path) -> None:
    """Create `folder` (its nearest existing ancestor must be a folder) and write
    a probe file in it; an OSError says it cannot be written. `shown` is the
    path the messages name."""
    import tempfile

    up = folder
    while not up.exists() and up != up.parent:
        up = up.parent
    if not up.is_dir():
        raise CliError(f"{option} {shown}: {up} is a file, not a folder")
    folder.mkdir(parents=True, exist_ok=True)
    with tempfile.NamedTemporaryFile(dir=folder, prefix=".uavsearch-check-"):
        pass


def _output_file(path: Path, option: str, default_suffix: str, suffixes, inside: str) -> Path:
    """Check an output file before any work: a directory gets `inside` written in
    it, a missing suffix gets the default; the folder is created and must be writable."""
    import os

    if path.is_dir():
        path = path / inside
    elif not path.suffix:
        path = path.with_suffix(default_suffix)
    if path.suffix.lower() not in suffixes:
        shown = sorted(suffixes) if isinstance(suffixes, (set, frozenset)) else list(suffixes)
        raise CliError(f"{option} {path}: the file name must end in {' or '.join(shown)}")
    if path.exists() and not path.is_file():
        raise CliError(f"{option} {path}: exists and is not a file")
    try:
        _writable_folder(path.parent, option, path)
        if path.exists() and not os.access(path, os.W_OK):
            raise PermissionError(13, "Permission denied")
    except OSError as e:
        raise CliError(f"{option} {path}: cannot write there ({e.strerror or e})") from None
    return path


def _output_dir(path: Path, option: str, *, must_write: bool = True) -> bool:
    """Check an output folder before any work; True if it is writable."""
    if path.exists() and not path.is_dir():
        raise CliError(f"{option} {path}: is a file, not a folder")
    try:
        _writable_folder(path, option, path)
        return True
    except OSError as e:
        if must_write or not path.is_dir():
            raise CliError(f"{option} {path}: cannot write there ({e.strerror or e})") from None
        return False



def _parse_sets(sets: list[str]) -> dict:
    """--set key=value (dotted scenario fields); values are read as JSON when they parse."""
    out = {}
    for item in sets:
        if "=" not in item:
            raise CliError(f"--set {item!r}: expected KEY=VALUE, e.g. igafa.n_p=20")
        key, value = item.split("=", 1)
        try:
            out[key.strip()] = json.loads(value)
        except json.JSONDecodeError:
            out[key.strip()] = value
    return out
