"""Missions (Table 2): results, determinism, and finding targets on the paper scenario."""

import json

import numpy as np
import pytest

from uavsearch import PlannerError, Scenario, methods, run_mission
from uavsearch.cli import main

FAST = {"planner.horizon": 8, "igafa.n_p": 16, "igafa.n_it": 10}


def test_a_mission_on_the_paper_scenario_finds_targets():
    found = [run_mission(Scenario.paper(), "csmtpe", seed, steps=40, options=FAST).n_found for seed in range(3)]
    assert sum(found) >= 2


def test_result_shapes_and_bookkeeping():
    r = run_mission(seed=2, steps=25, options=FAST, record=True)
    assert r.found_per_step.shape == (26,) and r.found_per_step[0] == 0
    assert np.all(np.diff(r.found_per_step) >= 0)
    assert r.trajectories.shape == (r.steps_run + 1, 3)
    assert r.target_trajectories.shape == (r.steps_run + 1, 2, 2)
    assert len(r.planning_ms) == r.steps_run and np.all(r.planning_ms > 0)
    assert len(r.records) == r.steps_run
    for j, k in enumerate(r.found_step):
        if k is not None:
            assert r.found_per_step[k] >= 1
    # UAVs move at most one cell a step and never share a cell.
    nx = 40
    for a, b in zip(r.trajectories[:-1], r.trajectories[1:]):
        assert len(set(b.tolist())) == 3
        assert np.all(np.maximum(abs(a // nx - b // nx), abs(a % nx - b % nx)) <= 1)


def test_same_seed_same_mission_with_one_or_two_threads():
    a = run_mission(seed=5, steps=15, options=FAST)
    b = run_mission(seed=5, steps=15, options=FAST)
    c = run_mission(seed=5, steps=15, options={**FAST, "planner.threads": 2})
    for x in (b, c):
        np.testing.assert_array_equal(a.trajectories, x.trajectories)
        np.testing.assert_array_equal(a.target_trajectories, x.target_trajectories)
        assert a.found_step == x.found_step and a.false_locks == x.false_locks


def test_rollout_mode_runs():
    r = run_mission(seed=1, steps=3, options={**FAST, "planner.mode": "rollout", "planner.horizon": 4})
    assert r.steps_run == 3


def test_unknown_method():
    assert "csmtpe" in methods()
    with pytest.raises(PlannerError, match="not known"):
        run_mission(method="nope", steps=1)


def test_cli_run_json(capsys, tmp_path):
    png, rec = tmp_path / "m.png", tmp_path / "m.npz"
    argv = ["run", "paper", "--seed", "1", "--steps", "6", "--json", "--plot", str(png), "--record", str(rec)]
    for k, v in FAST.items():
        argv += ["--set", f"{k}={v}"]
    assert main(argv) == 0
    out = json.loads(capsys.readouterr().out)
    assert {"found_per_step", "found_step", "false_locks", "planning_ms"} <= set(out)
    assert len(out["found_per_step"]) == 7 and len(out["planning_ms"]) == 6
    assert png.stat().st_size > 20_000
    data = np.load(rec)
    assert data["prob"].shape == (7, 80, 80) and data["planned"].shape[:2] == (7, 3)  # steps 0 to 6


@pytest.mark.parametrize("argv", [["run", "--method", "nope"], ["run", "--set", "igafa.n_p=0"], ["run", "--mode", "fast"],
                                  ["run", "--set", "nonsense"], ["run", "no-such-preset"]])
def test_cli_run_errors(argv, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error:")
