"""The Monte Carlo engine: sweeps of missions stored as they finish in SQLite,
resumable after any interruption, on local processes or a Ray cluster."""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from .. import _core
from ..errors import BackendError, StoreError
from ..provenance import package_version
from .backends import get_backend
from .spec import Method, RunSpec, make_spec
from .store import Store

__all__ = ["Method", "RunSpec", "make_spec", "Store", "StoreError", "run_sweep"]

#: How often a writer looks for runs that another writer has claimed.
POLL_S = 0.5


def preflight(specs: list[RunSpec]) -> None:
    """Refuse, before any run starts, a bad seed or step limit, or a scenario
    whose world exceeds the memory budget."""
    seen = set()
    for s in specs:
        _core.check_int("seed", s.seed)
        if s.steps is not None:
            _core.check_int("steps", s.steps)
        if s.scenario_json not in seen:
            seen.add(s.scenario_json)
            _core.check_resources(s.scenario_json)


def _mismatch(got: str, spec: RunSpec) -> str:
    """Why a worker's result is refused: it ran another code version than the sweep's key."""
    if package_version(got) != package_version(spec.code_version):
        return (f"a worker ran uavsearch {got}, this sweep is keyed by {spec.code_version}: install the same build "
                "on every node (or give the workers the wheel, see docs/user-guide.md, Ray)")
    if got.split("+f")[0] != spec.code_version.split("+f")[0]:
        return (f"planner {spec.label_text}: its sources in a worker ({got}) are not the sweep's "
                f"({spec.code_version}): were they edited during the sweep?")
    return (f"planner {spec.label_text}: its fingerprint() in a worker ({got}) is not the sweep's "
            f"({spec.code_version}): it must depend only on what the planner reads (its arguments, its files), "
            "not on the scenario, the seed or the process")


def run_sweep(
    specs: list[RunSpec],
    store_path: str | Path,
    *,
    backend: str = "local",
    workers: int | None = None,
    address: str | None = None,
    ray_temp_dir: str | Path | None = None,
    runtime_env: dict[str, Any] | None = None,
    progress: Callable[[int, int], None] | None = None,
    rebuild: bool = False,
    warn: Callable[[str], None] | None = None,
    note: Callable[[str], None] | None = None,
    tally: dict[str, int] | None = None,
    definition: dict[str, Any] | None = None,
) -> dict[str, dict[str, Any]]:
    """Run every spec not yet in the store; return {key: result} for all specs.

    ``progress(done, total)`` is called as runs finish (runs already stored
    count as done from the start). ``warn`` receives one line about damaged rows
    that were skipped and recomputed, stale runs (stored by another code
    version: kept, not reused), or a store read read-only; ``note`` one line
    about where the runs go (Ray). A run another writer has claimed is left to
    it, and waited for. ``tally`` (a dict) receives how many runs were read
    from the store at the start (``stored``), computed here (``computed``) and
    computed by another writer meanwhile (``others``). ``runtime_env`` is Ray's (how workers get the package:
    ``backends.ray_runtime_env``). ``definition`` (a sweep's) records the runs
    stored or found as that sweep's (``Store.begin_sweep``).
    """
    unique: dict[str, RunSpec] = {}
    for s in specs:
        unique.setdefault(s.key, s)
    with Store(store_path, rebuild=rebuild) as store:
        if definition is not None:
            store.begin_sweep(definition, unique)
        if warn and store.salvaged:
            warn(f"{store.path}: rebuilt; {store.salvaged} readable run(s) kept, the damaged file set aside")
        results = store.results(unique)
        store.register(unique[k] for k in results)
        if warn and store.damaged:
            n = len(store.damaged)
            what = "recomputed" if not store.readonly else "missing"
            warn(f"{store.path}: {n} damaged row(s) skipped and {what} ({store.damaged[0][1]}"
                 + (", ..." if n > 1 else "") + ")" + ("" if store.readonly else "; kept in the table damaged_runs"))
        if warn:
            stale = store.stale(unique.values())
            if stale:
                versions = ", ".join(f"{n} from {v}" for v, n in sorted(stale.items(), key=lambda x: -x[1])[:3])
                current = next(iter(unique.values())).code_version if unique else ""
                warn(f"{store.path}: {sum(stale.values())} stored run(s) of this sweep are stale ({versions}; "
                     f"this code is {current}): kept, not reused")
        total = len(unique)
        counts = tally if tally is not None else {}
        counts.update(stored=len(results), computed=0, others=0)
        if progress:
            progress(len(results), total)
        missing = [k for k in unique if k not in results]
        if missing and store.readonly:
            raise StoreError(f"{store.path.parent} is read-only and its store lacks {len(missing)} of {total} runs: "
                             "give a writable --out (or copy the store to one)")
        if warn and store.readonly:
            warn(f"{store.path} is read-only: reading it as it is")
        if not missing:
            return {k: results[k] for k in unique}
        preflight([unique[k] for k in missing])
        run = get_backend(backend)
        kwargs: dict[str, Any] = {"workers": workers}
        if backend == "ray":
            kwargs.update(address=address, temp_dir=ray_temp_dir, runtime_env=runtime_env, note=note)
        while missing:
            mine = []

            def claimed():
                for k in missing:
                    if store.claim(k):
                        mine.append(k)
                        yield unique[k].to_dict()

            for spec_dict, result in run(claimed(), **kwargs):
                spec = RunSpec.from_dict(spec_dict)
                if result.get("code_version") != spec.code_version:
                    raise BackendError(_mismatch(str(result.get("code_version")), spec))
                store.put(unique[spec.key], result)
                results[spec.key] = result
                counts["computed"] += 1
                if progress:
                    progress(len(results), total)
            got = store.results([k for k in missing if k not in results])
            store.register(unique[k] for k in got)
            results.update(got)
            counts["others"] += len(got)
            if got and progress:
                progress(len(results), total)
            missing = [k for k in missing if k not in results]
            if missing and not mine:
                time.sleep(POLL_S)  # another writer holds these claims: wait for its rows (or its death)
        return {k: results[k] for k in unique}
