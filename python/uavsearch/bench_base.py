"""An older commit of uavsearch built once into ``build/base-<commit>/`` (its
own venv, release build), so that ``uavsearch bench --against COMMIT`` can
time it side by side with the current code in one run.

The old tree is taken with ``git archive`` (no worktree, nothing checked out),
built with its own ``pip install`` (maturin, release) and installed with the
``env`` extra into ``build/base-<commit>/venv``. Cargo's target folder is kept
beside it, so a rebuild after a failed install is incremental. A stamp file
marks a finished build; later runs reuse it."""

from __future__ import annotations

import json
import os
import select
import subprocess
import sys
import tempfile
from pathlib import Path

from .errors import BaseBuildError


#: The script each measurement runs in a build's interpreter.
SIDE = Path(__file__).with_name("bench_side.py")


def _side_env(options: dict | None, env: dict | None) -> dict:
    """A side process's environment: one BLAS thread, ``options`` as
    UAVSEARCH_BENCH_OPTIONS, unpinned threads (older builds cannot pin), then
    the variables of ``env``."""
    e = dict(os.environ)
    for var in ("VIRTUAL_ENV", "UAVSEARCH_BENCH_OPTIONS", "UAVSEARCH_PIN_THREADS"):
        e.pop(var, None)
    if options:
        e["UAVSEARCH_BENCH_OPTIONS"] = json.dumps(options)
    for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        e.setdefault(var, "1")
    e.update(env or {})
    return e


def _side_cwd() -> str:
    root = SIDE.parent.parent.parent
    return str(root if (root / "Cargo.toml").exists() else Path.cwd())


def run_side(python: Path, args: list[str], options: dict | None = None, env: dict | None = None) -> dict:
    """One measurement of :mod:`uavsearch.bench_side` in ``python``, in a
    process of its own (:func:`_side_env`): its JSON line. A failure is a
    RuntimeError of one line."""
    out = subprocess.run([str(python), str(SIDE), *args], capture_output=True, text=True,
                         env=_side_env(options, env), timeout=1800, cwd=_side_cwd())
    if out.returncode != 0:
        last = (out.stderr.strip().splitlines() or ["no output"])[-1]
        raise RuntimeError(f"{python} {' '.join(args)}: {last}")
    return json.loads(out.stdout.strip().splitlines()[-1])


class Side:
    """:mod:`uavsearch.bench_side` serving measurements in ``python`` (one
    process for a whole run, the environment of :func:`run_side`), so that two
    builds' samples alternate with no process start between them: a start
    (interpreter, imports) took longer than most samples, and the machine's
    speed can change within it. Use as a context manager; a failure is a
    RuntimeError of one line (the side's last line of stderr)."""

    def __init__(self, python: Path, options: dict | None = None, env: dict | None = None):
        self.python = python
        self._err = tempfile.TemporaryFile(mode="w+")
        self._proc = subprocess.Popen([str(python), str(SIDE), "serve"], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                      stderr=self._err, text=True, env=_side_env(options, env), cwd=_side_cwd())

    def run(self, args: list[str], timeout: float = 1800.0) -> dict:
        """One measurement (the arguments of :func:`run_side`); a side that
        gives no answer within `timeout` seconds is stopped."""
        try:
            self._proc.stdin.write(json.dumps(list(args)) + "\n")
            self._proc.stdin.flush()
            # The side writes one line per request, so nothing is left buffered between requests.
            ready, _, _ = select.select([self._proc.stdout], [], [], timeout)
            if not ready:
                self._proc.kill()
                raise RuntimeError(f"{self.python} {' '.join(args)}: no answer in {timeout:g} s")
            line = self._proc.stdout.readline()
        except BrokenPipeError:
            line = ""
        if not line:
            self._err.seek(0)
            last = (self._err.read().strip().splitlines() or ["no output"])[-1]
            raise RuntimeError(f"{self.python} {' '.join(args)}: {last}")
        return json.loads(line)

    def close(self) -> None:
        if self._proc.poll() is None:
            try:
                self._proc.stdin.close()
            except BrokenPipeError:
                pass
            try:
                self._proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                self._proc.kill()
                self._proc.wait()
        self._err.close()

    def __enter__(self) -> "Side":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def repo_root() -> Path:
    """The source checkout this package runs from (bench --against needs one)."""
    here = Path(__file__).resolve().parents[2]
    if not (here / ".git").exists() or not (here / "Cargo.toml").exists():
        raise BaseBuildError(f"bench --against needs a git checkout of uavsearch; {here} is not one")
    return here


def resolve(commit: str, root: Path | None = None) -> str:
    """The full hash of ``commit`` (a hash, branch or tag) in the checkout."""
    root = root or repo_root()
    r = subprocess.run(["git", "-C", str(root), "rev-parse", "--verify", f"{commit}^{{commit}}"],
                       capture_output=True, text=True)
    if r.returncode != 0:
        raise BaseBuildError(f"--against {commit}: not a commit of {root}")
    return r.stdout.strip()


def base_dir(sha: str, root: Path | None = None) -> Path:
    return (root or repo_root()) / "build" / f"base-{sha[:12]}"


def base_python(commit: str, log=None) -> Path:
    """The interpreter of ``commit``'s build, building it first if needed."""
    root = repo_root()
    sha = resolve(commit, root)
    d = base_dir(sha, root)
    py = d / "venv" / "bin" / "python"
    stamp = d / ".built"
    if stamp.exists() and py.exists():
        return py
    d.mkdir(parents=True, exist_ok=True)
    src = d / "src"
    logf = d / "build.log"
    say = log or (lambda s: None)
    with open(logf, "w") as lf:
        def run(cmd, **kw):
            lf.write("$ " + " ".join(map(str, cmd)) + "\n")
            lf.flush()
            r = subprocess.run(cmd, stdout=lf, stderr=subprocess.STDOUT, **kw)
            if r.returncode != 0:
                raise BaseBuildError(f"building {sha[:12]} failed at `{' '.join(map(str, cmd[:3]))} ...` (see {logf})")

        if not (src / "Cargo.toml").exists():
            say(f"extracting {sha[:12]} into {src}")
            src.mkdir(parents=True, exist_ok=True)
            archive = subprocess.Popen(["git", "-C", str(root), "archive", sha], stdout=subprocess.PIPE)
            run(["tar", "-x", "-C", str(src)], stdin=archive.stdout)
            archive.wait()
        if not py.exists():
            run([sys.executable, "-m", "venv", str(d / "venv")])
        say(f"building {sha[:12]} (release; a few minutes) into {d}")
        env = dict(os.environ, CARGO_TARGET_DIR=str(d / "target"))
        env.pop("VIRTUAL_ENV", None)
        run([str(py), "-m", "pip", "install", "-q", "--upgrade", "pip"], env=env)
        run([str(py), "-m", "pip", "install", "-q", f"{src}[env]"], env=env)
    stamp.touch()
    return py


if __name__ == "__main__":  # python -m uavsearch.bench_base COMMIT: build it, print its interpreter
    print(base_python(sys.argv[1] if len(sys.argv) > 1 else "main", log=lambda s: print(s, file=sys.stderr)))
