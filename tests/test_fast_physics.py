"""The opt-in fast physics of Eq 10 (``maps.force_cutoff``, docs/assumptions.md
"Fast physics"): off by default, and its error against the exact prediction
bounded: the largest map difference over 100 steps, and the targets found per
step over 40 paired seeds not distinguishable from the exact path's."""

from __future__ import annotations

import numpy as np
import pytest

import uavsearch as us
from uavsearch.stats import paired_difference

CUTOFF = 1e-3


def test_it_is_off_by_default_and_checked():
    assert us.Scenario.paper().maps.force_cutoff == 0.0
    with pytest.raises(Exception, match="maps.force_cutoff"):
        us.World(us.Scenario.paper().replace(**{"maps.force_cutoff": -1.0}), seed=0)
    with pytest.raises(Exception, match="maps.force_cutoff"):
        us.World(us.Scenario.paper().replace(**{"maps.force_cutoff": 0.5}), seed=0)


def _moves(w: us.World, k: int) -> list[int]:
    """A legal move per UAV, the same rule for both worlds (a sweep of headings)."""
    out = []
    for i in range(len(w.uav_cells)):
        legal = w.legal_controls(i)
        out.append(next(u for u in ((k // 6 + 2 * i) % 8, 8) if u in legal))
    return out


def largest_map_difference(cutoff: float, steps: int = 100, seed: int = 0) -> tuple[float, float]:
    """The largest |p_fast - p_exact| over `steps` steps of the same moves, and the largest p."""
    s = us.Scenario.paper()
    exact, fast = us.World(s, seed=seed), us.World(s.replace(**{"maps.force_cutoff": cutoff}), seed=seed)
    worst, top = 0.0, 0.0
    for k in range(steps):
        m = _moves(exact, k)
        exact.step(m)
        fast.step(m)
        worst = max(worst, float(np.abs(exact.probability - fast.probability).max()))
        top = max(top, float(exact.probability.max()))
    return worst, top


def test_the_largest_map_difference_over_100_steps_is_small():
    worst, top = largest_map_difference(CUTOFF)
    # Measured at 1e-3: 7.4e-6 against a largest p of 4.2e-3 (1.8e-3 of it).
    assert 0.0 < worst < 5e-3 * top, (worst, top)
    # The error grows with the cut-off (a cut-off no force reaches changes nothing).
    assert largest_map_difference(1e-2, steps=30)[0] > largest_map_difference(1e-4, steps=30)[0]
    assert largest_map_difference(1e-300, steps=30)[0] == 0.0


@pytest.mark.slow
def test_targets_found_per_step_over_40_paired_seeds_are_not_distinguishable():
    # CSMTPE with a small budget (the planner reads the predicted maps, so the
    # cut-off can change its plans), 30 steps, seeds 0..39 paired.
    s = us.Scenario.paper().replace(**{"igafa.n_p": 8, "igafa.n_it": 4, "steps": 30})
    fast_s = s.replace(**{"maps.force_cutoff": CUTOFF})
    exact, fast, differ = [], [], 0
    for seed in range(40):
        a, b = us.run_mission(s, "csmtpe", seed), us.run_mission(fast_s, "csmtpe", seed)
        exact.append(np.asarray(a.found_per_step, dtype=float))
        fast.append(np.asarray(b.found_per_step, dtype=float))
        differ += not np.array_equal(a.trajectories, b.trajectories)
    # At the cut-off of 1e-3, all 40 paired missions were identical when this was written (differ == 0).
    exact, fast = np.array(exact), np.array(fast)
    # Per seed, the mean of found per step over the mission (the area under Fig 12's curve / steps).
    d = paired_difference(fast.mean(axis=1), exact.mean(axis=1), lo=0.0, hi=float(s.n_targets))
    assert d.low <= 0.0 <= d.high, d
    assert d.half_width < 0.25, d
    # And step by step: no step's paired interval excludes 0.
    for k in range(0, exact.shape[1], 5):
        dk = paired_difference(fast[:, k], exact[:, k], lo=0.0, hi=float(s.n_targets), warn=False)
        assert dk.low <= 0.0 <= dk.high or dk.width == 0.0, (k, dk)


def test_the_user_guide_turns_it_on_as_written():
    """The user guide's snippet (Throughput) makes an env on the fast physics at 0.1."""
    import re
    from pathlib import Path

    guide = (Path(__file__).resolve().parents[1] / "docs" / "user-guide.md").read_text()
    section = guide[guide.index("### Throughput"):]
    (code,) = re.findall(r"```python\n(.*?)```", section, flags=re.S)[:1]
    scope: dict = {}
    exec(compile(code, "user-guide.md", "exec"), scope)
    env = scope["env"]
    assert env.scenario.maps.force_cutoff == 0.1
    obs, _ = env.reset(seed=0)
    assert set(obs) == set(env.possible_agents)
