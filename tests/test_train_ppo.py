"""The PPO example (docs/examples/train_ppo.py) at small size: a MaskablePPO
training of a few thousand steps, its checkpoint as a planner that scores as
in the env, and the paired evaluation (needs the extra uavsearch[rl])."""

import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("sb3_contrib")

from uavsearch import run_mission  # noqa: E402
from uavsearch.env import SearchEnv, checkpoint_fingerprint  # noqa: E402
from uavsearch.scenario import load_scenario  # noqa: E402

# One worker runs this module (pytest-xdist --dist loadgroup): its module fixtures are computed once.
pytestmark = pytest.mark.xdist_group("train_ppo")

EXAMPLE = Path(__file__).resolve().parents[1] / "docs" / "examples" / "train_ppo.py"


@pytest.fixture(scope="module")
def example():
    spec = importlib.util.spec_from_file_location("train_ppo_example", EXAMPLE)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def trained(example, tmp_path_factory):
    out = tmp_path_factory.mktemp("ppo")
    meta = example.train("paper", steps=2048, envs=2, out=out, ppo={"n_steps": 256, "batch_size": 128},
                         report_every=1024)
    return out, meta


def test_a_small_training_writes_a_checkpoint_and_its_curve(trained, capsys):
    out, meta = trained
    assert meta["steps"] >= 2048 and meta["checkpoint_sha256"] == checkpoint_fingerprint(out / "model.zip")
    assert json.loads((out / "training.json").read_text()) == meta
    rows = np.loadtxt(out / "curve.csv", delimiter=",", skiprows=1, ndmin=2)
    assert len(rows) >= 10 and np.all(np.diff(rows[:, 0]) >= 0)  # ~20 episodes of 100 steps, in order


def test_the_checkpoint_scores_the_same_in_the_env_and_as_a_planner(example, trained):
    from sb3_contrib import MaskablePPO

    out, _ = trained
    model = MaskablePPO.load(out / "model.zip", device="cpu")
    planner = example.PPOPlanner(out / "model.zip")
    for seed in (0, 1):
        env = SearchEnv("paper", steps=40)
        obs, _ = env.reset(seed=seed)
        cells, done = [np.argmax(obs[3:].reshape(env.n_uavs, -1), axis=1)], False
        while not done:
            action, _ = model.predict(obs, action_masks=env.action_masks(), deterministic=True)
            obs, _, terminated, truncated, _ = env.step(action)
            cells.append(np.argmax(obs[3:].reshape(env.n_uavs, -1), axis=1))
            done = terminated or truncated
        r = run_mission(load_scenario("paper"), planner=planner, seed=seed, steps=40)
        assert r.found_step == env._core.found_step
        assert np.array_equal(r.trajectories[:len(cells)], np.array(cells))
    assert checkpoint_fingerprint(out / "model.zip") in planner.fingerprint()
    # Sampled actions are seeded by the run's seed: a run repeats.
    runs = [run_mission(load_scenario("paper"), planner=example.PPOPlanner(out / "model.zip", deterministic=False),
                        seed=5, steps=30).trajectories for _ in range(2)]
    assert np.array_equal(*runs)


@pytest.mark.filterwarnings("ignore::uavsearch.stats.SmallSampleWarning")  # 3 seeds, on purpose
def test_the_evaluation_pairs_seeds_and_never_overwrites(example, trained):
    out, meta = trained
    res = example.evaluate(out, "paper", range(3), ("random",), workers=1, steps=15)
    assert res["checkpoint_sha256"] == meta["checkpoint_sha256"] and set(res["methods"]) == {"ppo", "random"}
    assert len(res["found_step"]["ppo"]) == len(res["found_step"]["random"]) == 3
    lo, hi = res["methods"]["random"]["ppo_minus_found"][1:]
    assert -2 <= lo <= hi <= 2  # a difference of counts in [0, N_T], cut to its range
    assert (out / "curve.png").stat().st_size > 0 and "| random |" in example.markdown(res)
    with pytest.raises(SystemExit, match="exists"):
        example.evaluate(out, "paper", range(3), ("random",), workers=1, steps=15)
    with pytest.raises(SystemExit, match="exists"):
        example.train("paper", steps=256, envs=1, out=out)


def test_a_checkpoint_refuses_a_scenario_of_another_shape_in_one_line(example, trained):
    from uavsearch import PlannerError

    out, _ = trained  # trained on the paper scenario: (3 + 3, 40, 40)
    small = load_scenario(Path(__file__).resolve().parents[1] / "scenarios" / "suite" / "s01-small-pair.toml")
    with pytest.raises(PlannerError, match=r"s01-small-pair has observations of shape \(5, 10, 10\).*\(6, 40, 40\)"):
        run_mission(small, planner=example.PPOPlanner(out / "model.zip"), seed=0, steps=5)


def test_the_committed_baseline_is_a_planner_of_its_checkpoint(example):
    planner = example.PPOBaseline()
    assert planner.name == "ppo-s01"
    assert planner.fingerprint().endswith(checkpoint_fingerprint(example.BASELINE_CHECKPOINT))
    small = load_scenario(Path(__file__).resolve().parents[1] / "scenarios" / "suite" / "s01-small-pair.toml")
    r = run_mission(small, planner=planner, seed=0, steps=10)
    assert r.trajectories.shape[1] == 2 and np.all((0 <= r.trajectories) & (r.trajectories < 100))  # 10 x 10 cells
