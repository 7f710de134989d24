"""A random agent in the PettingZoo ParallelEnv: each UAV takes a random legal
control (its action mask) until every target is found or the step limit.

    python docs/examples/random_agent.py [--seed 0] [--steps 100]
"""

import argparse

import numpy as np

from uavsearch.env import parallel_env


def main(seed: int, steps: int) -> dict:
    env = parallel_env("paper", steps=steps)
    observations, infos = env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    total = 0.0
    while env.agents:
        actions = {}
        for agent in env.agents:
            legal = np.flatnonzero(observations[agent]["action_mask"])
            actions[agent] = int(rng.choice(legal))
        observations, rewards, terminations, truncations, infos = env.step(actions)
        total += rewards["uav_0"]  # the team's reward: every agent gets the same
    info = infos["uav_0"]
    print(f"seed {seed}: {info['found']} of 2 targets found in {info['step']} steps, "
          f"{info['false_locks']} false locks, team reward {total:.1f}")
    return info


if __name__ == "__main__":
    p = argparse.ArgumentParser()
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--steps", type=int, default=100)
    a = p.parse_args()
    main(a.seed, a.steps)
