"""Fig 15 over many situations: the optimizers on planning problems drawn from
missions, each with its own J*.

Fig 15 of the paper (and ``reproduce fig15``) is one planning problem: the
first step of the paper scenario, the same on every seed, so its 40 seeds
repeat the optimizers' randomness on one problem. Here a situation is the
state of a CSMTPE mission (preset, seed, step k); every optimizer then plans
once from it (a fresh planner: in shared mode the prediction holds the UAVs in
place, as at a mission's first step) at each budget and horizon, and is scored
by the share of the achievable gain (J_stay - J) / (J_stay - J*), J* the best J
found on that situation and horizon by any run, including reference runs at
REFERENCE_N_IT iterations. Differences are paired over situations.
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from ..plots.experiments import _title, _yerr, save
from ..stats import mean_interval, paired_difference
from .common import Config, Outputs, markdown_table, small_n_note, write_csv, write_markdown
from .optimizers import MPC_METHODS

PRESETS = ("3v2", "6v4", "3v2-noprior", "6v4-noprior")
#: The steps of the CSMTPE mission at which a situation is taken.
STEPS = (5, 20, 40)
#: N_IT of the budgets: 40 + 40 N_IT candidates with the defaults (440, 1,240, 3,640).
BUDGETS = (10, 30, 90)
HORIZONS = (10, 20)
#: The reference runs (J*): these optimizers at this N_IT (12,040 candidates).
REFERENCE = ("csmtpe", "pe-de", "pe-ga")
REFERENCE_N_IT = 300
NAMES = {"csmtpe": "IGAFA"}


def _name(m: str) -> str:
    return NAMES.get(m, m.upper())


def n_seeds(cfg: Config) -> int:
    """Seeds per preset and step: a quarter of --runs (10 for 40), at least 1."""
    return max(1, cfg.runs // 4)


def fig15_situations(cfg: Config) -> Outputs:
    seeds = range(n_seeds(cfg))
    steps = tuple(k for k in STEPS if cfg.steps is None or k <= cfg.steps) or (min(STEPS[0], cfg.steps or 1),)
    situations = [(p, seed, k) for p in PRESETS for seed in seeds for k in steps]

    def spec(p, seed, k, m, nk, n_it):
        return cfg.spec(p, m, seed, situation={"step": k, "driver": "csmtpe",
                                               "plan_options": {"planner.horizon": nk, "igafa.n_it": n_it}})

    specs = {(sit, m, nk, n_it): spec(*sit, m, nk, n_it) for sit in situations for nk in HORIZONS
             for n_it in BUDGETS for m in MPC_METHODS}
    refs = {(sit, m, nk): spec(*sit, m, nk, REFERENCE_N_IT) for sit in situations for nk in HORIZONS for m in REFERENCE}
    res = cfg.sweep("fig15-situations", list(specs.values()) + list(refs.values()))
    out = Outputs("fig15-situations")
    rows, kept = [], {nk: [] for nk in HORIZONS}
    for sit in situations:
        for nk in HORIZONS:
            runs = {(m, n_it): res[specs[(sit, m, nk, n_it)].key] for m in MPC_METHODS for n_it in BUDGETS}
            if any("skipped" in r for r in runs.values()):
                continue
            j_star = min([r["best"] for r in runs.values()] + [res[refs[(sit, m, nk)].key]["best"] for m in REFERENCE])
            j_stay = next(iter(runs.values()))["j_stay"]
            span = j_stay - j_star
            if not span > 1e-12 * max(1.0, abs(j_stay)):
                continue  # no plan does better than staying: no gain to share
            kept[nk].append(sit)
            for (m, n_it), r in runs.items():
                rows.append({"preset": sit[0], "seed": sit[1], "step": sit[2], "horizon": nk, "method": m,
                             "n_it": n_it, "evaluations": r["plan_evaluations"], "best_j": r["best"],
                             "j_stay": j_stay, "j_star": j_star, "share": (j_stay - r["best"]) / span})
    out.files.append(write_csv(cfg.out / "fig15-situations" / "fig15-situations.csv", rows))
    share = {(r["preset"], r["seed"], r["step"], r["horizon"], r["method"], r["n_it"]): r["share"] for r in rows}

    def values(m, nk, n_it, subset=None):
        sits = [s for s in kept[nk] if subset is None or s[0] in subset]
        return np.array([share[(*s, nk, m, n_it)] for s in sits])

    evals = {n_it: next((r["evaluations"] for r in rows if r["n_it"] == n_it), 40 + 40 * n_it) for n_it in BUDGETS}
    cols = [(nk, n_it) for nk in HORIZONS for n_it in BUDGETS]
    body = []
    for m in MPC_METHODS:
        cells = []
        for nk, n_it in cols:
            iv = mean_interval(values(m, nk, n_it), warn=False)
            cell = iv.fmt(1, percent=True)
            if m != "csmtpe":
                d = paired_difference(values(m, nk, n_it), values("csmtpe", nk, n_it), warn=False)
                cell += f"; {100 * d.estimate:+.1f} [{100 * d.low:+.1f}, {100 * d.high:+.1f}]" + (
                    " †" if d.excludes_zero() else "")
            cells.append(cell)
        body.append([_name(m)] + cells)
    header = ["optimizer", *[f"N_K = {nk}, {evals[n_it]:,} candidates" for nk, n_it in cols]]
    main = markdown_table(header, body)
    # PE-DE against IGAFA, by kind of situation.
    groups = {"all": None, "with a prior": ("3v2", "6v4"), "without a prior": ("3v2-noprior", "6v4-noprior"),
              "3 UAVs": ("3v2", "3v2-noprior"), "6 UAVs": ("6v4", "6v4-noprior")}
    dbody = []
    for g, subset in groups.items():
        cells = []
        for nk, n_it in cols:
            d = paired_difference(values("pe-de", nk, n_it, subset), values("csmtpe", nk, n_it, subset), warn=False)
            cells.append(f"{100 * d.estimate:+.1f} [{100 * d.low:+.1f}, {100 * d.high:+.1f}]" +
                         (" †" if d.excludes_zero() else "") + f" (n = {d.n})")
        dbody.append([g] + cells)
    detail = markdown_table(["situations", *[f"N_K = {nk}, {evals[n_it]:,}" for nk, n_it in cols]], dbody)
    n_sit = {nk: len(kept[nk]) for nk in HORIZONS}
    note = (f"Situations: the states of CSMTPE missions on {', '.join(PRESETS)} (seeds 0-{len(seeds) - 1}) at steps "
            f"{', '.join(map(str, steps))}: {len(situations)} in all, of which {n_sit[HORIZONS[0]]} (N_K = "
            f"{HORIZONS[0]}) and {n_sit[HORIZONS[-1]]} (N_K = {HORIZONS[-1]}) had a searching UAV and a plan better "
            f"than staying. Each cell: the mean share of the achievable gain (J_stay - J) / (J_stay - J*) with its 95% "
            f"interval, then the paired difference from IGAFA in points over the same situations († the interval "
            f"excludes 0). J* is the best J of any run on the situation and horizon, the reference runs of "
            f"{', '.join(_name(m) for m in REFERENCE)} at N_IT = {REFERENCE_N_IT} included. Second table: PE-DE minus "
            f"IGAFA, points, by kind of situation.")
    out.markdown = main + "\n" + detail + "\n" + note + "\n"
    out.files.append(write_markdown(cfg.out / "fig15-situations" / "fig15-situations.md",
                                    "Fig 15 over many situations: every optimizer, each situation its own J*",
                                    small_n_note(cfg) + out.markdown))
    out.files.append(save(_plot(values, evals, n_sit), cfg.out / "fig15-situations" / "fig15-situations.png"))
    return out


def _plot(values, evals, n_sit):
    fig, axes = plt.subplots(1, len(HORIZONS), figsize=(6.2 * len(HORIZONS), 4.4), constrained_layout=True,
                             sharey=True)
    xs = np.array([evals[n] for n in BUDGETS])
    for ax, nk in zip(np.atleast_1d(axes), HORIZONS):
        for i, m in enumerate(MPC_METHODS):
            ivs = [mean_interval(values(m, nk, n_it), warn=False) for n_it in BUDGETS]
            ax.errorbar(xs * (1 + 0.02 * (i - 3)), [100 * v.estimate for v in ivs],
                        yerr=100 * _yerr(ivs), marker="o", capsize=3, label=_name(m), color=f"C{i}")
        ax.set_xscale("log")
        ax.set_xticks(xs, [f"{x:,}" for x in xs])
        ax.set_xticks([], minor=True)  # the log axis' own labels would collide with the budgets'
        ax.set_xlabel("candidates evaluated (the budget)")
        ax.set_ylabel("share of the achievable gain, %")
        ax.grid(alpha=0.3)
        _title(ax, f"N_K = {nk}: {n_sit[nk]} situations, mean and 95% interval", 11)
    np.atleast_1d(axes)[0].legend(fontsize=8)
    return fig
