"""The research commands: ``uavsearch sweep`` (any scenarios x settings x
methods x seeds, on the run store, to a tidy table) and ``uavsearch compare``
(paired differences from a baseline, Wilson shares, a plot). Registered on the
app of ``uavsearch.cli``, whose ``main`` maps every error to one line."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Optional

import typer

from .. import planner_ref
from ..provenance import code_version, run_version
from .app import CliError, app, bar_print, err, out, progress_bar
from .inputs import _int, _output_dir, _parse_sets


def _need_study_extra() -> None:
    """pandas and pyarrow (the extra uavsearch[study]) before any run starts."""
    from ..errors import MissingExtraError

    for mod in ("pandas", "pyarrow"):
        try:
            __import__(mod)
        except ImportError:
            raise MissingExtraError(f"sweep and compare need {mod}: pip install 'uavsearch[study]'") from None


def _methods_help() -> str:
    from ..mission import methods

    return ("Methods, separated by commas: " + ", ".join(methods())
            + "; or a Python planner as package.module:Class or path/to/file.py:Class.")


@app.command()
def sweep(
    scenarios: list[str] = typer.Argument(..., metavar="SCENARIO...", help="Preset names or .toml files."),
    methods: str = typer.Option(..., "--methods", help=_methods_help()),
    planner_arg: list[str] = typer.Option([], "--planner-arg", help="A constructor argument of every Python planner "
                                          "of --methods: KEY=VALUE, the value read as JSON when it parses, else as "
                                          "text (repeatable; part of the runs' key and of the method's label)."),
    seeds: str = typer.Option(..., "--seeds", help="A:B runs seeds A, A+1, ..., B-1 (e.g. 0:40)."),
    out_dir: Path = typer.Option(..., "--out", help="The sweep's folder: its run store, results.parquet, results.csv."),
    steps: Optional[int] = typer.Option(None, "--steps", help="Step limit of every mission (default: each scenario's)."),
    sets: list[str] = typer.Option([], "--set", help="Override a field in every run: KEY=VALUE (repeatable)."),
    grid: list[str] = typer.Option([], "--grid", help="Sweep a field: KEY=V1,V2,... (repeatable: the product)."),
    backend: str = typer.Option("local", "--backend", help="local (processes) or ray."),
    address: Optional[str] = typer.Option(None, "--address",
                                          help="Ray: join the cluster at HOST:PORT (default: start a local Ray)."),
    workers: Optional[int] = typer.Option(None, "--workers", help="Runs at a time (default: all cores; with --address: "
                                          "the cluster's CPUs)."),
    ray_package: str = typer.Option("installed", "--ray-package",
                                    help="Ray: how workers get uavsearch: installed (each node's own), ship (this "
                                    "installation's package folder) or a FILE.whl."),
    rebuild: bool = typer.Option(False, "--rebuild", help="Move a damaged run store aside (kept) and start a new one, "
                                 "salvaging its readable runs."),
):
    """Run every scenario x setting x method x seed on the run store (resumable) and write a tidy table, one row a run."""
    from ..montecarlo import sweep as sw
    from ..montecarlo.backends import ray_runtime_env

    if backend not in ("local", "ray"):
        raise CliError(f"--backend {backend!r}: must be local or ray")
    if backend != "ray" and (address or ray_package != "installed"):
        raise CliError(f"{'--address' if address else '--ray-package'} needs --backend ray")
    if workers is not None:
        workers = _int("workers", workers, "--workers")
    if steps is not None:
        steps = _int("steps", steps, "--steps")
    plan = sw.Sweep(scenarios=list(scenarios), methods=[m.strip() for m in methods.split(",") if m.strip()],
                    seeds=sw.parse_seeds(seeds), steps=steps, sets=_parse_sets(sets), grid=sw.parse_grid(grid),
                    planner_args=planner_ref.parse_args(planner_arg))
    runtime_env = ray_runtime_env(ray_package) if backend == "ray" else None
    _need_study_extra()
    _output_dir(out_dir, "--out")
    specs = plan.specs()
    if plan.repeated:
        err.print(f"note: {len(plan.repeated)} setting(s) repeat the runs of another (the same scenario values, "
                  f"method and seed) and are counted once: {', '.join(plan.repeated[:3])}"
                  + (", ..." if len(plan.repeated) > 3 else ""), markup=False, highlight=False, soft_wrap=True)
    t0 = time.time()
    counts: dict[str, int] = {}
    with progress_bar() as bar:
        task = None

        def progress(done: int, total: int) -> None:
            nonlocal task
            if task is None:
                task = bar.add_task(f"sweep ({len(specs)} runs)", total=total, completed=done)
            bar.update(task, completed=done, total=total)

        df = sw.run(plan, out_dir, backend=backend, workers=workers, address=address, runtime_env=runtime_env,
                    progress=progress, rebuild=rebuild, warn=lambda s: bar_print(bar, "warning: " + s),
                    note=lambda s: bar_print(bar, "note: " + s), tally=counts)
    secs = time.time() - t0
    new, others = counts.get("computed", 0), counts.get("others", 0)
    rate = f", {new / secs:.2f} runs/s" if new and secs > 0 else ""
    by_others = f", {others} by another sweep on this store" if others else ""
    out.print(f"{len(df)} runs ({new} computed{by_others}, {counts.get('stored', 0)} from the store) in {secs:.0f} s"
              f"{rate}", markup=False, highlight=False)
    whole = sw.load_results(out_dir)
    sweeps = whole.attrs.get("sweep", {}).get("sweeps", 1)
    out.print(f"table: {out_dir / sw.TABLE}, {out_dir / sw.CSV} ({len(whole)} runs"
              + (f" of the {sweeps} sweeps into this folder" if sweeps > 1 else "")
              + f"; uavsearch.load_results({str(out_dir)!r}))", markup=False, highlight=False)


def _expected(method: str) -> str | None:
    """The code version a run of `method` (a built-in name or a planner's
    module:Class) would have now, without a planner's fingerprint (None: a
    planner that no longer imports)."""
    try:
        return run_version(method)
    except Exception:  # noqa: BLE001 - a planner module that is gone: its rows cannot be current
        return None


def _stale(df) -> list[str]:
    """The code versions of the table that this code would not give its runs."""
    planners = df["planner"] if "planner" in df.columns else [None] * len(df)
    out = set()
    for method, planner, version in zip(df["method"], planners, df["code_version"]):
        target = planner if isinstance(planner, str) and planner else str(method)
        if str(version).split("+f")[0] != _expected(target):
            out.add(str(version))
    return sorted(out)


@app.command()
def compare(
    directory: Path = typer.Argument(..., metavar="DIR", help="A sweep's folder (its --out)."),
    baseline: str = typer.Option("csmtpe", "--baseline", help="The method the others are compared with."),
    at: str = typer.Option("25,50,100", "--at", help="Steps to compare at, separated by commas."),
    out_dir: Optional[Path] = typer.Option(None, "--out", help="Where to write compare.md, .csv, .png (default: DIR)."),
    mixed_versions: bool = typer.Option(False, "--mixed-versions", help="Pair runs of different code versions "
                                        "(the package's, or a planner's sources or fingerprint); refused otherwise."),
):
    """Paired differences from a baseline (same seeds, 95% intervals), Wilson shares of missions that found every target, and a plot."""
    from ..montecarlo import compare as cp
    from ..montecarlo.sweep import load_results

    steps = [_int("steps", k, "--at") for k in cp.parse_at(at)]
    _need_study_extra()
    df = load_results(directory)
    target = out_dir if out_dir is not None else directory
    _output_dir(target, "--out" if out_dir is not None else "DIR")
    result = cp.compare(df, baseline=baseline, at=steps, mixed_versions=mixed_versions)
    files = cp.write(result, target)
    notes = list(result.notes)
    stale = _stale(df)
    if stale:
        notes.append(f"some results were computed by uavsearch {', '.join(stale)}; this is {code_version()} "
                     "(run the sweep again to bring them up to date)")
    out.print(result.markdown, markup=False, highlight=False)
    for n in notes:
        err.print(f"note: {n}", markup=False, highlight=False, soft_wrap=True)
    out.print("files: " + ", ".join(str(f) for f in files), markup=False, highlight=False)
