"""The command line: ``uavsearch demo | run | replay | reproduce | bench | scenario``.

Every error is one line on stderr: exit code 2 for a usage or input error, 1
for a runtime failure (see ``main``, the one place that maps exceptions to
messages and exit codes). Numbers are checked against the core's ranges and
output paths are checked before any long work starts.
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
from .files import safe_name

try:  # typer >= 0.20 vendors click under typer._click
    from typer._click.exceptions import ClickException as _ClickException
    from typer._click.exceptions import NoArgsIsHelpError as _NoArgsIsHelp
except ImportError:  # pragma: no cover - older typer on click
    from click.exceptions import ClickException as _ClickException

    class _NoArgsIsHelp(Exception):
        pass

app = typer.Typer(add_completion=False, pretty_exceptions_enable=False, no_args_is_help=True,
                  help="Multi-UAV cooperative search of evasive moving targets (Wang et al. 2023).")
scenario_app = typer.Typer(add_completion=False, no_args_is_help=True, help="List and show scenarios; convert a GeoJSON area.")
app.add_typer(scenario_app, name="scenario")

err = Console(stderr=True)
# Piped or redirected, stdout gets wide lines (tables keep their columns whole); a terminal gets its own width.
out = Console() if sys.stdout.isatty() else Console(width=int(__import__("os").environ.get("COLUMNS") or 0) or 250)


def _version(value: bool) -> None:
    if value:
        from .provenance import code_version, git_commit

        commit = git_commit()
        print(f"uavsearch {__import__('uavsearch').__version__} (code version {code_version()}"
              + (f", git {commit[:12]}{'+dirty' if commit.endswith('+dirty') else ''}" if commit else "") + ")")
        raise typer.Exit()


@app.callback()
def _root(version: bool = typer.Option(False, "--version", is_eager=True, callback=_version,
                                       help="Print the version (and the code version runs are keyed by) and exit.")):
    """Multi-UAV cooperative search of evasive moving targets (Wang et al. 2023)."""

def _core_methods() -> list[str]:
    from ._core import methods

    return list(methods())


class CliError(Exception):
    """A user-facing error: printed as one line, exit code 2."""


def _int(name: str, value, option: str | None = None) -> int:
    """An integer option checked against the core's range of that name (limits.rs)."""
    from ._core import check_int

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


@app.command()
def demo(out_dir: Path = typer.Option(Path("out/demo"), "--out", help="Where to write the pictures.")):
    """The main job: CSMTPE on the paper's scenario, pictured as Fig 11 (and Fig 8)."""
    from .experiments import write_fig8
    from .mission import run_mission
    from .plots.mission import plot_mission
    from .scenario import Scenario

    _output_dir(out_dir, "--out")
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
    method: str = typer.Option("csmtpe", "--method", help="The search method: " + ", ".join(_core_methods())
                                + "; or a Python planner as package.module:Class."),
    seed: int = typer.Option(0, "--seed", help="The run's seed."),
    steps: Optional[int] = typer.Option(None, "--steps", help="Step limit (default: the scenario's)."),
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

    from ._core import check_resources

    if method not in methods() and ":" not in method:
        raise CliError(f"--method {method!r} is not known: choose one of {', '.join(methods())}, "
                       "or a Python planner as package.module:Class")
    options = _parse_sets(sets)
    if mode is not None:
        if mode not in ("shared", "rollout"):
            raise CliError(f"--mode {mode!r}: must be shared or rollout")
        options["planner.mode"] = mode
    # Everything is checked before the mission runs: numbers, scenario, memory, output paths.
    seed = _int("seed", seed, "--seed")
    if steps is not None:
        steps = _int("steps", steps, "--steps")
    s = load_scenario(scenario)
    from .replay.outputs import check_outputs

    checked = s.replace(**options) if options else s
    limit = steps if steps is not None else checked.steps
    check_resources(checked.to_json(), None)  # records stream to disk: memory stays flat
    which = None
    if plot_steps:
        try:
            which = sorted({int(v) for v in plot_steps.split(",")})
        except ValueError:
            which = None
        if not which or which[0] < 1 or which[-1] > limit:
            raise CliError(f"--plot-steps {plot_steps!r}: expected step numbers in [1, {limit}] separated by commas, "
                           "e.g. 1,19,40")
    # A default file name (an output given as a folder) is made from sanitised text: never outside the folder.
    stem = f"{safe_name(checked.name)}-{safe_name(method)}-seed{seed}"
    if plot is not None:
        plot = _output_file(plot, "--plot", ".png", PICTURES, f"{stem}.png")
    if record is not None:
        record = _output_file(record, "--record", ".npz", {".npz"}, f"{stem}.npz")
    gif, mp4, html = _replay_files(gif, mp4, html, stem)
    check_outputs(gif=gif, mp4=mp4, html=html)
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


def _replay_files(gif, mp4, html, stem: str):
    """--gif/--mp4/--html checked like every output file (a folder gets STEM.EXT inside)."""
    from .replay.outputs import SUFFIXES

    return tuple(None if p is None else _output_file(p, f"--{k}", f".{k}", SUFFIXES[k], f"{stem}.{k}")
                 for k, p in (("gif", gif), ("mp4", mp4), ("html", html)))


def _write_replays(records, gif, mp4, html, fps: float = 6.0, **more) -> list[str]:
    """Write --gif/--mp4/--html (and replay's --png, --geojson: ``more``) with a progress bar; the lines to print."""
    from rich.progress import Progress

    from .replay.outputs import describe, write_outputs

    with Progress(console=err, transient=True) as bar:
        tasks = {}

        def progress(kind, done, total):
            if kind not in tasks:
                tasks[kind] = bar.add_task(f"drawing the {kind} frames", total=total)
            bar.update(tasks[kind], completed=done)

        files = write_outputs(records, gif=gif, mp4=mp4, html=html, fps=fps, progress=progress, **more)
    return [describe(kind, path) for kind, path in files]


def _png_steps(text: str | None, last: int) -> list[int]:
    """--png-at 18,45 -> [18, 45], each a step of the replay (0 to ``last``); none given: the last step."""
    if text is None:
        return [last]
    try:
        steps = list(dict.fromkeys(int(v) for v in text.split(",")))
    except ValueError:
        steps = []
    if not steps or min(steps) < 0 or max(steps) > last:
        raise CliError(f"--png-at {text!r}: expected steps in [0, {last}] separated by commas, e.g. 18,45")
    return steps


@app.command()
def replay(
    records: list[Path] = typer.Argument(..., metavar="RECORD.npz ...",
                                         help="1 to 6 records (FILE.npz from run --record), shown side by side, in step."),
    gif: Optional[Path] = typer.Option(None, "--gif", help="Write an animated replay to FILE.gif (1280 x 720)."),
    mp4: Optional[Path] = typer.Option(None, "--mp4", help="Write a replay video to FILE.mp4 (1280 x 720; needs ffmpeg)."),
    html: Optional[Path] = typer.Option(None, "--html", help="Write the interactive viewer to FILE.html."),
    png: Optional[Path] = typer.Option(None, "--png", help="Write PNG frames (2560 x 1440) to FILE.png, or FILE-stepK.png "
                                       "for each step of --png-at (default: the last step)."),
    png_at: Optional[str] = typer.Option(None, "--png-at", help="Steps of the PNG frames, e.g. 18,45 (without --png: "
                                         "replay-stepK.png here)."),
    geojson: Optional[Path] = typer.Option(None, "--geojson", help="Write the area, the UAV and target paths, the finds "
                                           "and the false locks to FILE.geojson (lon/lat for an area from GeoJSON, "
                                           "else the area's metres)."),
    maps: Optional[str] = typer.Option(None, "--maps", help="The maps of each record: some of p,chi,psi (default: as "
                                       "many as stay 280 px wide at 1280 x 720)."),
    scale: str = typer.Option("all", "--scale", help="Colour scales: all (over all steps), step (each step's range) "
                              "or log (4 decades below the top)."),
    fps: float = typer.Option(6.0, "--fps", min=0.5, max=60, help="Steps per second of the GIF and MP4."),
):
    """Replay recorded missions as a GIF, an MP4, PNG frames, GeoJSON or an interactive HTML viewer (several records: side by side, in step)."""
    from .plots.mission import SCALE_MODES
    from .replay import Record
    from .replay.html import MAX_RECORDS
    from .replay.layout import parse_maps
    from .replay.outputs import check_outputs

    if png_at is not None and png is None:
        png = Path("replay.png")
    if all(x is None for x in (gif, mp4, html, png, geojson)):
        raise CliError("nothing to write: give --html FILE.html, --gif FILE.gif, --mp4 FILE.mp4, --png FILE.png "
                       "(--png-at 18,45) or --geojson FILE.geojson")
    if not 1 <= len(records) <= MAX_RECORDS:
        raise CliError(f"replay takes 1 to {MAX_RECORDS} records to show side by side, not {len(records)}")
    if scale not in SCALE_MODES:
        raise CliError(f"--scale {scale!r}: must be one of {', '.join(SCALE_MODES)}")
    try:
        keys = parse_maps(maps) if maps is not None else None
    except ValueError as e:
        raise CliError(str(e)) from None
    stem = safe_name(Path(records[0]).stem, "replay")
    gif, mp4, html = _replay_files(gif, mp4, html, stem)
    if png is not None:
        png = _output_file(png, "--png", ".png", {".png"}, f"{stem}.png")
    if geojson is not None:
        geojson = _output_file(geojson, "--geojson", ".geojson", {".geojson", ".json"}, f"{stem}.geojson")
    check_outputs(gif=gif, mp4=mp4, html=html, png=png, geojson=geojson)
    loaded = [Record.load(r) for r in records]
    if len({json.dumps({k: v for k, v in r.grid.items() if k != "geo"}, sort_keys=True) for r in loaded}) > 1:
        raise CliError("the records are on different grids (area or cells): only records of one area can be shown "
                       "side by side")
    steps = _png_steps(png_at, max(int(r["step"][-1]) for r in loaded)) if png is not None else []
    for line in _write_replays(loaded, gif, mp4, html, fps, png=png, png_at=steps, geojson=geojson, maps=keys,
                               scale=scale):
        out.print(line)


@app.command()
def reproduce(
    name: str = typer.Argument(..., help="An experiment (the list: uavsearch reproduce --help)."),
    runs: int = typer.Option(40, "--runs", help="Monte Carlo runs (seeds 0..N-1) per setting."),
    out_dir: Path = typer.Option(Path("out"), "--out", help="Output folder (the run store lives here too)."),
    backend: str = typer.Option("local", "--backend", help="local (processes) or ray."),
    address: Optional[str] = typer.Option(None, "--address", help="A Ray cluster's address (default: start a local Ray)."),
    workers: Optional[int] = typer.Option(None, "--workers", help="Parallel runs (default: all cores)."),
    steps: Optional[int] = typer.Option(None, "--steps", help="Step limit of every mission (default: 100)."),
    sets: list[str] = typer.Option([], "--set", help="Override a scenario field in every run: KEY=VALUE."),
    reports: Optional[Path] = typer.Option(None, "--reports", help="Where to write the reports (default: --out)."),
    rebuild: bool = typer.Option(False, "--rebuild", help="Move a damaged run store aside (kept) and start a new one, "
                                 "salvaging its readable runs."),
):
    """Reproduce an experiment of Section 6: CSV, markdown (ours beside the paper's) and PNG files."""
    import time

    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

    from .experiments import GROUPS, Config, expand, run_experiment
    from .stats import SMALL_N

    names = expand(name)
    if backend not in ("local", "ray"):
        raise CliError(f"--backend {backend!r}: must be local or ray")
    runs = _int("runs", runs, "--runs")
    if workers is not None:
        workers = _int("workers", workers, "--workers")
    if steps is not None:
        steps = _int("steps", steps, "--steps")
    options = _parse_sets(sets)
    if options:
        from .scenario import Scenario

        Scenario.paper().replace(**options)  # an unknown or bad --set fails now, not in a worker
    notes: list[str] = []
    if runs < SMALL_N:  # printed after the reports, so that an error stays the one line on stderr
        notes.append(f"warning: --runs {runs}: intervals from fewer than {SMALL_N} runs are rough")
    writable = _output_dir(out_dir, "--out", must_write=False)
    if reports is not None:
        _output_dir(reports, "--reports")
        report_dir = reports
    elif writable:
        report_dir = out_dir
    else:
        import tempfile

        report_dir = Path(tempfile.mkdtemp(prefix="uavsearch-reports-"))
        notes.append(f"note: --out {out_dir} is read-only: the reports are printed only (write them with --reports DIR)")
    columns = (TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
               TextColumn("eta"), TimeRemainingColumn())
    report, t0 = [], time.time()
    with Progress(*columns, console=err) as bar:
        tasks = {}

        def progress(exp, done, total):
            if exp not in tasks:
                tasks[exp] = bar.add_task(f"{exp} runs", total=total)
            bar.update(tasks[exp], completed=done, total=total)

        def warn(line: str) -> None:
            bar.console.print(f"warning: {line}", markup=False, highlight=False, soft_wrap=True)

        cfg = Config(out=report_dir, runs=runs, steps=steps, backend=backend, workers=workers, address=address,
                     options=options, progress=progress, store_dir=out_dir, rebuild=rebuild, warn=warn)
        try:
            for n in names:
                started = time.time()
                result = run_experiment(n, cfg)
                report.append((n, result, time.time() - started))
        except BaseException:
            bar.live.transient = True  # the error is the one line left on stderr
            raise
    for line in notes:
        err.print(line, markup=False, highlight=False, soft_wrap=True)
    for n, result, secs in report:
        files = ", ".join(str(f) for f in result.files) if report_dir == out_dir or reports is not None else "(not kept)"
        out.print(f"[bold]{n}[/bold] ({secs:.0f} s): " + files)
        out.print(result.markdown)
    if name in GROUPS:
        out_dir = report_dir
        path = out_dir / ("reproduction.md" if name == "all" else f"{name}.md")
        command = f"uavsearch reproduce {name} --runs {runs}" + (f" --steps {steps}" if steps else "")
        title = {"all": "Reproduction of Wang et al. (2023), Section 6",
                 "comms": "Limited communication (beyond the paper)"}.get(name, "Ablations and sensitivity")
        body = [f"# {title}\n\nProduced by `{command}` in {time.time() - t0:.0f} s ({backend} backend).\n"]
        body += [(out_dir / n / f"{n}.md").read_text() for n, _, _ in report if (out_dir / n / f"{n}.md").exists()]
        diffs = [d for _, r, _ in report for d in r.differences]
        if diffs:
            body.append("## Where we differ from the paper by more than the 95% confidence interval\n\n" + "\n".join(
                f"- {w}: ours {iv.fmt()}, paper {p:.2f}" for w, iv, p in diffs) + "\n")
        from .files import write_text

        write_text(path, "\n".join(body))
        out.print(f"summary: {path}")


def _one_line(message: str) -> str:
    return " ".join(str(message).split())


class _Terminated(Exception):
    """SIGTERM, raised in the main thread so that workers and files are closed."""


def _on_sigterm(signum, frame):
    raise _Terminated()


def _failure(e: BaseException) -> tuple[int, str]:
    """The one map from an exception to (exit code, one-line message)."""
    if isinstance(e, _ClickException):
        return 2, e.format_message()
    if isinstance(e, ValidationError):
        first = e.errors()[0]
        where = ".".join(str(p) for p in first["loc"])
        return 2, f"scenario field {where}: {first['msg']}"
    if isinstance(e, UavSearchError):
        return int(getattr(e, "exit_code", 2)), str(e)
    if isinstance(e, (CliError, FileNotFoundError, ValueError)):
        return 2, str(e)
    if isinstance(e, _Terminated):
        return 143, "terminated"
    if isinstance(e, KeyboardInterrupt):
        return 130, "interrupted"
    if isinstance(e, MemoryError):
        return 1, "out of memory (lower the grid size, or see UAVSEARCH_MEMORY_BUDGET in docs/user-guide.md)"
    if isinstance(e, OSError):
        where = f"{e.filename}: " if getattr(e, "filename", None) else ""
        return 1, f"{where}{e.strerror or e}"
    return 1, f"internal error ({type(e).__name__}: {e}); set UAVSEARCH_DEBUG=1 for the traceback, and please report it"


def _experiment_help(command) -> None:
    """`reproduce --help` lists every experiment (read from the registry only when help is asked for)."""
    from .experiments.registry import EXPERIMENTS, GROUPS, SECTION6

    sub = getattr(command, "commands", {}).get("reproduce")
    for p in getattr(sub, "params", []):
        if p.name == "name":
            p.help = (f"An experiment of Section 6: {', '.join(SECTION6)}; an ablation: "
                      f"{', '.join(n for n in EXPERIMENTS if n not in SECTION6)}; or a group: "
                      + ", ".join(f"{g} ({len(v)} experiments)" for g, v in GROUPS.items()) + ".")


def main(argv: Optional[list[str]] = None) -> int:
    """Entry point: runs the app and turns every error into one line: exit 2
    for a usage or input error, 1 for a runtime failure (never a traceback)."""
    import os
    import signal
    import threading

    import matplotlib

    matplotlib.use("Agg")  # the CLI only writes files; the library itself picks no backend
    command = typer.main.get_command(app)
    args = sys.argv[1:] if argv is None else list(argv)
    if "reproduce" in args and any(a in ("--help", "-h") for a in args):
        _experiment_help(command)
    previous = None
    if threading.current_thread() is threading.main_thread():
        previous = signal.signal(signal.SIGTERM, _on_sigterm)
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
    except BaseException as e:  # noqa: BLE001 - the one place that turns errors into lines
        if isinstance(e, SystemExit):
            raise
        if os.environ.get("UAVSEARCH_DEBUG"):
            raise
        code, message = _failure(e)
        print(f"error: {_one_line(message)}", file=sys.stderr)
        return code
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)
    return 0


from . import cli_bench  # noqa: E402,F401  (registers bench on app)
from . import cli_study  # noqa: E402,F401  (registers sweep and compare on app)
from . import cli_scenario  # noqa: E402,F401  (registers scenario list, show and from-geojson)

if __name__ == "__main__":  # python -m uavsearch.cli: the package's module, on whose app every command is registered
    from uavsearch.cli import main as _main

    sys.exit(_main())


def entry() -> None:
    """Console-script wrapper."""
    sys.exit(main())
