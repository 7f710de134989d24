"""The calibration of p^F, the one value of the sensor model the paper does not
give (Section 2.3): CSMTPE with the paper's filter (Eq 11-12 as printed, the
filter's p^F equal to the rate of false alarms) over Table 4's five
configurations, for each p^F of a grid, on the same seeds. The distance of
each p^F to the paper is the root mean square over the fifteen cells of
Table 4 (five configurations, steps 25, 50 and 100) of our mean minus the
paper's; the value with the smallest distance is the presets' ``p_false``.

This is a fit of one free parameter to one table. Tables 6, 7 and 8 are not
used in it: they are the out-of-sample check.
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from ..plots.experiments import _title, save
from . import paper_values as P
from .common import Config, Outputs, interval, markdown_table, small_n_note, write_csv, write_markdown
from .missions import _paper_at, _rows, _select, _steps

#: The methods run at each p^F as an out-of-sample check (Table 7; not in the fit).
OUT_OF_SAMPLE = ("greedy", "parallel")
#: The p^F values tried (per UAV and step, as the paper words it).
PF_GRID = (0.01, 0.02, 0.05, 0.07, 0.1, 0.15, 0.2)


def distance(means: dict[tuple[str, int], float], steps) -> float:
    """Root mean square over configurations and steps of ours minus the paper's (Table 4)."""
    d = [means[(c, k)] - _paper_at(k, P.TABLE4[c]) for c in P.CONFIGS for k in steps if _paper_at(k, P.TABLE4[c])
         is not None]
    return float(np.sqrt(np.mean(np.square(d)))) if d else float("nan")


#: Bootstrap resamples of the seeds for the interval of a distance difference.
BOOTSTRAP = 2000


def distance_differences(found: dict, steps, best: float, seed: int = 0) -> dict[float, tuple[float, float]]:
    """The 95% percentile-bootstrap interval of distance(p) - distance(best) for
    each p: the seeds are resampled together (every p and configuration ran on
    the same seeds, so the differences are paired). `found[p][(c, k)]` is the
    array of found-by-step-k over the seeds."""
    rng = np.random.default_rng(seed)
    n = len(next(iter(next(iter(found.values())).values())))
    idx = rng.integers(0, n, size=(BOOTSTRAP, n))
    dist = {p: np.array([distance({ck: v[i].mean() for ck, v in f.items()}, steps) for i in idx])
            for p, f in found.items()}
    return {p: tuple(np.percentile(dist[p] - dist[best], [2.5, 97.5])) for p in found if p != best}


def calibrate_pf(cfg: Config, grid: tuple[float, ...] = PF_GRID) -> Outputs:
    opts = lambda p: {"sensing.likelihood": "paper", "sensing.p_false": p}  # noqa: E731
    specs = {(p, c, seed): cfg.spec(c, "csmtpe", seed, options=opts(p)) for p in grid for c in P.CONFIGS
             for seed in cfg.seeds}
    # Out of sample (not in the fit): Table 7's greedy and parallel search at each p^F.
    oos = {(p, m, c, seed): cfg.spec(c, m, seed, options=opts(p)) for p in grid for m in OUT_OF_SAMPLE
           for c in P.CONFIGS for seed in cfg.seeds}
    res = cfg.sweep("calibrate-pf", list(specs.values()) + list(oos.values()))
    out = Outputs("calibrate-pf")
    rows = _rows(cfg, res, specs, ("p_false", "config", "seed"))
    oos_rows = _rows(cfg, res, oos, ("p_false", "method", "config", "seed"))
    out.files.append(write_csv(cfg.out / "calibrate-pf" / "calibrate-pf.csv", rows))
    steps = _steps(cfg)
    means = {p: {(c, k): float(np.mean([x[f"found_{k}"] for x in _select(rows, p_false=p, config=c)]))
                 for c in P.CONFIGS for k in steps} for p in grid}
    dist = {p: distance(means[p], steps) for p in grid}
    best = min(grid, key=lambda p: dist[p])
    found = {p: {(c, k): np.array([x[f"found_{k}"] for x in _select(rows, p_false=p, config=c)], dtype=float)
                 for c in P.CONFIGS for k in steps} for p in grid}
    diff = distance_differences(found, steps, best) if cfg.runs > 1 else {}
    body = []
    for p in grid:
        cells = []
        for c in P.CONFIGS:
            nt = cfg.scenario(c).n_targets
            cells.append(" / ".join(interval([x[f"found_{k}"] for x in _select(rows, p_false=p, config=c)], 0, nt)
                                    .fmt() for k in steps))
        mark = " (best)" if p == best else ""
        d = diff.get(p)
        dcell = "-" if d is None else f"{dist[p] - dist[best]:+.3f} [{d[0]:+.3f}, {d[1]:+.3f}]"
        body.append([f"{p}{mark}", f"{dist[p]:.3f}", dcell] + cells)
    paper_row = ["the paper", "-", "-"] + [" / ".join(f"{_paper_at(k, P.TABLE4[c]):.2f}" for k in steps
                                                if _paper_at(k, P.TABLE4[c]) is not None) for c in P.CONFIGS]
    header = ["p^F", "distance (RMS)", "minus the best's [95% bootstrap]", *[f"{P.LABELS[c]}: steps {' / '.join(map(str, steps))}" for c in P.CONFIGS]]
    main = markdown_table(header, body + [paper_row])
    n_cells = sum(_paper_at(k, P.TABLE4[c]) is not None for c in P.CONFIGS for k in steps)
    note = (f"CSMTPE with the paper's filter (Eq 11-12 as printed, filter p^F = p^F of the false alarms, per UAV), "
            f"seeds 0-{cfg.runs - 1}. Distance: root mean square over the {n_cells} cells of "
            f"Table 4 of our mean minus the paper's. Smallest: **p^F = {best}** ({dist[best]:.3f}). The third column: "
            f"each distance minus the smallest, with a 95% percentile-bootstrap interval ({BOOTSTRAP} resamples of "
            "the seeds, paired across p^F). A fit of one free parameter to one table: Tables 6, 7 and 8 are not "
            "used in it.")
    last = steps[-1]
    obody = []
    for p in grid:
        cells, all_d = [], []
        for m in OUT_OF_SAMPLE:
            d = [np.mean([x[f"found_{last}"] for x in _select(oos_rows, p_false=p, method=m, config=c)])
                 - P.TABLE7[c][m] for c in P.CONFIGS]
            all_d += d
            per = ", ".join(f"{P.LABELS[c]} {P.TABLE7[c][m] + v:.2f}" for c, v in zip(P.CONFIGS, d))
            cells.append(f"{np.sqrt(np.mean(np.square(d))):.3f} ({per})")
        obody.append([f"{p}" + (" (best for Table 4)" if p == best else ""), *cells])
    paper7 = ["the paper", *[", ".join(f"{P.LABELS[c]} {P.TABLE7[c][m]:.2f}" for c in P.CONFIGS)
                             for m in OUT_OF_SAMPLE]]
    oos_table = markdown_table(["p^F", *[f"{m}: RMS to Table 7 (ours at step {last})" for m in OUT_OF_SAMPLE]],
                               obody + [paper7])
    oos_note = ("Out of sample: the same p^F grid with greedy and parallel search (Table 7, with a prior), not used "
                "in the fit; the distance is the root mean square over the five configurations of our mean at step "
                f"{last} minus the paper's Table 7 (its step 100).")
    out.markdown = main + "\n" + note + "\n\n" + oos_table + "\n" + oos_note + "\n"
    out.files.append(write_csv(cfg.out / "calibrate-pf" / "calibrate-pf-out-of-sample.csv", oos_rows))
    out.files.append(write_markdown(cfg.out / "calibrate-pf" / "calibrate-pf.md",
                                    f"Calibration of p^F to Table 4, {cfg.runs} runs", small_n_note(cfg) + out.markdown))
    out.files.append(save(_plot(grid, dist, means, steps, best, cfg.runs), cfg.out / "calibrate-pf" / "calibrate-pf.png"))
    return out


def _plot(grid, dist, means, steps, best, runs):
    fig, axes = plt.subplots(1, 1 + len(steps), figsize=(4.2 * (1 + len(steps)), 3.8), constrained_layout=True)
    ax = axes[0]
    ax.plot(grid, [dist[p] for p in grid], "o-", color="black")
    ax.axvline(best, color="grey", ls=":")
    ax.set_xscale("log")
    ax.set_xlabel("p^F (per UAV and step)")
    ax.set_ylabel("distance to Table 4 (RMS, targets)")
    _title(ax, f"distance; smallest at p^F = {best}", 11)
    for ax, k in zip(axes[1:], steps):
        for i, c in enumerate(P.CONFIGS):
            ax.plot(grid, [means[p][(c, k)] for p in grid], "o-", color=f"C{i}", label=P.LABELS[c])
            paper = _paper_at(k, P.TABLE4[c])
            if paper is not None:
                ax.axhline(paper, color=f"C{i}", ls="--", lw=0.8)
        ax.set_xscale("log")
        ax.set_xlabel("p^F")
        ax.set_ylabel(f"targets found at step {k}")
        _title(ax, f"step {k} (dashed: the paper), mean of {runs} runs", 11)
        ax.grid(alpha=0.3)
    axes[1].legend(fontsize=8)
    return fig
