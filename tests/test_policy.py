"""A policy as a planner (uavsearch.env.PolicyPlanner): the same run in the env
and as a planner (run_mission and the Monte Carlo API), seed by seed."""

import textwrap

import numpy as np
import pytest

pytest.importorskip("gymnasium")
pytest.importorskip("pettingzoo")

from uavsearch import PlannerError, run_mission  # noqa: E402
from uavsearch.scenario import load_scenario  # noqa: E402
from uavsearch.env import PolicyPlanner, SearchEnv, checkpoint_fingerprint, parallel_env  # noqa: E402
from uavsearch.montecarlo import make_spec, run_sweep  # noqa: E402
from uavsearch.world import CONTROL_STEPS  # noqa: E402

SCENARIO = "3v2"
STEPS = 60
SEEDS = range(6)


def lookahead(obs, mask):
    """A hand-written centralised policy: each UAV to the legal neighbour where
    P(T_rc) x (1 - chi) is largest (the first on ties). UAVs often ask for one
    cell, so the env's UAV-order resolution decides who moves."""
    n = mask.size // 9
    score = obs[0] * (1.0 - obs[1])
    ny, nx = score.shape
    out = []
    for i in range(n):
        r, c = divmod(int(np.argmax(obs[3 + i])), nx)
        best, best_s = 8, -1.0
        for u in range(9):
            if mask[i * 9 + u]:
                dc, dr = CONTROL_STEPS[u]
                s = score[min(max(r + dr, 0), ny - 1), min(max(c + dc, 0), nx - 1)]
                if s > best_s:
                    best, best_s = u, s
        out.append(best)
    return np.array(out)


def east(obs, mask):
    """Every UAV asks for east, always: most requests are masked by the edge or the others, and resolved."""
    return np.zeros(mask.size // 9, dtype=np.int64)


def crowd(obs, mask):
    """Every UAV heads for the grid's centre and never stays: there, two UAVs
    ask for one free cell (once an episode on these seeds), and only the
    UAV-order resolution lets the first in."""
    n = mask.size // 9
    ny, nx = obs.shape[1:]
    out = []
    for i in range(n):
        r, c = divmod(int(np.argmax(obs[3 + i])), nx)
        dist = [(r + dr - ny // 2) ** 2 + (c + dc - nx // 2) ** 2 for dc, dr in CONTROL_STEPS[:8]]
        out.append(int(np.argmin(dist)))  # masked or not: the env resolves it
    return np.array(out)


def greedy_agent(entry, mask):
    """A hand-written per-agent policy: to the legal neighbour where P(T_rc) x (1 - chi) is largest."""
    obs = entry["observation"]
    score = obs[0] * (1.0 - obs[1])
    ny, nx = score.shape
    r, c = divmod(int(np.argmax(obs[3])), nx)
    vals = [score[min(max(r + dr, 0), ny - 1), min(max(c + dc, 0), nx - 1)] if mask[u] else -1.0
            for u, (dc, dr) in enumerate(CONTROL_STEPS)]
    return int(np.argmax(vals))


def env_run(policy, seed, scenario=SCENARIO):
    env = SearchEnv(scenario, steps=STEPS)
    obs, _ = env.reset(seed=seed)
    cells = [np.argmax(obs[3:].reshape(env.n_uavs, -1), axis=1)]
    done = False
    while not done:
        obs, _, terminated, truncated, _ = env.step(policy(obs, env.action_masks()))
        cells.append(np.argmax(obs[3:].reshape(env.n_uavs, -1), axis=1))
        done = terminated or truncated
    return env._core.found_step, np.array(cells)


@pytest.mark.parametrize("policy", [lookahead, east, crowd])
def test_a_policy_finds_the_same_in_the_env_and_as_a_planner(policy):
    found = []
    for seed in SEEDS:
        found_step, cells = env_run(policy, seed)
        r = run_mission(load_scenario(SCENARIO), planner=PolicyPlanner(policy), seed=seed, steps=STEPS)
        assert r.found_step == found_step, seed
        assert np.array_equal(r.trajectories[:len(cells)], cells), seed
        found += [f for f in found_step if f is not None]
    if policy is lookahead:
        assert found  # targets are found at some steps: the comparison has content


def test_the_montecarlo_api_scores_a_policy_planner_as_the_env(tmp_path, monkeypatch):
    (tmp_path / "lookahead_policy.py").write_text(textwrap.dedent("""
        from uavsearch.env import PolicyPlanner
        from test_policy_copy import lookahead

        def Lookahead():
            return PolicyPlanner(lookahead, name="lookahead")
    """))
    (tmp_path / "test_policy_copy.py").write_text(open(__file__).read())
    monkeypatch.chdir(tmp_path)
    monkeypatch.syspath_prepend(str(tmp_path))
    s = load_scenario(SCENARIO)
    specs = [make_spec(s, "lookahead_policy:Lookahead", seed, steps=STEPS) for seed in SEEDS]
    results = run_sweep(specs, tmp_path / "store", workers=1)
    for spec in specs:
        assert results[spec.key]["found_step"] == env_run(lookahead, spec.seed)[0], spec.seed


def test_agents_layout_runs_as_the_pettingzoo_env():
    for seed in SEEDS[:2]:
        env = parallel_env(SCENARIO, steps=STEPS)
        obs, _ = env.reset(seed=seed)
        while env.agents:
            obs, *_ = env.step({a: greedy_agent(obs[a], obs[a]["action_mask"]) for a in env.agents})
        r = run_mission(load_scenario(SCENARIO), planner=PolicyPlanner(greedy_agent, "agents"), seed=seed, steps=STEPS)
        assert r.found_step == env._core.found_step


def test_a_predict_policy_gets_masks_and_the_deterministic_flag():
    seen = []

    class Model:
        def predict(self, obs, state=None, episode_start=None, deterministic=False, action_masks=None):
            seen.append((obs.shape, action_masks.shape, deterministic))
            return lookahead(obs, action_masks), None

    s = load_scenario(SCENARIO)
    a = run_mission(s, planner=PolicyPlanner(Model(), name="model"), seed=1, steps=8)
    b = run_mission(s, planner=PolicyPlanner(lookahead), seed=1, steps=8)
    assert a.found_step == b.found_step and np.array_equal(a.trajectories, b.trajectories)
    n = s.n_uavs
    assert seen[0] == ((3 + n, *seen[0][0][1:]), (n * 9,), True)


def test_the_observation_is_the_envs():
    env = SearchEnv(SCENARIO)
    obs, _ = env.reset(seed=3)
    got = {}

    def spy(o, mask):
        got.setdefault("obs", o.copy())
        got.setdefault("mask", mask.copy())
        return np.full(mask.size // 9, 8)

    run_mission(load_scenario(SCENARIO), planner=PolicyPlanner(spy), seed=3, steps=1)
    assert np.array_equal(got["obs"], obs) and np.array_equal(got["mask"], env.action_masks())


@pytest.mark.parametrize("out, message", [
    (np.zeros(2, dtype=np.int64), "expected 3 integer control"),
    (np.zeros(3), "returned float64"),
    (np.array([0, 9, 0]), "control 9 for UAV 1 is out of range"),
])
def test_a_bad_action_is_one_line_naming_the_step(out, message):
    with pytest.raises(PlannerError, match=message) as e:
        run_mission(load_scenario(SCENARIO), planner=PolicyPlanner(lambda o, m: out, name="bad"), seed=0, steps=2)
    assert "step 0: policy bad" in str(e.value) and "\n" not in str(e.value)


def test_raise_refuses_a_masked_request_as_the_env_does():
    with pytest.raises(PlannerError, match="masked"):
        run_mission(load_scenario(SCENARIO), planner=PolicyPlanner(east, invalid_action="raise"), seed=0, steps=STEPS)


@pytest.mark.parametrize("kw, message", [
    ({"observation": "pixels"}, "observation = 'pixels'"),
    ({"window": 3}, "for observation=\"agents\" only"),
    ({"invalid_action": "skip"}, "invalid_action"),
    ({"deterministic": 1}, "deterministic"),
])
def test_bad_settings_are_refused(kw, message):
    with pytest.raises(PlannerError, match=message):
        PolicyPlanner(lookahead, **kw)
    with pytest.raises(PlannerError, match="neither callable"):
        PolicyPlanner(42)


def test_the_fingerprint_holds_the_settings_and_the_checkpoint(tmp_path):
    f = tmp_path / "model.zip"
    f.write_bytes(b"weights one")
    one = checkpoint_fingerprint(f)
    f.write_bytes(b"weights two")
    assert one != checkpoint_fingerprint(f) and one.startswith("sha256:")
    p, q = PolicyPlanner(lookahead, fingerprint=one), PolicyPlanner(lookahead, deterministic=False, fingerprint=one)
    assert one in p.fingerprint() and p.fingerprint() != q.fingerprint()
    assert PolicyPlanner(lookahead).name == "lookahead"


def test_with_comms_an_agents_policy_sees_the_maps_the_env_shows_own_or_shared():
    """With [comms], PolicyPlanner(maps=...) scores as parallel_env(maps=...) seed by seed, and own and shared
    maps lead the same policy to other missions (a policy that reads the maps)."""
    from uavsearch.scenario import Scenario

    s = load_scenario(SCENARIO).replace(comms={"range": 600.0, "p_loss": 0.3})
    assert isinstance(s, Scenario)
    trails = {}
    for maps in ("own", "shared"):
        for seed in SEEDS[:2]:
            env = parallel_env(s, steps=STEPS, maps=maps)
            obs, _ = env.reset(seed=seed)
            while env.agents:
                obs, *_ = env.step({a: greedy_agent(obs[a], obs[a]["action_mask"]) for a in env.agents})
            r = run_mission(s, planner=PolicyPlanner(greedy_agent, "agents", maps=maps), seed=seed, steps=STEPS)
            assert r.found_step == env._core.found_step, (maps, seed)
            trails[maps, seed] = r.trajectories
    assert any(not np.array_equal(trails["own", k], trails["shared", k]) for k in SEEDS[:2])
    with pytest.raises(PlannerError, match='maps = .mine.: must be "own"'):
        PolicyPlanner(greedy_agent, "agents", maps="mine")
    with pytest.raises(PlannerError, match='for observation="agents" only'):
        PolicyPlanner(greedy_agent, maps="shared")
    assert "maps=shared" in PolicyPlanner(greedy_agent, "agents", maps="shared").fingerprint()
    assert "maps" not in PolicyPlanner(greedy_agent, "agents").fingerprint()
