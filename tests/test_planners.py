"""Python planners under Table 2's rules: the same mission as a built-in
planner's when they choose the same controls, a read-only view, errors that
name the step, the UAV and the control, and the command line."""

import json

import numpy as np
import pytest

import uavsearch as us
from uavsearch import PlannerError, Scenario, World, run_mission
from uavsearch.cli import main
from uavsearch.planners import MissionView, PlanResult, load_planner
from uavsearch.world import CONTROL_STEPS

FAST = {"planner.horizon": 8, "igafa.n_p": 16, "igafa.n_it": 8}
STEP_OF = {s: u for u, s in enumerate(CONTROL_STEPS)}


class Replay:
    """Plays back the controls a built-in mission applied (searching UAVs only)."""

    name = "replay"

    def __init__(self, trajectories, nx=40):
        self.steps = [[STEP_OF[(int(y % nx - x % nx), int(y // nx - x // nx))] for x, y in zip(a, b)]
                      for a, b in zip(trajectories[:-1], trajectories[1:])]
        self.seen = []
        self.resets = 0

    def reset(self, scenario, seed):
        self.resets += 1

    def plan(self, view):
        self.seen.append((view.step, view.searching, view.tracking))
        return [self.steps[view.step][u] for u in view.searching]


@pytest.mark.parametrize("method,seed", [("csmtpe", 2), ("greedy", 4)])
def test_a_python_planner_with_a_built_in_planners_controls_gives_its_mission(method, seed):
    s = Scenario.paper().replace(**FAST)
    ref = run_mission(s, method, seed, steps=60, record=True)
    p = Replay(ref.trajectories)
    ticks = []
    r = run_mission(s, planner=p, seed=seed, steps=60, record=True, progress=lambda *a: ticks.append(a))
    assert r.method == "replay" and p.resets == 1
    np.testing.assert_array_equal(r.found_per_step, ref.found_per_step)
    np.testing.assert_array_equal(r.trajectories, ref.trajectories)
    np.testing.assert_array_equal(r.target_trajectories, ref.target_trajectories)
    assert r.found_step == ref.found_step and r.false_locks == ref.false_locks and r.steps_run == ref.steps_run
    assert len(r.records) == len(ref.records)
    np.testing.assert_array_equal(r.records[-1]["prob"], ref.records[-1]["prob"])
    assert r.records[-1]["tracking"] == ref.records[-1]["tracking"]
    assert len(ticks) == r.steps_run and ticks[-1][0] == r.steps_run
    # The view's searching UAVs are those not tracking, in order.
    for k, searching, tracking in p.seen:
        assert searching == tuple(i for i, t in enumerate(tracking) if t is None)


def test_the_view_is_read_only_and_matches_the_world():
    s = Scenario.paper().replace(**FAST)
    checked = []

    class Probe:
        def plan(self, view: MissionView):
            if view.step == 3:
                w = World(s, seed=7)
                for c in ([0, 2, 4], [1, 2, 3], [0, 0, 0]):
                    w.step(c)
                np.testing.assert_array_equal(view.probability, w.probability)
                np.testing.assert_array_equal(view.existence, w.existence)
                np.testing.assert_array_equal(view.uav_cells, w.uav_cells)
                for a in (view.probability, view.certainty, view.response, view.uav_cells, view.existence):
                    with pytest.raises(ValueError):
                        a[0] = 0.5
                plan = np.array([[0] * 8, [6] * 8, [4] * 8])
                assert view.objective(plan) == pytest.approx(w.objective(plan))
                genes = [100, 700, 1300, 200]
                np.testing.assert_array_equal(view.decode_priority(genes), w.decode_priority(genes))
                # The view's world is a copy: stepping it changes nothing.
                view.world.step([8, 8, 8])
                assert view.world.step_count == 4 and view._m.steps_run == 3
                assert view.budget == us._core.evaluation_budget(s.to_json())
                checked.append(True)
            return [[0, 2, 4], [1, 2, 3], [0, 0, 0], [8, 8, 8]][min(view.step, 3)]

    run_mission(s, planner=Probe(), seed=7, steps=5)
    assert checked


def test_legal_controls_are_the_grid_and_the_other_uavs():
    s = Scenario.paper().replace(uavs=[[50.0, 50.0], [150.0, 50.0], [150.0, 150.0]])

    class Check:
        def plan(self, view):
            assert view.legal_controls(0) == [2, 8]  # the corner and the others leave north and stay
            cells = [int(c) for c in view.uav_cells]
            for uav in range(3):
                r, c = divmod(cells[uav], 40)
                want = [u for u, (dc, dr) in enumerate(CONTROL_STEPS)
                        if 0 <= r + dr < 40 and 0 <= c + dc < 40
                        and (u == 8 or all((r + dr) * 40 + c + dc != x for j, x in enumerate(cells) if j != uav))]
                assert view.legal_controls(uav) == want
            # With UAV 1 moved east, UAV 0 may go east.
            moved = [cells[0], cells[1] + 1, cells[2]]
            assert 0 in view.legal_controls(0, moved) and 0 not in view.legal_controls(0)
            return [8, 8, 8]

    run_mission(s, planner=Check(), seed=0, steps=1)


@pytest.mark.parametrize("controls,match", [
    ([8, 8], r"step 2: expected one control per searching UAV \(3: UAVs \[0, 1, 2\]\), got 2"),
    ([8, 9, 8], "step 2: control 9 for UAV 1 is out of range"),
    ([8, 8, 8, 8], "got 4"),
    ([2.5, 8, 8], "step 2: control 2.5 for UAV 0 is not an integer"),
    ([8, True, 8], "step 2: control True for UAV 1 is not an integer"),
    ([8, 8, "N"], "step 2: control 'N' for UAV 2 is not an integer"),
    ("NNN", "returned str"),
])
def test_bad_controls_stop_the_mission_naming_step_uav_and_control(controls, match):
    calls = []

    class Bad:
        def plan(self, view):
            calls.append(view.step)
            return controls if view.step == 2 else [8, 8, 8]

    with pytest.raises(PlannerError, match=match):
        run_mission(Scenario.paper(), planner=Bad(), seed=0, steps=10)
    assert calls == [0, 1, 2]


def test_an_illegal_move_names_the_uav_and_the_step():
    s = Scenario.paper().replace(uavs=[[50.0, 50.0], [150.0, 50.0], [850.0, 850.0]])

    class OffGrid:
        def plan(self, view):
            return [5, 8, 8]

    with pytest.raises(PlannerError, match="step 0: control 5 for UAV 0 moves UAV 0 out of the mission grid"):
        run_mission(s, planner=OffGrid(), steps=3)

    class Collide:
        def plan(self, view):
            return [0, 8, 8]

    with pytest.raises(PlannerError, match="step 0: control 0 for UAV 0 moves UAV 0 into mission cell 1"):
        run_mission(s, planner=Collide(), steps=3)


def test_a_plan_result_is_recorded():
    class WithPlan:
        def plan(self, view):
            plan = np.full((len(view.searching), 4), 2)
            return PlanResult(controls=plan[:, 0], plan=plan, evaluations=7, convergence=[3.0, 2.0],
                              convergence_evaluations=[4, 7])

    r = run_mission(Scenario.paper(), planner=WithPlan(), seed=0, steps=3, record=True)
    assert r.evaluations.tolist() == [7, 7, 7]
    np.testing.assert_array_equal(r.convergence[0], [3.0, 2.0])
    assert [len(p) for p in r.records[0]["planned"]] == [4, 4, 4]

    class BadPlan:
        def plan(self, view):
            return PlanResult(controls=[8, 8, 8], plan=[[9, 9], [8, 8], [8, 8]])

    with pytest.raises(PlannerError, match="plan"):
        run_mission(Scenario.paper(), planner=BadPlan(), steps=2)


def test_load_planner_and_the_command_line(capsys):
    p = load_planner("uavsearch.examples.planners:Frontier")
    assert p.name == "frontier"
    for bad, match in (("uavsearch.nope:X", "cannot import"), ("uavsearch.examples.planners:Nope", "no attribute"),
                       ("uavsearch.world:World", "without a plan")):
        with pytest.raises(PlannerError, match=match):
            load_planner(bad)
    assert main(["run", "paper", "--method", "uavsearch.examples.planners:Frontier", "--steps", "8", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["method"] == "frontier" and len(out["found_per_step"]) == 9
    assert main(["run", "--method", "uavsearch.nope:X", "--steps", "2"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error:") and "uavsearch.nope" in err[0]


def test_a_python_planner_beats_staying_still():
    """The example planner finds targets the way a planner should: more than
    a swarm that never moves, on the same seeds."""
    from uavsearch.examples.planners import Frontier

    class Still:
        def plan(self, view):
            return [8] * len(view.searching)

    s = Scenario.paper()
    moving = sum(run_mission(s, planner=Frontier(), seed=k, steps=60).n_found for k in range(4))
    still = sum(run_mission(s, planner=Still(), seed=k, steps=60).n_found for k in range(4))
    assert moving > still


def test_a_python_planners_record_streams_and_a_failed_mission_leaves_none(tmp_path):
    from uavsearch.examples.planners import Frontier
    from uavsearch.replay import Record

    class Short:
        def plan(self, view):
            plan = np.full((len(view.searching), 4), 8)
            return PlanResult(controls=plan[:, 0], plan=plan)

    for planner in (Frontier(), Short()):
        path = tmp_path / f"{type(planner).__name__}.npz"
        r = run_mission(Scenario.paper(), planner=planner, seed=2, steps=6, record_to=path)
        rec = Record.load(path)
        assert rec.method == r.method and len(rec) == r.steps_run + 1

    class Breaks:
        def plan(self, view):
            return [8, 8, 8] if view.step < 3 else [8, 8]

    path = tmp_path / "broken.npz"
    with pytest.raises(PlannerError, match="step 3"):
        run_mission(Scenario.paper(), planner=Breaks(), seed=2, steps=6, record_to=path)
    assert list(tmp_path.glob("broken*")) == [] and list(tmp_path.glob(".broken*")) == []


@pytest.mark.parametrize("kwargs", [{"seed": -1}, {"seed": 1.5}, {"steps": -2}])
def test_bad_seeds_and_steps_for_a_python_planner(kwargs):
    class Stay:
        def plan(self, view):
            return [8] * len(view.searching)

    with pytest.raises(us.ScenarioError, match=next(iter(kwargs))):
        run_mission(Scenario.paper(), planner=Stay(), **kwargs)


def test_a_planner_in_a_file_beside_the_user_runs_from_the_command_line(tmp_path, monkeypatch, capsys):
    (tmp_path / "my_planner.py").write_text(
        "class Still:\n"
        "    name = 'still'\n"
        "    def __init__(self, scenario):\n"
        "        self.n = scenario.n_uavs\n"
        "    def plan(self, view):\n"
        "        return [8] * len(view.searching)\n")
    monkeypatch.chdir(tmp_path)
    assert main(["run", "paper", "--method", "my_planner:Still", "--steps", "3", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["method"] == "still" and out["trajectories"][0] == out["trajectories"][-1]
