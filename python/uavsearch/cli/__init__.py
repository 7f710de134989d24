"""The command line: ``uavsearch demo | run | replay | reproduce | bench |
scenario | sweep | compare | benchmark``.

One app (:mod:`.app`, with its consoles ``err`` and ``out`` and ``main``,
the one place that maps exceptions to one-line messages and exit codes: 2 for
a usage or input error, 1 for a runtime failure) and one module per command
group, each registering its commands on that app. Numbers are checked against
the core's ranges and output paths before any long work starts (:mod:`.inputs`).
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
