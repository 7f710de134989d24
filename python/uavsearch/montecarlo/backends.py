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


#: Ray's longest socket path (AF_UNIX) less what it adds to the temp dir:
#: /session_YYYY-MM-DD_HH-MM-SS_UUUUUU_PID/sockets/plasma_store.
RAY_TEMP_MAX = 107 - 66


def ray_temp_dir(wanted: str | Path | None) -> tuple[Path | None, str | None]:
    """The folder a local Ray writes its session files to: ``wanted`` (a
    sweep's OUT/ray), or a short folder under the system's temp dir when
    ``wanted`` is too long for Ray's socket paths; and a note saying so."""
    if wanted is None:
        return None, None
    wanted = Path(wanted).resolve()
    if len(str(wanted)) <= RAY_TEMP_MAX:
        return wanted, None
    import hashlib
    import tempfile

    short = Path(tempfile.gettempdir()) / f"uavsearch-ray-{hashlib.sha256(str(wanted).encode()).hexdigest()[:8]}"
    return short, f"Ray's files go to {short} ({wanted} is too long for Ray's socket paths)"


def _auth_for_local_ray(temp_dir: Path | None) -> dict[str, str]:
    """Environment for a local Ray started here: unless the user chose Ray's
    authentication (RAY_AUTH_MODE, RAY_AUTH_TOKEN, RAY_AUTH_TOKEN_PATH), a new
    token in the temp dir instead of Ray's default ~/.ray/auth_token."""
    if temp_dir is None or any(os.environ.get(v) for v in ("RAY_AUTH_MODE", "RAY_AUTH_TOKEN", "RAY_AUTH_TOKEN_PATH")):
        return {}
    import secrets

    temp_dir.mkdir(parents=True, exist_ok=True)
    token = temp_dir / "auth_token"
    if not token.exists() or not token.read_text().strip():
        fd = os.open(token, os.O_CREAT | os.O_WRONLY | os.O_TRUNC, 0o600)
        try:
            os.write(fd, secrets.token_hex(32).encode())
        finally:
            os.close(fd)
    return {"RAY_AUTH_TOKEN_PATH": str(token)}


def ray_runtime_env(package: str | Path | None) -> dict[str, Any] | None:
    """How Ray workers get uavsearch: ``installed`` (None: each node imports its
    own installed copy), ``ship`` (this installation's package folder, compiled
    core included, sent through a runtime_env; the nodes need the
    dependencies and the same Python and platform), or a path to a wheel
    (sent through a runtime_env and pip-installed on each node, with its
    dependencies, once per wheel)."""
    if package in (None, "", "installed"):
        return None
    if package == "ship":
        return {"py_modules": [str(Path(__file__).resolve().parents[1])]}
    wheel = Path(package)
    if wheel.suffix != ".whl" or not wheel.is_file():
        raise ValueError(f"--ray-package {package}: expected installed, ship or an existing .whl file")
    return {"py_modules": [str(wheel.resolve())]}


def ray_backend(specs: Iterable[dict[str, Any]], address: str | None = None, workers: int | None = None,
                temp_dir: str | Path | None = None, runtime_env: dict[str, Any] | None = None,
                note: Callable[[str], None] | None = None) -> Iterator[Result]:
    """Yield (spec, result) as Ray tasks finish.

    Without an address, a local Ray starts with ``workers`` CPUs (all by
    default) and its files in ``temp_dir``. With an address, this process
    joins that cluster (its files stay where the cluster keeps them) and
    ``workers`` caps the runs in flight (default: the cluster's CPUs).
    """
    try:
        import ray
    except ImportError as e:  # pragma: no cover - depends on the extra
        raise BackendError("the Ray backend needs the extra: pip install 'uavsearch[ray]'") from e
    started = False
    env_before: dict[str, str | None] = {}
    if not ray.is_initialized():
        kwargs: dict[str, Any] = {"ignore_reinit_error": True, "include_dashboard": False, "log_to_driver": False}
        if runtime_env:
            kwargs["runtime_env"] = runtime_env
        if address:
            _probe(address)
            kwargs["address"] = address
        else:
            if workers:
                kwargs["num_cpus"] = workers
            where, why = ray_temp_dir(temp_dir)
            if why and note:
                note(why)
            if where is not None:
                kwargs["_temp_dir"] = str(where)
                for k, v in _auth_for_local_ray(where).items():
                    env_before[k] = os.environ.get(k)
                    os.environ[k] = v
        try:
            ray.init(**kwargs)
        except Exception as e:  # ray raises ConnectionError, RuntimeError, TimeoutError ...
            where = f" at {address}" if address else ""
            raise BackendError(f"cannot start or join a Ray cluster{where}: {' '.join(str(e).split())[:200]}") from None
        started = True
    try:
        cpus = max(1, int(ray.cluster_resources().get("CPU", 1)))
        n = workers or cpus
        if note:
            on = f"the Ray cluster at {address}" if address else "a local Ray"
            note(f"{on}: {n} run(s) at a time ({cpus} CPU(s) in the cluster)")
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
                try:
                    result = ray.get(ref)
                except Exception as e:  # a worker that cannot import uavsearch, a dead node ...
                    raise BackendError(f"a Ray task failed: {' '.join(str(e).split())[:300]}") from None
                yield refs.pop(ref), result
            fill()
    finally:
        if started:
            ray.shutdown()
        for k, v in env_before.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def get_backend(name: str) -> Callable[..., Iterator[Result]]:
    if name == "local":
        return local
    if name == "ray":
        return ray_backend
    raise ValueError(f"backend = {name!r} is not known: must be local or ray")
