"""UAVs that differ (issue 21): `uavs` tables in the Python scenario model, the
preset `mixed-sensors` with every method and both envs, and a UAV past its
endurance leaving the PettingZoo env's agents."""

import json
import tomllib

import gymnasium
import numpy as np
import pytest
from pettingzoo.test import parallel_api_test

import uavsearch as us
import uavsearch.env as E
from uavsearch import Scenario, ScenarioError, UavParams, World, load_scenario, run_mission

FAST = {"planner.horizon": 4, "igafa.n_p": 8, "igafa.n_it": 4}


def test_tables_parse_round_trip_and_default_to_the_scenarios_values():
    s = load_scenario("mixed-sensors")
    assert s.n_uavs == 4 and isinstance(s.uavs[0], tuple) and isinstance(s.uavs[1], UavParams)
    assert s.uavs[1].gamma_d == 7 and s.uavs[1].p_false is None
    assert s.uav_position(0) == (850.0, 850.0) and s.uav_position(3) == (3550.0, 450.0)
    # Unset fields are left out of the JSON, as the core writes them; TOML round-trips.
    assert json.loads(s.to_json())["uavs"][:2] == [
        [850.0, 850.0], {"position": [1850.0, 3550.0], "gamma_d": 7, "p_max": 0.9, "p_min": 0.3, "d_min": 100.0, "d_max": 500.0}]
    assert json.loads(s.to_json())["uavs"] == json.loads(us._core.normalize_scenario(s.to_json()))["uavs"]
    again = Scenario.from_dict(tomllib.loads(s.to_toml()))
    assert again == s
    # A plain entry keeps its JSON: the scenario's hash does not move.
    assert Scenario.paper().to_json() == Scenario.paper().replace(uavs=[list(u) for u in Scenario.paper().uavs]).to_json()


@pytest.mark.parametrize("uav,msg", [
    ({"position": [50.0, 50.0], "gamma_d": 4}, "uavs[1].gamma_d = 4 is out of range: must be an odd integer in [1, 99]"),
    ({"position": [50.0, 50.0], "endurance": 0}, "uavs[1].endurance = 0 is out of range: must be an integer in [1, 1000000]"),
    ({"position": [50.0, 50.0], "p_min": 0.99}, "uavs[1].p_min = 0.99 is out of range: must be <= uavs[1].p_max"),
    ({"position": [50.0, 50.0], "p_max": True}, "uavs[1].p_max = true is out of range: must be a number, not a boolean"),
    ({"position": [50.0, 50.0], "gamma": 3}, "uavs[1].gamma: unknown field"),
    ({"gamma_d": 3}, "uavs[1].position: missing"),
])
def test_a_bad_table_is_refused_naming_the_field_and_its_range(uav, msg):
    with pytest.raises(ScenarioError) as e:
        Scenario.paper().replace(uavs=[[850.0, 850.0], uav])
    assert str(e.value).startswith(msg), str(e.value)


def test_tables_with_nothing_set_give_the_plain_missions():
    plain = Scenario.paper().replace(**FAST)
    tables = plain.replace(uavs=[{"position": list(u)} for u in plain.uavs])
    for method in ("csmtpe", "greedy"):
        a, b = run_mission(plain, method, 5, steps=8), run_mission(tables, method, 5, steps=8)
        np.testing.assert_array_equal(a.trajectories, b.trajectories)
        np.testing.assert_array_equal(a.target_trajectories, b.target_trajectories)


@pytest.mark.parametrize("method", us.methods())
def test_mixed_sensors_runs_every_method(method):
    s = load_scenario("mixed-sensors").replace(**FAST)
    r = run_mission(s, method, 1, steps=12)
    t = np.asarray(r.trajectories)
    assert r.steps_run == 12 and t.shape == (13, 4)
    # UAV 3 waits for step 10 at its start cell, then flies.
    assert (t[:11, 3] == t[0, 3]).all()
    assert len(set(t[:, :3].ravel().tolist())) > 3, "the others move"


def test_the_world_reads_each_uavs_own_window():
    w = World(load_scenario("mixed-sensors"), seed=0)
    assert [w.uav_window_pd(i).shape for i in range(4)] == [(5, 5), (7, 7), (3, 3), (5, 5)]
    assert w.uav_window_pd(1)[3, 3] == 0.9 and w.uav_window_pd(2)[1, 1] == 0.98
    assert w.active == [True, True, True, False]
    w.step([8, 8, 8, 0])
    alarms = np.asarray(w.alarms)
    assert alarms.shape == (4, 7, 7)
    assert (alarms[3] == -1).all(), "a UAV out of the mission reads nothing"
    assert (alarms[2][[0, 1, 5, 6]] == -1).all() and (alarms[2][2:5, 2:5] >= 0).all(), "a 3 x 3 window centred"


def test_the_envs_run_mixed_sensors():
    env = gymnasium.make("uavsearch/Search-v0", scenario="mixed-sensors", steps=15).unwrapped
    obs, info = env.reset(seed=2)
    assert obs.shape == (7, 40, 40)
    for _ in range(15):
        obs, reward, term, trunc, info = env.step(env.action_space.sample())
    assert trunc or term
    penv = E.parallel_env("mixed-sensors", steps=15)
    obs, infos = penv.reset(seed=2)
    assert infos["uav_3"]["state"] == "waiting"
    assert obs["uav_3"]["action_mask"].tolist() == [0] * 8 + [1]
    parallel_api_test(E.parallel_env("mixed-sensors", steps=20), num_cycles=25)


def test_a_uav_past_its_endurance_leaves_the_agents():
    s = Scenario.paper().replace(uavs=[[850.0, 850.0], {"position": [1850.0, 3550.0], "endurance": 3},
                                       {"position": [1250.0, 2250.0], "start_step": 2, "endurance": 4}])
    parallel_api_test(E.parallel_env(s, steps=12), num_cycles=15)
    env = E.parallel_env(s, steps=12)
    env.reset(seed=0)
    live, states = [], []
    for _ in range(8):
        _, _, term, trunc, infos = env.step({a: 8 for a in env.agents})
        live.append(list(env.agents))
        states.append(infos.get("uav_2", {}).get("state"))
    assert live[1] == ["uav_0", "uav_1", "uav_2"] and live[2] == ["uav_0", "uav_2"]
    assert live[5] == ["uav_0"] and live[7] == ["uav_0"]
    assert states[0] == "waiting" and states[2] == "searching"
    # The mission underneath: UAV 1 flew steps 0-2, UAV 2 steps 2-5.
    r = run_mission(s.replace(**FAST), "random", 0, steps=12)
    t = np.asarray(r.trajectories)
    assert (t[3:, 1] == t[3, 1]).all() and (t[:3, 2] == t[0, 2]).all() and (t[6:, 2] == t[6, 2]).all()


def test_a_record_of_mixed_sensors_keeps_each_uavs_window(tmp_path):
    from uavsearch.replay.record import Record

    r = run_mission(load_scenario("mixed-sensors").replace(**FAST), "greedy", 0, steps=12, record=True)
    path = Record.from_result(r).save(tmp_path / "m.npz")
    rec = Record.load(path)  # checked on load: each UAV's alarms lie in its own window
    assert rec["alarms"].shape[-1] == 49


def test_the_python_side_reads_the_cores_rule_of_who_flies():
    from uavsearch.montecarlo.worker import window_coverage

    s = load_scenario("mixed-sensors").replace(**{"uavs": [[850.0, 850.0], {"position": [1850.0, 3550.0], "gamma_d": 3},
                                                            {"position": [1250.0, 2250.0], "start_step": 2, "endurance": 3}]})
    w = World(s, seed=0)
    for k in range(8):
        assert w.active == [s.uav_flies(i, k) for i in range(3)], k
        w.step([8, 8, 8])
    # Coverage: UAVs 0 and 1 hold their cells (25 + 9 cells); UAV 2 adds its 25 from step 3 on.
    t = np.tile(np.asarray(w.uav_cells), (6, 1))
    cov = window_coverage(t, s) * 1600
    np.testing.assert_allclose(cov, [0, 34, 34, 59, 59, 59])


@pytest.mark.parametrize("likelihood,false_alarm", [("paper", "per_uav"), ("consistent", "per_uav"),
                                                    ("consistent", "per_cell")])
@pytest.mark.parametrize("mode", ["rollout", "shared"])
def test_the_objective_with_uavs_that_differ_matches_the_transcription(mode, likelihood, false_alarm):
    import paper_eqs as eq

    own = {0: {"gamma_d": 3, "p_max": 0.8, "d_max": 250.0, "p_f": 0.2}, 1: {"gamma_d": 7, "p_min": 0.4, "d_min": 150.0}}
    table = lambda i, p: {"position": p, **{("p_false" if k == "p_f" else k): v for k, v in own[i].items()}}  # noqa: E731
    s = Scenario(area={"width": 1000.0, "height": 800.0}, uavs=[table(0, [150.0, 150.0]), table(1, [750.0, 550.0])],
                 targets=[{"kind": "normal", "mean": [500.0, 400.0], "cov": [[40000.0, 10000.0], [10000.0, 30000.0]]}],
                 sensing={"p_false": 0.05, "likelihood": likelihood, "false_alarm": false_alarm},
                 planner={"horizon": 3, "lambda_g": 0.0})
    w = World(s, seed=4)
    for m in ([1, 5], [0, 4], [8, 8]):
        w.step(m)
    rng = np.random.default_rng(1)
    for _ in range(4):
        plan = w.decode_priority(rng.integers(0, 80, size=6))
        got = w.objective(plan, mode=mode)
        ref = eq.objective(w.probability, w.certainty, w.response, w.uav_cells, w.last_controls, [0, 1], plan.tolist(),
                           mode, nx=10, ny=8, p_f=0.05, false_alarm=false_alarm, likelihood=likelihood, sensors=own)
        assert got == pytest.approx(ref, rel=1e-6)
