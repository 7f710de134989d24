"""What made a result: the code version every stored run is keyed by, and the
hash of a scenario's full values.

The code version is ``PACKAGE_VERSION+HASH12``: the package version, then the
first 12 hex digits of a SHA-256 over

- the core's source: every Rust file of both crates, their manifests and the
  workspace's Cargo.lock (hashed when the extension is built, ``build.rs``);
- the Python modules a run goes through (:data:`RUN_MODULES`).

It is the same for a wheel and for a checkout built from the same source, and
it changes with any edit that could change a run's numbers, committed or not
(a git commit would miss uncommitted edits, and would change with every
commit that only touches the docs). The git commit, when the package runs
from a checkout, is recorded beside it (:func:`git_commit`) but not keyed by.
"""

from __future__ import annotations

import hashlib
import json
import subprocess
from functools import lru_cache
from pathlib import Path
from typing import Any

from . import _core

PACKAGE_DIR = Path(__file__).resolve().parent
#: The Python modules on the path of a stored run (relative to the package).
RUN_MODULES = ("mission.py", "scenario.py", "montecarlo/worker.py")


@lru_cache(maxsize=1)
def code_hash() -> str:
    """SHA-256 (hex) over the core's source hash and the run modules' bytes."""
    h = hashlib.sha256(_core.source_hash.encode())
    for name in RUN_MODULES:
        body = (PACKAGE_DIR / name).read_bytes()
        h.update(b"\0" + name.encode() + b"\0" + len(body).to_bytes(8, "little") + body)
    return h.hexdigest()


@lru_cache(maxsize=1)
def code_version() -> str:
    """``PACKAGE_VERSION+HASH12``: the version that stored runs are keyed by."""
    return f"{_core.__version__}+{code_hash()[:12]}"


@lru_cache(maxsize=64)
def run_version(method: str) -> str:
    """The code version of a run of ``method``: :func:`code_version`, and for
    a Python planner (``package.module:Class``) 8 hex digits of SHA-256 over
    its module's source too (``+p`` then the digits), so that an edit to the
    planner makes its stored runs stale. Only that module's file is hashed,
    not what it imports."""
    if ":" not in method:
        return code_version()
    import importlib.util
    import os
    import sys

    from ._core import PlannerError

    mod = method.partition(":")[0]
    if os.getcwd() not in sys.path and "" not in sys.path:  # where load_planner finds it too
        sys.path.insert(0, os.getcwd())
    try:
        found = importlib.util.find_spec(mod)
    except (ImportError, ValueError) as e:
        raise PlannerError(f"method {method!r}: cannot import module {mod!r}: {e}") from None
    if found is None or not found.origin or not Path(found.origin).is_file():
        raise PlannerError(f"method {method!r}: cannot find the source of module {mod!r}")
    digest = hashlib.sha256(Path(found.origin).read_bytes()).hexdigest()[:8]
    return f"{code_version()}+p{digest}"


@lru_cache(maxsize=1)
def git_commit() -> str | None:
    """The checkout's commit (``+dirty`` with uncommitted changes) when the
    package runs from a git checkout (an editable install), else None."""
    root = PACKAGE_DIR.parents[1]
    if not (root / ".git").exists():
        return None
    try:
        head = subprocess.run(["git", "-C", str(root), "rev-parse", "HEAD"], capture_output=True, text=True,
                              timeout=10, check=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(root), "status", "--porcelain", "--untracked-files=no", "--",
                                "crates", "python", "Cargo.lock"],
                               capture_output=True, text=True, timeout=10, check=True).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return None
    return head + ("+dirty" if dirty else "") if head else None


def scenario_hash(scenario_json: str | dict[str, Any]) -> str:
    """16 hex digits of SHA-256 over a scenario's full values (canonical JSON,
    keys sorted): two scenarios with one name and different values differ."""
    data = json.loads(scenario_json) if isinstance(scenario_json, str) else scenario_json
    return hashlib.sha256(json.dumps(data, sort_keys=True, separators=(",", ":")).encode()).hexdigest()[:16]


def describe() -> dict[str, Any]:
    """The provenance of this installation, for metadata files."""
    return {"package_version": _core.__version__, "code_version": code_version(), "code_hash": code_hash(),
            "core_source_hash": _core.source_hash, "git_commit": git_commit()}
