"""Where runs execute: local processes (the default) or a Ray cluster.

Both take an iterable of specs and pull from it only as workers free up, so
that a sweep claims runs one at a time (two writers on one store share it).
Local workers die with their parent (Linux parent-death signal), so that a
killed sweep leaves no process behind."""

from __future__ import annotations

import os
import signal
import socket
import sys
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from multiprocessing import get_context
from pathlib import Path
from typing import Any

from ..errors import BackendError
from .worker import execute

Result = tuple[dict[str, Any], dict[str, Any]]

PR_SET_PDEATHSIG = 1


def _die_with_parent(parent: int) -> None:
    """Pool initializer: SIGKILL this worker when its parent dies (however it dies)."""
    if sys.platform.startswith("linux"):
        try:
            import ctypes

            ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
        except (OSError, AttributeError):  # pragma: no cover - no prctl
            pass
    if os.getppid() != parent:  # the parent died before the signal was armed
        os._exit(1)
    # A worker ignores Ctrl-C: the parent decides when to stop.
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def local(specs: Iterable[dict[str, Any]], workers: int | None = None) -> Iterator[Result]:
    """Yield (spec, result) as runs finish, on `workers` processes (all cores by default).

    One worker runs in this process (no pool), which keeps tests and small
    sweeps cheap; the results are the same either way.
    """
    n = workers or os.cpu_count() or 1
    it = iter(specs)
    if n <= 1:
        for spec in it:
            yield spec, execute(spec)
        return
    # "spawn": workers start clean, whatever threads this process has.
    pool = ProcessPoolExecutor(max_workers=n, mp_context=get_context("spawn"), initializer=_die_with_parent,
                               initargs=(os.getpid(),))
    pending: dict = {}
    clean = False
    try:
        def fill() -> None:
            while len(pending) < n:
                spec = next(it, None)
                if spec is None:
                    return
                pending[pool.submit(execute, spec)] = spec

        fill()
        while pending:
            finished, _ = wait(pending, return_when=FIRST_COMPLETED)
            for fut in finished:
                spec = pending.pop(fut)
                yield spec, fut.result()
            fill()
        clean = True
    finally:
        if clean:
            pool.shutdown(wait=True)
        else:
            # Interrupted (or a run failed): stop the workers now rather than finish their missions.
            procs = list(getattr(pool, "_processes", {}).values())
            pool.shutdown(wait=False, cancel_futures=True)
            for p in procs:
                if p.is_alive():
                    p.terminate()


def _probe(address: str, timeout: float = 5.0) -> None:
    """Fail fast, with one line, when nothing listens at a Ray cluster's address."""
    if address in ("auto", "local"):
        return
    bare = address.split("://", 1)[-1].rstrip("/")
    host, _, port = bare.rpartition(":")
    if not host or not port.isdigit():
        raise BackendError(f"--address {address!r}: expected HOST:PORT (or ray://HOST:PORT, or auto)")
    try:
        with socket.create_connection((host.strip("[]"), int(port)), timeout=timeout):
            pass
    except OSError as e:
        why = e.strerror or type(e).__name__
        raise BackendError(f"cannot reach a Ray cluster at {address}: {why}") from None


def ray_backend(specs: Iterable[dict[str, Any]], address: str | None = None, workers: int | None = None,
                temp_dir: str | Path | None = None) -> Iterator[Result]:
    """Yield (spec, result) as Ray tasks finish. Without an address, a local Ray starts."""
    try:
        import ray
    except ImportError as e:  # pragma: no cover - depends on the extra
        raise BackendError("the Ray backend needs the extra: pip install 'uavsearch[ray]'") from e
    started = False
    if not ray.is_initialized():
        kwargs: dict[str, Any] = {"ignore_reinit_error": True, "include_dashboard": False, "log_to_driver": False}
        if address:
            _probe(address)
            kwargs["address"] = address
        else:
            if workers:
                kwargs["num_cpus"] = workers
            if temp_dir:
                kwargs["_temp_dir"] = str(temp_dir)
        try:
            ray.init(**kwargs)
        except Exception as e:  # ray raises ConnectionError, RuntimeError, TimeoutError ...
            where = f" at {address}" if address else ""
            raise BackendError(f"cannot start or join a Ray cluster{where}: {' '.join(str(e).split())[:200]}") from None
        started = True
    try:
        n = workers or max(1, int(ray.cluster_resources().get("CPU", 1)))
        remote = ray.remote(num_cpus=1)(execute)
        it = iter(specs)
        refs: dict = {}

        def fill() -> None:
            while len(refs) < n:
                spec = next(it, None)
                if spec is None:
                    return
                refs[remote.remote(spec)] = spec

        fill()
        while refs:
            ready, _ = ray.wait(list(refs), num_returns=1)
            for ref in ready:
                yield refs.pop(ref), ray.get(ref)
            fill()
    finally:
        if started:
            ray.shutdown()


def get_backend(name: str) -> Callable[..., Iterator[Result]]:
    if name == "local":
        return local
    if name == "ray":
        return ray_backend
    raise ValueError(f"backend = {name!r} is not known: must be local or ray")
