"""Train MaskablePPO (sb3-contrib) on the centralised env and evaluate it as a
planner beside the built-in methods, on the same seeds (docs/learning.md).

    pip install "uavsearch[rl]"
    python docs/examples/train_ppo.py train --scenario paper --steps 200000 --out out/ppo
    python docs/examples/train_ppo.py evaluate --out out/ppo --seeds 1000:1100

Training: ``--envs`` copies of the centralised env stepped together in Rust
(:class:`uavsearch.env.sb3.SB3VectorEnv`, with ``action_masks()`` for
MaskablePPO) in SB3's ``VecMonitor``. The reward is the env's own
(``--reward``): ``"information"`` (the default; the drop over the step of the
existence map's entropy, in nats) or ``"found"`` (1 per target found), minus
``--false-lock-penalty`` per false lock. ``--scenario`` is a built-in name or a
.toml file (e.g. ``scenarios/suite/s01-small-pair.toml``). Writes
``model.zip``, ``curve.csv`` (one row per training episode) and
``training.json`` into ``--out``.

Evaluation: the checkpoint as a :class:`uavsearch.env.PolicyPlanner`
(deterministic actions), and ``--methods`` through the Monte Carlo API (a store
in ``--out``/store), on the seeds ``--seeds``: targets found and the restricted
mean time to find, with the paired difference PPO - method and its 95 %
interval (:mod:`uavsearch.stats`). Writes ``evaluation.json`` (with the
checkpoint's SHA-256) and ``curve.png``. Outputs are never overwritten.
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import sys
import time
from pathlib import Path

import numpy as np

from uavsearch import run_mission, stats
from uavsearch.env import PolicyPlanner, SearchEnv, checkpoint_fingerprint
from uavsearch.errors import PlannerError
from uavsearch.files import save_figure, write_bytes, write_text
from uavsearch.montecarlo import make_spec, run_sweep
from uavsearch.provenance import run_version
from uavsearch.scenario import Scenario, load_scenario

#: PPO's settings (sb3-contrib's MaskablePPO): small epochs and one torch
#: thread, to fit a shared 2-core machine.
PPO = dict(n_steps=128, batch_size=256, n_epochs=4, gamma=0.99, ent_coef=0.01, learning_rate=3e-4)


def make_envs(scenario: str, envs: int, reward: str, false_lock_penalty: float):
    """``envs`` copies of the centralised env as one SB3 ``VecEnv``, stepped
    together in Rust (:class:`uavsearch.env.sb3.SB3VectorEnv`), in SB3's
    ``VecMonitor`` (episode returns and lengths)."""
    from stable_baselines3.common.vec_env import VecMonitor

    from uavsearch.env.sb3 import SB3VectorEnv

    return VecMonitor(SB3VectorEnv(envs, scenario, observation="box", reward=reward,
                                   false_lock_penalty=false_lock_penalty))


def policy_for(shape: tuple[int, ...]) -> tuple[str, dict]:
    """SB3's NatureCNN ("CnnPolicy", observations in [0, 1] not rescaled) when
    the map is at least 36 x 36 cells (the smallest its three convolutions
    take), else an MLP on the flattened observation ("MlpPolicy")."""
    if min(shape[1:]) >= 36:
        return "CnnPolicy", {"normalize_images": False}
    return "MlpPolicy", {}


def _new(path: Path) -> Path:
    if path.exists():
        sys.exit(f"error: {path} exists: give another --out (results are never overwritten)")
    return path


def train(scenario: str = "paper", steps: int = 200_000, envs: int = 8, out: str | Path = "out/ppo", seed: int = 0,
          reward: str = "information", false_lock_penalty: float = 0.1, ppo: dict | None = None,
          report_every: int = 10_000) -> dict:
    """Train, save the checkpoint and the curve; return training.json's content."""
    import torch
    from sb3_contrib import MaskablePPO
    from stable_baselines3.common.callbacks import BaseCallback

    out = Path(out)
    model_path = _new(out / "model.zip")
    torch.set_num_threads(1)
    venv = make_envs(scenario, envs, reward, false_lock_penalty)
    settings = {**PPO, **(ppo or {})}
    # Observations are (3 + N_U, N_y, N_x) float32 in [0, 1], channels first. MaskablePPO seeds the envs
    # (env i's first episode on seed + i, the next ones on a fixed chain from it) and torch with ``seed``.
    policy, policy_kwargs = policy_for(venv.observation_space.shape)
    model = MaskablePPO(policy, venv, policy_kwargs=policy_kwargs, seed=seed, device="cpu", verbose=0, **settings)
    rows: list[tuple[int, int, int, float]] = []
    t0 = time.time()

    class Curve(BaseCallback):
        def _on_step(self) -> bool:
            for info, done in zip(self.locals["infos"], self.locals["dones"]):
                if done:
                    rows.append((self.num_timesteps, int(info["found"]), int(info["false_locks"]),
                                 float(info["episode"]["r"])))
            if self.num_timesteps // report_every != (self.num_timesteps - self.training_env.num_envs) // report_every:
                recent = [r[1] for r in rows[-100:]]
                print(f"{self.num_timesteps}/{steps} steps, {self.num_timesteps / (time.time() - t0):.0f} steps/s, "
                      f"{len(rows)} episodes, targets found (last 100): {np.mean(recent) if recent else 0:.2f}",
                      flush=True)
            return True

    model.learn(steps, callback=Curve())
    wall = time.time() - t0
    buf = io.BytesIO()
    model.save(buf)
    write_bytes(model_path, buf.getvalue())
    lines = io.StringIO()
    w = csv.writer(lines)
    w.writerow(["timestep", "found", "false_locks", "return"])
    w.writerows(rows)
    write_text(out / "curve.csv", lines.getvalue())
    meta = {"scenario": scenario, "steps": int(model.num_timesteps), "envs": envs, "seed": seed,
            "reward": reward, "false_lock_penalty": false_lock_penalty, "ppo": settings,
            "policy": policy, "policy_kwargs": policy_kwargs, "env": "SB3VectorEnv(observation='box')", "wall_s": round(wall, 1),
            "episodes": len(rows), "checkpoint": model_path.name, "checkpoint_sha256": checkpoint_fingerprint(model_path),
            "torch": torch.__version__, "code_version": run_version("csmtpe")}
    write_text(out / "training.json", json.dumps(meta, indent=2) + "\n")
    return meta


class PPOPlanner(PolicyPlanner):
    """A saved MaskablePPO as a planner, its fingerprint the checkpoint's hash:
    ``run_mission(s, planner=PPOPlanner("out/ppo/model.zip"))``. A scenario
    whose observation is not the checkpoint's shape stops the run with one line."""

    def __init__(self, checkpoint: str | Path = "out/ppo/model.zip", deterministic: bool = True, name: str = "ppo"):
        from sb3_contrib import MaskablePPO

        model = MaskablePPO.load(checkpoint, device="cpu")
        super().__init__(model, "central", deterministic=deterministic, name=name,
                         fingerprint=checkpoint_fingerprint(checkpoint))
        self._shape = tuple(model.observation_space.shape)
        self._checked: str | None = None

    def reset(self, scenario: Scenario, seed: int) -> None:
        text = scenario.to_json()
        if text != self._checked:
            shape = tuple(SearchEnv(scenario).observation_space.shape)
            if shape != self._shape:
                raise PlannerError(f"planner {self.name}: scenario {scenario.name} has observations of shape {shape}, "
                                   f"the checkpoint was trained on {self._shape}")
            self._checked = text
        super().reset(scenario, seed)


#: The leaderboard's trained baseline (docs/learning.md): MaskablePPO trained on
#: the suite's s01-small-pair, its checkpoint committed beside the docs.
BASELINE_CHECKPOINT = Path(__file__).resolve().parents[1] / "learning" / "ppo-s01-small-pair.zip"


class PPOBaseline(PPOPlanner):
    """The committed baseline as a planner taking no arguments, for the
    benchmark: ``uavsearch benchmark --methods csmtpe,docs/examples/train_ppo.py:PPOBaseline
    --suite DIR`` with DIR holding s01-small-pair.toml (the only scenario of its
    shape it was trained on). Its fingerprint holds the checkpoint's SHA-256."""

    def __init__(self, deterministic: bool = True):
        super().__init__(BASELINE_CHECKPOINT, deterministic=deterministic, name="ppo-s01")


def _seeds(text: str) -> range:
    a, _, b = text.partition(":")
    return range(int(a), int(b)) if b else range(int(a))


def evaluate(out: str | Path = "out/ppo", scenario: str = "paper", seeds: range = range(1000, 1100),
             methods: tuple[str, ...] = ("csmtpe", "greedy", "random"), workers: int = 2,
             steps: int | None = None, deterministic: bool = True) -> dict:
    """PPO against ``methods`` on ``seeds``, paired; writes evaluation.json
    (evaluation-stochastic.json with sampled actions) and curve.png."""
    import torch

    out = Path(out)
    result_path = _new(out / ("evaluation.json" if deterministic else "evaluation-stochastic.json"))
    torch.set_num_threads(1)
    s = load_scenario(scenario)
    limit = steps if steps is not None else s.steps
    n_t = len(s.targets)
    planner = PPOPlanner(out / "model.zip", deterministic=deterministic)
    found: dict[str, list] = {"ppo": []}
    t0 = time.time()
    for i, seed in enumerate(seeds):
        found["ppo"].append(run_mission(s, planner=planner, seed=seed, steps=steps).found_step)
        if (i + 1) % 20 == 0 or i + 1 == len(seeds):
            print(f"ppo: {i + 1}/{len(seeds)} missions ({time.time() - t0:.0f} s)", flush=True)
    specs = {m: [make_spec(s, m, seed, steps=steps) for seed in seeds] for m in methods}
    done = run_sweep([x for v in specs.values() for x in v], out / "store", workers=workers,
                     progress=lambda d, t: print(f"baselines: {d}/{t} missions", flush=True) if d % 50 == 0 else None)
    for m, v in specs.items():
        found[m] = [done[x.key]["found_step"] for x in v]
    count = {m: [sum(f is not None for f in fs) for fs in v] for m, v in found.items()}
    rmt = {m: [stats.restricted_mean_time(fs, limit) for fs in v] for m, v in found.items()}

    def iv(x: stats.Interval) -> list[float]:
        return [round(x.estimate, 3), round(x.low, 3), round(x.high, 3)]

    table = {m: {"found": iv(stats.mean_interval(count[m], 0, n_t)), "time": iv(stats.mean_interval(rmt[m], 0, limit)),
                 "ppo_minus_found": None if m == "ppo" else iv(stats.paired_difference(count["ppo"], count[m], 0, n_t)),
                 "ppo_minus_time": None if m == "ppo" else iv(stats.paired_difference(rmt["ppo"], rmt[m], 0, limit))}
             for m in found}
    res = {"scenario": scenario, "deterministic": deterministic, "seeds": [seeds.start, seeds.stop], "n": len(seeds), "limit": limit,
           "checkpoint_sha256": checkpoint_fingerprint(out / "model.zip"), "planner": planner.fingerprint(),
           "code_version": run_version("csmtpe"), "methods": table, "found_step": found}
    write_text(result_path, json.dumps(res, indent=1) + "\n")
    print(markdown(res))
    if deterministic:
        plot_curve(out, res)
    return res


def markdown(res: dict) -> str:
    """The evaluation as a Markdown table (means and paired differences with 95 % intervals)."""
    def f(v):
        return "" if v is None else f"{v[0]:.2f} [{v[1]:.2f}, {v[2]:.2f}]"
    lines = [f"| method | targets found | mean time to find | PPO - method, found | PPO - method, time |",
             "|---|---|---|---|---|"]
    for m, r in res["methods"].items():
        lines.append(f"| {m} | {f(r['found'])} | {f(r['time'])} | {f(r['ppo_minus_found'])} | {f(r['ppo_minus_time'])} |")
    return "\n".join(lines)


def plot_curve(out: Path, res: dict | None = None) -> Path:
    """Targets found per training episode (mean of the last 100) against steps,
    with the evaluated methods' means on the evaluation seeds as lines."""
    import matplotlib.pyplot as plt

    rows = np.loadtxt(out / "curve.csv", delimiter=",", skiprows=1, ndmin=2)
    fig, ax = plt.subplots(figsize=(7, 4.8))
    if rows.size:
        t, found = rows[:, 0], rows[:, 1]
        smooth = np.array([found[max(0, i - 99):i + 1].mean() for i in range(len(found))])
        ax.plot(t, smooth, color="C0", label="PPO, training episodes (mean of last 100)")
    # Methods with the same mean share one line (their names joined), so none hides another.
    lines: dict[float, list[str]] = {}
    for m, r in (res or {}).get("methods", {}).items():
        lines.setdefault(r["found"][0], []).append(f"{m} (deterministic actions)" if m == "ppo" else m)
    for i, (value, names) in enumerate(lines.items()):
        ax.axhline(value, ls="--", color=f"C{i + 1}", label=f"{' and '.join(names)}, evaluation seeds")
    ax.set_xlabel("training steps")
    ax.set_ylabel("targets found per episode")
    ax.set_title(f"MaskablePPO on {(res or {}).get('scenario', '')}".strip())
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.17), ncol=2, frameon=False)
    fig.tight_layout()
    path = save_figure(fig, out / "curve.png", dpi=120)
    plt.close(fig)
    return path


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    t = sub.add_parser("train")
    t.add_argument("--scenario", default="paper")
    t.add_argument("--steps", type=int, default=200_000)
    t.add_argument("--envs", type=int, default=8)
    t.add_argument("--seed", type=int, default=0)
    t.add_argument("--reward", default="information", choices=("information", "found"))
    t.add_argument("--false-lock-penalty", type=float, default=0.1)
    t.add_argument("--out", default="out/ppo")
    e = sub.add_parser("evaluate")
    e.add_argument("--scenario", default="paper")
    e.add_argument("--seeds", default="1000:1100", help="A:B, the seeds A..B-1")
    e.add_argument("--methods", default="csmtpe,greedy,random")
    e.add_argument("--workers", type=int, default=2)
    e.add_argument("--stochastic", action="store_true", help="sample PPO's actions (seeded by each run's seed)")
    e.add_argument("--out", default="out/ppo")
    a = p.parse_args(argv)
    if a.cmd == "train":
        meta = train(a.scenario, a.steps, a.envs, a.out, a.seed, a.reward, a.false_lock_penalty)
        print(json.dumps(meta, indent=2))
    else:
        evaluate(a.out, a.scenario, _seeds(a.seeds), tuple(a.methods.split(",")), a.workers,
                 deterministic=not a.stochastic)


if __name__ == "__main__":
    main()
