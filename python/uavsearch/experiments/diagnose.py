"""Where and why CSMTPE loses to greedy (issue 20): measurements on planning
problems drawn from missions of the benchmark suite.

A situation is the state of a driver's mission (greedy by default) on a suite
scenario, seed and step k. From it, with every plan scored from that same state:

- CSMTPE plans ``repeats`` times (a fresh planner each time, seeds 0, 1, ...;
  in shared mode the prediction holds the UAVs in place, as at a mission's
  first step), at the scenario's budget and at larger ones;
- the greedy method's plan over the horizon: greedy flown N_K steps in a copy
  of the world (its moves react to what the copy senses);
- the plan that stays put.

Each plan gets J in the shared mode (what CSMTPE optimises) and in the rollout
mode (Eq 10 driven by the plan itself, the faithful J). Reported per scenario:
how often greedy's plan beats CSMTPE's best under each J (under the shared J:
the optimizer missed a better plan; under the rollout J only: the shared
approximation misranks them), the gains over staying, and the Spearman
correlation of the two J over the plans.

    python -m uavsearch.experiments.diagnose --suite-names s02-square-noprior,s03-rect-priors --seeds 0:4 --steps 0,20
"""

from __future__ import annotations

import argparse
import json
import time
from collections.abc import Sequence
from typing import Any

import numpy as np

from .. import _core
from ..stats import mean_interval, paired_difference
from ..world import World
from .benchmark import load_suite


def situation(scenario, seed: int, step: int, driver: str = "greedy"):
    """The world and searching UAVs after ``step`` steps of ``driver``'s mission (None if it ended before)."""
    m = _core.Mission(scenario.to_json(), driver, int(seed), None, False)
    while m.steps_run < step and m.step():
        pass
    searching = list(m.searching)
    if m.steps_run < step or not searching:
        return None
    return World._wrap(m.world(), scenario, int(seed)), searching


def greedy_horizon_plan(world: World, searching: Sequence[int], seed: int, step: int) -> np.ndarray:
    """Greedy's moves over the horizon, flown in a copy of the world: shape (N_S, N_K)."""
    nk = world.scenario.horizon
    w = world.clone()
    plan = np.full((len(searching), nk), 8, dtype=np.int64)
    n = len(world.scenario.uavs)
    for q in range(nk):
        p = w.plan_once("greedy", seed=seed, step=step + q, searching=list(searching))
        controls = [8] * n
        for i, u in enumerate(searching):
            controls[u] = int(p["plan"][i, 0])
        plan[:, q] = [controls[u] for u in searching]
        w.step(controls)
    return plan


def measure(world: World, searching: Sequence[int], seed: int, step: int, repeats: int = 3,
            budgets: Sequence[dict[str, Any]] = ()) -> dict[str, Any]:
    """J (shared and rollout) of CSMTPE's plans, greedy's horizon plan and staying, from one state."""
    def both(plan) -> tuple[float, float]:
        return (float(world.objective(plan, searching=searching, mode="shared")),
                float(world.objective(plan, searching=searching, mode="rollout")))

    nk = world.scenario.horizon
    out: dict[str, Any] = {"stay": both(np.full((len(searching), nk), 8))}
    t = time.perf_counter()
    plans = [world.plan_once("csmtpe", seed=r, step=step, searching=list(searching))["plan"] for r in range(repeats)]
    out["csmtpe_s"] = (time.perf_counter() - t) / max(repeats, 1)
    out["csmtpe"] = [both(p) for p in plans]
    t = time.perf_counter()
    out["greedy"] = both(greedy_horizon_plan(world, searching, seed, step))
    out["greedy_s"] = time.perf_counter() - t
    for i, opts in enumerate(budgets):
        p = world.plan_once("csmtpe", seed=0, step=step, searching=list(searching), options=opts)["plan"]
        out[f"budget{i}"] = both(p)
    return out


def summarise(name: str, rows: list[dict[str, Any]], budgets: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """Per scenario: the gains over staying (J_stay - J, larger is better) in each mode, paired over situations."""
    from scipy.stats import spearmanr

    def gain(r, plan, mode):
        return r["stay"][mode] - plan[mode]

    res: dict[str, Any] = {"scenario": name, "situations": len(rows)}
    for mode, label in ((0, "shared"), (1, "rollout")):
        # CSMTPE's pick: of its repeats, the plan with the best shared J (what more restarts would choose).
        cs = [gain(r, min(r["csmtpe"], key=lambda p: p[0]), mode) for r in rows]
        first = [gain(r, r["csmtpe"][0], mode) for r in rows]  # one plan, seed 0: the budgets' pair
        gr = [gain(r, r["greedy"], mode) for r in rows]
        res[f"{label}: csmtpe gain"] = mean_interval(cs, warn=False).fmt(3)
        res[f"{label}: greedy gain"] = mean_interval(gr, warn=False).fmt(3)
        res[f"{label}: greedy - csmtpe"] = paired_difference(gr, cs, warn=False).fmt(3)
        res[f"{label}: greedy better (share)"] = float(np.mean([g > c for g, c in zip(gr, cs)]))
        for i, opts in enumerate(budgets):
            b = [gain(r, r[f"budget{i}"], mode) for r in rows]
            res[f"{label}: {json.dumps(opts)} - csmtpe (seed 0)"] = paired_difference(b, first, warn=False).fmt(3)
        res[f"{label}: best of repeats - seed 0"] = paired_difference(cs, first, warn=False).fmt(3)
    pairs = [p for r in rows for p in (*r["csmtpe"], r["greedy"])]
    rho = [spearmanr([p[0] for p in (*r["csmtpe"], r["greedy"], r["stay"])],
                     [p[1] for p in (*r["csmtpe"], r["greedy"], r["stay"])]).statistic for r in rows]
    res["spearman(shared, rollout) within a situation"] = mean_interval([x for x in rho if np.isfinite(x)],
                                                                        warn=False).fmt(2)
    res["plans"] = len(pairs)
    res["csmtpe plan s"] = float(np.mean([r["csmtpe_s"] for r in rows]))
    res["greedy horizon plan s"] = float(np.mean([r["greedy_s"] for r in rows]))
    return res


def ablation(sweeps: Sequence[str], benchmark: str | None = None, baseline: str | None = None,
             others: Sequence[str] = ("greedy",), at: Sequence[int] = (25, 50, 100)):
    """The leaderboard of a sweep's settings as methods: each row of each sweep
    folder (``uavsearch sweep ... --grid K=V1,V2``) becomes the method
    ``METHOD[K=V]``; the rows of ``others`` (greedy by default) on the same
    scenarios and seeds come from a benchmark folder. Paired by seed, as the
    benchmark pairs them. Returns the Leaderboard (``benchmark.markdown`` shows it)."""
    from ..montecarlo.sweep import load_results
    from .benchmark import leaderboard

    rows, names = [], set()
    for d in sweeps:
        df = load_results(d)
        keys = [k for k in (df.attrs.get("sweep", {}) or {}).get("grid", {}) if k in df.columns]
        for r in df.to_dict("records"):
            label = ",".join(f"{k.split('.')[-1]}={r[k]}" for k in keys)
            r["method"] = f"{r['method']}[{label}]" if label else r["method"]
            r["planning_ms_mean"] = r["planning_ms_total"] / max(int(r["steps_run"]), 1)
            rows.append(r)
            names.add(r["scenario"])
    if benchmark is not None:
        df = load_results(benchmark)
        for r in df[df["method"].isin(list(others)) & df["scenario"].isin(sorted(names))].to_dict("records"):
            rows.append(r)
    seeds = {}
    for r in rows:
        seeds.setdefault((r["scenario"], r["method"]), set()).add(int(r["seed"]))
    common = {scn: set.intersection(*(v for (sc, _), v in seeds.items() if sc == scn)) for scn in names}
    rows = [r for r in rows if int(r["seed"]) in common[r["scenario"]]]
    methods = list(dict.fromkeys(r["method"] for r in rows))
    return leaderboard(rows, baseline or methods[0], at)


def planning_times(scenario, variants: dict[str, dict[str, Any]], seeds: Sequence[int], steps: int = 100):
    """Median planning time of a step of CSMTPE missions under each variant's
    options, side by side in this one process (the variants alternate on each
    seed); per variant, the ratio to the first variant: the geometric mean
    over seeds of the ratio of the per-mission medians, with the 95% t interval
    of the mean log ratio."""
    from ..mission import run_mission

    med: dict[str, list[float]] = {k: [] for k in variants}
    for seed in seeds:
        for name, opts in variants.items():
            r = run_mission(scenario.replace(**opts) if opts else scenario, "csmtpe", seed, steps=steps)
            med[name].append(float(np.median(r.planning_ms)))
    first = next(iter(variants))
    out = {}
    for name, v in med.items():
        logs = np.log(np.asarray(v) / np.asarray(med[first]))
        iv = mean_interval(logs, warn=False)
        out[name] = {"median_ms": float(np.median(v)), "ratio": float(np.exp(iv.estimate)),
                     "ratio_low": float(np.exp(iv.low)) if np.isfinite(iv.low) else float("nan"),
                     "ratio_high": float(np.exp(iv.high)) if np.isfinite(iv.high) else float("nan")}
    return out


def main(argv: Sequence[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--suite-names", required=True, help="suite scenarios, separated by commas")
    ap.add_argument("--seeds", default="0:4")
    ap.add_argument("--steps", default="0,20", help="steps of the driver's mission at which situations are taken")
    ap.add_argument("--driver", default="greedy")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--budgets", default='[{"igafa.n_it": 90}, {"igafa.n_l": 48}]',
                    help="JSON list of plan options, each a larger budget to compare")
    ap.add_argument("--out", default=None, help="a JSON file for the raw figures")
    a = ap.parse_args(argv)
    lo, hi = (int(v) for v in a.seeds.split(":"))
    steps = [int(v) for v in a.steps.split(",")]
    budgets = json.loads(a.budgets)
    wanted = a.suite_names.split(",")
    entries = {e.scenario.name: e for e in load_suite()}
    raw, summary = {}, []
    for name in wanted:
        s = entries[name].scenario
        rows = []
        for seed in range(lo, hi):
            for k in steps:
                got = situation(s, seed, k, a.driver)
                if got is None:
                    continue
                r = measure(*got, seed=seed, step=k, repeats=a.repeats, budgets=budgets)
                r.update(seed=seed, step=k)
                rows.append(r)
                print(f"{name} seed {seed} step {k}: stay {r['stay']}, greedy {r['greedy']}, "
                      f"csmtpe best-shared {min(r['csmtpe'])}", flush=True)
        raw[name] = rows
        if rows:
            summary.append(summarise(name, rows, budgets))
            print(json.dumps(summary[-1], indent=1), flush=True)
    if a.out:
        from ..files import write_text

        write_text(a.out, json.dumps({"summary": summary, "raw": raw}, indent=1))


if __name__ == "__main__":
    main()
