"""A Python planner against CSMTPE on the same seeds, under the same Table 2
process (locks, tracking, recording): targets found at steps 25, 50 and 100
and the restricted mean time to find, with paired differences.

    python docs/examples/planner_vs_csmtpe.py [--seeds 40] [--steps 100] [--workers 2]
"""

import argparse
import multiprocessing
from concurrent.futures import ProcessPoolExecutor

import numpy as np

import uavsearch as us
# The planner, a few lines: each searching UAV heads for the most promising
# cell near it, P(T_rc) x (1 - chi); read it in python/uavsearch/examples/planners.py.
from uavsearch.examples.planners import Frontier
from uavsearch.stats import paired_difference, restricted_mean_time


def one(job):
    who, seed, steps = job
    s = us.Scenario.paper()
    r = us.run_mission(s, planner=Frontier(), seed=seed, steps=steps) if who == "frontier" \
        else us.run_mission(s, "csmtpe", seed=seed, steps=steps)
    return who, seed, r.found_per_step, r.found_step


def main(seeds: int, steps: int, workers: int) -> dict:
    jobs = [(who, k, steps) for k in range(seeds) for who in ("frontier", "csmtpe")]
    if workers <= 1:
        runs = [one(j) for j in jobs]
    else:  # spawned workers (a forked child would inherit a thread pool without its threads)
        with ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn")) as pool:
            runs = list(pool.map(one, jobs))
    out = {who: {k: (f, fs) for w, k, f, fs in runs if w == who} for who in ("frontier", "csmtpe")}
    print(f"{seeds} seeds, paper scenario (3 UAVs, 2 evasive targets); paired differences frontier - csmtpe (95% CI)")
    rows = {}
    for at in (25, 50, 100):
        if at > steps:
            continue
        a = [out["frontier"][k][0][at] for k in range(seeds)]
        b = [out["csmtpe"][k][0][at] for k in range(seeds)]
        d = paired_difference(a, b, lo=0, hi=2, warn=False)
        rows[at] = (np.mean(a), np.mean(b), d)
        print(f"  found at step {at:3d}: frontier {np.mean(a):.2f}, csmtpe {np.mean(b):.2f}, difference {d.fmt()}")
    ta = [restricted_mean_time(out["frontier"][k][1], steps) for k in range(seeds)]
    tb = [restricted_mean_time(out["csmtpe"][k][1], steps) for k in range(seeds)]
    d = paired_difference(ta, tb, warn=False)
    print(f"  mean time to find (censored at {steps}): frontier {np.mean(ta):.1f}, csmtpe {np.mean(tb):.1f}, "
          f"difference {d.fmt(1)}")
    return rows


if __name__ == "__main__":
    p = argparse.ArgumentParser()
    p.add_argument("--seeds", type=int, default=40)
    p.add_argument("--steps", type=int, default=100)
    p.add_argument("--workers", type=int, default=2)
    a = p.parse_args()
    main(a.seeds, a.steps, a.workers)
