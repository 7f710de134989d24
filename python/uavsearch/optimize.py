"""The optimizer bridge: a Python optimizer inside the built-in MPC.

Each planning step, :class:`OptimizerPlanner` builds the step's problem in the
core (the objective J of Eq 25 in the scenario's mode, the priority decoder of
Section 5.1.1, the shared mode's driving plan from the last step's best, as
``csmtpe`` has them), makes a fresh optimizer for it, and runs its ask/tell
loop until the budget is spent (by default IGAFA's, so the two compare on
equal terms). Candidates are evaluated in batches in Rust, in parallel, with
the GIL released; the best plan's first controls are applied.

An optimizer is any object with ``ask() -> array (n, n_var)`` and
``tell(x, f)`` (minimising ``f``), and optionally ``done() -> bool``; it is
made by a factory called with a :class:`ProblemSpec`. With
``encoding="real"`` (the default) a candidate is 2 N_L numbers, one (column,
row) position per gene in cell units inside ``spec.lower``/``spec.upper``,
rounded to the cell that holds it (the relaxation PE-PSO, PE-DE and PE-ABC
use); with ``encoding="priority"`` it is N_L mission cells (pick them from
``spec.reachable``). :func:`pymoo_planner` wraps a pymoo algorithm.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from ._core import PlannerError
from .planners import MissionView, PlanResult


@dataclass(frozen=True)
class ProblemSpec:
    """What an optimizer is told about one planning step's problem."""

    #: "real" or "priority".
    encoding: str
    #: Variables of a candidate: 2 N_L (real) or N_L (priority).
    n_var: int
    #: Bounds of each variable (real: the reachable box in cell units; priority: 0 and N_cells - 1).
    lower: np.ndarray
    upper: np.ndarray
    #: Mission cells a searching UAV can reach within the horizon.
    reachable: np.ndarray
    #: Candidates this step may evaluate.
    budget: int
    #: The built-in optimizers' population N_P (a natural batch size).
    batch: int
    #: This step's random stream (seeded by the mission's seed and the step).
    rng: np.random.Generator
    step: int


class OptimizerPlanner:
    """A Python planner: the built-in MPC with the optimizer ``make(spec)``.

    ``budget`` is the candidates per step (default: the built-in optimizers',
    ``view.budget``). ``name`` names the method in results.
    """

    def __init__(self, make: Callable[[ProblemSpec], Any], *, encoding: str = "real", budget: int | None = None,
                 name: str = "python-optimizer"):
        if encoding not in ("real", "priority"):
            raise PlannerError(f"encoding = {encoding!r} is not known: must be \"real\" or \"priority\"")
        if budget is not None and (isinstance(budget, bool) or not isinstance(budget, int) or budget < 1):
            raise PlannerError(f"budget = {budget!r} is out of range: must be an integer >= 1")
        self.make, self.encoding, self.budget, self.name = make, encoding, budget, name
        self._previous: dict[int, list[int]] | None = None

    def reset(self, scenario, seed: int) -> None:
        self._previous = None

    def plan(self, view: MissionView) -> PlanResult:
        pb = view.problem(self._previous)
        budget = self.budget or view.budget
        n_l = pb.n_genes
        if self.encoding == "real":
            lower, upper = pb.bounds
            evaluate, n_var = pb.evaluate_real, 2 * n_l
        else:
            n_cells = view.existence.size
            lower, upper = np.zeros(n_l), np.full(n_l, n_cells - 1.0)
            evaluate, n_var = pb.evaluate_priority, n_l
        spec = ProblemSpec(self.encoding, n_var, lower, upper, pb.reachable, budget, view.scenario.igafa.n_p,
                           np.random.default_rng([view.seed, view.step]), view.step)
        opt = self.make(spec)
        while pb.evaluations < budget:
            x = np.asarray(opt.ask())
            if x.ndim == 1:
                x = x[None, :]
            if x.ndim != 2 or x.shape[1] != n_var or len(x) == 0:
                raise PlannerError(f"step {view.step}: the optimizer asked {x.shape}: expected a batch of shape (n >= 1, {n_var})")
            if x.dtype.kind not in "iuf":  # complex, boolean, strings, objects: never cast silently
                raise PlannerError(f"step {view.step}: the optimizer asked {x.dtype} candidates: expected real numbers")
            if not (np.abs(x.astype(np.float64)) < 2.0**53).all():  # NaN fails too; so does a uint64 that int64 would wrap
                r, c = map(int, np.argwhere(~(np.abs(x.astype(np.float64)) < 2.0**53))[0])
                raise PlannerError(f"step {view.step}: the optimizer asked candidate {r} with {x[r, c]} at variable {c}: "
                                   "expected finite numbers (of magnitude below 2^53)")
            x = x[: budget - pb.evaluations]
            if self.encoding == "real":
                f = evaluate(np.ascontiguousarray(x, dtype=np.float64))
            else:
                f = evaluate(np.ascontiguousarray(np.rint(x), dtype=np.int64))
            opt.tell(x, f)
            if callable(getattr(opt, "done", None)) and opt.done():
                break
        plan = pb.best_plan
        self._previous = {uav: plan[s].tolist() for s, uav in enumerate(view.searching)}
        curve, curve_evals = pb.convergence
        return PlanResult(controls=plan[:, 0].tolist(), plan=plan, evaluations=pb.evaluations,
                          convergence=curve, convergence_evaluations=curve_evals)


class _PymooAskTell:
    """pymoo's ask/tell interface over one step's problem."""

    def __init__(self, algorithm, spec: ProblemSpec):
        from pymoo.core.problem import Problem

        self.problem = Problem(n_var=spec.n_var, n_obj=1, xl=spec.lower, xu=spec.upper)
        self.algorithm = algorithm
        algorithm.setup(self.problem, termination=("n_evals", spec.budget), seed=int(spec.rng.integers(2**31)),
                        verbose=False)
        self.pop = None

    def ask(self):
        self.pop = self.algorithm.ask()
        return self.pop.get("X")

    def tell(self, x, f):
        from pymoo.core.evaluator import Evaluator
        from pymoo.problems.static import StaticProblem

        f = np.asarray(f, dtype=float)
        if len(f) < len(self.pop):  # the budget ran out inside the batch
            self.pop = self.pop[: len(f)]
        Evaluator().eval(StaticProblem(self.problem, F=f[:, None]), self.pop)
        self.algorithm.tell(infills=self.pop)

    def done(self):
        return not self.algorithm.has_next()


def pymoo_planner(make_algorithm: Callable[[], Any], **kwargs) -> OptimizerPlanner:
    """An :class:`OptimizerPlanner` running a fresh pymoo algorithm each step,
    e.g. ``pymoo_planner(lambda: DE(pop_size=40))`` (real encoding)."""
    kwargs.setdefault("name", "pymoo")
    return OptimizerPlanner(lambda spec: _PymooAskTell(make_algorithm(), spec), **kwargs)
