"""The command line: ``uavsearch demo | run | replay | reproduce | bench | scenario``.

Every error is one line on stderr and exit code 2.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Optional

import numpy as np
import typer
from pydantic import ValidationError
from rich.console import Console
from rich.table import Table

from ._core import UavSearchError

try:  # typer >= 0.20 vendors click under typer._click
    from typer._click.exceptions import ClickException as _ClickException
    from typer._click.exceptions import NoArgsIsHelpError as _NoArgsIsHelp
except ImportError:  # pragma: no cover - older typer on click
    from click.exceptions import ClickException as _ClickException

    class _NoArgsIsHelp(Exception):
        pass

app = typer.Typer(add_completion=False, pretty_exceptions_enable=False, no_args_is_help=True,
                  help="Multi-UAV cooperative search of evasive moving targets (Wang et al. 2023).")
scenario_app = typer.Typer(add_completion=False, no_args_is_help=True, help="List and show scenario presets.")
app.add_typer(scenario_app, name="scenario")

err = Console(stderr=True)
out = Console()

class CliError(Exception):
    """A user-facing error: printed as one line, exit code 2."""


@app.command()
def demo(out_dir: Path = typer.Option(Path("out/demo"), "--out", help="Where to write the pictures.")):
    """The main job: CSMTPE on the paper's scenario, pictured as Fig 11 (and Fig 8)."""
    from .experiments import write_fig8
    from .mission import run_mission
    from .plots.mission import plot_mission
    from .scenario import Scenario

    out_dir.mkdir(parents=True, exist_ok=True)
    fig8 = write_fig8(out_dir)
    from .replay import write_html

    with err.status("CSMTPE on the paper scenario (3 UAVs, 2 evasive targets) ..."):
        result = run_mission(Scenario.paper(), "csmtpe", seed=0, record_to=out_dir / "mission.npz")
    png = out_dir / "mission.png"
    plot_mission(result.record_path, png)
    viewer = write_html(result.record_path, out_dir / "mission.html")
    found = ", ".join("-" if f is None else f"step {f}" for f in result.found_step)
    out.print(f"CSMTPE found {result.n_found} of {len(result.found_step)} targets ({found}); "
              f"median planning time {float(np.median(result.planning_ms)):.0f} ms")
    out.print(f"Fig 11-style picture: {png}")
    out.print(f"interactive replay: {viewer} (record: {result.record_path})")
    out.print(f"Fig 8: {fig8.png}")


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


@app.command()
def run(
    scenario: str = typer.Argument("paper", help="A preset name or a .toml file."),
    method: str = typer.Option("csmtpe", "--method", help="The search method."),
    seed: int = typer.Option(0, "--seed", min=0, help="The run's seed."),
    steps: Optional[int] = typer.Option(None, "--steps", min=0, help="Step limit (default: the scenario's)."),
    mode: Optional[str] = typer.Option(None, "--mode", help="Objective evaluation: shared or rollout."),
    sets: list[str] = typer.Option([], "--set", help="Override a scenario field: KEY=VALUE (repeatable)."),
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object on stdout."),
    record: Optional[Path] = typer.Option(None, "--record", help="Stream the mission (maps, plans, alarms, metadata) to FILE.npz."),
    plot: Optional[Path] = typer.Option(None, "--plot", help="Write a Fig 11-style picture to FILE.png."),
    plot_steps: Optional[str] = typer.Option(None, "--plot-steps", help="Steps to draw, e.g. 1,19,40 (default: and the last)."),
    gif: Optional[Path] = typer.Option(None, "--gif", help="Write an animated replay to FILE.gif."),
    mp4: Optional[Path] = typer.Option(None, "--mp4", help="Write a replay video to FILE.mp4 (needs ffmpeg)."),
    html: Optional[Path] = typer.Option(None, "--html", help="Write the interactive replay viewer to FILE.html."),
):
    """Run one mission (Table 2) and summarise it."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

    from .mission import methods, run_mission
    from .scenario import load_scenario

    if method not in methods() and ":" not in method:
        raise CliError(f"--method {method!r} is not known: choose one of {', '.join(methods())}, "
                       "or a Python planner as package.module:Class")
    options = _parse_sets(sets)
    if mode is not None:
        if mode not in ("shared", "rollout"):
            raise CliError(f"--mode {mode!r}: must be shared or rollout")
        options["planner.mode"] = mode
    s = load_scenario(scenario)
    from .replay.outputs import check_outputs

    check_outputs(gif=gif, mp4=mp4, html=html)
    which = [int(v) for v in plot_steps.split(",")] if plot_steps else None
    scratch = None
    if record is None and any(x is not None for x in (plot, gif, mp4, html)):
        import tempfile

        scratch = tempfile.TemporaryDirectory(prefix="uavsearch-")
    record_to = record if scratch is None else Path(scratch.name) / "mission.npz"
    columns = (TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(),
               TextColumn("found {task.fields[found]}"), TimeRemainingColumn())
    with Progress(*columns, console=err, transient=True) as bar:
        task = bar.add_task(f"{method} on {s.name}", total=steps if steps is not None else s.steps, found=0)

        def tick(k, limit, found):
            bar.update(task, completed=k, total=limit, found=found)

        result = run_mission(s, method, seed, steps=steps, record_to=record_to, options=options, progress=tick)
    written = []
    if record_to is not None and any(x is not None for x in (plot, gif, mp4, html)):
        from .replay import Record

        rec = Record.load(record_to)
        if plot is not None:
            from .plots.mission import plot_mission

            plot_mission(rec, plot, which)
        written = _write_replays([rec], gif, mp4, html)
    if scratch is not None:
        scratch.cleanup()
    if as_json:
        print(json.dumps(result.to_json_dict()))
        return
    t = Table(title=f"{method} on {result.scenario.name}, seed {seed}")
    t.add_column("targets found")
    t.add_column("found at step")
    t.add_column("false locks")
    t.add_column("steps run")
    t.add_column("planning time (median)")
    found_at = ", ".join("-" if f is None else str(f) for f in result.found_step)
    t.add_row(f"{result.n_found} / {len(result.found_step)}", found_at, str(result.false_locks), str(result.steps_run),
              f"{float(np.median(result.planning_ms)) if len(result.planning_ms) else 0.0:.1f} ms")
    out.print(t)
    if plot is not None:
        out.print(f"picture: {plot}")
    if record is not None:
        out.print(f"record: {record}")
    for line in written:
        out.print(line)


def _write_replays(records, gif, mp4, html, fps: float = 6.0) -> list[str]:
    """Write --gif/--mp4/--html with a progress bar; the lines to print."""
    from rich.progress import Progress

    from .replay.outputs import describe, write_outputs

    with Progress(console=err, transient=True) as bar:
        tasks = {}

        def progress(kind, done, total):
            if kind not in tasks:
                tasks[kind] = bar.add_task(f"drawing the {kind} frames", total=total)
            bar.update(tasks[kind], completed=done)

        files = write_outputs(records, gif=gif, mp4=mp4, html=html, fps=fps, progress=progress)
    return [describe(kind, path) for kind, path in files]


@app.command()
def replay(
    records: list[Path] = typer.Argument(..., metavar="RECORD.npz [RECORD.npz]",
                                         help="A record (FILE.npz from run --record), or two to compare side by side."),
    gif: Optional[Path] = typer.Option(None, "--gif", help="Write an animated replay to FILE.gif."),
    mp4: Optional[Path] = typer.Option(None, "--mp4", help="Write a replay video to FILE.mp4 (needs ffmpeg)."),
    html: Optional[Path] = typer.Option(None, "--html", help="Write the interactive viewer to FILE.html."),
    fps: float = typer.Option(6.0, "--fps", min=0.5, max=60, help="Steps per second of the GIF and MP4."),
):
    """Replay recorded missions as a GIF, an MP4 or an interactive HTML viewer (two records: side by side, in step)."""
    from .replay import Record
    from .replay.outputs import check_outputs

    if gif is None and mp4 is None and html is None:
        raise CliError("nothing to write: give --html FILE.html, --gif FILE.gif or --mp4 FILE.mp4")
    if len(records) > 2:
        raise CliError(f"replay takes one record or two to compare, not {len(records)}")
    check_outputs(gif=gif, mp4=mp4, html=html)
    loaded = [Record.load(r) for r in records]
    for line in _write_replays(loaded, gif, mp4, html, fps):
        out.print(line)


@app.command()
def reproduce(
    name: str = typer.Argument(..., help="An experiment: fig8, table3, fig9-fig15, table4-table8 (Section 6), "
                               "ablation-lambda-r, ablation-lambda-h, ablation-prediction, ablation-false-alarms, "
                               "ablation-me-pso-revisits, ablation-motion-cost, ablation-rollout, pf-sensitivity, table3-pf; "
                               "or all (Section 6) or ablations."),
    runs: int = typer.Option(40, "--runs", min=1, help="Monte Carlo runs (seeds 0..N-1) per setting."),
    out_dir: Path = typer.Option(Path("out"), "--out", help="Output folder (the run store lives here too)."),
    backend: str = typer.Option("local", "--backend", help="local (processes) or ray."),
    address: Optional[str] = typer.Option(None, "--address", help="A Ray cluster's address (default: start a local Ray)."),
    workers: Optional[int] = typer.Option(None, "--workers", min=1, help="Parallel runs (default: all cores)."),
    steps: Optional[int] = typer.Option(None, "--steps", min=1, help="Step limit of every mission (default: 100)."),
    sets: list[str] = typer.Option([], "--set", help="Override a scenario field in every run: KEY=VALUE."),
):
    """Reproduce an experiment of Section 6: CSV, markdown (ours beside the paper's) and PNG files."""
    import time

    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

    from .experiments import GROUPS, Config, expand, run_experiment
    from .stats import SMALL_N

    names = expand(name)
    if runs < SMALL_N:
        err.print(f"warning: --runs {runs}: intervals from fewer than {SMALL_N} runs are rough")
    if backend not in ("local", "ray"):
        raise CliError(f"--backend {backend!r}: must be local or ray")
    options = _parse_sets(sets)
    columns = (TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
               TextColumn("eta"), TimeRemainingColumn())
    report, t0 = [], time.time()
    with Progress(*columns, console=err) as bar:
        tasks = {}

        def progress(exp, done, total):
            if exp not in tasks:
                tasks[exp] = bar.add_task(f"{exp} runs", total=total)
            bar.update(tasks[exp], completed=done, total=total)

        cfg = Config(out=out_dir, runs=runs, steps=steps, backend=backend, workers=workers, address=address,
                     options=options, progress=progress)
        for n in names:
            started = time.time()
            result = run_experiment(n, cfg)
            report.append((n, result, time.time() - started))
    for n, result, secs in report:
        out.print(f"[bold]{n}[/bold] ({secs:.0f} s): " + ", ".join(str(f) for f in result.files))
        out.print(result.markdown)
    if name in GROUPS:
        path = out_dir / ("reproduction.md" if name == "all" else f"{name}.md")
        command = f"uavsearch reproduce {name} --runs {runs}" + (f" --steps {steps}" if steps else "")
        title = "Reproduction of Wang et al. (2023), Section 6" if name == "all" else "Ablations and sensitivity"
        body = [f"# {title}\n\nProduced by `{command}` in {time.time() - t0:.0f} s ({backend} backend).\n"]
        body += [(out_dir / n / f"{n}.md").read_text() for n, _, _ in report if (out_dir / n / f"{n}.md").exists()]
        diffs = [d for _, r, _ in report for d in r.differences]
        if diffs:
            body.append("## Where we differ from the paper by more than the 95% confidence interval\n\n" + "\n".join(
                f"- {w}: ours {iv.fmt()}, paper {p:.2f}" for w, iv, p in diffs) + "\n")
        path.write_text("\n".join(body))
        out.print(f"summary: {path}")


@app.command()
def bench(
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object."),
    repeats: int = typer.Option(200, min=1, help="Samples of the Rust predict step."),
    numpy_repeats: int = typer.Option(30, min=1, help="Samples of the numpy transcription."),
    plan_repeats: int = typer.Option(3, min=1, help="Planning steps timed per cell of the grid (shared mode)."),
    skip_plan: bool = typer.Option(False, "--skip-plan", help="Only time Eq 10."),
    skip_rollout: bool = typer.Option(False, "--skip-rollout", help="Time the planner in shared mode only."),
    skip_env: bool = typer.Option(False, "--skip-env", help="Do not time the envs (uavsearch.env)."),
    env_steps: int = typer.Option(1000, "--env-steps", min=100, help="Env steps timed per round (7 rounds)."),
    peer_python: Optional[Path] = typer.Option(None, "--peer-python",
                                               help="A Python that has dsse 1.1.9 (default: this one, or build/peer from make peer)."),
):
    """Time the Rust core against the numpy transcriptions in one run (medians, one core)."""
    from rich.progress import Progress

    from .bench import HORIZONS, PLAN_GRID, bench_plan, bench_predict

    with err.status("timing Eq 10 (predict) ..."):
        r = bench_predict(repeats=repeats, numpy_repeats=numpy_repeats)
    rows = []
    if not skip_plan:
        modes = ("shared",) if skip_rollout else ("shared", "rollout")
        with Progress(console=err, transient=True) as bar:
            task = bar.add_task("timing planning steps", total=len(PLAN_GRID) * len(HORIZONS) * len(modes))
            rows = bench_plan(modes=modes, repeats=plan_repeats, progress=lambda: bar.advance(task))
    envs = None
    if not skip_env:
        envs = _bench_envs(env_steps, peer_python)
    if as_json:
        figures = {"predict": r, "plan": rows, "env": envs}
        for key in ("env_steps_per_s", "env_steps_per_s_batched", "world_steps_per_s", "dsse_steps_per_s",
                    "env_steps_per_cpu_s", "world_steps_per_cpu_s"):
            figures[key] = envs[key] if envs else None
        print(json.dumps(figures))
        return
    t = Table(title=f"{r['case']} (medians; one core)")
    for col in ("implementation", "time per step", "numpy / this"):
        t.add_column(col)
    t.add_row("Rust core, world path (force tables)", f"{r['rust_field_us']:.0f} µs", f"{r['ratio_field']:.1f}x")
    t.add_row("Rust core, model.predict (any UAV pose)", f"{r['rust_generic_us']:.0f} µs", f"{r['ratio_generic']:.1f}x")
    t.add_row("numpy transcription", f"{r['numpy_us']:.0f} µs", "1.0x")
    out.print(t)
    if rows:
        p = Table(title="CSMTPE planning step (Table 5 grid; the paper's MATLAB: 3.1 s to 8.5 s)")
        for col in ("N_U", "N_K", "mode", "planning step", "candidates", "objective calls", "objective",
                    "objectives/s", "numpy objective", "numpy / this"):
            p.add_column(col)
        for x in rows:
            p.add_row(str(x["n_u"]), str(x["n_k"]), x["mode"], f"{x['plan_ms']:.0f} ms", str(x["evaluations"]),
                      str(x["objective_calls"]), f"{x['objective_us']:.0f} µs", f"{x['objectives_per_s']:.0f}",
                      f"{x['numpy_objective_us'] / 1e3:.1f} ms", f"{x['ratio_objective']:.0f}x")
        out.print(p)
    if envs:
        _print_envs(envs)


def _bench_envs(steps: int, peer_python: Optional[Path]) -> Optional[dict]:
    try:
        from .bench_envs import bench_envs
    except ImportError as e:  # the extra uavsearch[env] is not installed
        err.print(f"env benchmark skipped: {e} (pip install uavsearch[env])")
        return None
    from rich.progress import Progress

    with Progress(console=err, transient=True) as bar:
        task = bar.add_task("timing envs", total=7)
        return bench_envs(steps=steps, peer=str(peer_python) if peer_python else None, progress=lambda: bar.advance(task))


def _print_envs(e: dict) -> None:
    t = Table(title=f"Env steps per second, {e['case']} (medians of {len(e['rounds']['env'])} rounds, one run)",
              caption="one env: PettingZoo steps with observations, masks, rewards and infos; World.step: the same "
                      "moves without the env; CPU: steps per second of CPU time (batched: of all threads), which "
                      "a busy machine disturbs less")
    for col in ("", "steps/s", "ratio", "CPU steps/s", "CPU ratio"):
        t.add_column(col)
    one, one_cpu = e["env_steps_per_s"], e["env_steps_per_cpu_s"]
    t.add_row("World.step alone", f"{e['world_steps_per_s']:.0f}", f"{e['world_steps_per_s'] / one:.2f}x",
              f"{e['world_steps_per_cpu_s']:.0f}", f"{e['world_steps_per_cpu_s'] / one_cpu:.2f}x")
    t.add_row("one env", f"{one:.0f}", "1.00x", f"{one_cpu:.0f}", "1.00x")
    t.add_row(f"{e['batch']} envs batched, {e['threads']} threads", f"{e['env_steps_per_s_batched']:.0f}",
              f"{e['ratio_batched']:.2f}x", f"{e['env_steps_per_cpu_s_batched']:.0f}", f"{e['batch_cpu_efficiency']:.2f}x")
    if e["dsse_steps_per_s"]:
        t.add_row("dsse 1.1.9, 3 drones, 40 x 40", f"{e['dsse_steps_per_s']:.0f}",
                  f"{e['ratio_dsse_to_env']:.2f}x", f"{e['dsse_steps_per_cpu_s']:.0f}", f"{e['ratio_dsse_to_env_cpu']:.2f}x")
    else:
        t.add_row("dsse 1.1.9", "not installed (make peer)", "-", "-", "-")
    out.print(t)


@scenario_app.command("list")
def scenario_list():
    """The preset names."""
    from .scenario import preset_names

    for n in preset_names():
        out.print(n)


@scenario_app.command("show")
def scenario_show(name: str = typer.Argument("paper", help="A preset name or a .toml file.")):
    """Every value of a scenario, as TOML you can copy and edit."""
    from .scenario import load_scenario

    sys.stdout.write(load_scenario(name).to_toml())


def _one_line(message: str) -> str:
    return " ".join(str(message).split())


def main(argv: Optional[list[str]] = None) -> int:
    """Entry point: runs the app and turns every error into one line, exit 2."""
    import matplotlib

    matplotlib.use("Agg")  # the CLI only writes files; the library itself picks no backend
    command = typer.main.get_command(app)
    try:
        result = command.main(args=argv, prog_name="uavsearch", standalone_mode=False)
        if isinstance(result, int) and result:
            return result
    except typer.Exit as e:
        return e.exit_code
    except typer.Abort:
        print("error: aborted", file=sys.stderr)
        return 2
    except _NoArgsIsHelp:
        return 2
    except _ClickException as e:
        print(f"error: {_one_line(e.format_message())}", file=sys.stderr)
        return 2
    except ValidationError as e:
        first = e.errors()[0]
        where = ".".join(str(p) for p in first["loc"])
        print(f"error: scenario field {where}: {_one_line(first['msg'])}", file=sys.stderr)
        return 2
    except (CliError, UavSearchError, FileNotFoundError, ValueError) as e:
        print(f"error: {_one_line(str(e))}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())


def entry() -> None:
    """Console-script wrapper."""
    sys.exit(main())
