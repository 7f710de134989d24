"""The experiments on one planning step: Fig 9 (A_IT x B_IT), Fig 10 (eta_W)
and Fig 15 (every optimizer), on the paper scenario at its start.

Raw J is mostly a constant here (each of J_E, J_H, J_R is bounded by
sum_q omega^q, and a plan that sees nothing scores about the same as the
best), so the reports use the share of the achievable gain,

    (J_stay - J) / (J_stay - J*),

where J_stay is the J of every UAV staying put over the horizon and J* is the
best J any optimizer found on that seed with LONG times the budget (the
reference runs below). 100% means as good as the long runs, 0% no better than
staying. A short run can beat every long run on a seed, so a share can pass 100%.
"""

from __future__ import annotations

import numpy as np

from ..plots.experiments import plot_gain, save
from ..stats import mean_interval, paired_difference
from . import paper_values as P
from .common import Config, Outputs, markdown_table, small_n_note, write_csv, write_markdown

MPC_METHODS = ("csmtpe", "pe-ga", "me-ga", "me-pso", "pe-pso", "pe-de", "pe-abc")
#: The reference runs' budget, as a multiple of N_IT (and so of the evaluations).
LONG = 30


def _curve_on_grid(result: dict, grid: np.ndarray) -> np.ndarray:
    """Best-so-far J after each number of evaluations in `grid` (a step function)."""
    evals = np.asarray(result["convergence_evaluations"])
    best = np.asarray(result["convergence"])
    idx = np.searchsorted(evals, grid, side="right") - 1
    return np.where(idx >= 0, best[np.clip(idx, 0, None)], np.nan)


def stay_objective(cfg: Config, seed: int) -> float:
    """J_stay: the J of every UAV staying put over the horizon, at the first planning step."""
    from ..world import STAY, World

    s = cfg.scenario("3v2")
    return float(World(s, seed=seed).objective(np.full((s.n_uavs, s.horizon), STAY)))


def reference(cfg: Config) -> dict[int, float]:
    """J* per seed: the best J of every optimizer at LONG times N_IT (stored runs, shared by Fig 9, 10 and 15)."""
    n_it = cfg.scenario("3v2").igafa.n_it
    specs = {(m, seed): cfg.spec("3v2", m, seed, options={"igafa.n_it": LONG * n_it}, steps=1, keep_convergence=True)
             for m in MPC_METHODS for seed in cfg.seeds}
    res = cfg.sweep("reference", list(specs.values()))
    return {seed: min(res[specs[(m, seed)].key]["convergence"][-1] for m in MPC_METHODS) for seed in cfg.seeds}


def _convergence(cfg: Config, name: str, variants: dict, method_of=lambda v: "csmtpe"):
    """Run the first planning step for each variant and seed; return the
    evaluations grid, the best-J curves on it and the normalised gains."""
    specs = {(v, seed): cfg.spec("3v2", method_of(v), seed, options=opts, steps=1, keep_convergence=True)
             for v, opts in variants.items() for seed in cfg.seeds}
    res = cfg.sweep(name, list(specs.values()))
    n_p = cfg.scenario("3v2").igafa.n_p
    top = max(max(res[s.key]["convergence_evaluations"]) for s in specs.values())
    grid = np.arange(n_p, top + 1, n_p)
    curves = {v: np.array([_curve_on_grid(res[specs[(v, seed)].key], grid) for seed in cfg.seeds]) for v in variants}
    j_star = reference(cfg)
    j_stay = {seed: stay_objective(cfg, seed) for seed in cfg.seeds}
    span = np.array([j_stay[s] - j_star[s] for s in cfg.seeds])[:, None]
    stay = np.array([j_stay[s] for s in cfg.seeds])[:, None]
    gains = {v: (stay - c) / np.where(span > 0, span, np.nan) for v, c in curves.items()}
    return grid, curves, gains, j_stay, j_star


def _report(cfg: Config, name: str, title: str, variants: dict, label, ref, method_of=lambda v: "csmtpe",
            note: str = "") -> Outputs:
    grid, curves, gains, j_stay, j_star = _convergence(cfg, name, variants, method_of)
    out = Outputs(name)
    rows = [{"variant": label(v), "seed": seed, "iteration": int(g // grid[0]) - 1, "evaluations": int(g),
             "best_j": float(b), "j_stay": j_stay[seed], "j_star": j_star[seed], "normalised_gain": float(n)}
            for v in variants for i, seed in enumerate(cfg.seeds)
            for g, b, n in zip(grid, curves[v][i], gains[v][i])]
    out.files.append(write_csv(cfg.out / name / f"{name}.csv", rows))
    end = {v: gains[v][:, -1] for v in variants}
    ivs = {v: mean_interval(end[v], warn=False) for v in variants}
    diffs = {v: paired_difference(end[v], end[ref], warn=False) for v in variants if v != ref}
    ranking = sorted(variants, key=lambda v: -np.nanmean(end[v]))
    body = []
    for v in variants:
        d = diffs.get(v)
        dcell = "-" if d is None else f"{100 * d.estimate:+.1f} [{100 * d.low:+.1f}, {100 * d.high:+.1f}]" + (
            " †" if d.excludes_zero() else "")
        raw = mean_interval(curves[v][:, -1], warn=False)
        body.append([label(v) + (" (reference)" if v == ref else ""), ivs[v].fmt(1, percent=True), dcell,
                     raw.fmt(5), str(ranking.index(v) + 1)])
    out.markdown = markdown_table(["setting", "share of the achievable gain", f"paired difference from {label(ref)}, "
                                   "points", "best J (raw)", "rank"], body)
    evals = int(grid[-1])
    text = (f"After {evals} candidates evaluated (the equal budget). The share of the achievable gain is (J_stay - J) / "
            f"(J_stay - J*) per seed, J* the best of every optimizer at {LONG} x N_IT on that seed; intervals are 95% "
            f"(Student t; paired by seed for the differences, † the interval excludes 0). " + note)
    out.files.append(write_markdown(cfg.out / name / f"{name}.md", f"{title}, {cfg.runs} runs",
                                    small_n_note(cfg) + out.markdown, text))
    fig = plot_gain(grid, {label(v): g for v, g in gains.items()}, {label(v): d for v, d in diffs.items()}, label(ref),
                    title)
    out.files.append(save(fig, cfg.out / name / f"{name}.png"))
    return out


def fig9(cfg: Config) -> Outputs:
    """A_IT x B_IT without the weight matrix (Section 6.2, first test)."""
    grid = (0.5, 1.0, 2.0)
    variants = {(a, b): {"igafa.a_it": a, "igafa.b_it": b, "igafa.use_weights": False} for a in grid for b in grid}
    return _report(cfg, "fig9", "Fig 9: A_IT x B_IT (no W)", variants, lambda v: f"A_IT = {v[0]}, B_IT = {v[1]}",
                   P.FIG9_BEST, note="The paper shows curves only and picks A_IT = B_IT = 1 (the reference).")


def fig10(cfg: Config) -> Outputs:
    """eta_W with the weight matrix (Section 6.2, second test)."""
    variants = {e: {"igafa.eta_w": e} for e in (0.1, 0.3, 0.5, 0.7, 0.9)}
    return _report(cfg, "fig10", "Fig 10: eta_W", variants, lambda v: f"eta_W = {v}", P.FIG10_BEST,
                   note="The paper shows curves only and picks eta_W = 0.5 (the reference).")


def fig15(cfg: Config) -> Outputs:
    """Every optimizer on the same budget (Section 6.4)."""
    variants = {m: {} for m in MPC_METHODS}
    names = {"csmtpe": "IGAFA (CSMTPE)"}
    return _report(cfg, "fig15", "Fig 15: every optimizer, equal budgets", variants, lambda v: names.get(v, v.upper()),
                   "csmtpe", method_of=lambda v: v,
                   note="Every optimizer gets IGAFA's budget. The paper finds IGAFA best, the motion encodings worst.")
