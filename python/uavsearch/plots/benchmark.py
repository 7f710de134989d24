"""The picture of ``uavsearch benchmark``: one panel per suite scenario (the
mean targets found against the step for each method, error bars the
leaderboard's 95% intervals at the compared steps), and a last panel with each
method's mean paired difference from the baseline over the scenarios (as a
share of the targets, stratified 95% intervals)."""

from __future__ import annotations

import math

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure

from . import literal_text
from .experiments import _yerr


@literal_text
def plot_benchmark(board) -> Figure:
    scenarios = list(board.scenarios)
    methods = list(board.methods)
    colours = {m: plt.get_cmap("tab10")(i % 10) for i, m in enumerate(methods)}
    panels = len(scenarios) + 1
    cols = min(4, panels)
    rows = math.ceil(panels / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(3.6 * cols, 3.0 * rows + 0.8), squeeze=False,
                             constrained_layout=True)
    flat = list(axes.ravel())
    found_keys = [m for m in board.metrics if m.key.startswith("found@")]
    for ax, scn in zip(flat, scenarios):
        limit, nt, ks = board.limits[scn], board.n_targets[scn], board.steps_at[scn]
        width = max(0.6, 0.01 * limit)
        for i, m in enumerate(methods):
            curve = board.curves.get((scn, m))
            if curve is None:
                continue
            ax.step(np.arange(limit + 1), curve, where="post", color=colours[m], lw=1.2, alpha=0.8)
            ivs = [board.cells[(scn, m, x.key)].value for x in found_keys]
            shift = (i - (len(methods) - 1) / 2) * width
            ax.errorbar(np.array(ks, dtype=float) + shift, [v.estimate for v in ivs], yerr=_yerr(ivs), fmt="o",
                        color=colours[m], capsize=2, ms=3)
        ax.set_xlim(0, limit + 2 * width)
        ax.set_ylim(-0.05 * nt, nt * 1.08)
        ax.set_title(f"{scn} ({board.runs[scn]} seeds)", fontsize=9)
        ax.set_xlabel("step", fontsize=8)
        ax.set_ylabel("targets found (mean)", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.3)
    ax = flat[len(scenarios)]
    others = [m for m in methods if m != board.baseline]
    ax.axhline(0.0, color="0.3", lw=0.8)
    for i, m in enumerate(others):
        ivs = [board.overall.get((m, x.key)) for x in found_keys]
        if any(v is None for v in ivs):
            continue
        shift = (i - (len(others) - 1) / 2) * 0.15
        ax.errorbar(np.arange(len(ivs)) + shift, [100 * v.estimate for v in ivs],
                    yerr=100 * _yerr(ivs), fmt="o", color=colours[m], capsize=3, ms=4)
    ax.set_xticks(np.arange(len(found_keys)), [k.key.replace("found@", "step ") for k in found_keys], fontsize=7)
    ax.set_xlim(-0.5, len(found_keys) - 0.5)
    ax.set_title(f"all scenarios: found minus {board.baseline}", fontsize=9)
    ax.set_ylabel("% of the targets (paired, 95% CI)", fontsize=8)
    ax.tick_params(labelsize=7)
    ax.grid(alpha=0.3, axis="y")
    for ax in flat[panels:]:
        ax.axis("off")
    handles = [plt.Line2D([], [], color=colours[m], marker="o", lw=1.2, label=m) for m in methods]
    fig.legend(handles=handles, loc="outside upper center", ncol=min(len(methods), 8), fontsize=9, frameon=False)
    return fig
