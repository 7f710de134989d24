"""``uavsearch demo | run | replay``: one mission, summarised and pictured,
and recorded missions replayed. Registered on the app of ``uavsearch.cli.app``,
whose ``main`` maps every error to one line."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Optional

import numpy as np
import typer
from rich.table import Table

from .. import planner_ref
from ..files import safe_name
from .app import CliError, app, err, out
from .inputs import PICTURES, _int, _output_dir, _output_file, _parse_sets


def _core_methods() -> list[str]:
    from .._core import methods

    return list(methods())



@app.command()
def demo(out_dir: Path = typer.Option(Path("out/demo"), "--out", help="Where to write the pictures.")):
    """The main job: CSMTPE on the paper's scenario, pictured as Fig 11 (and Fig 8)."""
    from ..experiments import write_fig8
    from ..mission import run_mission
    from ..plots.mission import plot_mission
    from ..scenario import Scenario

    _output_dir(out_dir, "--out")
    fig8 = write_fig8(out_dir)
    from ..replay import write_html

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


@app.command()
def run(
    scenario: str = typer.Argument("paper", help="A preset name or a .toml file."),
    method: str = typer.Option("csmtpe", "--method", help="The search method: " + ", ".join(_core_methods())
                                + "; or a Python planner as package.module:Class or path/to/file.py:Class."),
    planner_arg: list[str] = typer.Option([], "--planner-arg", help="A constructor argument of the Python planner: "
                                          "KEY=VALUE, the value read as JSON when it parses, else as text (repeatable)."),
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

    from ..mission import methods, run_mission
    from ..scenario import load_scenario

    from .._core import check_resources

    if method not in methods() and not planner_ref.is_planner(method):
        raise CliError(f"--method {method!r} is not known: choose one of {', '.join(methods())}, "
                       f"or a Python planner as {planner_ref.FORMS}")
    planner_args = planner_ref.parse_args(planner_arg)
    if planner_args and not planner_ref.is_planner(method):
        raise CliError(f"--planner-arg: the built-in method {method} takes no arguments")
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
    from ..replay.outputs import check_outputs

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

        result = run_mission(s, method, seed, steps=steps, record_to=record_to, options=options, progress=tick,
                             planner_args=planner_args)
    written = []
    if record_to is not None and any(x is not None for x in (plot, gif, mp4, html)):
        from ..replay import Record

        rec = Record.load(record_to)
        if plot is not None:
            from ..plots.mission import plot_mission

            plot_mission(rec, plot, which)
        written = _write_replays([rec], gif, mp4, html)
    if scratch is not None:
        scratch.cleanup()
    if as_json:
        print(json.dumps(result.to_json_dict()))
        return
    t = Table(title=f"{result.method} on {result.scenario.name}, seed {seed}")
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
    from ..replay.outputs import SUFFIXES

    return tuple(None if p is None else _output_file(p, f"--{k}", f".{k}", SUFFIXES[k], f"{stem}.{k}")
                 for k, p in (("gif", gif), ("mp4", mp4), ("html", html)))


def _write_replays(records, gif, mp4, html, fps: float = 6.0, **more) -> list[str]:
    """Write --gif/--mp4/--html (and replay's --png, --geojson: ``more``) with a progress bar; the lines to print."""
    from rich.progress import Progress

    from ..replay.outputs import describe, write_outputs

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
    from ..plots.mission import SCALE_MODES
    from ..replay import Record
    from ..replay.html import MAX_RECORDS
    from ..replay.layout import parse_maps
    from ..replay.outputs import check_outputs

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

