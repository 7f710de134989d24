"""The optimizer bridge: the built-in MPC objective and decoder for Python
optimizers, on the built-in optimizers' budget; pymoo through ask/tell."""

import numpy as np
import pytest

from uavsearch import PlannerError, Scenario, World, run_mission
from uavsearch.examples.optimizers import CrossEntropy
from uavsearch.optimize import OptimizerPlanner, ProblemSpec, pymoo_planner
from uavsearch.planners import MissionView

FAST = {"planner.horizon": 8, "igafa.n_p": 16, "igafa.n_it": 8, "igafa.n_l": 8}


class Fixed:
    """Proposes the same batches every step (priority lists of cells near the UAVs)."""

    batches = []

    def __init__(self, spec: ProblemSpec):
        self.spec, self.k = spec, 0
        rng = np.random.default_rng(spec.step)
        self.lists = rng.choice(spec.reachable, size=(3, 10, spec.n_var))

    def ask(self):
        x = self.lists[self.k % 3]
        self.k += 1
        Fixed.batches.append(x)
        return x

    def tell(self, x, f):
        Fixed.told = (x, f)


def test_the_bridge_scores_candidates_with_the_built_in_objective_and_decoder():
    s = Scenario.paper().replace(**FAST)
    seen = []

    class Check(OptimizerPlanner):
        def plan(self, view: MissionView):
            pb = view.problem(self._previous)
            genes = np.random.default_rng(view.step).choice(pb.reachable, size=(5, pb.n_genes))
            f = pb.evaluate_priority(genes)
            w = view.world
            for g, v in zip(genes, f):
                plan = w.decode_priority(g, searching=view.searching)
                np.testing.assert_array_equal(pb.decode(g.tolist()), plan)
                # Shared mode: the last step's best plan, shifted by one, drives the prediction.
                driving = None
                if self._previous:
                    driving = np.full_like(plan, 8)
                    for i, uav in enumerate(view.searching):
                        driving[i, :-1] = self._previous[uav][1:]
                assert v == pytest.approx(w.objective(plan, searching=view.searching, driving=driving), rel=1e-12)
            seen.append(view.step)
            return super().plan(view)

    run_mission(s, planner=Check(CrossEntropy, budget=64), seed=1, steps=4)
    assert seen == [0, 1, 2, 3]


def test_an_outside_optimizer_gets_the_built_in_budget_and_the_best_it_found():
    s = Scenario.paper().replace(**FAST)
    Fixed.batches = []
    r = run_mission(s, planner=OptimizerPlanner(Fixed, encoding="priority", name="fixed"), seed=0, steps=2)
    from uavsearch import _core

    budget = _core.evaluation_budget(s.to_json())
    assert r.method == "fixed" and r.evaluations.tolist() == [budget, budget]
    # Batches are cut at the budget; the best is the least J of everything proposed.
    assert sum(len(b) for b in Fixed.batches) >= 2 * budget
    for curve in r.convergence:
        assert np.all(np.diff(curve) <= 0)
    w = World(s, seed=0)
    first = np.concatenate(Fixed.batches)[:budget]
    js = [w.objective(w.decode_priority(g)) for g in first]
    assert r.convergence[0][-1] == pytest.approx(min(js), rel=1e-12)


def test_the_real_encoding_matches_its_priority_list():
    s = Scenario.paper().replace(**FAST)
    checked = []

    class Check(OptimizerPlanner):
        def plan(self, view):
            pb = view.problem()
            lo, hi = pb.bounds
            x = np.random.default_rng(3).uniform(lo, hi, size=(6, 2 * pb.n_genes))
            cells = (np.floor(x[:, 1::2]).astype(int) * 40 + np.floor(x[:, 0::2]).astype(int))
            np.testing.assert_array_equal(pb.evaluate_real(x), pb.evaluate_priority(cells))
            checked.append(True)
            return super().plan(view)

    run_mission(s, planner=Check(CrossEntropy, budget=32), seed=2, steps=1)
    assert checked


def test_the_cross_entropy_example_and_pymoo_run_on_the_budget():
    s = Scenario.paper().replace(**FAST)
    cem = run_mission(s, planner=OptimizerPlanner(CrossEntropy, name="cem"), seed=3, steps=3)
    assert cem.method == "cem" and (cem.evaluations == cem.evaluations[0]).all()
    from pymoo.algorithms.soo.nonconvex.de import DE

    de = run_mission(s, planner=pymoo_planner(lambda: DE(pop_size=16)), seed=3, steps=3)
    assert de.method == "pymoo" and (de.evaluations == cem.evaluations[0]).all()
    assert all(len(c) >= 2 and c[-1] <= c[0] for c in de.convergence)


@pytest.mark.parametrize("ask,match", [(lambda spec: np.zeros((4, spec.n_var + 1)), "expected a batch of shape"),
                                       (lambda spec: np.zeros((0, spec.n_var)), "expected a batch of shape"),
                                       (lambda spec: np.full((2, spec.n_var), np.nan), "with nan at variable 0"),
                                       (lambda spec: np.zeros((2, spec.n_var), dtype=bool), "bool candidates"),
                                       # a uint64 beyond int64 was cast to -2**63 and named so
                                       (lambda spec: np.full((2, spec.n_var), 2**63, dtype=np.uint64),
                                        "candidate 0 with 9223372036854775808 at variable 0: expected finite numbers")])
@pytest.mark.parametrize("encoding", ["real", "priority"])
def test_bad_batches_name_the_step(ask, match, encoding):
    class Bad:
        def __init__(self, spec):
            self.spec = spec

        def ask(self):
            return ask(self.spec)

        def tell(self, x, f):
            pass

    with pytest.raises(PlannerError, match="step 0: .*" + match):
        run_mission(Scenario.paper().replace(**FAST), planner=OptimizerPlanner(Bad, encoding=encoding), steps=2)
    with pytest.raises(PlannerError, match="encoding"):
        OptimizerPlanner(Bad, encoding="binary")


def test_a_shifted_plan_the_uavs_can_no_longer_follow_drives_as_in_the_built_in_mpc():
    """Seed 1, step 9: the last step's best plan, shifted, moves a UAV into a
    cell another now holds; the built-in MPC makes such a move a stay, and so
    does the bridge (it used to refuse the plan). The situation arises under the
    former defaults (the consistent filter, p^F = 0.01, a false lock resumes),
    which the test therefore sets."""
    s = Scenario.paper().replace(
        **{
            "igafa.n_p": 12,
            "sensing.likelihood": "consistent",
            "sensing.p_false": 0.01,
            "mission.false_lock": "resume",
        }
    )
    illegal = []

    class Probe(OptimizerPlanner):
        def plan(self, view):
            if self._previous:
                shifted = np.full((len(view.searching), s.horizon), 8)
                for i, uav in enumerate(view.searching):
                    shifted[i, :-1] = self._previous[uav][1:]
                try:
                    view.world.objective(shifted, searching=view.searching, driving=shifted)
                except PlannerError:
                    illegal.append(view.step)
            return super().plan(view)

    r = run_mission(s, planner=Probe(CrossEntropy, budget=48), seed=1, steps=12)
    assert 9 in illegal and r.steps_run == 12
