"""``uavsearch reproduce``: an experiment of Section 6 (or an ablation, or a
group of them) as CSV, markdown and PNG files. Registered on the app of
``uavsearch.cli.app``, whose ``main`` maps every error to one line."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from .app import CliError, app, bar_print, err, out, progress_bar
from .inputs import _int, _output_dir, _parse_sets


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


    from ..experiments import GROUPS, Config, expand, run_experiment
    from ..stats import SMALL_N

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
        from ..scenario import Scenario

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
    report, t0 = [], time.time()
    with progress_bar() as bar:
        tasks = {}

        def progress(exp, done, total):
            if exp not in tasks:
                tasks[exp] = bar.add_task(f"{exp} runs", total=total)
            bar.update(tasks[exp], completed=done, total=total)

        cfg = Config(out=report_dir, runs=runs, steps=steps, backend=backend, workers=workers, address=address,
                     options=options, progress=progress, store_dir=out_dir, rebuild=rebuild,
                     warn=lambda line: bar_print(bar, f"warning: {line}"))
        for n in names:
            started = time.time()
            result = run_experiment(n, cfg)
            report.append((n, result, time.time() - started))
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
        from ..files import write_text

        write_text(path, "\n".join(body))
        out.print(f"summary: {path}")

