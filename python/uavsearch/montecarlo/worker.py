"""Executing one run: the function every backend calls (it must stay importable
at module level, so that process pools and Ray can ship it)."""

from __future__ import annotations

import time
from typing import Any

import numpy as np


def window_coverage(trajectories: np.ndarray, scenario) -> np.ndarray:
    """The share of mission cells that some UAV's detection window has covered
    by each step (index 0, the start: none; there is no sensing at k = 0)."""
    a = scenario.area
    nx, ny = int(round(a.width / a.l_u)), int(round(a.height / a.l_u))
    h = scenario.sensing.gamma_d // 2
    seen = np.zeros((ny + 2 * h, nx + 2 * h), dtype=bool)
    out = np.zeros(len(trajectories))
    for k in range(1, len(trajectories)):
        for cell in np.asarray(trajectories[k]):
            r, c = divmod(int(cell), nx)
            seen[r:r + 2 * h + 1, c:c + 2 * h + 1] = True
        out[k] = seen[h:h + ny, h:h + nx].mean()
    return out


def execute(spec_dict: dict[str, Any]) -> dict[str, Any]:
    """Run one mission and return its compact, JSON-ready result."""
    from ..mission import run_mission
    from ..provenance import run_version
    from ..scenario import Scenario
    from .spec import RunSpec

    spec = RunSpec.from_dict(spec_dict)
    s = Scenario.model_validate_json(spec.scenario_json)
    t0 = time.perf_counter()
    r = run_mission(s, spec.method, spec.seed, steps=spec.steps)
    out = {
        "found_per_step": r.found_per_step.tolist(),
        "found_step": r.found_step,
        "false_locks": r.false_locks,
        "steps_run": r.steps_run,
        "planning_ms": [round(float(v), 4) for v in r.planning_ms],
        "evaluations": [int(v) for v in r.evaluations],
        "final_uav_cells": r.trajectories[-1].tolist(),
        "covered_per_step": [round(float(v), 6) for v in window_coverage(r.trajectories, s)],
        "final_targets": np.round(r.target_trajectories[-1], 3).tolist(),
        "wall_s": time.perf_counter() - t0,
        # The version of the code that computed this run (a cluster's node may have another installed).
        "code_version": run_version(spec.method),
    }
    if spec.keep_convergence and r.convergence:
        out["convergence"] = [float(v) for v in r.convergence[0]]
        out["convergence_evaluations"] = [int(v) for v in r.convergence_evaluations[0]]
    return out
