"""The batch's scaling curve for ``uavsearch bench --scaling``: 16 batched
envs (the paper scenario, random actions) on 1, 2, ... threads, each count in
a process of its own (``RAYON_NUM_THREADS``; pinned with
``UAVSEARCH_PIN_THREADS=1`` and free), rounds alternating between the counts,
medians reported; and the model of larger machines from the measured cost.

The model: a batched step of N envs on t threads takes W(t) = s + p
ceil(N / t) / N, s the serial part (the call, the checks, the Python around
it), p the envs' work on one thread. s and p come from the medians at 1 and 2
threads (W(1) = s + p, W(2) = s + p / 2 for even N), so the curve beyond the
cores at hand is W's, not a measurement."""

from __future__ import annotations

import math
import os
import sys
from pathlib import Path
from statistics import median

from .bench_base import run_side


def _run(case: list[str], threads: int, pinned: bool) -> dict:
    return run_side(Path(sys.executable), case, env={"RAYON_NUM_THREADS": str(threads), "UAVSEARCH_PIN_THREADS": "1" if pinned else "0"})


def fit(w1: float, w2: float) -> tuple[float, float]:
    """(s, p) of the model above from the per-step times at 1 and 2 threads."""
    p = 2.0 * (w1 - w2)
    return w1 - p, p


def model(w1: float, w2: float, n: int, threads: int) -> float:
    """W(threads) of the model above, from the per-step times at 1 and 2 threads."""
    s, p = fit(w1, w2)
    return s + p * math.ceil(n / threads) / n


def cores() -> int:
    """The CPUs this process may run on."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)


def default_threads() -> list[int]:
    """The thread counts timed by default: 1, 2, the cores and twice the cores."""
    return sorted({1, 2, cores(), 2 * cores()})


#: Rounds of each thread count by default.
ROUNDS = 5


def bench_scaling(threads: list[int] | None = None, steps: int = 1000, rounds: int = ROUNDS, n: int = 16, progress=None) -> dict:
    """Steps per second of `n` batched envs on each thread count (free and
    pinned), of one env, and the model's curve to 16 cores. `progress` is
    called after each thread count of each round."""
    threads = threads or default_threads()
    runs: dict[str, list[float]] = {"env": []}
    for t in threads:
        runs[f"free {t}"], runs[f"pinned {t}"] = [], []
    for _ in range(rounds):
        r = _run(["env", str(steps)], 1, False)
        runs["env"].append(r["steps"] / r["seconds"])
        for t in threads:
            for pinned in (False, True):
                r = _run(["batched", str(steps), str(n)], t, pinned)
                runs[f"{'pinned' if pinned else 'free'} {t}"].append(r["steps"] / r["seconds"])
            if progress:
                progress()
    m = {k: median(v) for k, v in runs.items()}
    rows = []
    for t in threads:
        rows.append({"threads": t, "steps_per_s": m[f"free {t}"], "steps_per_s_pinned": m[f"pinned {t}"],
                     "ratio_to_env": m[f"free {t}"] / m["env"], "ratio_to_env_pinned": m[f"pinned {t}"] / m["env"]})
    curve = []
    if 1 in threads and 2 in threads:
        # Per batched step (n envs), seconds, from the pinned medians (the steadier ones).
        w1, w2 = n / m["pinned 1"], n / m["pinned 2"]
        for t in (1, 2, 4, 8, 16):
            rate = n / model(w1, w2, n, t)
            curve.append({"threads": t, "steps_per_s": rate, "ratio_to_env": rate / m["env"]})
        s, p = fit(w1, w2)
        fitted = {"serial_share": s / w1, "serial_us": s * 1e6, "per_env_us": p / n * 1e6}
    else:
        fitted = None
    return {"batch": n, "cores": cores(), "rounds": rounds, "env_steps_per_s": m["env"], "rows": rows, "model": curve,
            "fit": fitted, "runs": runs}
