"""Issue 18, the envs' and the planners' inputs: a masked request is refused
in "raise" mode even when an earlier UAV takes the cell, reset options are
never ignored silently, masks are honoured everywhere, booleans and floats are
never taken as integers, shapes are never flattened, no step before reset,
masked cells drawn, and the optimizer bridge refuses complex, NaN and
mismatched values."""

import warnings

import numpy as np
import pytest

import uavsearch as us
from uavsearch.env import SearchEnv, VectorSearchEnv, parallel_env
from uavsearch.env.spaces import EnvError
from uavsearch.optimize import OptimizerPlanner
from uavsearch.planners import PlanResult

FAST = {"planner.horizon": 3, "igafa.n_p": 4, "igafa.n_it": 1}
#: Two UAVs two cells apart on one row: (row 8, col 8) and (row 8, col 10).
TWO = us.Scenario.paper().replace(uavs=[[850.0, 850.0], [1050.0, 850.0]])
ZONE = us.Scenario.paper().replace(**{"no_fly": [{"polygon": [[900.0, 700.0], [1200.0, 700.0], [1200.0, 1000.0],
                                                              [900.0, 1000.0]]}]})


def test_raise_refuses_a_move_into_the_cell_an_earlier_uav_takes():
    e = parallel_env(TWO, invalid_action="raise")
    e.reset(seed=0)
    cells = e._core.world().uav_cells.copy()
    with pytest.raises(us.PlannerError, match="UAV 1|uav_1"):
        e.step({"uav_0": 0, "uav_1": 4})  # E and W: both into (8, 9)
    assert np.array_equal(e._core.world().uav_cells, cells)  # nothing was applied
    g = SearchEnv(TWO, invalid_action="raise")
    g.reset(seed=0)
    with pytest.raises(us.PlannerError):
        g.step([0, 4])
    e.step({"uav_0": 0, "uav_1": 8})  # one of them: fine
    stay = parallel_env(TWO)  # "stay": the second stays, as documented
    stay.reset(seed=0)
    stay.step({"uav_0": 0, "uav_1": 4})
    assert stay._core.world().last_controls == [0, 8]


def test_reset_options_are_never_ignored_silently():
    for env in (SearchEnv("paper"), parallel_env("paper"), VectorSearchEnv(2, "paper")):
        with pytest.warns(UserWarning, match="'steps' ignored"):
            env.reset(seed=0, options={"steps": 5})
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            env.reset(seed=0, options={})
            env.reset(seed=0, options=None)
        with pytest.raises(EnvError, match="dict"):
            env.reset(seed=0, options=[1])


def test_world_legal_controls_honour_the_mask():
    w = us.World(ZONE.replace(uavs=[[850.0, 850.0], [2050.0, 2050.0], [3050.0, 3050.0]]))
    free = w.free_mask
    legal = w.legal_controls(0)
    r, c = divmod(int(w.uav_cells[0]), 40)
    steps = us.world.CONTROL_STEPS
    assert not free[8, 9] and 0 not in legal
    for u in range(9):
        dc, dr = steps[u]
        assert (u in legal) == bool(free[r + dr, c + dc])
        if u in legal:
            us.World(w.scenario).step([u, 8, 8])  # every legal control steps


def test_booleans_and_floats_are_never_integers(tmp_path):
    e = SearchEnv("paper")
    e.reset(seed=0)
    for bad in ([0, 0, True], [0, np.True_, 0], np.array([0, 0, 1], dtype=bool), [0, 0, 1.0], [0, 0, 1.5]):
        with pytest.raises(EnvError):
            e.step(bad)
    v = VectorSearchEnv(2, "paper")
    v.reset(seed=0)
    with pytest.raises(EnvError):
        v.step([[0, 0, True], [8, 8, 8]])
    with pytest.raises(us.ModelError):
        us.model.shift_cell(1.5, 3, 10)
    with pytest.raises(us.ModelError):
        us.model.shift_cell(3, [1.0, 2.0], 10)
    assert us.model.shift_cell(np.int32(0), 2, 10) == 1

    seen = []

    class Probe:
        def plan(self, view):
            for bad in (1.5, True, "1", np.float64(1.0)):
                with pytest.raises(us.PlannerError):
                    view.legal_controls(bad)
            with pytest.raises(us.PlannerError):
                view.legal_controls(0, [0.5, 1, 2])
            for uav, cells in ((-1, None), (2**70, None), (10**400, None), (3, None), (0, [2**70, 1, 2]), (0, [-1, 1, 2])):
                with pytest.raises(us.PlannerError, match=r"legal_controls: .*uav must be in \[0, 3\)"):
                    view.legal_controls(uav, cells)  # the fuzz's OverflowError before: never a traceback
            seen.append(view.legal_controls(np.int64(1)))
            return [8] * len(view.searching)

    us.run_mission(us.Scenario.paper(), planner=Probe(), steps=1)
    assert seen and seen[0]


def test_shapes_are_never_flattened():
    w = us.World(us.Scenario.paper())
    for bad in (np.zeros((3, 1), dtype=int), np.zeros((1, 3), dtype=int), [[0], [0], [0]]):
        with pytest.raises(us.WorldError):
            w.step(bad)
    assert w.step_count == 0
    w.step(np.array([8, 8, 8]))
    assert w.step_count == 1


def test_no_step_before_reset():
    with pytest.raises(EnvError, match="reset"):
        SearchEnv("paper").step([8, 8, 8])
    with pytest.raises(EnvError, match="reset"):
        VectorSearchEnv(2, "paper").step(np.full((2, 3), 8))
    with pytest.raises(EnvError, match="reset"):
        parallel_env("paper").step({"uav_0": 8})


def test_seeds_and_rewards_are_checked_naming_them():
    SearchEnv("paper").reset(seed=np.int64(5))
    parallel_env("paper").reset(seed=np.uint32(5))
    v = VectorSearchEnv(2, "paper")
    v.reset(seed=np.int64(3))
    assert v.seeds == [3, 4]
    v.reset(seed=np.array([7, 9]))
    assert v.seeds == [7, 9]
    for bad in (1.5, "3", True, -1, 2**64):
        with pytest.raises(EnvError, match="seed"):
            v.reset(seed=bad)
        with pytest.raises(EnvError, match="seed"):
            SearchEnv("paper").reset(seed=bad)
    for name in ("reward_found", "false_lock_penalty", "step_penalty"):
        for bad in ("x", float("nan"), True, None, float("inf")):
            with pytest.raises(EnvError, match=name):
                SearchEnv("paper", **{name: bad})


def test_rgb_array_draws_masked_cells():
    from uavsearch.env.render import MASKED

    s = ZONE.replace(uavs=[[2050.0, 2050.0], [3050.0, 3050.0], [3550.0, 3550.0]])
    for env in (parallel_env(s, render_mode="rgb_array"), SearchEnv(s, render_mode="rgb_array")):
        env.reset(seed=0)
        img = env.render()[::-1]  # row 0 at y = 0
        free = us.World(s).free_mask
        for r, c in [(8, 9), (8, 10), (9, 11)]:
            assert not free[r, c] and np.array_equal(img[r * 8 + 4, c * 8 + 4], MASKED)
        assert free[20, 20] and not np.array_equal(img[20 * 8 + 4, 20 * 8 + 4], MASKED)


class _Uniform:
    def __init__(self, spec, dtype=float, change=None):
        self.spec, self.change = spec, change

    def ask(self):
        x = self.spec.rng.uniform(self.spec.lower, self.spec.upper, (4, self.spec.n_var))
        return self.change(x) if self.change else x

    def tell(self, x, f):
        pass


@pytest.mark.parametrize("change, needle", [
    (lambda x: x + 1j, "complex"),
    (lambda x: x.astype(bool), "bool"),
    (lambda x: x.astype(str), "<U"),
    (lambda x: np.where(x > 0, np.nan, x), "finite"),
    (lambda x: np.full_like(x, np.inf), "finite"),
])
def test_the_bridge_refuses_candidates_that_are_not_real_numbers(change, needle):
    p = OptimizerPlanner(lambda spec: _Uniform(spec, change=change))
    with pytest.raises(us.PlannerError, match=needle):
        us.run_mission(us.Scenario.paper(), planner=p, steps=1, options=FAST)


@pytest.mark.parametrize("conv, evals, needle", [
    ([float("nan"), 1.0], [1, 2], "finite"),
    ([1.0, float("inf")], [1, 2], "finite"),
    ([1.0 + 2j], [1], "finite real"),
    ([1.0, 2.0], [1], "2 convergence values but 1"),
    ([], [3], "0 convergence values but 1"),
    ([1.0, 2.0], [5, 3], "never decrease"),
    ([1.0], [-1], "never decrease"),
    ([[1.0]], [1], "finite real"),
])
def test_a_planner_s_convergence_is_checked(conv, evals, needle):
    class P:
        def plan(self, view):
            return PlanResult([8] * len(view.searching), convergence=conv, convergence_evaluations=evals)

    with pytest.raises(us.PlannerError, match=needle):
        us.run_mission(us.Scenario.paper(), planner=P(), steps=1)


@pytest.mark.parametrize("kw,needle", [
    ({"evaluations": -1}, r"step 0: PlanResult.evaluations = -1 is out of range: must be an integer in \[0, 2\*\*63 - 1\]"),
    ({"evaluations": 2**63}, r"evaluations = 9223372036854775808 is out of range"),
    ({"evaluations": 10**400}, r"evaluations = 1000.* is out of range"),  # the fuzz found this one: OverflowError
    ({"evaluations": True}, r"evaluations = True is out of range"),
    ({"plan": np.full((3, 2), 2**63, dtype=np.uint64)}, r"step 0: PlanResult.plan: expected controls in \[0, 8\], got values in \[9223372036854775808, "),
    ({"plan": np.full((3, 2), -1)}, r"plan: expected controls in \[0, 8\]"),
    ({"convergence": [1.0], "convergence_evaluations": np.array([2**63], dtype=np.uint64)}, r"in \[0, 2\*\*63 - 1\]"),
    ({"convergence": [1.0, 2.0], "convergence_evaluations": np.array([5, 3], dtype=np.uint64)}, "never decrease"),
    ({"convergence": [1.0], "convergence_evaluations": [2**70]}, "never decrease"),
])
def test_a_planner_s_counts_and_plan_outside_what_the_results_hold_are_one_planner_error(kw, needle):
    class P:
        def plan(self, view):
            return PlanResult([8] * len(view.searching), **kw)

    with pytest.raises(us.PlannerError, match=needle):
        us.run_mission(us.Scenario.paper(), planner=P(), steps=1)


def test_the_largest_count_is_kept_as_given():
    class P:
        def plan(self, view):
            return PlanResult([8] * len(view.searching), evaluations=2**63 - 1, plan=np.full((3, 2), 8, dtype=np.uint64),
                              convergence=[1.0], convergence_evaluations=np.array([2**63 - 1], dtype=np.uint64))

    r = us.run_mission(us.Scenario.paper(), planner=P(), steps=1)
    assert r.evaluations.tolist() == [2**63 - 1] and r.convergence_evaluations[0].tolist() == [2**63 - 1]


def test_a_good_convergence_is_kept():
    class P:
        def plan(self, view):
            return PlanResult([8] * len(view.searching), evaluations=np.int64(3), convergence=np.array([2.0, 1.5]),
                              convergence_evaluations=[2, 3])

    r = us.run_mission(us.Scenario.paper(), planner=P(), steps=2)
    assert r.convergence[0].tolist() == [2.0, 1.5] and r.convergence_evaluations[0].tolist() == [2, 3]
    assert r.evaluations.tolist() == [3, 3]


def test_every_env_takes_its_option_defaults_from_the_core():
    """Each env option's default is defined once, in the core (EnvOptions::default): the
    keywords of every env and of PolicyPlanner show the core's values, and a core env made
    with no options steps exactly as one made with those values written out."""
    import inspect

    from uavsearch import _core
    from uavsearch.env import PolicyPlanner, SearchParallelEnv

    d = _core.env_defaults()
    assert d["reward"] in _core.env_choices()["reward"] and d["maps"] in _core.env_choices()["maps"]
    for f in (SearchParallelEnv.__init__, SearchEnv.__init__, VectorSearchEnv.__init__, PolicyPlanner.__init__):
        params = inspect.signature(f).parameters
        shown = {k: params[k].default for k in d if k in params}
        assert shown and shown == {k: d[k] for k in shown}, f.__qualname__
    j = us.Scenario.paper().replace(**FAST).to_json()
    written = _core.EnvOptions(**{k: v for k, v in d.items() if k != "autoreset"})
    bare, written = _core.SearchEnvCore(j, 3), _core.SearchEnvCore(j, 3, options=written)
    for _ in range(3):
        a = np.array([0, 1, 2], dtype=np.int64)
        assert bare.step(a) == written.step(a)
    assert bare.to_state() == written.to_state()


@pytest.mark.parametrize("name", ["reward", "maps", "invalid_action", "autoreset"])
def test_an_unknown_choice_names_the_option_and_every_name(name):
    from uavsearch import _core

    j = us.Scenario.paper().replace(**FAST).to_json()
    with pytest.raises(us.PlannerError) as e:
        if name == "autoreset":
            _core.EnvBatch(j, [0], autoreset="no-such")
        else:
            _core.EnvOptions(**{name: "no-such"})
    names = _core.env_choices()[name]
    assert str(e.value).startswith(f'{name} = "no-such" is not known') and all(f'"{n}"' in str(e.value) for n in names)
