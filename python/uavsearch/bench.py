"""Benchmarks: the Rust core against the numpy transcription, measured in the
same run. Report medians and ratios; the machine is shared and noisy."""

from __future__ import annotations

import time
from statistics import median

import numpy as np

from . import _core
from .reference import predict_numpy
from .scenario import Scenario
from .world import CONTROL_STEPS, World

#: The cut-off of the fast physics rows of the envs (maps.force_cutoff; docs/assumptions.md, "Fast physics").
FAST_CUTOFF = 1e-3
#: The cut-offs of Eq 10's fast physics rows: the envs' and the largest validation accepts.
FAST_CUTOFFS = (FAST_CUTOFF, 0.1)

#: Last controls of the three paper UAVs in the predict benchmark: NE, SE, E.
PREDICT_CONTROLS = (1, 7, 0)


def _headings(controls) -> np.ndarray:
    h = np.array([CONTROL_STEPS[u] for u in controls], dtype=float)
    n = np.linalg.norm(h, axis=1, keepdims=True)
    return np.divide(h, n, out=np.zeros_like(h), where=n > 0)


def bench_predict(repeats: int = 200, numpy_repeats: int = 30, scenario: Scenario | None = None) -> dict:
    """One Eq 10 step on the 80 x 80 paper map with three UAVs."""
    s = scenario or Scenario.paper()
    controls = list(PREDICT_CONTROLS[: len(s.uavs)])
    fast_s = [s.replace(**{"maps.force_cutoff": c}).to_json() for c in FAST_CUTOFFS]
    field: list[float] = []
    fasts: list[list[float]] = [[] for _ in FAST_CUTOFFS]
    for _ in range(5):  # the exact and the fast paths alternately, so that the load falls on all alike
        field += _core.bench_predict(s.to_json(), controls, max(repeats // 5, 1), "field")
        for f, js in zip(fasts, fast_s):
            f += _core.bench_predict(js, controls, max(repeats // 5, 1), "field")
    generic = _core.bench_predict(s.to_json(), controls, repeats, "generic")
    w = World(s, seed=0)
    p, uavs, headings = w.probability, w.uav_positions, _headings(controls)
    m = s.motion
    kw = dict(cell=s.area.l_t, l_tmax=m.l_tmax, a_a=m.a_a, delta_a=m.delta_a, a_b=m.a_b, delta_b1=m.delta_b1, delta_b2=m.delta_b2)
    predict_numpy(p, uavs, headings, **kw)  # warm-up, not timed
    ref = []
    for _ in range(numpy_repeats):
        t = time.perf_counter()
        predict_numpy(p, uavs, headings, **kw)
        ref.append(time.perf_counter() - t)
    f_med, g_med, n_med = median(field), median(generic), median(ref)
    x_meds = [median(f) for f in fasts]
    x_med = x_meds[0]
    return {
        "case": f"predict {w.probability.shape[0]}x{w.probability.shape[1]}, {len(uavs)} UAVs",
        "rust_field_us": f_med * 1e6,
        "rust_generic_us": g_med * 1e6,
        "numpy_us": n_med * 1e6,
        "ratio_field": n_med / f_med,
        "ratio_generic": n_med / g_med,
        "rust_fast_us": x_med * 1e6,
        "fast_cutoff": FAST_CUTOFF,
        "ratio_fast": n_med / x_med,
        "ratio_fast_to_field": f_med / x_med,
        # Each cut-off of FAST_CUTOFFS (the first is the one above).
        "fast": [{"cutoff": c, "us": x * 1e6, "ratio_to_field": f_med / x} for c, x in zip(FAST_CUTOFFS, x_meds)],
        "repeats": repeats,
        "numpy_repeats": numpy_repeats,
    }


#: Table 5's grid: (scenario preset, N_U) x N_K.
PLAN_GRID = (("3v2", 3), ("6v2", 6))
HORIZONS = (10, 20)


def bench_plan(modes=("shared", "rollout"), repeats: int = 3, rollout_repeats: int = 1, numpy_repeats: int = 3,
               progress=None) -> list[dict]:
    """The planning step of CSMTPE over Table 5's grid, and the objective alone
    against its numpy transcription (rollout mode, the same candidate)."""
    from .reference import objective_numpy
    from .scenario import load_scenario

    rows = []
    for preset, n_u in PLAN_GRID:
        for n_k in HORIZONS:
            base = load_scenario(preset).replace(**{"planner.horizon": n_k})
            w = World(base, seed=0)
            plan = w.decode_priority(np.arange(0, 1600, 97)[: base.igafa.n_l])
            ref = []
            for _ in range(numpy_repeats):
                t = time.perf_counter()
                objective_numpy(base, w.probability, w.certainty, w.response, w.uav_cells, w.last_controls, plan)
                ref.append(time.perf_counter() - t)
            for mode in modes:
                s = base.replace(**{"planner.mode": mode})
                r = _core.bench_plan(s.to_json(), "csmtpe", rollout_repeats if mode == "rollout" else repeats)
                per_obj = r["seconds_per_objective"]
                rows.append({
                    "n_u": n_u, "n_k": n_k, "mode": mode,
                    "plan_ms": median(r["seconds"]) * 1e3,
                    "evaluations": r["evaluations"],
                    "objective_calls": r["objective_calls"],
                    "steps_shared": r["steps_shared"],
                    "objective_us": per_obj * 1e6,
                    "objectives_per_s": 1.0 / per_obj,
                    "numpy_objective_us": median(ref) * 1e6,
                    "ratio_objective": median(ref) / per_obj,
                })
                if progress:
                    progress()
    return rows
