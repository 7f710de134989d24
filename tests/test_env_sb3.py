"""Issue 19: Stable-Baselines3 and sb3-contrib take the envs without glue: the
SB3 VecEnv over the batched Rust envs (same-step autoreset, terminal
observations, action_masks for MaskablePPO), and the Gymnasium env's "dict"
and "image" observations under MultiInputPolicy and CnnPolicy as they are."""

import gymnasium
import numpy as np
import pytest

pytest.importorskip("stable_baselines3", reason="stable-baselines3 (and torch) are not installed (the rl extra)")
sb3_contrib = pytest.importorskip("sb3_contrib", reason="sb3-contrib is not installed (the rl extra)")

import uavsearch.env as E  # noqa: E402
from uavsearch.env.sb3 import SB3VectorEnv  # noqa: E402
from stable_baselines3.common.vec_env import VecMonitor  # noqa: E402


def test_the_sb3_vec_env_steps_as_the_gymnasium_vector_env_with_sb3s_autoreset():
    sb3 = SB3VectorEnv(3, "paper", steps=4, step_penalty=0.5)
    gym = E.VectorSearchEnv(3, "paper", steps=4, step_penalty=0.5)  # next-step: the last observation stays
    sb3.seed(11)
    obs = sb3.reset()
    want, _ = gym.reset(seed=11)
    np.testing.assert_array_equal(obs, want)
    assert sb3.action_masks().shape == (3, 27) and sb3.action_masks().dtype == bool
    rng = np.random.default_rng(0)
    for t in range(4):
        a = rng.integers(0, 9, size=(3, 3))
        obs, rewards, dones, infos = sb3.step(a)
        want, r, term, trunc, info = gym.step(a)
        assert rewards.dtype == np.float32 and np.array_equal(rewards, r.astype(np.float32))
        np.testing.assert_array_equal(dones, term | trunc)
        if t < 3:
            np.testing.assert_array_equal(obs, want)
            np.testing.assert_array_equal(sb3.action_masks(), info["action_mask"].reshape(3, -1))
    assert dones.all()
    for i in range(3):  # SB3's convention: the last observation aside, the next episode's first returned
        np.testing.assert_array_equal(infos[i]["terminal_observation"], want[i])
        assert infos[i]["TimeLimit.truncated"] and infos[i]["found"] == info["found"][i]
    fresh, *_ = gym.step(np.full((3, 3), 8))  # next-step resets now, to the same new episodes
    np.testing.assert_array_equal(obs, fresh)
    assert sb3.has_attr("action_masks") and len(sb3.env_method("action_masks")) == 3
    with pytest.raises(AttributeError):
        sb3.env_method("render")


def test_maskable_ppo_learns_on_the_sb3_vec_env_with_cnn_policy_as_it_is():
    envs = VecMonitor(SB3VectorEnv(2, "paper", steps=12, observation="image", reward="information"))
    model = sb3_contrib.MaskablePPO("CnnPolicy", envs, n_steps=16, batch_size=16, n_epochs=1, seed=0,
                                    policy_kwargs={"features_extractor_kwargs": {"features_dim": 32}}, device="cpu")
    model.learn(64)
    assert model.num_timesteps == 64
    obs = envs.reset()
    masks = np.stack(envs.env_method("action_masks"))
    actions, _ = model.predict(obs, action_masks=masks, deterministic=True)
    masks = masks.reshape(2, 3, 9)
    assert all(masks[i, u, actions[i, u]] for i in range(2) for u in range(3))  # masked choices only


@pytest.mark.parametrize("observation, policy", [("dict", "MultiInputPolicy"), ("image", "CnnPolicy")])
def test_maskable_ppo_takes_the_gymnasium_env_without_wrappers(observation, policy):
    env = gymnasium.make("uavsearch/Search-v0", scenario="paper", steps=10, observation=observation,
                         reward="information")
    model = sb3_contrib.MaskablePPO(policy, env, n_steps=16, batch_size=16, n_epochs=1, seed=0, device="cpu")
    model.learn(32)
    obs, _ = env.reset(seed=0)
    action, _ = model.predict(obs, action_masks=env.unwrapped.action_masks(), deterministic=True)
    assert env.action_space.contains(action)
