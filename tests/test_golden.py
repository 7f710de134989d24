"""Bitwise identity with the paper's method as it was before areas of any shape
and the guidance term (issue 13): every method, on two paper presets (which set
planner.lambda_g = 0), gives the very missions main gave (digests computed on main at 2405380) —
the same targets found per step, UAV cells and target positions. The digests
in tests/data/golden_main.json were computed on main with

    python tests/test_golden.py tests/data/golden_main.json

(run with main's build); a change that moves any paper result breaks this test."""

from __future__ import annotations

import hashlib
import json
import sys
from pathlib import Path

import numpy as np
import pytest

import uavsearch as us

DATA = Path(__file__).parent / "data" / "golden_main.json"
PRESETS = ("paper", "6v3-noprior")
STEPS = 12


def digest(preset: str, method: str, seed: int) -> str:
    r = us.run_mission(us.load_scenario(preset), method, seed, steps=STEPS)
    payload = {"found": np.asarray(r.found_per_step).tolist(), "traj": np.asarray(r.trajectories).tolist(),
               "tt": np.asarray(r.target_trajectories).tolist()}
    return hashlib.sha256(json.dumps(payload).encode()).hexdigest()


def cases():
    return [(p, m, 0) for p in PRESETS for m in us.methods()]


@pytest.mark.parametrize("preset,method,seed", cases())
def test_paper_missions_are_bitwise_mains(preset, method, seed):
    want = json.loads(DATA.read_text())
    assert digest(preset, method, seed) == want[f"{preset}/{method}/{seed}"]


if __name__ == "__main__":
    out = {f"{p}/{m}/{s}": digest(p, m, s) for p, m, s in cases()}
    Path(sys.argv[1]).write_text(json.dumps(out, indent=1, sort_keys=True) + "\n")
