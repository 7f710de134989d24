"""The guidance term beyond the horizon (planner.lambda_g, docs/areas.md):
missions with lambda_g at a value against lambda_g = 0 on the same seeds,
and every method on a preset.

    python -m uavsearch.experiments.guidance pair far-prior --runs 40 --out out/guidance
    python -m uavsearch.experiments.guidance methods coast --runs 10 --out out/guidance
    python -m uavsearch.experiments.guidance coverage coast --out out/guidance
    python -m uavsearch.experiments.guidance speed 3v2 --out out/guidance

Each mission is one line of ``<out>/<case>.jsonl`` (appended as it ends, so
an interrupted run resumes); the summary, with paired differences and their
intervals from :mod:`uavsearch.stats`, is printed and written as markdown.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from ..mission import methods as all_methods
from ..mission import run_mission
from ..scenario import Scenario, load_scenario
from ..stats import mean_interval, paired_difference, restricted_mean_time

#: Mixed near and far priors: 3 UAVs at the middle of the west edge of a 6 km
#: square (as in the far-prior preset), two priors within a horizon's reach
#: and one 4.9 km away.
MIXED = {
    "name": "mixed-near-far",
    "uavs": [[550.0, 2650.0], [550.0, 3050.0], [550.0, 3450.0]],
    "steps": 120,
    "area": {"width": 6000.0, "height": 6000.0},
    "targets": [
        {"kind": "normal", "mean": [1500.0, 2300.0], "cov": [[90000.0, 0.0], [0.0, 90000.0]]},
        {"kind": "normal", "mean": [1400.0, 3800.0], "cov": [[90000.0, 0.0], [0.0, 90000.0]]},
        {"kind": "normal", "mean": [5450.0, 3050.0], "cov": [[90000.0, 0.0], [0.0, 90000.0]]},
    ],
}


def scenario_of(name: str) -> Scenario:
    return Scenario.from_dict(MIXED) if name == MIXED["name"] else load_scenario(name)


def _done(path: Path) -> dict[tuple, dict]:
    out = {}
    if path.exists():
        for line in path.read_text().splitlines():
            if line.strip():
                r = json.loads(line)
                out[(r["method"], r["lambda_g"], r["seed"])] = r
    return out


def _run(path: Path, s: Scenario, method: str, lambda_g: float, seed: int, steps: int | None, done: dict) -> dict:
    key = (method, lambda_g, seed)
    if key in done:
        return done[key]
    r = run_mission(s.replace(**{"planner.lambda_g": lambda_g}), method, seed, steps=steps)
    limit = steps if steps is not None else s.steps
    row = {"method": method, "lambda_g": lambda_g, "seed": seed, "limit": limit,
           "found": int(r.found_per_step[-1]), "found_step": r.found_step,
           "time": restricted_mean_time(r.found_step, limit)}
    with path.open("a") as f:
        f.write(json.dumps(row) + "\n")
    done[key] = row
    return row


def pair(case: str, runs: int, out: Path, method: str = "csmtpe", lambda_g: float | None = None,
         steps: int | None = None) -> dict[str, Any]:
    """lambda_g (default: the scenario default's) against 0 on seeds 0..runs-1."""
    s = scenario_of(case)
    on = float(lambda_g if lambda_g is not None else Scenario().planner.lambda_g)
    out.mkdir(parents=True, exist_ok=True)
    path = out / f"{case}-{method}.jsonl"
    done = _done(path)
    a, b = [], []
    for seed in range(runs):
        a.append(_run(path, s, method, on, seed, steps, done))
        b.append(_run(path, s, method, 0.0, seed, steps, done))
    n_t = s.n_targets
    fa, fb = [r["found"] for r in a], [r["found"] for r in b]
    ta, tb = [r["time"] for r in a], [r["time"] for r in b]
    limit = a[0]["limit"]
    return {
        "case": case, "method": method, "runs": runs, "lambda_g": on, "steps": limit, "targets": n_t,
        "found_on": mean_interval(fa, 0, n_t), "found_off": mean_interval(fb, 0, n_t),
        "found_diff": paired_difference(fa, fb, 0, n_t),
        "time_on": mean_interval(ta, 0, limit), "time_off": mean_interval(tb, 0, limit),
        "time_diff": paired_difference(ta, tb, 0, limit),
    }


def pair_markdown(r: dict[str, Any]) -> str:
    return (f"| {r['case']} | {r['method']} | {r['runs']} | {r['found_on'].fmt()} | {r['found_off'].fmt()} | "
            f"{r['found_diff'].fmt()} | {r['time_on'].fmt(1)} | {r['time_off'].fmt(1)} | {r['time_diff'].fmt(1)} |")


PAIR_HEADER = ("| case | method | seeds | found, lambda_g on | found, 0 | paired diff | time on | time 0 | paired diff |\n"
               "|---|---|---|---|---|---|---|---|---|")


def every_method(case: str, runs: int, out: Path, steps: int | None = None) -> list[dict[str, Any]]:
    """Every method on the preset as it is (its own lambda_g), seeds 0..runs-1."""
    s = scenario_of(case)
    out.mkdir(parents=True, exist_ok=True)
    lg = float(s.planner.lambda_g)
    rows = []
    for m in all_methods():
        path = out / f"{case}-methods.jsonl"
        done = _done(path)
        rs = [_run(path, s, m, lg, seed, steps, done) for seed in range(runs)]
        limit = rs[0]["limit"]
        rows.append({"method": m, "runs": runs, "found": mean_interval([r["found"] for r in rs], 0, s.n_targets, warn=False),
                     "time": mean_interval([r["time"] for r in rs], 0, limit, warn=False), "targets": s.n_targets,
                     "steps": limit})
    return rows


def methods_markdown(case: str, rows: list[dict[str, Any]]) -> str:
    lines = [f"| method ({case}, {rows[0]['runs']} seeds, {rows[0]['steps']} steps) | targets found (of {rows[0]['targets']}) "
             f"| mean time to find (censored at the limit) |", "|---|---|---|"]
    lines += [f"| {r['method']} | {r['found'].fmt()} | {r['time'].fmt(1)} |" for r in rows]
    return "\n".join(lines)


def sweep_coverage(case: str, n_uavs: int | None = None, steps: int = 600) -> dict[str, Any]:
    """The parallel sweep alone (detection switched nearly off so that no target
    ends the mission): the share of free mission cells its windows have
    covered by each step."""
    import numpy as np

    from .. import _core

    s = scenario_of(case)
    if n_uavs is not None:
        s = s.replace(uavs=list(s.uavs)[:n_uavs])
    s = s.replace(**{"sensing.p_max": 0.02, "sensing.p_min": 0.01, "steps": steps})
    r = run_mission(s, "parallel", 0)
    free = _core.free_mask(s.to_json())
    nx, h = free.shape[1], s.sensing.gamma_d // 2
    seen = np.zeros_like(free)
    share = []
    for cells in r.trajectories:
        for c in cells:
            row, col = divmod(int(c), nx)
            seen[max(0, row - h):row + h + 1, max(0, col - h):col + h + 1] = True
        share.append(float((seen & free).sum() / free.sum()))
    return {"case": case, "n_uavs": s.n_uavs, "free": int(free.sum()), "share": share}


def plan_speed(case: str, rounds: int = 5, repeats: int = 2, lambda_g: float = 1.0) -> dict[str, Any]:
    """The shared planning step of CSMTPE (N_K = 20) with lambda_g = 0 and on,
    interleaved in one run; medians of the step times."""
    from statistics import median

    from .. import _core

    base = scenario_of(case).replace(**{"planner.mode": "shared", "planner.horizon": 20})
    t: dict[float, list[float]] = {0.0: [], lambda_g: []}
    for _ in range(rounds):
        for lg in t:
            t[lg] += _core.bench_plan(base.replace(**{"planner.lambda_g": lg}).to_json(), "csmtpe", repeats)["seconds"]
    m0, m1 = median(t[0.0]), median(t[lambda_g])
    return {"case": case, "off_ms": m0 * 1e3, "on_ms": m1 * 1e3, "ratio": m1 / m0, "n": len(t[0.0])}


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("what", choices=["pair", "methods", "coverage", "speed"])
    ap.add_argument("case", help="a preset, a .toml file or mixed-near-far")
    ap.add_argument("--runs", type=int, default=40)
    ap.add_argument("--steps", type=int, default=None)
    ap.add_argument("--method", default="csmtpe")
    ap.add_argument("--lambda-g", type=float, default=None)
    ap.add_argument("--uavs", type=int, default=None, help="coverage: the first N UAVs only")
    ap.add_argument("--out", type=Path, required=True)
    a = ap.parse_args(argv)
    a.out.mkdir(parents=True, exist_ok=True)
    if a.what == "coverage":
        c = sweep_coverage(a.case, a.uavs)
        sh = c["share"]
        full = next(i for i, v in enumerate(sh) if v >= sh[-1])
        text = (f"{a.case}, N_U = {c['n_uavs']}: {c['free']} free cells; covered by step 100: {sh[min(100, len(sh) - 1)]:.3f}; "
                f"{sh[-1]:.4f} by step {full}")
        name = f"{a.case}-coverage-{c['n_uavs']}.md"
    elif a.what == "speed":
        r = plan_speed(a.case)
        text = (f"{a.case}: planning step, lambda_g = 0: {r['off_ms']:.1f} ms, on: {r['on_ms']:.1f} ms, "
                f"ratio {r['ratio']:.3f} (medians of {r['n']} each, interleaved)")
        name = f"{a.case}-speed.md"
    elif a.what == "pair":
        r = pair(a.case, a.runs, a.out, a.method, a.lambda_g, a.steps)
        text = PAIR_HEADER + "\n" + pair_markdown(r)
        name = f"{a.case}-{a.method}-pair.md"
    else:
        text = methods_markdown(a.case, every_method(a.case, a.runs, a.out, a.steps))
        name = f"{a.case}-methods.md"
    from ..files import write_text

    write_text(a.out / name, text + "\n")
    print(text)


if __name__ == "__main__":
    main()
