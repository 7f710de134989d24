"""What made a result: the code version every stored run is keyed by, and the
hash of a scenario's full values.

The code version is ``PACKAGE_VERSION+HASH12``: the package version, then the
first 12 hex digits of a SHA-256 over

- the core's source: every Rust file of both crates, their manifests and the
  workspace's Cargo.lock (hashed when the extension is built, ``build.rs``);
- every Python module of the package a run can execute (all but
  :data:`NOT_RUN`, :func:`run_modules`);

and for a Python planner, the planner's module (or file) and the modules it
imports from outside the standard library and site-packages, and what its
``fingerprint()`` says it reads (:func:`run_version`).

It is the same for a wheel and for a checkout built from the same source, and
it changes with any edit that could change a run's numbers, committed or not
(a git commit would miss uncommitted edits, and would change with every
commit that only touches the docs). The git commit, when the package runs
from a checkout, is recorded beside it (:func:`git_commit`) but not keyed by.
"""

from __future__ import annotations

import fnmatch
import hashlib
import importlib.util
import json
import os
import re
import subprocess
import sys
from functools import lru_cache
from pathlib import Path
from typing import Any

from . import _core, planner_ref

PACKAGE_DIR = Path(__file__).resolve().parent
#: The package's modules that never run in a stored run: the command line,
#: pictures, replays, benchmarks, the envs, the experiments' reports, the
#: references for tests and the example planners (an example used as a
#: method is hashed as a planner, :func:`run_version`). Every other module is
#: hashed into the code version, so a module added to the run path is covered
#: (tests/test_provenance.py runs a mission in a fresh process and checks that
#: every module it executes is hashed).
NOT_RUN = ("__main__.py", "cli/*", "bench*.py", "plots/*", "env/*", "examples/*", "reference/*",
           "experiments/*", "replay/animate.py", "replay/html.py", "replay/outputs.py", "replay/browser.py",
           "replay/bench.py")


def run_modules(root: Path | None = None) -> list[str]:
    """The package modules hashed into the code version (paths relative to the package)."""
    root = PACKAGE_DIR if root is None else root
    names = sorted(p.relative_to(root).as_posix() for p in root.rglob("*.py"))
    return [n for n in names if not any(fnmatch.fnmatchcase(n, pat) for pat in NOT_RUN)]


@lru_cache(maxsize=1)
def code_hash() -> str:
    """SHA-256 (hex) over the core's source hash and the run modules' bytes."""
    h = hashlib.sha256(_core.source_hash.encode())
    for name in run_modules():
        _update(h, name, (PACKAGE_DIR / name).read_bytes())
    return h.hexdigest()


def _update(h, name: str, body: bytes) -> None:
    h.update(b"\0" + name.encode() + b"\0" + len(body).to_bytes(8, "little") + body)


@lru_cache(maxsize=1)
def code_version() -> str:
    """``PACKAGE_VERSION+HASH12``: the version that stored runs are keyed by."""
    return f"{_core.__version__}+{code_hash()[:12]}"


# --- Python planners -------------------------------------------------------------------------

def find_module(name: str, local_top: str | None = None):
    """The spec of module ``name``, found without running any of it: on
    ``sys.path`` as it stands, and for a top-level module or package that is
    not found there, in the current folder (as ``python -m`` would find it,
    without putting the folder on ``sys.path``, so nothing else is shadowed).
    ``local_top`` forces that top-level name to the current folder. None if
    it is not found."""
    from importlib.machinery import PathFinder

    parts = name.split(".")
    top = parts[0]
    spec = None
    if top != local_top:
        mod = sys.modules.get(top)
        try:
            spec = getattr(mod, "__spec__", None) if mod is not None else importlib.util.find_spec(top)
        except (ImportError, ValueError):
            spec = None
    if spec is None and (local_top is None or top == local_top):
        spec = PathFinder.find_spec(top, [os.getcwd()])
    for i in range(1, len(parts)):
        locations = list(spec.submodule_search_locations or []) if spec is not None else []
        if not locations:
            return None
        spec = PathFinder.find_spec(".".join(parts[: i + 1]), locations)
    return spec


def is_local(name: str) -> bool:
    """Whether the top-level module of ``name`` would come from the current folder."""
    top = name.split(".")[0]
    if top in sys.modules:
        return False
    try:
        return importlib.util.find_spec(top) is None and find_module(top, local_top=top) is not None
    except (ImportError, ValueError):
        return False


def _library_dirs() -> list[Path]:
    """The standard library's and site-packages' folders (their modules are not hashed)."""
    import site
    import sysconfig

    dirs = {sysconfig.get_paths().get(k) for k in ("stdlib", "platstdlib", "purelib", "platlib")}
    try:
        dirs |= set(site.getsitepackages()) | {site.getusersitepackages()}
    except AttributeError:  # pragma: no cover - a virtualenv's old site module
        pass
    out = []
    for d in dirs:
        if d and Path(d).exists():
            out.append(Path(d).resolve())
    return out


def _inside(path: Path, dirs: list[Path]) -> bool:
    return any(path == d or d in path.parents for d in dirs)


def _imports(source: bytes, name: str, is_package: bool) -> list[str]:
    """The absolute names a module's source imports (``import a.b``: a and a.b;
    ``from a import b``: a and a.b, in case b is a module), anywhere in it."""
    import ast

    try:
        tree = ast.parse(source)
    except (SyntaxError, ValueError):
        return []
    package = name if is_package else name.rpartition(".")[0]
    out: list[str] = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                parts = a.name.split(".")
                out += [".".join(parts[: i + 1]) for i in range(len(parts))]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".") if package else []
                base = base[: len(base) - (node.level - 1)] if node.level > 1 else base
                if not base:
                    continue
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            if not mod:
                continue
            parts = mod.split(".")
            out += [".".join(parts[: i + 1]) for i in range(len(parts))]
            out += [f"{mod}.{a.name}" for a in node.names if a.name != "*"]
    return out


#: At most this many modules of a planner are hashed (a guard against a runaway walk).
MAX_PLANNER_MODULES = 2000


def planner_sources(module: str, file: str | Path | None = None) -> dict[str, Path]:
    """The source files of a Python planner's module and of every module it
    imports, directly or not, from outside the standard library and
    site-packages (a package module counts only if the code version does not
    hash it, e.g. an example planner): {module name: file}. Found by reading
    the sources (``import`` statements anywhere in them), running nothing.
    With ``file`` (a planner given as ``path/to/file.py:Class``), that file is
    the module ``module`` (a name for it), and its imports are walked."""
    local_top = module.split(".")[0] if file is None and is_local(module) else None
    libraries = _library_dirs()
    hashed = {(PACKAGE_DIR / n).resolve() for n in run_modules()}
    found: dict[str, Path] = {}
    parts = module.split(".")
    todo, seen = [module, *(".".join(parts[:i]) for i in range(1, len(parts)))], set()  # its packages run too
    if file is not None:
        found[module] = Path(file).resolve()
        todo, seen = _imports(found[module].read_bytes(), "", False), {module}
    while todo and len(found) < MAX_PLANNER_MODULES:
        name = todo.pop()
        if name in seen:
            continue
        seen.add(name)
        try:
            spec = find_module(name, local_top if name.split(".")[0] == local_top else None)
        except (ImportError, ValueError):
            spec = None
        if spec is None or not spec.origin or not spec.has_location:
            continue
        origin = Path(spec.origin).resolve()
        if not origin.is_file() or _inside(origin, libraries) and name != module or origin in hashed:
            continue
        found[name] = origin
        if origin.suffix == ".py":
            todo += _imports(origin.read_bytes(), name, spec.submodule_search_locations is not None)
    return found


@lru_cache(maxsize=64)
def _planner_hash(method: str, stamp: tuple) -> str:
    from ._core import PlannerError

    where, _, _ = method.rpartition(":")
    if planner_ref.is_file(method):
        if not Path(where).is_file():
            raise PlannerError(f"method {method!r}: cannot import file {where!r}: it does not exist")
        sources = planner_sources(where, file=where)
    else:
        try:
            spec = find_module(where)
        except (ImportError, ValueError) as e:
            raise PlannerError(f"method {method!r}: cannot import module {where!r}: {e}") from None
        if spec is None or not spec.origin or not Path(spec.origin).is_file():
            raise PlannerError(f"method {method!r}: cannot find the source of module {where!r}")
        sources = planner_sources(where)
    h = hashlib.sha256()
    for name, path in sorted(sources.items()):
        _update(h, name, path.read_bytes())
    return h.hexdigest()[:8]


def _stamp(method: str) -> tuple:
    """What invalidates the cached hash of a planner's file: its size and time (a module: nothing)."""
    where = method.rpartition(":")[0]
    if planner_ref.is_file(method):
        try:
            st = Path(where).stat()
            return (str(Path(where).resolve()), st.st_mtime_ns, st.st_size)
        except OSError:
            return (where,)
    return ()


def run_version(method: str, fingerprint: str | None = None) -> str:
    """The code version of a run of ``method``: :func:`code_version`, and for
    a Python planner (``package.module:Class`` or ``path/to/file.py:Class``)
    ``+p`` and 8 hex digits of SHA-256 over its module's source and the
    sources of the modules it imports from outside the standard library and
    site-packages (:func:`planner_sources`), so that an edit to any of them
    makes its stored runs stale; then, for a planner whose ``fingerprint()``
    says what else it reads (a checkpoint), ``+f`` and 8 hex digits of SHA-256
    over that fingerprint (:func:`with_fingerprint`)."""
    if not planner_ref.is_planner(method):
        return code_version()
    version = f"{code_version()}+p{_planner_hash(method, _stamp(method))}"
    return with_fingerprint(version, fingerprint)


run_version.cache_clear = _planner_hash.cache_clear  # type: ignore[attr-defined]  (as when it was cached itself)


def with_fingerprint(version: str, fingerprint: str | None) -> str:
    """A run's code version with a planner's fingerprint: ``+f`` and 8 hex
    digits of its SHA-256 (unchanged without one)."""
    if fingerprint is None:
        return version
    return f"{version}+f{hashlib.sha256(fingerprint.encode()).hexdigest()[:8]}"


def package_version(version: str) -> str:
    """The package's part of a run's code version (without a planner's ``+p``
    and ``+f`` parts): runs of one package code share it."""
    return re.sub(r"(\+[pf][0-9a-f]{8})+$", "", str(version))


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


def _without_none(v: Any) -> Any:
    if isinstance(v, dict):
        return {k: _without_none(x) for k, x in v.items() if x is not None}
    if isinstance(v, list):
        return [_without_none(x) for x in v]
    return v


def scenario_hash(scenario_json: str | dict[str, Any]) -> str:
    """16 hex digits of SHA-256 over a scenario's full values (canonical JSON,
    keys sorted): two scenarios with one name and different values differ.
    An unset optional field (None) is left out, as TOML leaves it out, so a
    scenario and its TOML text hash alike."""
    data = json.loads(scenario_json) if isinstance(scenario_json, str) else scenario_json
    data = _without_none(data)
    return hashlib.sha256(json.dumps(data, sort_keys=True, separators=(",", ":")).encode()).hexdigest()[:16]


def describe() -> dict[str, Any]:
    """The provenance of this installation, for metadata files."""
    return {"package_version": _core.__version__, "code_version": code_version(), "code_hash": code_hash(),
            "core_source_hash": _core.source_hash, "git_commit": git_commit()}
