"""The Python-side errors, under the one base class ``UavSearchError`` (the
core's errors are defined in the binding). ``exit_code`` is what the command
line exits with: 2 for a usage or input error, 1 for a runtime failure."""

from __future__ import annotations

from ._core import PlannerError, UavSearchError


class StoreError(UavSearchError):
    """A run store that cannot be used: damaged, foreign, read-only and incomplete."""

    exit_code = 2


class BackendError(UavSearchError):
    """A backend that cannot run the sweep (an unreachable Ray cluster, a dead worker pool)."""

    exit_code = 1


class MissingExtraError(UavSearchError):
    """A command needs an optional dependency that is not installed (pip install 'uavsearch[EXTRA]')."""

    exit_code = 1


class BaseBuildError(UavSearchError):
    """An older commit could not be built for ``uavsearch bench --against``."""

    exit_code = 1


class InputError(UavSearchError, ValueError):
    """A file or value given to the tool that it cannot use (too large, not a regular file, malformed)."""

    exit_code = 2


class StoreWriteError(StoreError):
    """A run store that cannot be written now (a full disk, an I/O error); the runs stored so far are kept."""

    exit_code = 1


class UserCodeError(PlannerError):
    """The user's own code (a Python planner or optimizer) raised: names the planner, the step and the run."""

    exit_code = 1
