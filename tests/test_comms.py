"""`[comms]` (issue 21): validated, documented parameters; links drawn each
step from the run's RNG; absent, nothing changes, and with ideal links the
missions are the ones without it (each UAV's own maps are the shared ones)."""

import json

import numpy as np
import pytest

from uavsearch import CommsParams, Scenario, ScenarioError, World, run_mission

FAST = {"planner.horizon": 4, "igafa.n_p": 8, "igafa.n_it": 4}


def test_absent_comms_leaves_the_json_and_the_hash_alone():
    s = Scenario.paper()
    assert s.comms is None and "comms" not in json.loads(s.to_json())
    c = s.replace(comms={"range": 800.0, "hops": 2})
    assert json.loads(c.to_json())["comms"] == {"range": 800.0, "p_loss": 0.0, "delay": 0, "topology": "range", "hops": 2}
    assert c.comms == CommsParams(range=800.0, hops=2)
    assert Scenario.from_dict(__import__("tomllib").loads(c.to_toml())) == c


@pytest.mark.parametrize("comms,msg", [
    ({"range": 0.0}, "comms.range = 0 is out of range: must be > 0"),
    ({"p_loss": 2.0}, "comms.p_loss = 2 is out of range: must be in [0, 1]"),
    ({"delay": -1}, "comms.delay = -1 is out of range: must be an integer in [0, 1000]"),
    ({"hops": 0}, "comms.hops = 0 is out of range: must be an integer in [1, 1000]"),
    ({"topology": "star"}, "comms.topology"),
    ({"rang": 5.0}, "comms.rang: unknown field"),
])
def test_bad_comms_values_are_refused_naming_the_field(comms, msg):
    with pytest.raises(ScenarioError) as e:
        Scenario.paper().replace(comms=comms)
    assert str(e.value).startswith(msg), str(e.value)


def test_links_follow_the_range_and_the_missions_do_not_change():
    s = Scenario.paper().replace(**FAST)
    c = s.replace(comms={"range": 1500.0, "p_loss": 0.0})
    w = World(c, seed=1)
    assert w.links is None
    w.step([8, 8, 8])
    pos = np.asarray(w.uav_positions)
    d = np.hypot(*(pos[:, None, :] - pos[None, :, :]).transpose(2, 0, 1))
    np.testing.assert_array_equal(np.asarray(w.links), (d <= 1500.0) & ~np.eye(3, dtype=bool))
    # Ideal links and central planning: each UAV's own maps are the shared ones (it locks
    # with them), the missions those without [comms].
    ideal = s.replace(comms={"topology": "full"}, **{"planner.coordination": "central"})
    a, b = run_mission(s, "csmtpe", 4, steps=6), run_mission(ideal, "csmtpe", 4, steps=6)
    np.testing.assert_array_equal(a.trajectories, b.trajectories)
    np.testing.assert_array_equal(a.target_trajectories, b.target_trajectories)
    lossy = s.replace(comms={"topology": "full", "p_loss": 0.5, "delay": 3})
    w1, w2 = World(lossy, seed=3), World(lossy, seed=3)
    for _ in range(4):
        w1.step([8, 8, 8]), w2.step([8, 8, 8])
        assert w1.links == w2.links


def test_coordination_is_validated_and_decentralised_missions_repeat():
    with pytest.raises(ScenarioError, match="planner.coordination"):
        Scenario.paper().replace(**{"planner.coordination": "distributed"})
    s = Scenario.paper().replace(**FAST, comms={"range": 800.0, "p_loss": 0.3, "delay": 2})
    assert s.planner.coordination is None and "coordination" not in json.loads(s.to_json())["planner"]
    a, b = run_mission(s, "csmtpe", 2, steps=8), run_mission(s, "csmtpe", 2, steps=8)
    np.testing.assert_array_equal(a.trajectories, b.trajectories)
    c = run_mission(s.replace(**{"planner.coordination": "central"}), "csmtpe", 2, steps=8)
    assert not np.array_equal(a.trajectories, c.trajectories)


def test_records_keep_each_uavs_maps_and_the_links(tmp_path):
    from uavsearch.replay import Record, RecordError

    s = Scenario.paper().replace(**FAST, comms={"range": 1500.0, "p_loss": 0.3, "delay": 1})
    path = tmp_path / "m.npz"
    r = run_mission(s, "greedy", 2, steps=6, record=True, record_to=path)
    a, b = Record.load(path), r.record()
    assert a["own_prob"].shape == (7, 3, *a["prob"].shape[1:]) and a["links"].shape == (7, 3, 3)
    for k in ("own_prob", "own_certainty", "own_response", "links"):
        np.testing.assert_array_equal(a[k], b[k], err_msg=k)
    # The start: every UAV holds the prior, no link yet; then the links are the world's.
    assert (a["own_prob"][0] == a["prob"][0]).all() and not a["links"][0].any()
    assert a["links"][1:].any() and not a["links"][:, [0, 1, 2], [0, 1, 2]].any()
    # Lossy, late links: the UAVs' maps differ from the shared ones and from each other.
    assert not np.array_equal(a["own_certainty"][-1, 0], a["certainty"][-1])
    assert not np.array_equal(a["own_certainty"][-1, 0], a["own_certainty"][-1, 1])
    # Without [comms] a record has none of them; a record missing one of the four is refused.
    plain = run_mission(Scenario.paper().replace(**FAST), "greedy", 2, steps=3, record=True).record()
    assert not {"own_prob", "links"} & set(plain.arrays)
    broken = Record(a.meta, {k: v for k, v in a.arrays.items() if k != "own_response"})
    broken.save(tmp_path / "broken.npz")
    with pytest.raises(RecordError, match="own_response is missing"):
        Record.load(tmp_path / "broken.npz")


def test_records_keep_where_each_uav_last_heard_of_the_others(tmp_path):
    from uavsearch.replay import Record, RecordError

    base = Scenario.paper().replace(**FAST)
    diag = [0, 1, 2]
    # Full links, no delay: every UAV hears every other at once (its true cell, this step).
    a = run_mission(base.replace(comms={"topology": "full"}), "greedy", 2, steps=6, record=True).record()
    steps = a["step"][:, None, None]
    assert a["heard_cell"].shape == a["heard_step"].shape == (7, 3, 3)
    np.testing.assert_array_equal(a["heard_cell"], np.broadcast_to(a["uav_cells"][:, None, :], (7, 3, 3)))
    np.testing.assert_array_equal(a["heard_step"][1:], np.broadcast_to(steps[1:], (6, 3, 3)))
    # A delay of 2: the news is the cell of two steps before (none yet up to step 2: the start cell).
    d = run_mission(base.replace(comms={"topology": "full", "delay": 2}), "greedy", 2, steps=6, record=True).record()
    off = ~np.eye(3, dtype=bool)
    for k in range(7):
        want_cell = d["uav_cells"][k - 2] if k >= 3 else d["uav_cells"][0]
        assert (d["heard_cell"][k][off] == np.broadcast_to(want_cell, (3, 3))[off]).all(), k
        assert (d["heard_step"][k][off] == (k - 2 if k >= 3 else -1)).all(), k
    np.testing.assert_array_equal(d["heard_cell"][:, diag, diag], d["uav_cells"])
    # Every message lost: nobody hears anybody; each other UAV stays at its start cell, step -1.
    deaf = run_mission(base.replace(comms={"topology": "full", "p_loss": 1.0}), "greedy", 2, steps=6,
                       record=True).record()
    assert (deaf["heard_step"][:, off] == -1).all()
    assert (deaf["heard_cell"][:, off] == np.broadcast_to(deaf["uav_cells"][0], (3, 3))[off]).all()
    assert (deaf["uav_cells"][-1] != deaf["uav_cells"][0]).any(), "the UAVs moved, so the start cells are stale"
    # Range-limited, no delay: i heard j this step exactly when j's message reached i over the links
    # (relays included): the links of the step closed over paths.
    r = run_mission(base.replace(comms={"range": 1500.0}), "greedy", 2, steps=12, record=True).record()
    for k in range(1, 13):
        reach = r["links"][k].copy()
        for _ in range(3):
            reach = reach | (reach.astype(int) @ reach.astype(int) > 0)
        heard_now = r["heard_step"][k] == k  # [i, j]: i's news of j is of this step
        assert (heard_now[off] == reach.T[off]).all(), k
    # Without [comms] none; a record with only one of the two, or with them but without [comms], is refused.
    plain = run_mission(base, "greedy", 2, steps=3, record=True).record()
    assert not {"heard_cell", "heard_step"} & set(plain.arrays)
    a.save(tmp_path / "a.npz")
    Record(a.meta, {k: v for k, v in a.arrays.items() if k not in ("heard_cell", "heard_step")}).save(tmp_path / "old.npz")
    Record.load(tmp_path / "old.npz")  # a record made before them still opens
    Record(a.meta, {k: v for k, v in a.arrays.items() if k != "heard_step"}).save(tmp_path / "half.npz")
    with pytest.raises(RecordError, match="heard_step is missing"):
        Record.load(tmp_path / "half.npz")
    bad = dict(a.arrays, heard_step=a["heard_step"] + 100)
    Record(a.meta, bad).save(tmp_path / "late.npz")
    with pytest.raises(RecordError, match="heard_step"):
        Record.load(tmp_path / "late.npz")


def test_a_world_shows_each_uavs_own_maps():
    from uavsearch import WorldError

    s = Scenario.paper()
    deaf = World(s.replace(comms={"topology": "full", "p_loss": 1.0}), seed=1)
    ideal = World(s.replace(comms={"topology": "full"}), seed=1)
    for _ in range(4):
        deaf.step([8, 0, 4]), ideal.step([8, 0, 4])
    for i in range(3):
        own = ideal.own_maps(i)
        np.testing.assert_array_equal(own["probability"], ideal.probability)
        np.testing.assert_array_equal(own["certainty"], ideal.certainty)
        np.testing.assert_array_equal(own["response"], ideal.response)
    # Nothing heard: UAV 0 (which stayed) is certain only around its own cell.
    chi = deaf.own_maps(0)["certainty"]
    assert 0 < (chi > 0).sum() < (deaf.certainty > 0).sum()
    with pytest.raises(WorldError, match=r"uav = 3 is out of range: must be an integer in \[0, 2\]"):
        deaf.own_maps(3)


def test_the_parallel_env_observes_own_maps_or_with_maps_shared_the_shared_ones():
    import pickle

    from uavsearch.env import parallel_env
    from uavsearch.env.spaces import EnvError

    s = Scenario.paper().replace(comms={"topology": "full", "p_loss": 1.0})
    envs = {m: parallel_env(s, steps=10, maps=m) for m in ("own", "shared")}
    obs = {m: e.reset(seed=3)[0] for m, e in envs.items()}
    rewards = {m: [] for m in envs}
    for k in range(5):
        for m, e in envs.items():
            obs[m], r, *_ = e.step({a: [8, 0, 4][i] for i, a in enumerate(e.agents)})
            rewards[m].append(r)
    assert rewards["own"] == rewards["shared"], "the option changes what is seen, not the mission"
    state = envs["shared"].state()
    np.testing.assert_array_equal(envs["own"].state(), state)
    for a in ("uav_0", "uav_1", "uav_2"):
        np.testing.assert_array_equal(obs["shared"][a]["observation"][:3], state[:3])
    # Nothing heard: each agent's own certainty is its own, less than the shared one.
    own = [obs["own"][a]["observation"][1] for a in ("uav_0", "uav_1", "uav_2")]
    assert all(0 < (c > 0).sum() < (state[1] > 0).sum() for c in own)
    assert not np.array_equal(own[0], own[1])
    # The option survives a copy.
    e = envs["shared"]
    again = pickle.loads(pickle.dumps(e))
    acts = {a: 4 for a in e.agents}
    np.testing.assert_array_equal(again.step(acts)[0]["uav_1"]["observation"], e.step(acts)[0]["uav_1"]["observation"])
    assert again.maps == "shared"
    np.testing.assert_array_equal(again.step(acts)[0]["uav_1"]["observation"][:3], again.state()[:3])
    with pytest.raises(EnvError, match='maps = .mine. is not known: must be "own" or "shared"'):
        parallel_env(s, maps="mine")
