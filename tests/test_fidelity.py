"""The paper's conventions where the code gives a choice (issue 17): a false
lock detaches the UAV (convention iv), the UAVs' initial map apart from where
the targets start (Table 8), and planning problems drawn from missions."""

import numpy as np
import pytest

import uavsearch as us
from uavsearch import _core

# False alarms everywhere and a lock threshold met by one alarm: false locks come early.
NOISY = {"sensing.p_false": 0.9, "sensing.p_thold": 0.05, "steps": 30}


def _mission(options, method="greedy", seed=3):
    s = us.load_scenario("3v2").replace(**options)
    return _core.Mission(s.to_json(), method, seed, None, False), s


def _run_until_false_lock(m):
    while not m.finished:
        before = m.result()["false_locks"]
        m.step()
        if m.result()["false_locks"] > before:
            return True
    return False


def test_a_false_lock_detaches_the_uav_and_it_holds_the_cell():
    m, _ = _mission({**NOISY, "mission.false_lock": "detach"})
    assert _run_until_false_lock(m), "p_false = 0.9 and p_thold = 0.05 should give a false lock"
    detached = {i: c for i, c in enumerate(m.detached) if c is not None}
    assert detached and all(i not in m.searching for i in detached)
    # The locked cell is in the UAV's window (2 cells away at most): it is there
    # within a few steps, then holds it, never searching again.
    for k in range(12):
        if m.finished:
            break
        m.step()
        cells = m.world().uav_cells
        for i, lock in detached.items():
            assert i not in m.searching and m.detached[i] == lock
            if k >= 4:
                assert int(cells[i]) == lock, (i, k)


def test_resume_keeps_searching_after_a_false_lock():
    m, _ = _mission({**NOISY, "mission.false_lock": "resume"})
    assert _run_until_false_lock(m)
    assert all(c is None for c in m.detached)
    assert sorted(m.searching) == [i for i, t in enumerate(m.tracking) if t is None]


def test_detach_and_resume_agree_until_the_first_false_lock():
    a, _ = _mission({**NOISY, "mission.false_lock": "detach"})
    b, _ = _mission({**NOISY, "mission.false_lock": "resume"})
    _run_until_false_lock(a)
    _run_until_false_lock(b)
    assert a.steps_run == b.steps_run
    np.testing.assert_array_equal(a.result()["trajectories"], b.result()["trajectories"])


def test_the_env_masks_a_detached_uav_to_stay_and_says_so():
    from uavsearch import env as E

    s = us.load_scenario("3v2").replace(**NOISY)
    e = E.parallel_env(s)
    obs, infos = e.reset(seed=3)
    seen = False
    for _ in range(30):
        actions = {a: int(np.flatnonzero(obs[a]["action_mask"])[0]) for a in e.agents}
        obs, _, term, trunc, infos = e.step(actions)
        for a in e.agents:
            if infos[a]["state"] == "detached":
                seen = True
                mask = obs[a]["action_mask"]
                assert mask.sum() == 1 and mask[8] == 1
        if seen or not e.agents:
            break
    assert seen


def test_a_uniform_map_does_not_move_the_targets():
    s = us.load_scenario("3v2")
    w_prior = us.World(s, seed=7)
    w_flat = us.World(s.replace(**{"maps.prior": "uniform"}), seed=7)
    w_ref = us.World(s.replace(targets=[{"kind": "uniform"}] * 2), seed=7)
    # The belief is the uniform prior's map; the targets start where the priors put them.
    np.testing.assert_array_equal(w_flat.probability, w_ref.probability)
    np.testing.assert_array_equal(w_flat.target_positions, w_prior.target_positions)
    assert not np.array_equal(w_flat.probability, w_prior.probability)
    p = w_flat.probability
    assert np.allclose(p, p.flat[0]) and 1.99 < p.sum() < 2.0


def test_plan_once_at_the_start_is_the_missions_first_plan():
    s = us.load_scenario("3v2")
    r = us.run_mission(s, "csmtpe", 4, steps=1)
    p = us.World(s, seed=4).plan_once("csmtpe", seed=4, step=0)
    assert p["best"] == r.convergence[0][-1]
    assert p["evaluations"] == r.evaluations[0]
    assert p["j_stay"] == pytest.approx(us.World(s, seed=4).objective(np.full((3, 20), 8)), rel=1e-12)
    assert p["best"] <= p["j_stay"]
    with pytest.raises(us.ScenarioError, match="plan_once changes only"):
        us.World(s, seed=4).plan_once("csmtpe", options={"sensing.p_false": 0.5})


@pytest.mark.parametrize("preset", ["paper", "3v1", "6v4", "6v4-noprior"])
def test_the_paper_presets_use_the_papers_conventions(preset):
    s = us.load_scenario(preset)
    assert s.sensing.likelihood == "paper" and s.sensing.p_filter is None
    assert s.mission.false_lock == "detach"
    assert s.planner.lambda_g == 0.0
