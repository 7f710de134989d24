"""``uavsearch bench --against COMMIT``: this build timed side by side with an
older commit's, in one run. The older commit is built once into
``build/base-<commit>/`` (:mod:`uavsearch.bench_base`); each case of
:mod:`uavsearch.bench_side` then runs in both interpreters, alternately, round
after round, so that the machine's load falls on both alike; each
interpreter serves its samples from one process for the whole run, so that no
process start falls between the two samples of a round. Reported: medians
of wall and CPU seconds per step and their ratios (older / this, > 1 is
faster), the median of the rounds' paired ratios with its distribution-free
interval (:func:`uavsearch.stats.median_interval`; none at one round), and
whether both builds give the very same missions (digests).

The child processes run with one BLAS thread each (OPENBLAS_NUM_THREADS and
friends), as every process of uavsearch does. This build loads each preset with
the options that give the older commit's missions (:mod:`uavsearch.legacy`:
the defaults that moved since), so that both time the very same problems and
the digests can agree."""

from __future__ import annotations

import math
import sys
from pathlib import Path
from statistics import median

from .bench_base import Side, base_python, repo_root, resolve
from .bench_side import PRESETS
from .legacy import options_as_of
from .stats import median_interval

#: Rounds of each case by default: the paired ratios' interval then reaches
#: 96.1% (the 2nd to 8th of 9; 5 rounds reach 93.8% with [min, max]).
ROUNDS = 9

#: (label, bench_side arguments, per-step unit)
CASES = (
    ("World.step (paper)", ["world", "2000"], "step"),
    ("CSMTPE planning step, N_U = 3, N_K = 10, shared", ["plan", "3v2", "10", "shared", "5"], "plan"),
    ("CSMTPE planning step, N_U = 6, N_K = 20, shared", ["plan", "6v2", "20", "shared", "3"], "plan"),
    ("CSMTPE planning step, N_U = 3, N_K = 10, rollout", ["plan", "3v2", "10", "rollout", "1"], "plan"),
    ("one env (PettingZoo, paper)", ["env", "1000"], "step"),
    ("16 envs batched", ["batched", "1000"], "step"),
)


def _per_step(r: dict, unit: str) -> tuple[float, float | None]:
    """Median wall seconds per step (plan: per planning step) and CPU seconds if known."""
    if unit == "plan":
        return median(r["seconds"]), None
    return r["seconds"] / r["steps"], r["cpu_seconds"] / r["steps"]


def bench_against(commit: str, rounds: int = ROUNDS, cases=CASES, check_missions: bool = True, progress=None,
                  log=None) -> dict:
    """Time every case `rounds` times in both builds, alternately, and compare.
    Each build serves its samples from one process for the whole run
    (:class:`uavsearch.bench_base.Side`)."""
    sha = resolve(commit)
    old = base_python(commit, log=log)
    new = Path(sys.executable)
    like = options_as_of(sha, PRESETS, repo_root())  # this build, on the older commit's problems
    with Side(old) as side_old, Side(new, like) as side_new:
        sides = {"old": side_old, "new": side_new}
        rows = []
        for label, args, unit in cases:
            wall: dict[str, list[float]] = {"old": [], "new": []}
            cpu: dict[str, list[float]] = {"old": [], "new": []}
            for r in range(rounds):
                # Alternate which build goes first, so that neither always runs on a warmer machine.
                for side in (("old", "new") if r % 2 == 0 else ("new", "old")):
                    w, c = _per_step(sides[side].run(args), unit)
                    wall[side].append(w)
                    if c is not None:
                        cpu[side].append(c)
                if progress:
                    progress()
            rows.append(_row(label, args, rounds, wall, cpu))
        same = None
        if check_missions:
            a, b = side_old.run(["digests", "100"]), side_new.run(["digests", "100"])
            same = {"identical": a == b, "compared": len(a), "differ": sorted(k for k in a if a[k] != b.get(k))}
    return {"against": sha, "rows": rows, "missions": same, "options": like}


def _row(label: str, args: list[str], rounds: int, wall: dict, cpu: dict) -> dict:
    """A case's medians and ratios (older / this) from its rounds."""
    mw = {k: median(v) for k, v in wall.items()}
    mc = {k: median(v) for k, v in cpu.items() if v}
    # The rounds' ratios, old / new, paired by round; their median with its
    # distribution-free interval (and the coverage it reaches at this n).
    iv, level = median_interval(o / n for o, n in zip(wall["old"], wall["new"]))
    bound = lambda v: None if math.isnan(v) else v  # noqa: E731  (JSON has no NaN)
    return {
        "case": label, "args": args, "rounds": rounds,
        "old_s": mw["old"], "new_s": mw["new"], "ratio": mw["old"] / mw["new"], "ratio_paired": iv.estimate,
        "ratio_paired_low": bound(iv.low), "ratio_paired_high": bound(iv.high), "ratio_paired_level": level,
        "old_cpu_s": mc.get("old"), "new_cpu_s": mc.get("new"),
        "ratio_cpu": (mc["old"] / mc["new"]) if mc else None,
        "wall_old": wall["old"], "wall_new": wall["new"],
    }
