"""The picture of ``uavsearch compare``: per setting, the mean targets found
against the step for each method (error bars: the 95% intervals at the
compared steps), and the paired difference from the baseline at those steps
(error bars: its 95% interval). The error bars are the table's intervals."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure

from . import literal_text
from .experiments import _yerr


@literal_text
def plot_comparison(cmp) -> Figure:
    """One row per setting: found against the step, and the paired differences."""
    labels = list(cmp.settings)
    methods = list(dict.fromkeys(m for s in cmp.settings.values() for m in s.runs))
    colours = {m: plt.get_cmap("tab10")(i % 10) for i, m in enumerate(methods)}
    rows = len(labels)
    fig, axes = plt.subplots(rows, 2, figsize=(11, 3.4 * rows + 0.6), squeeze=False, constrained_layout=True,
                             gridspec_kw={"width_ratios": [1.6, 1]})
    for row, label in zip(axes, labels):
        s, ks = cmp.settings[label], cmp.at[label]
        ax, dx = row
        width = max(1.0, 0.012 * s.limit)
        others = [m for m in s.runs if m != cmp.baseline]
        for i, m in enumerate(s.runs):
            c = colours[m]
            ax.step(np.arange(s.limit + 1), cmp.curves[(label, m)], where="post", color=c, lw=1.2, alpha=0.6)
            ivs = [cmp.found[(label, m, k)] for k in ks]
            shift = (i - (len(s.runs) - 1) / 2) * width
            ax.errorbar(np.array(ks) + shift, [v.estimate for v in ivs], yerr=_yerr(ivs), fmt="o", color=c,
                        capsize=3, ms=4, label=f"{m} ({ivs[0].n} runs)")
        ax.set_xlim(0, s.limit + 2 * width)
        ax.set_ylim(-0.05 * s.n_targets, s.n_targets * 1.05)
        ax.set_xlabel("step")
        ax.set_ylabel("targets found (mean, 95% CI)")
        ax.set_title(label, fontsize=10)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="best")
        dx.axhline(0.0, color="0.3", lw=0.8)
        for i, m in enumerate(others):
            ivs = [cmp.diff.get((label, m, k)) for k in ks]
            if any(v is None for v in ivs):
                continue
            shift = (i - (len(others) - 1) / 2) * 0.12
            dx.errorbar(np.arange(len(ks)) + shift, [v.estimate for v in ivs], yerr=_yerr(ivs), fmt="o",
                        color=colours[m], capsize=3, ms=4, label=m)
        dx.set_xticks(np.arange(len(ks)), [f"step {k}" for k in ks])
        dx.set_xlim(-0.5, len(ks) - 0.5)
        dx.set_ylabel(f"found minus {cmp.baseline} (paired)")
        dx.set_title(f"difference from {cmp.baseline}, same seeds (95% CI)", fontsize=10)
        dx.grid(alpha=0.3, axis="y")
        if others:
            dx.legend(fontsize=8)
    return fig
