"""The command line: ``uavsearch demo | run | replay | reproduce | bench |
scenario | sweep | compare | benchmark``.

One app (:mod:`.app`, with its consoles ``err`` and ``out`` and ``main``,
the one place that maps exceptions to one-line messages and exit codes: 2 for
a usage or input error, 1 for a runtime failure) and one module per command
group, each registering its commands on that app. Numbers are checked against
the core's ranges and output paths before any long work starts (:mod:`.inputs`).

Each command imports the modules that do its work (experiments, sweeps,
plots, replay) inside its own function, so that ``uavsearch --help`` and a
one-line error need none of matplotlib, pandas, scipy or the optional extras
(``tests/test_packaging.py`` checks it). None of these imports dodges a
cycle: nothing below this package imports it. Importing every command's
modules at the top measured 3.7 s against 1.6 s here (Dec 2026, the machine busy).
"""

from __future__ import annotations

from .app import app, entry, main

# Each module registers its commands on app, in the order `uavsearch --help` lists them.
from . import missions  # noqa: E402,F401,I001  (demo, run, replay)
from . import reproduce  # noqa: E402,F401
from . import bench  # noqa: E402,F401
from . import study  # noqa: E402,F401  (sweep, compare)
from . import scenario  # noqa: E402,F401  (scenario list, show, from-geojson)
from . import benchmark  # noqa: E402,F401

__all__ = ["app", "entry", "main"]
