"""Bitwise identity of the paper's missions across code versions.

1. **The old defaults** (before issue 17: the consistent likelihood, p^F =
   0.01, a false lock resumes the search, and the no-prior presets' targets
   placed uniformly): every method on two paper presets, with those settings
   given as options, gives the very missions main gave at 2405380
   (tests/data/golden_main.json): the same targets found per step, UAV cells
   and target positions. So the old model is still there, exactly.
2. **The current defaults** (the paper's Eq 11-12, p^F = 0.15, detach,
   tests/data/golden_v2.json, computed at the commit that made them the
   defaults): a change that moves any paper result breaks this test.

To compute the second file again (only when a result is meant to change):

    python tests/test_golden.py tests/data/golden_v2.json
"""

from __future__ import annotations

import hashlib
import json
import sys
from pathlib import Path

import numpy as np
import pytest

import uavsearch as us
from uavsearch.legacy import old_defaults

DATA = Path(__file__).parent / "data"
PRESETS = ("paper", "6v3-noprior")
STEPS = 12


def digest(preset: str, method: str, seed: int, options: dict | None = None) -> str:
    s = us.load_scenario(preset)
    r = us.run_mission(s.replace(**options) if options else s, method, seed, steps=STEPS)
    payload = {"found": np.asarray(r.found_per_step).tolist(), "traj": np.asarray(r.trajectories).tolist(),
               "tt": np.asarray(r.target_trajectories).tolist()}
    return hashlib.sha256(json.dumps(payload).encode()).hexdigest()


def cases():
    return [(p, m, 0) for p in PRESETS for m in us.methods()]


@pytest.mark.parametrize("preset,method,seed", cases())
def test_the_old_defaults_give_mains_missions(preset, method, seed):
    want = json.loads((DATA / "golden_main.json").read_text())
    assert digest(preset, method, seed, old_defaults(preset)) == want[f"{preset}/{method}/{seed}"]


@pytest.mark.parametrize("preset,method,seed", cases())
def test_paper_missions_are_bitwise_the_same(preset, method, seed):
    want = json.loads((DATA / "golden_v2.json").read_text())
    assert digest(preset, method, seed) == want[f"{preset}/{method}/{seed}"]


if __name__ == "__main__":
    out = {f"{p}/{m}/{s}": digest(p, m, s) for p, m, s in cases()}
    Path(sys.argv[1]).write_text(json.dumps(out, indent=1, sort_keys=True) + "\n")
