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
    # Each UAV's own window, while it flies (UAVs that differ: `uavs` tables).
    halves = [scenario.uav_gamma_d(i) // 2 for i in range(scenario.n_uavs)]
    h = max(halves)
    seen = np.zeros((ny + 2 * h, nx + 2 * h), dtype=bool)
    out = np.zeros(len(trajectories))
    for k in range(1, len(trajectories)):
        for i, cell in enumerate(np.asarray(trajectories[k])):
            if not scenario.uav_flies(i, k - 1):
                continue
            r, c = divmod(int(cell), nx)
            e = halves[i]
            seen[r + h - e:r + h + e + 1, c + h - e:c + h + e + 1] = True
        out[k] = seen[h:h + ny, h:h + nx].mean()
    return out


def plan_situation(spec, s) -> dict[str, Any]:
    """A planning problem drawn from a mission (RunSpec.situation): the driver's
    mission to step k, then one planning step of spec.method from that state."""
    from .. import _core
    from ..world import World

    sit = spec.situation
    k = int(sit["step"])
    m = _core.Mission(spec.scenario_json, str(sit.get("driver", "csmtpe")), spec.seed, None, False)
    while m.steps_run < k and m.step():
        pass
    searching = list(m.searching)
    r = m.result()
    # The driver's mission so far, in the fields every stored result has; then the planning problem's.
    out: dict[str, Any] = {"found_per_step": [int(v) for v in r["found_per_step"]], "found_step": r["found_step"],
                           "false_locks": int(r["false_locks"]), "steps_run": int(r["steps_run"]),
                           "planning_ms": [round(float(v), 4) for v in r["planning_ms"]],
                           "evaluations": [int(v) for v in r["evaluations"]], "n_searching": len(searching)}
    if m.steps_run < k or not searching:
        out["skipped"] = "the mission ended before the step" if m.steps_run < k else "no UAV searches"
        return out
    world = World._wrap(m.world(), s, spec.seed)
    p = world.plan_once(spec.method, seed=spec.seed, step=k, searching=searching, options=sit.get("plan_options"))
    out.update(best=float(p["best"]), j_stay=float(p["j_stay"]), plan_evaluations=int(p["evaluations"]),
               convergence=[float(v) for v in p["convergence"]],
               convergence_evaluations=[int(v) for v in p["convergence_evaluations"]])
    return out


def execute(spec_dict: dict[str, Any]) -> dict[str, Any]:
    """Run one mission (or one planning problem drawn from a mission) and return its compact, JSON-ready result."""
    from ..mission import run_mission
    from ..provenance import run_version
    from ..scenario import Scenario
    from .spec import RunSpec

    spec = RunSpec.from_dict(spec_dict)
    s = Scenario.model_validate_json(spec.scenario_json)
    t0 = time.perf_counter()
    if spec.situation is not None:
        out = plan_situation(spec, s)
        out.update(wall_s=time.perf_counter() - t0, code_version=run_version(spec.method))
        return out
    r = run_mission(s, spec.method, spec.seed, steps=spec.steps, planner_args=spec.planner_args or None)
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
        # The version of the code that computed this run (a cluster's node may have another installed;
        # a planner's fingerprint may differ in a worker): the sweep refuses a result of another version.
        "code_version": r.code_version,
    }
    if spec.keep_convergence and r.convergence:
        out["convergence"] = [float(v) for v in r.convergence[0]]
        out["convergence_evaluations"] = [int(v) for v in r.convergence_evaluations[0]]
    return out
