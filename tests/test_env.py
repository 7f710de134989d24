"""The envs (uavsearch.env): the PettingZoo and Gymnasium API tests, one lock
rule with the built-in missions, the observation layout, masks, rewards,
episode ends, seeding, bad actions, batched stepping and rendering."""

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from pettingzoo.test import parallel_api_test, parallel_seed_test

import uavsearch.env as E
from uavsearch import Scenario, World, run_mission
from uavsearch.env.spaces import EnvError
from uavsearch.world import CONTROL_STEPS

FAST = {"planner.horizon": 8, "igafa.n_p": 16, "igafa.n_it": 8}
STEP_OF = {s: u for u, s in enumerate(CONTROL_STEPS)}


def controls_from(trajectories: np.ndarray, nx: int = 40) -> list[list[int]]:
    """Each step's control of every UAV, read off a mission's trajectories."""
    out = []
    for a, b in zip(trajectories[:-1], trajectories[1:]):
        out.append([STEP_OF[(int(y % nx - x % nx), int(y // nx - x // nx))] for x, y in zip(a, b)])
    return out


def test_parallel_api_and_seed_tests():
    with pytest.warns(UserWarning, match="'options' ignored"):  # its probe reset(options={"options": 1}) is named
        parallel_api_test(E.parallel_env("paper", steps=60), num_cycles=150)
        parallel_api_test(E.parallel_env("3v2", window=4, steps=30), num_cycles=40)
    parallel_seed_test(lambda: E.parallel_env("paper", steps=40), num_cycles=40)


def test_gymnasium_check_env_and_registration():
    env = gymnasium.make("uavsearch/Search-v0", scenario="3v2", render_mode="rgb_array", steps=50)
    check_env(env.unwrapped)
    assert env.action_space == gymnasium.spaces.MultiDiscrete([9] * 3)
    assert env.observation_space.shape == (6, 40, 40)
    check_env(gymnasium.make("uavsearch/Search-v0", scenario="6v2", steps=20).unwrapped)


@pytest.mark.parametrize("method,seed", [("csmtpe", 3), ("greedy", 1), ("parallel", 2)])
def test_an_env_driven_by_a_planners_controls_finds_what_its_mission_found(method, seed):
    s = Scenario.paper().replace(**FAST)
    r = run_mission(s, method, seed, steps=80)
    env = E.parallel_env(s, steps=80)
    env.reset(seed=seed)
    found, false_locks = [0], 0
    for c in controls_from(r.trajectories):
        _, rewards, term, trunc, infos = env.step(dict(zip(env.possible_agents, c)))
        found.append(infos["uav_0"]["found"])
        false_locks = infos["uav_0"]["false_locks"]
    found += [found[-1]] * (81 - len(found))
    np.testing.assert_array_equal(found, r.found_per_step)
    assert false_locks == r.false_locks
    if r.steps_run < 80:  # every target found: the env terminated at the same step
        assert all(term.values()) and env.agents == []


def test_observation_layout():
    env = E.parallel_env("paper")
    obs, _ = env.reset(seed=4)
    for _ in range(6):
        obs, *_ = env.step({a: 0 for a in env.agents})
    assert env.channels == ("existence", "certainty", "response", "self", "others")
    w = env._core.world()
    cells = w.uav_cells
    for i, a in enumerate(env.possible_agents):
        o = obs[a]["observation"]
        assert o.dtype == np.float32 and o.shape == (5, 40, 40)
        np.testing.assert_array_equal(o[0], w.existence.astype(np.float32))
        np.testing.assert_array_equal(o[1], w.certainty.astype(np.float32))
        np.testing.assert_array_equal(o[2], w.response.astype(np.float32))
        r, c = divmod(int(cells[i]), 40)
        assert o[3, r, c] == 1 and o[3].sum() == 1
        others = [divmod(int(x), 40) for j, x in enumerate(cells) if j != i]
        assert o[4].sum() == len(others) and all(o[4, rr, cc] == 1 for rr, cc in others)
    # The central layout: three maps, then one channel per UAV.
    g = E.SearchEnv("paper")
    o, _ = g.reset(seed=4)
    assert g.channels == ("existence", "certainty", "response", "uav_0", "uav_1", "uav_2")
    for i, cell in enumerate(g._core.world().uav_cells):
        assert o[3 + i].reshape(-1)[cell] == 1 and o[3 + i].sum() == 1


def test_a_local_window_is_a_slice_of_the_whole_map_padded_outside():
    full, local = E.parallel_env("paper"), E.parallel_env("paper", window=3)
    of, _ = full.reset(seed=2)
    ol, _ = local.reset(seed=2)
    for _ in range(4):
        act = {"uav_0": 4, "uav_1": 5, "uav_2": 6}
        of, *_ = full.step(act)
        ol, *_ = local.step(act)
    assert local.channels[-1] == "inside"
    cells = full._core.world().uav_cells
    for i, a in enumerate(full.possible_agents):
        r, c = divmod(int(cells[i]), 40)
        big = np.zeros((5, 40 + 6, 40 + 6), dtype=np.float32)
        big[:, 3:43, 3:43] = of[a]["observation"]
        inside = np.zeros((46, 46), dtype=np.float32)
        inside[3:43, 3:43] = 1
        win = ol[a]["observation"]
        assert win.shape == (6, 7, 7)
        np.testing.assert_array_equal(win[:5], big[:, r:r + 7, c:c + 7])
        np.testing.assert_array_equal(win[5], inside[r:r + 7, c:c + 7])
        assert win[3, 3, 3] == 1


def _grid_mask(cells, uav, nx=40, ny=40):
    """The legal controls by hand: inside the grid and off the others' cells."""
    r, c = divmod(cells[uav], nx)
    out = np.zeros(9, dtype=np.int8)
    for u, (dc, dr) in enumerate(CONTROL_STEPS):
        rr, cc = r + dr, c + dc
        if 0 <= rr < ny and 0 <= cc < nx and (u == 8 or all((rr * nx + cc) != x for j, x in enumerate(cells) if j != uav)):
            out[u] = 1
    return out


def test_masks_mark_the_grid_and_the_other_uavs():
    s = Scenario.paper().replace(uavs=[[50.0, 50.0], [150.0, 50.0], [150.0, 150.0]])
    env = E.parallel_env(s)
    obs, _ = env.reset(seed=0)
    np.testing.assert_array_equal(obs["uav_0"]["action_mask"], [0, 0, 1, 0, 0, 0, 0, 0, 1])
    rng = np.random.default_rng(1)
    for _ in range(30):
        obs, *_ = env.step({a: int(rng.integers(9)) for a in env.agents})
        cells = [int(c) for c in env._core.world().uav_cells]
        assert len(set(cells)) == 3
        for i, a in enumerate(env.possible_agents):
            if env._core.tracking[i] is None:
                np.testing.assert_array_equal(obs[a]["action_mask"], _grid_mask(cells, i))


def test_a_tracking_uav_has_only_stay_and_its_action_is_ignored():
    s = Scenario.paper().replace(**FAST)
    r = run_mission(s, "csmtpe", 3, steps=80)
    first = min(k for k in r.found_step if k is not None)
    env = E.parallel_env(s, steps=80)
    env.reset(seed=3)
    for c in controls_from(r.trajectories)[:first]:
        obs, _, _, _, infos = env.step(dict(zip(env.possible_agents, c)))
    trackers = [a for a in env.possible_agents if infos[a]["state"] == "tracking"]
    assert trackers and all(infos[a]["tracking"] >= 0 for a in trackers)
    for a in trackers:
        np.testing.assert_array_equal(obs[a]["action_mask"], [0] * 8 + [1])


def test_rewards_penalties_and_the_step_limit():
    # Frequent false alarms and a low lock threshold: false locks happen.
    s = Scenario.paper().replace(**{"sensing.p_false": 0.9, "sensing.p_thold": 0.005})
    env = E.parallel_env(s, steps=40, false_lock_penalty=0.25, step_penalty=0.01, reward_found=2.0)
    env.reset(seed=5)
    total, rng, n = 0.0, np.random.default_rng(0), 0
    while env.agents:
        _, rew, term, trunc, infos = env.step({a: int(rng.integers(9)) for a in env.agents})
        assert len(set(rew.values())) == 1  # the team's reward
        total += rew["uav_0"]
        n += 1
    info = infos["uav_0"]
    assert info["false_locks"] > 0
    assert total == pytest.approx(2.0 * info["found"] - 0.25 * info["false_locks"] - 0.01 * n)
    assert n == 40 or info["found"] == 2
    assert all(trunc.values()) != all(term.values())
    with pytest.raises(EnvError, match="reset"):
        env.step({})


def test_same_seed_same_episode_and_unseeded_resets_follow_the_seed():
    def episode(env, seed, steps=15):
        obs, _ = env.reset(seed=seed)
        rng = np.random.default_rng(9)
        frames = [obs["uav_1"]["observation"]]
        for _ in range(steps):
            obs, *_ = env.step({a: int(rng.integers(9)) for a in env.agents})
            frames.append(obs["uav_1"]["observation"])
        return np.stack(frames)

    a, b = E.parallel_env("paper"), E.parallel_env("paper")
    np.testing.assert_array_equal(episode(a, 11), episode(b, 11))
    assert not np.array_equal(episode(a, 11), episode(a, 12))
    a.reset(seed=3)
    b.reset(seed=3)
    a.reset()
    b.reset()
    assert a.world_seed == b.world_seed and a.world_seed != 3
    # reset(seed=s) is the world of World(scenario, s).
    np.testing.assert_array_equal(a.reset(seed=8)[0]["uav_0"]["observation"][0], World(seed=8).existence.astype(np.float32))


@pytest.mark.parametrize("actions,match", [
    ({"uav_0": 1.5, "uav_1": 8, "uav_2": 8}, "uav_0: action 1.5"),
    ({"uav_0": 8, "uav_1": 9, "uav_2": 8}, "uav_1: action 9 is out of range"),
    ({"uav_0": 8, "uav_1": True, "uav_2": 8}, "uav_1: action True"),
    ({"uav_0": 8, "uav_1": 8, "uav_2": "N"}, "uav_2: action 'N'"),
    ({"uav_0": 8, "uav_1": 8}, "no action for uav_2"),
    ({"uav_0": 8, "uav_1": 8, "uav_2": 8, "uav_7": 1}, "unknown agent 'uav_7'"),
    ([8, 8, 8], "expected a dict"),
])
def test_bad_actions_name_the_agent(actions, match):
    env = E.parallel_env("paper")
    env.reset(seed=0)
    with pytest.raises(EnvError, match=match):
        env.step(actions)
    env.step({a: np.int64(8) for a in env.agents})  # numpy integers are fine


def test_masked_actions_raise_when_asked_and_stay_otherwise():
    s = Scenario.paper().replace(uavs=[[50.0, 50.0], [150.0, 50.0], [850.0, 850.0]])
    env = E.parallel_env(s, invalid_action="raise")
    env.reset(seed=0)
    with pytest.raises(EnvError, match="uav_0: action 0 is masked"):
        env.step({"uav_0": 0, "uav_1": 8, "uav_2": 8})
    g = E.SearchEnv(s, invalid_action="raise")
    g.reset(seed=0)
    with pytest.raises(EnvError, match="uav_0: action 5 is masked"):
        g.step([5, 8, 8])
    stay = E.SearchEnv(s)
    stay.reset(seed=0)
    stay.step([5, 8, 8])  # off the grid: the UAV stays
    assert int(stay._core.world().uav_cells[0]) == 0
    for bad, match in (([8, 8], r"shape \(3,\)"), ([8, 8, 2.5], "uav_2: action 2.5"), ([8, -1, 8], "uav_1: action -1")):
        with pytest.raises(EnvError, match=match):
            stay.step(bad)


def test_a_vector_env_steps_as_single_envs_and_resets_itself():
    vec = E.VectorSearchEnv(3, "paper", steps=6)
    singles = [E.SearchEnv("paper", steps=6) for _ in range(3)]
    obs, info = vec.reset(seed=20)
    for i, e in enumerate(singles):
        o, _ = e.reset(seed=20 + i)
        np.testing.assert_array_equal(obs[i], o)
    rng = np.random.default_rng(2)
    for t in range(6):
        a = rng.integers(0, 9, size=(3, 3))
        obs, rew, term, trunc, info = vec.step(a)
        for i, e in enumerate(singles):
            o, r, te, tr, inf = e.step(a[i])
            np.testing.assert_array_equal(obs[i], o)
            assert rew[i] == r and term[i] == te and trunc[i] == tr
            np.testing.assert_array_equal(info["action_mask"][i], inf["action_mask"])
    assert trunc.all()
    # Next-step autoreset: the step after the end starts new episodes, reward 0.
    obs, rew, term, trunc, _ = vec.step(np.full((3, 3), 8))
    assert not rew.any() and not term.any() and not trunc.any()
    for i in range(3):
        fresh = E.SearchEnv("paper")
        np.testing.assert_array_equal(obs[i], fresh.reset(seed=vec.seeds[i])[0])
    with pytest.raises(EnvError, match=r"shape \(num_envs, N_U\)"):
        vec.step(np.zeros((2, 3), dtype=int))
    with pytest.raises(EnvError, match="env 1, uav_2: action 9"):
        vec.step(np.array([[8, 8, 8], [8, 8, 9], [8, 8, 8]]))


def test_rgb_array_rendering():
    env = E.parallel_env("paper", render_mode="rgb_array")
    env.reset(seed=0)
    img = env.render()
    assert img.dtype == np.uint8 and img.shape == (320, 320, 3)
    from uavsearch.env.render import UAV_COLOURS

    for colour in UAV_COLOURS[:3]:
        assert (img == colour).all(axis=-1).sum() >= 36  # each UAV's square
    assert E.parallel_env("paper").render() is None
    with pytest.raises(EnvError, match="render_mode"):
        E.parallel_env("paper", render_mode="human")


@pytest.mark.parametrize("kwargs,match", [({"steps": -1}, "steps = -1"), ({"window": 2.5}, "window = 2.5"),
                                          ({"invalid_action": "skip"}, "invalid_action"),
                                          ({"step_penalty": float("nan")}, "step_penalty")])
def test_bad_options_are_refused(kwargs, match):
    from uavsearch import UavSearchError

    with pytest.raises(UavSearchError, match=match):
        E.parallel_env("paper", **kwargs)


def test_bench_json_has_the_env_figures(capsys):
    from uavsearch.cli import main

    assert main(["bench", "--json", "--skip-plan", "--repeats", "5", "--numpy-repeats", "1", "--env-steps", "100",
                 "--peer-python", "/nonexistent/python"]) == 0
    import json

    out = json.loads(capsys.readouterr().out)
    for key in ("env_steps_per_s", "env_steps_per_s_batched", "world_steps_per_s"):
        assert out[key] > 0
    assert {"predict", "plan", "env", "dsse_steps_per_s"} <= set(out)
    assert out["env"]["ratio_batched"] == pytest.approx(out["env_steps_per_s_batched"] / out["env_steps_per_s"])
    # The fast physics row: the same env at maps.force_cutoff, its ratio to the exact one.
    assert out["env"]["fast_cutoff"] > 0 and out["env"]["env_steps_per_s_fast"] > 0
    assert out["env"]["ratio_fast"] == pytest.approx(out["env"]["env_steps_per_s_fast"] / out["env_steps_per_s"])
    assert out["env"]["fastest_cutoff"] == 0.1 and out["env"]["env_steps_per_s_fastest"] > 0
    assert out["env"]["ratio_fastest"] == pytest.approx(out["env"]["env_steps_per_s_fastest"] / out["env_steps_per_s"])
    # The exact env with Eq 10 on two threads (maps.threads = 2), its ratio to one; no dsse here.
    assert out["env"]["env_steps_per_s_two"] > 0 and out["env"]["env_steps_per_cpu_s_two"] > 0
    assert out["env"]["ratio_two"] == pytest.approx(out["env"]["env_steps_per_s_two"] / out["env_steps_per_s"])
    assert out["env"]["ratio_dsse_to_two"] is None
    # The ratios paired round by round: the median and interval of the rounds' own ratios.
    from uavsearch.stats import median_interval

    rounds, paired = out["env"]["rounds"], out["env"]["paired"]
    assert paired["env_to_dsse"] is None and paired["two_to_dsse"] is None
    iv, coverage = median_interval(b / e for b, e in zip(rounds["batched"], rounds["env"]))
    b = paired["batched_to_env"]
    assert (b["median"], b["low"], b["high"], b["coverage"]) == pytest.approx((iv.estimate, iv.low, iv.high, coverage))
    assert b["low"] <= b["median"] <= b["high"] and b["low"] < b["high"]
    # Eq 10's fast physics rows: each cut-off of the bench's, the first the one of the envs.
    fast = out["predict"]["fast"]
    assert [x["cutoff"] for x in fast] == [out["env"]["fast_cutoff"], 0.1]
    for x in fast:
        assert x["us"] > 0 and x["ratio_to_field"] == pytest.approx(out["predict"]["rust_field_us"] / x["us"])
    assert fast[0]["us"] == pytest.approx(out["predict"]["rust_fast_us"])
    # The pinned batch's row (Linux), and the bench leaves the threads as it found them.
    assert out["env"]["env_steps_per_s_batched_pinned"] > 0
    assert out["env"]["ratio_batched_pinned"] == pytest.approx(out["env"]["env_steps_per_s_batched_pinned"] / out["env_steps_per_s"])
    import uavsearch

    assert not uavsearch.threads_pinned()


def test_bench_table_gives_the_paired_ratios_with_their_interval(capsys):
    import re

    from uavsearch.cli import main

    assert main(["bench", "--skip-plan", "--repeats", "5", "--numpy-repeats", "1", "--env-steps", "100",
                 "--peer-python", "/nonexistent/python"]) == 0
    text = capsys.readouterr().out
    # One line, however narrow the console (the tests' workers print 80 columns wide).
    line = next(x for x in text.splitlines() if x.startswith("Paired by round"))
    # Seven rounds: the interval is [min, max], at 98.4% coverage; no dsse, so only the batch's ratio.
    m = re.fullmatch(r"Paired by round \(median \[interval, 98\.4% coverage\]\): 16 batched / one env "
                     r"([0-9.]+)x \[([0-9.]+), ([0-9.]+)\]", line.strip())
    assert m, line
    med, low, high = map(float, m.groups())
    assert low <= med <= high


def test_bench_pairs_the_envs_with_the_peer_on_its_own_grid(tmp_path, capsys, monkeypatch):
    """With a peer (here a stand-in for dsse's interpreter that answers at once),
    the bench hands it its grid size, times one env on that grid, and pairs
    each env with the peer round by round."""
    import re

    from rich.console import Console

    import uavsearch.cli.bench as cli_bench
    from uavsearch import _core
    from uavsearch.bench_envs import PEER_GRID, bench_envs, peer_grid_scenario
    from uavsearch.scenario import Scenario
    from uavsearch.stats import median_interval

    calls = tmp_path / "calls"
    peer = tmp_path / "python"
    peer.write_text(f"#!/bin/sh\necho \"$@\" >> {calls}\n"
                    'echo \'{"seconds": 0.004, "cpu_seconds": 0.004, "steps": 100, "grid": 40}\'\n')
    peer.chmod(0o755)
    e = bench_envs(steps=100, rounds=3, peer=str(peer))
    # Each round ran the peer's script once, on its grid.
    lines = calls.read_text().split("\n")[:-1]
    assert len(lines) == 3 and all(x.split()[1:] == ["100", str(PEER_GRID)] for x in lines)
    assert e["dsse_steps_per_s"] == pytest.approx(100 / 0.004)
    # The env on the peer's grid: PEER_GRID x PEER_GRID mission cells, each one probability cell.
    g = peer_grid_scenario(Scenario.paper())
    w = _core.World(g.to_json(), 0)
    assert np.asarray(w.probability).size == PEER_GRID**2 and len(np.asarray(_core.free_mask(g.to_json())).ravel()) == PEER_GRID**2
    assert e["peer_grid"] == PEER_GRID and e["env_steps_per_s_grid"] > 0
    assert e["ratio_dsse_to_grid"] == pytest.approx(e["dsse_steps_per_s"] / e["env_steps_per_s_grid"])
    # Every pair with the peer: the median and interval of the rounds' own ratios.
    rounds = e["rounds"]
    for name, case in (("env_to_dsse", "env"), ("two_to_dsse", "two"), ("grid_to_dsse", "grid")):
        iv, coverage = median_interval(a / b for a, b in zip(rounds[case], rounds["dsse"]))
        p = e["paired"][name]
        assert (p["median"], p["low"], p["high"], p["coverage"]) == pytest.approx((iv.estimate, iv.low, iv.high, coverage))
    # The table's row and the paired line name them (on a console wide
    # enough for the row's label: the tests' workers print 80 columns wide).
    monkeypatch.setattr(cli_bench, "out", Console(width=250))
    cli_bench._print_envs(e)
    text = capsys.readouterr().out
    assert f"one env on dsse's grid ({PEER_GRID} x {PEER_GRID} probability cells)" in text
    line = next(x for x in text.splitlines() if x.startswith("Paired by round"))
    found = {}
    for part in line.split(": ", 1)[1].split("; "):
        m = re.fullmatch(r"(.+) ([0-9.]+)x \[([0-9.]+), ([0-9.]+)\]", part.strip())
        assert m, part
        found[m.group(1)] = float(m.group(2))
    assert set(found) == {"one env / dsse", "2 threads / dsse", "on dsse's grid / dsse", "16 batched / one env"}, line
    assert found["on dsse's grid / dsse"] == pytest.approx(e["paired"]["grid_to_dsse"]["median"], abs=0.006)


def test_the_fast_and_the_checked_paths_give_the_same_step():
    """Plain ints take the core's path (dicts made in Rust); numpy integers the
    Python one: the same observations, masks, rewards and infos."""
    a, b = E.parallel_env("paper", window=None), E.parallel_env("paper")
    oa, _ = a.reset(seed=6)
    ob, _ = b.reset(seed=6)
    rng = np.random.default_rng(3)
    for _ in range(25):
        act = {ag: int(rng.integers(9)) for ag in a.agents}
        ra = a.step(act)
        rb = b.step({ag: np.int64(u) for ag, u in act.items()})
        for x, y in zip(ra, rb):
            assert x.keys() == y.keys()
            for k in x:
                if isinstance(x[k], dict):
                    assert x[k].keys() == y[k].keys()
                    for kk in x[k]:
                        np.testing.assert_array_equal(x[k][kk], y[k][kk])
                        assert type(x[k][kk]) is type(y[k][kk])
                else:
                    assert x[k] == y[k]


@pytest.mark.parametrize("seed", [-1, 2**64, 1.5, True])
def test_bad_seeds_are_refused(seed):
    with pytest.raises(EnvError, match="seed"):
        E.parallel_env("paper").reset(seed=seed)
    with pytest.raises(EnvError, match="seed"):
        E.SearchEnv("paper").reset(seed=seed)
    with pytest.raises(EnvError, match="seed"):
        E.VectorSearchEnv(2, "paper").reset(seed=[0, seed])


def test_the_state_is_the_central_observation():
    env = E.parallel_env("paper", window=3)
    env.reset(seed=9)
    g = E.SearchEnv("paper")
    o, _ = g.reset(seed=9)
    assert env.state_space.shape == o.shape
    np.testing.assert_array_equal(env.state(), o)
