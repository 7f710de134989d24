"""The one app every command is registered on, its consoles and the one place
that maps exceptions to messages and exit codes (``main``).

Every error is one line on stderr: exit code 2 for a usage or input error, 1
for a runtime failure. The command modules of this package import from here
(never the reverse); ``uavsearch.cli`` imports them all, so that importing
the package registers every command.
"""

from __future__ import annotations

import os
import sys
from contextlib import contextmanager
from typing import Iterator, Optional

import typer
from pydantic import ValidationError
from rich.console import Console
from rich.progress import (BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn,
                           TimeRemainingColumn)

from .._core import UavSearchError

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
out = Console() if sys.stdout.isatty() else Console(width=int(os.environ.get("COLUMNS") or 0) or 250)


@contextmanager
def progress_bar() -> Iterator[Progress]:
    """The progress bar of long work, on stderr; on an error it is cleared, so
    the error is the one line left on stderr."""
    columns = (TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
               TextColumn("eta"), TimeRemainingColumn())
    with Progress(*columns, console=err, transient=False) as bar:
        try:
            yield bar
        except BaseException:
            bar.live.transient = True
            raise


def bar_print(bar: Progress, line: str) -> None:
    """One plain line above the progress bar (a warning, a note)."""
    bar.console.print(line, markup=False, highlight=False, soft_wrap=True)


def _version(value: bool) -> None:
    if value:
        from .. import __version__
        from ..provenance import code_version, git_commit

        commit = git_commit()
        print(f"uavsearch {__version__} (code version {code_version()}"
              + (f", git {commit[:12]}{'+dirty' if commit.endswith('+dirty') else ''}" if commit else "") + ")")
        raise typer.Exit()


@app.callback()
def _root(version: bool = typer.Option(False, "--version", is_eager=True, callback=_version,
                                       help="Print the version (and the code version runs are keyed by) and exit.")):
    """Multi-UAV cooperative search of evasive moving targets (Wang et al. 2023)."""


class CliError(Exception):
    """A user-facing error: printed as one line, exit code 2."""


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
    from ..experiments.registry import EXPERIMENTS, GROUPS, SECTION6

    sub = getattr(command, "commands", {}).get("reproduce")
    for p in getattr(sub, "params", []):
        if p.name == "name":
            p.help = (f"An experiment of Section 6: {', '.join(SECTION6)}; an ablation: "
                      f"{', '.join(n for n in EXPERIMENTS if n not in SECTION6)}; or a group: "
                      + ", ".join(f"{g} ({len(v)} experiments)" for g, v in GROUPS.items()) + ".")


def _use_agg() -> None:
    """The CLI only writes files: matplotlib's Agg backend, whatever MPLBACKEND
    says (the library itself picks none). Set in the environment when matplotlib
    is not loaded yet, so that a command that draws nothing does not import it
    (0.3 s of every `uavsearch --help`); else switched to."""
    loaded = sys.modules.get("matplotlib")
    if loaded is None:
        os.environ["MPLBACKEND"] = "Agg"
    else:
        loaded.use("Agg")


def main(argv: Optional[list[str]] = None) -> int:
    """Entry point: runs the app and turns every error into one line: exit 2
    for a usage or input error, 1 for a runtime failure (never a traceback)."""
    import signal
    import threading

    _use_agg()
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


def entry() -> None:
    """Console-script wrapper."""
    sys.exit(main())
