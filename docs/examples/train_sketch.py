"""A sketch of training with a standard RL library (not run in CI: it needs
torch and takes hours). sb3-contrib's MaskablePPO with a CNN policy on the
centralised env, reading the action masks; the 16 envs are stepped together
in Rust (uavsearch.env.sb3.SB3VectorEnv). Install: pip install "uavsearch[env]"
stable-baselines3 sb3-contrib.

    python docs/examples/train_sketch.py
"""

import gymnasium as gym

import uavsearch.env  # noqa: F401  (registers "uavsearch/Search-v0")


def main(total_steps: int = 2_000_000):
    from sb3_contrib import MaskablePPO

    from uavsearch.env.sb3 import SB3VectorEnv

    # Observations are (3 + N_U, 40, 40) uint8 images, channels first: SB3's CnnPolicy takes them as they are.
    envs = SB3VectorEnv(16, "paper", observation="image", false_lock_penalty=0.1, step_penalty=0.001)
    model = MaskablePPO("CnnPolicy", envs, n_steps=256, verbose=1)
    model.learn(total_timesteps=total_steps)
    model.save("ppo_uavsearch")

    # Evaluate under the same rules as CSMTPE: the env's found counts are the missions'.
    env = gym.make("uavsearch/Search-v0", scenario="paper", observation="image")
    found = []
    for seed in range(40):
        obs, info = env.reset(seed=seed)
        done = False
        while not done:
            action, _ = model.predict(obs, action_masks=env.unwrapped.action_masks(), deterministic=True)
            obs, reward, terminated, truncated, info = env.step(action)
            done = terminated or truncated
        found.append(info["found"])
    print("mean targets found:", sum(found) / len(found))


if __name__ == "__main__":
    main()
