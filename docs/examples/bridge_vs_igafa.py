"""A Python optimizer on the paper's problem through the optimizer bridge,
against IGAFA on equal budgets (IGAFA's 1240 candidates per planning step):
the best J of the first planning step of each seed (the same problem for
both), and whole missions (targets found).

    python docs/examples/bridge_vs_igafa.py [--seeds 40] [--steps 100] [--workers 2]
"""

import argparse
import multiprocessing
from concurrent.futures import ProcessPoolExecutor

import numpy as np

import uavsearch as us
from uavsearch.optimize import OptimizerPlanner
from uavsearch.stats import paired_difference


class CrossEntropy:
    """The cross-entropy method on the real encoding, in a few lines: a
    Gaussian per variable, refitted to the best tenth of each batch."""

    def __init__(self, spec):
        self.spec, self.rng = spec, spec.rng
        self.mean = self.rng.uniform(spec.lower, spec.upper)
        self.std = (spec.upper - spec.lower) / 2.0

    def ask(self):
        x = self.rng.normal(self.mean, self.std, size=(self.spec.batch, self.spec.n_var))
        return np.clip(x, self.spec.lower, self.spec.upper - 1e-9)

    def tell(self, x, f):
        elite = x[np.argsort(f)[: max(2, self.spec.batch // 10)]]
        self.mean, self.std = elite.mean(axis=0), elite.std(axis=0) + 0.3


def one(job):
    who, seed, steps = job
    s = us.Scenario.paper()
    planner = OptimizerPlanner(CrossEntropy, name="cem") if who == "cem" else None
    r = us.run_mission(s, "csmtpe", seed=seed, steps=steps, planner=planner)
    return who, seed, r.convergence[0][-1], r.evaluations[0], r.found_per_step


def main(seeds: int, steps: int, workers: int) -> None:
    jobs = [(who, k, steps) for k in range(seeds) for who in ("cem", "csmtpe")]
    if workers <= 1:
        runs = [one(j) for j in jobs]
    else:  # spawned workers (a forked child would inherit a thread pool without its threads)
        with ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn")) as pool:
            runs = list(pool.map(one, jobs))
    by = {who: {k: rest for w, k, *rest in runs if w == who} for who in ("cem", "csmtpe")}
    budget = {int(by[w][k][1]) for w in by for k in by[w]}
    print(f"{seeds} seeds, paper scenario; candidates per planning step: {sorted(budget)} (equal budgets)")
    j_cem = [by["cem"][k][0] for k in range(seeds)]
    j_igafa = [by["csmtpe"][k][0] for k in range(seeds)]
    d = paired_difference(j_cem, j_igafa, warn=False)
    print(f"  best J of the first planning step (lower is better): cem {np.mean(j_cem):.4f}, "
          f"igafa {np.mean(j_igafa):.4f}, difference {d.fmt(4)}")
    at = min(100, steps)
    a = [by["cem"][k][2][at] for k in range(seeds)]
    b = [by["csmtpe"][k][2][at] for k in range(seeds)]
    d = paired_difference(a, b, lo=0, hi=2, warn=False)
    print(f"  targets found by step {at}: cem {np.mean(a):.2f}, igafa {np.mean(b):.2f}, difference {d.fmt()}")


if __name__ == "__main__":
    p = argparse.ArgumentParser()
    p.add_argument("--seeds", type=int, default=40)
    p.add_argument("--steps", type=int, default=100)
    p.add_argument("--workers", type=int, default=2)
    a = p.parse_args()
    main(a.seeds, a.steps, a.workers)
