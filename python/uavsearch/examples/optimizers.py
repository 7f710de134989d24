"""An ask/tell optimizer for the optimizer bridge, in a few lines: the
cross-entropy method on the real encoding (a Gaussian per variable, refitted
to the best tenth of each batch).

    from uavsearch.optimize import OptimizerPlanner
    from uavsearch.examples.optimizers import CrossEntropy
    planner = OptimizerPlanner(CrossEntropy, name="cem")
"""

from __future__ import annotations

import numpy as np


class CrossEntropy:
    def __init__(self, spec, elite: float = 0.1):
        self.spec, self.rng = spec, spec.rng
        self.mean = self.rng.uniform(spec.lower, spec.upper)
        self.std = (spec.upper - spec.lower) / 2.0
        self.n_elite = max(2, int(elite * spec.batch))

    def ask(self):
        x = self.rng.normal(self.mean, self.std, size=(self.spec.batch, self.spec.n_var))
        return np.clip(x, self.spec.lower, self.spec.upper - 1e-9)

    def tell(self, x, f):
        best = x[np.argsort(f)[: self.n_elite]]
        self.mean, self.std = best.mean(axis=0), best.std(axis=0) + 0.3
