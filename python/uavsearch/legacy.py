"""The options that give an older commit's missions on today's code: the one
place that knows which defaults moved, read by ``tests/test_golden.py`` (the
old model is still there, exactly) and by ``uavsearch bench --against`` (so
that an older build and this one are timed on the same problems).

Issue 17 (commits c2dc95d to 0518871) changed the defaults: the paper's
likelihood of Eq 11-12 instead of the consistent one, p^F = 0.15 instead of
0.01, a false lock detaches instead of resuming the search, and the no-prior
presets' targets start from the priors while the UAVs' map is uniform. Later
changes of a default (the horizon and the warm start of a user scenario,
issue 20) leave the presets as they were: they set the paper's values.
"""

from __future__ import annotations

import subprocess
from pathlib import Path

from .scenario import load_scenario

#: The last commit of issue 17's change of the defaults: a base that has it
#: needs no options; an older one needs :func:`old_defaults`.
DEFAULTS_MOVED = "0518871397b7d62dcc1327a00d4f6100f6e1cec5"


def old_defaults(preset: str) -> dict:
    """The options that give a preset's missions as they were before issue 17."""
    opts = {"sensing.likelihood": "consistent", "sensing.p_false": 0.01, "mission.false_lock": "resume"}
    if preset.endswith("-noprior"):
        n = load_scenario(preset).n_targets
        opts.update({"maps.prior": "targets", "targets": [{"kind": "uniform"}] * n})
    return opts


def options_as_of(base: str, presets, root: Path) -> dict[str, dict]:
    """{preset: the options this code needs to give the missions of commit ``base``}
    (empty for a base that already has today's defaults)."""
    r = subprocess.run(["git", "-C", str(root), "merge-base", "--is-ancestor", DEFAULTS_MOVED, base],
                       capture_output=True, text=True)
    if r.returncode == 0:
        return {}
    return {p: old_defaults(p) for p in presets}
