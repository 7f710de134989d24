"""Issue 19, the ecosystem's tools: the envs pickle and deep-copy and continue
bit-identically; the "box" and "image" observations pass PettingZoo's and
Gymnasium's checks and SuperSuit's wrappers; SuperSuit's concat_vec_envs_v1
and Gymnasium's AsyncVectorEnv run them in other processes; reward =
"information" is the drop of the existence map's entropy (numpy transcription)."""

import copy
import multiprocessing as mp
import pickle
import subprocess
import sys

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from pettingzoo.test import parallel_api_test

import uavsearch.env as E
from uavsearch import Scenario
from uavsearch.env.spaces import EnvError

ss = pytest.importorskip("supersuit", reason="SuperSuit is a test dependency (the dev extra)")

#: The paper scenario with UAV 1 leaving after 3 steps (its endurance): an agent dies.
LEAVING = Scenario.paper().replace(uavs=[[850.0, 850.0], {"position": [1850.0, 3550.0], "endurance": 3},
                                         [1250.0, 2250.0]])


def _same(a, b):
    """Observations (arrays or dicts of arrays, or dicts of those) identical bit for bit."""
    if isinstance(a, dict):
        assert a.keys() == b.keys()
        for k in a:
            _same(a[k], b[k])
    elif isinstance(a, (tuple, list)):
        assert len(a) == len(b)
        for x, y in zip(a, b):
            _same(x, y)
    elif isinstance(a, np.ndarray):
        assert a.dtype == b.dtype and np.array_equal(a, b)
    else:
        assert a == b


def _parallel_actions(env, k):
    return {a: (k * 5 + 2 * i) % 9 for i, a in enumerate(env.agents)}


@pytest.mark.parametrize("kwargs", [{}, {"observation": "box", "window": 3, "reward": "information"},
                                    {"observation": "image", "step_penalty": 0.01, "invalid_action": "raise"}])
def test_a_pickled_or_copied_parallel_env_continues_as_the_original(kwargs):
    env = E.parallel_env("paper", steps=40, **kwargs)
    env.reset(seed=4)
    for k in range(6):
        env.step({a: 8 for a in env.agents} if kwargs.get("invalid_action") else _parallel_actions(env, k))
    copies = [pickle.loads(pickle.dumps(env)), copy.deepcopy(env)]
    for k in range(60):
        if not env.agents:
            break
        acts = {a: 8 for a in env.agents} if kwargs.get("invalid_action") else _parallel_actions(env, k)
        want = env.step(acts)
        for c in copies:
            _same(c.step(acts), want)
    assert not env.agents  # ran to the end, and the copies with it
    # Unseeded resets follow the same generator.
    want = env.reset()
    for c in copies:
        _same(c.reset(), want)
        assert c.world_seed == env.world_seed


def test_a_pickled_gymnasium_env_continues_as_the_original_made_with_gymnasium_make():
    env = gymnasium.make("uavsearch/Search-v0", scenario="3v2", steps=30, reward="information")
    env.reset(seed=8)
    rng = np.random.default_rng(0)
    for _ in range(4):
        env.step(rng.integers(0, 9, size=3))
    other = pickle.loads(pickle.dumps(env))
    for _ in range(40):
        a = rng.integers(0, 9, size=3)
        want = env.step(a)
        _same(other.step(a)[:4], want[:4])
        if want[2] or want[3]:
            break


def test_the_one_liner_of_the_issue_and_a_vector_env_pickle():
    p = subprocess.run([sys.executable, "-c", "import pickle, uavsearch.env as e; "
                        "pickle.loads(pickle.dumps(e.parallel_env('paper')))"], capture_output=True, text=True,
                       timeout=120)
    assert p.returncode == 0, p.stderr[-2000:]
    vec = E.VectorSearchEnv(3, "paper", steps=5)
    vec.reset(seed=1)
    for _ in range(5):
        vec.step(np.full((3, 3), 2))
    other = copy.deepcopy(vec)  # the pending resets are part of the state
    for k in range(7):
        a = np.full((3, 3), k % 9)
        want, got = vec.step(a), other.step(a)
        for x, y in zip(want, got):
            _same(x, y)


def test_a_damaged_env_state_is_refused():
    from uavsearch import UavSearchError, _core

    with pytest.raises(UavSearchError, match="state"):
        _core.SearchEnvCore.from_state("{}")
    env = E.parallel_env("paper")
    state = env._core.to_state()
    with pytest.raises(UavSearchError, match="state"):
        _core.SearchEnvCore.from_state(state.replace('"found"', '"lost"'))
    with pytest.raises(UavSearchError, match="state"):
        _core.EnvBatch.from_state('{"envs": [], "pending": [], "autoreset": "next_step"}')


def _far_side(env, actions):
    return [env.step(a)[0] for a in actions]


def test_a_parallel_env_crosses_a_process_boundary_mid_episode():
    env = E.parallel_env("paper", observation="box")
    env.reset(seed=2)
    for k in range(3):
        env.step(_parallel_actions(env, k))
    actions = [{a: (k + i) % 9 for i, a in enumerate(env.possible_agents)} for k in range(5)]
    with mp.get_context("spawn").Pool(1) as pool:
        there = pool.apply(_far_side, (env, actions))
    here = _far_side(env, actions)
    _same(dict(enumerate(there)), dict(enumerate(here)))


@pytest.mark.parametrize("observation", ["box", "image"])
def test_flat_observations_pass_the_api_tests_and_carry_the_mask_in_info(observation):
    parallel_api_test(E.parallel_env("3v2", steps=25, observation=observation), num_cycles=30)
    parallel_api_test(E.parallel_env(LEAVING, steps=8, observation=observation, window=2), num_cycles=10)
    check_env(E.SearchEnv("3v2", steps=20, observation=observation).unwrapped)
    env = E.parallel_env("paper", observation=observation)
    obs, infos = env.reset(seed=5)
    dense = E.parallel_env("paper")
    want, _ = dense.reset(seed=5)
    for a in env.possible_agents:
        assert env.observation_space(a).contains(obs[a])
        np.testing.assert_array_equal(infos[a]["action_mask"], want[a]["action_mask"])
        if observation == "box":
            np.testing.assert_array_equal(obs[a], want[a]["observation"])
        else:  # round(255 v), the one rule (spaces.to_image)
            assert obs[a].dtype == np.uint8
            np.testing.assert_array_equal(obs[a], np.rint(want[a]["observation"].astype(np.float64) * 255))
    # The slow (checked) path puts the masks in info too.
    obs, _, _, _, infos = env.step({a: np.int64(8) for a in env.agents})
    _, _, _, _, dinfos = dense.step({a: 8 for a in dense.agents})
    assert "action_mask" in infos["uav_0"] and "action_mask" not in dinfos["uav_0"]


def test_a_dict_gymnasium_observation_passes_check_env():
    env = E.SearchEnv("3v2", steps=20, observation="dict")
    check_env(env)
    obs, info = env.reset(seed=0)
    np.testing.assert_array_equal(obs["action_mask"], info["action_mask"])
    assert obs["observation"].shape == env.observation_space["observation"].shape
    with pytest.raises(EnvError, match="observation = 'flat'"):
        E.SearchEnv("paper", observation="flat")


def test_supersuits_wrappers_take_the_box_parallel_env():
    env = E.parallel_env(LEAVING, steps=10, observation="box")
    wrapped = ss.dtype_v0(ss.flatten_v0(ss.frame_stack_v2(ss.black_death_v3(env), 3, stack_dim=0)), np.float64)
    obs, infos = wrapped.reset(seed=1)
    c, h, w = env._core.obs_shape
    assert wrapped.observation_space("uav_0").shape == (3 * c * h * w,)
    assert obs["uav_0"].dtype == np.float64 and obs["uav_0"].shape == (3 * c * h * w,)
    for k in range(6):  # past UAV 1's endurance (3 steps): black death keeps it, with zeros
        obs, rewards, _, _, infos = wrapped.step({a: 8 for a in wrapped.agents})
        assert set(obs) == set(env.possible_agents)
    assert "uav_1" not in env.agents and not obs["uav_1"][-c * h * w:].any()
    assert obs["uav_0"][-c * h * w:].any()
    # SuperSuit's black_death_v3 (3.11) ends an episode only when every agent
    # is both terminated and truncated (fixed upstream, SuperSuit PR 265): not run to the end here.


def test_supersuits_wrappers_take_the_gymnasium_env():
    env = ss.dtype_v0(ss.flatten_v0(ss.frame_stack_v2(E.SearchEnv("paper", steps=5), 2)), np.float16)
    obs, info = env.reset(seed=0)
    assert obs.dtype == np.float16 and obs.shape == env.observation_space.shape
    for _ in range(5):
        obs, r, term, trunc, info = env.step(np.array([8, 8, 8]))
    assert trunc and info["action_mask"].shape == (3, 9)


@pytest.mark.parametrize("num_cpus", [0, 2])
def test_concat_vec_envs_runs_four_copies_of_the_parallel_env(num_cpus):
    env = E.parallel_env("3v2", steps=6, observation="box")
    vec = ss.concat_vec_envs_v1(ss.pettingzoo_env_to_vec_env_v1(env), 4, num_cpus=num_cpus, base_class="gymnasium")
    try:
        obs, infos = vec.reset(seed=3)
        assert obs.shape == (4 * 3,) + env._core.obs_shape
        alone = E.parallel_env("3v2", steps=6, observation="box")
        want, _ = alone.reset(seed=3)  # the first copy gets the seed itself
        np.testing.assert_array_equal(obs[:3], np.stack([want[a] for a in alone.possible_agents]))
        for k in range(7):  # past the end: the copies reset themselves
            obs, rews, terms, truncs, infos = vec.step(np.full(12, k % 9))
            if k == 5:
                assert truncs.all()
        assert all("action_mask" in i for i in infos)
    finally:
        vec.close()


def test_async_vector_env_runs_copies_of_the_gymnasium_env():
    env = E.SearchEnv("3v2", steps=8, reward="information")
    fns = [lambda blob=pickle.dumps(env): pickle.loads(blob)] * 2
    a = gymnasium.vector.AsyncVectorEnv(fns, context="spawn")
    s = gymnasium.vector.SyncVectorEnv(fns)
    try:
        want, got = s.reset(seed=7), a.reset(seed=7)
        for k in range(10):
            acts = np.full((2, 3), k % 9)
            want, got = s.step(acts), a.step(acts)
            np.testing.assert_array_equal(want[0], got[0])
            np.testing.assert_array_equal(want[1], got[1])
    finally:
        a.close()
        s.close()


def _entropy(p: np.ndarray) -> float:
    """The summed binary entropy of P(T_rc), nats, 0 log 0 = 0 (docs/assumptions.md)."""
    p = p.astype(np.float64).ravel()
    with np.errstate(divide="ignore", invalid="ignore"):
        h = -np.where(p > 0, p * np.log(p), 0.0) - np.where(p < 1, (1 - p) * np.log(1 - p), 0.0)
    return float(h.sum())


@pytest.mark.parametrize("scenario", ["paper", "6v2-noprior"])
def test_the_information_reward_is_the_drop_of_the_existence_maps_entropy(scenario):
    env = E.SearchEnv(scenario, steps=30, reward="information", false_lock_penalty=0.5, step_penalty=0.01)
    found = E.SearchEnv(scenario, steps=30)
    env.reset(seed=3)
    found.reset(seed=3)
    rng = np.random.default_rng(1)
    before = _entropy(env._core.world().existence)
    rewards = []
    for _ in range(30):
        a = rng.integers(0, 9, size=env.n_uavs)
        _, r, term, trunc, info = env.step(a)
        _, r_found, *_, info_found = found.step(a)
        after = _entropy(env._core.world().existence)
        penalty = 0.5 * (info["false_locks"] - (rewards[-1][1] if rewards else 0)) + 0.01
        assert r == pytest.approx(before - after - penalty, rel=1e-9, abs=1e-9)
        assert info["found"] == info_found["found"]  # the same episode, only the reward differs
        rewards.append((r, info["false_locks"]))
        before = after
        if term or trunc:
            break
    assert any(r > 0 for r, _ in rewards)  # a look at cells with a prior lowers the entropy


def test_reward_options_are_checked():
    with pytest.raises(EnvError, match="reward = 'dense'"):
        E.parallel_env("paper", reward="dense")
    with pytest.raises(EnvError, match="reward_found = 2.0 applies to reward=\"found\" only"):
        E.SearchEnv("paper", reward="information", reward_found=2.0)
    with pytest.raises(EnvError, match="observation = 'dict'"):
        E.VectorSearchEnv(2, "paper", observation="dict")


@pytest.mark.parametrize("mode", [gymnasium.vector.AutoresetMode.NEXT_STEP, gymnasium.vector.AutoresetMode.SAME_STEP])
def test_gymnasiums_vector_wrappers_read_the_autoreset_mode(mode):
    from gymnasium.wrappers.vector import RecordEpisodeStatistics

    vec = RecordEpisodeStatistics(E.VectorSearchEnv(2, "paper", steps=4, step_penalty=0.25, autoreset_mode=mode))
    assert vec.metadata["autoreset_mode"] == mode
    obs, _ = vec.reset(seed=0)
    for t in range(4):
        obs, rew, term, trunc, infos = vec.step(np.full((2, 3), 8))
    assert trunc.all() and list(infos["episode"]["l"]) == [4, 4]
    np.testing.assert_allclose(infos["episode"]["r"], [-1.0, -1.0])
    if mode == gymnasium.vector.AutoresetMode.SAME_STEP:  # reset already: the new episode's first observation
        fresh, _ = E.VectorSearchEnv(2, "paper").reset(seed=vec.unwrapped.seeds)
        np.testing.assert_array_equal(obs, fresh)
        assert infos["_final_obs"].all() and infos["final_obs"][0].shape == obs[0].shape
    obs, rew, term, trunc, infos = vec.step(np.full((2, 3), 8))
    assert "episode" not in infos and not trunc.any()
