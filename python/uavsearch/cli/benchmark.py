"""``uavsearch benchmark``: every method on every scenario of the benchmark
suite over fixed seeds, on the run store (resumable), then one leaderboard of
paired differences from a baseline. Registered on the app of
:mod:`.app`, whose ``main`` maps every error to one line."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Optional

import typer

from .. import planner_ref
from .app import CliError, app, bar_print, out, progress_bar
from .inputs import _int, _output_dir, _parse_sets

HELP = """Every method on every scenario of the benchmark suite, seeds paired, on the run store (resumable), then one
leaderboard: targets found by steps 25, 50 and 100, the censored time to find, the share of missions that found every
target and the planning time per step, each as a paired difference from --baseline with its 95% interval, and a
picture with one panel per scenario (DIR/leaderboard.md, .csv, .png; the tidy table DIR/results.parquet).

\b
Your own planner on the leaderboard: any class with plan(view) -> one control per
searching UAV (docs/user-guide.md, "Planners in Python"), named as package.module:Class:
  uavsearch benchmark --methods csmtpe,greedy,mypkg.planners:MyPlanner --seeds 0:20 --out out/bench
or a file, with constructor arguments, on two of the suite's scenarios:
  uavsearch benchmark --methods csmtpe,greedy,study/mine.py:MyPlanner \\
    --planner-arg checkpoint=model.zip --scenarios s01-small-pair,s12-corridor-pair
Run again with more seeds or methods: only the new runs are computed (runs of another code
version, or of an edited planner module, are computed again, never reused).
"""


@app.command(help=HELP)
def benchmark(
    methods: str = typer.Option(",".join(("csmtpe", "greedy", "parallel", "random")), "--methods",
                                help="Methods, separated by commas: the built-in ones (uavsearch run --help) or "
                                "Python planners as package.module:Class."),
    planner_arg: list[str] = typer.Option([], "--planner-arg", help="A constructor argument of every Python planner "
                                          "of --methods: KEY=VALUE, the value read as JSON when it parses, else as "
                                          "text (repeatable; part of the runs' key and of the method's label)."),
    seeds: str = typer.Option("0:20", "--seeds", help="A:B runs seeds A, A+1, ..., B-1 on every scenario."),
    scenarios: Optional[str] = typer.Option(None, "--scenarios", help="Only these scenarios of the suite, by name, "
                                            "separated by commas (default: all)."),
    out_dir: Path = typer.Option(Path("out/benchmark"), "--out",
                                 help="The benchmark's folder: its run store, tidy table and leaderboard."),
    baseline: str = typer.Option("csmtpe", "--baseline", help="The method every other is compared with."),
    suite: Optional[Path] = typer.Option(None, "--suite", help="A folder of scenario .toml files, each starting "
                                         "with a comment line saying what it tests (default: the packaged suite, "
                                         "uavsearch/scenarios/suite)."),
    seeds_for: list[str] = typer.Option([], "--seeds-for", help="Other seeds for one scenario: NAME=A:B "
                                        "(repeatable; e.g. fewer for the large case)."),
    steps: Optional[int] = typer.Option(None, "--steps", help="Step limit of every mission (default: each "
                                        "scenario's)."),
    at: str = typer.Option("25,50,100", "--at", help="The steps of 'targets found by step K', separated by commas."),
    sets: list[str] = typer.Option([], "--set", help="Override a field in every run: KEY=VALUE (repeatable)."),
    workers: Optional[int] = typer.Option(None, "--workers", help="Runs at a time (default: all cores)."),
    rebuild: bool = typer.Option(False, "--rebuild", help="Move a damaged run store aside (kept) and start a new one, "
                                 "salvaging its readable runs."),
):
    from .study import _need_study_extra
    from ..experiments import benchmark as bm
    from ..montecarlo.compare import parse_at
    from ..montecarlo.sweep import parse_seeds

    if workers is not None:
        workers = _int("workers", workers, "--workers")
    if steps is not None:
        steps = _int("steps", steps, "--steps")
    ks = tuple(_int("steps", k, "--at") for k in parse_at(at))
    names = [m.strip() for m in methods.split(",") if m.strip()]
    chosen = None if scenarios is None else [n.strip() for n in scenarios.split(",") if n.strip()]
    plan = bm.Benchmark(methods=names, seeds=parse_seeds(seeds), baseline=baseline, suite=suite, steps=steps,
                        seeds_for=bm.parse_seeds_for(seeds_for), sets=_parse_sets(sets), at=ks, scenarios=chosen,
                        planner_args=planner_ref.parse_args(planner_arg))
    _need_study_extra()
    _output_dir(out_dir, "--out")
    specs = plan.specs()
    if not specs:
        raise CliError("nothing to run")
    t0 = time.time()
    counts: dict[str, int] = {}
    with progress_bar() as bar:
        task = None

        def progress(done: int, total: int) -> None:
            nonlocal task
            if task is None:
                task = bar.add_task(f"benchmark ({len(plan.entries)} scenarios, {len(names)} methods)", total=total,
                                    completed=done)
            bar.update(task, completed=done, total=total)

        board = bm.run(plan, out_dir, workers=workers, progress=progress, rebuild=rebuild,
                       warn=lambda line: bar_print(bar, f"warning: {line}"), tally=counts)
    secs = time.time() - t0
    out.print(bm.markdown(board), markup=False, highlight=False)
    out.print(f"{len(specs)} runs ({counts.get('computed', 0)} computed, {counts.get('stored', 0)} from the store"
              + (f", {counts['others']} by another writer" if counts.get("others") else "") + f") in {secs:.0f} s",
              markup=False, highlight=False)
    out.print("files: " + ", ".join(str(out_dir / f) for f in (bm.BOARD_MD, bm.BOARD_CSV, bm.BOARD_PNG))
              + f"; table: {out_dir / 'results.parquet'}", markup=False, highlight=False)
