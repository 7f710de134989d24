"""Pictures of the experiments of Section 6 (Fig 9, 10, 12-16, Tables 3-8).

Every function returns a matplotlib Figure (and draws into ``ax`` where one
axes is enough); ``save`` writes it. Error bars are the intervals of the
experiment's table (uavsearch.stats.Interval), so a table and its picture
always agree. The backend is the caller's: importing this module picks none.
"""

from __future__ import annotations

import textwrap
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure

from ..stats import Interval


def _title(ax, title: str, fontsize: float = 12) -> None:
    """A title wrapped to the width of its axes, so a long one is never cut."""
    inches = ax.get_position().width * ax.figure.get_figwidth()
    ax.set_title(textwrap.fill(title, max(20, int(inches * 72 / (0.6 * fontsize)))), fontsize=fontsize)


def save(fig: Figure, path: str | Path, dpi: int = 110) -> Path:
    """Write `fig` to `path` (folders made) and close it."""
    from ..files import save_figure

    try:
        return save_figure(fig, path, dpi=dpi)
    finally:
        plt.close(fig)


def _axes(ax, figsize):
    if ax is not None:
        return ax.figure, ax
    fig, ax = plt.subplots(figsize=figsize, constrained_layout=True)
    return fig, ax


def _yerr(ivs: list[Interval]) -> np.ndarray:
    """matplotlib's asymmetric error bars (distances below and above the mean)."""
    lo = [0.0 if np.isnan(i.low) else i.estimate - i.low for i in ivs]
    hi = [0.0 if np.isnan(i.high) else i.high - i.estimate for i in ivs]
    return np.array([lo, hi])


def plot_found_curve(curves: np.ndarray, bands: list[Interval], paper: dict[int, float], ax=None) -> Figure:
    """Fig 12: the mean number of targets found against the step, with its 95% interval per step."""
    fig, ax = _axes(ax, (7, 4.2))
    steps = np.arange(curves.shape[1])
    for c in curves:
        ax.step(steps, c, where="post", color="0.8", lw=0.6)
    ax.fill_between(steps, [b.low for b in bands], [b.high for b in bands], color="tab:blue", alpha=0.25, step="post",
                    label="95% interval")
    ax.step(steps, curves.mean(axis=0), where="post", color="tab:blue", lw=2, label=f"ours, mean of {len(curves)} runs")
    ks = [k for k in paper if k < len(steps)]
    ax.plot(ks, [paper[k] for k in ks], "o", color="tab:red", ms=8, label="paper (Fig 12)")
    ax.set_xlabel("simulation step k")
    ax.set_ylabel("targets found")
    ax.set_title("Fig 12: targets found against the step (3 UAVs, 2 targets)")
    ax.legend(loc="lower right")
    ax.grid(alpha=0.3)
    return fig


def plot_configurations(cases: dict) -> Figure:
    """Fig 13: per configuration, the prior (background) and the positions at the end."""
    from ..world import World

    fig, axes = plt.subplots(1, len(cases), figsize=(4.2 * len(cases), 4.4), constrained_layout=True, squeeze=False)
    for ax, (name, (scenario, r)) in zip(axes[0], cases.items()):
        a = scenario.area
        nx = int(round(a.width / a.l_u))
        prior = World(scenario, seed=0).probability
        ax.imshow(prior, origin="lower", extent=(0, a.width, 0, a.height), cmap="Greens")
        cells = np.asarray(r["final_uav_cells"])
        ax.plot((cells % nx + 0.5) * a.l_u, (cells // nx + 0.5) * a.l_u, "^", color="tab:red", ms=9, mec="white",
                label="UAVs")
        t = np.asarray(r["final_targets"])
        found = [f is not None for f in r["found_step"]]
        for (x, y), f in zip(t, found):
            ax.plot(x, y, "*", ms=14, mec="black", color="gold" if f else "none")
        state = f"all found at step {r['steps_run']}" if all(found) else f"{sum(found)} found by step {r['steps_run']}"
        ax.set_title(f"{scenario.n_uavs}:{scenario.n_targets}, {state}", fontsize=10)
        ax.set_xlabel("x (m)")
    axes[0][0].set_ylabel("y (m)")
    fig.suptitle("Fig 13: UAVs (triangles) and targets (stars; filled: found) when the search ended; background: the prior")
    return fig


def plot_grouped_bars(data: dict[str, dict[str, Interval]], ylabel: str, title: str,
                      paper: dict[str, dict[str, float | None]] | None = None, ax=None) -> Figure:
    """Bars of several series per group, with the tables' 95% intervals as error
    bars, and the paper's values (where given) as black diamonds."""
    groups = list(data)
    series = list(next(iter(data.values())))
    width = 0.8 / len(series)
    many = len(series) > 4  # then the legend goes right of the bars, where it hides none
    fig, ax = _axes(ax, (max(1.6 + 1.5 * len(groups), 1.2 + 0.3 * len(groups) * len(series)) + 3.0 * many, 4.2))
    x = np.arange(len(groups))
    shown = False
    for i, s in enumerate(series):
        xs = x + (i - (len(series) - 1) / 2) * width
        ivs = [data[g][s] for g in groups]
        ax.bar(xs, [v.estimate for v in ivs], width, yerr=_yerr(ivs), capsize=3, label=s, color=f"C{i}")
        if paper:
            pv = [(xx, paper[g].get(s)) for xx, g in zip(xs, groups) if paper.get(g, {}).get(s) is not None]
            if pv:
                ax.plot(*zip(*pv), "D", color="black", ms=5, label=None if shown else "paper")
                shown = True
    ax.set_xticks(x, groups)
    ax.set_xlabel("N_U : N_T")
    ax.set_ylabel(ylabel)
    _title(ax, title)
    if many:
        ax.legend(fontsize=8, loc="center left", bbox_to_anchor=(1.02, 0.5))
    else:
        ax.legend(fontsize=8)
    ax.grid(axis="y", alpha=0.3)
    return fig


def plot_steps_bars(data: dict[str, dict[str, list[Interval]]], steps) -> Figure:
    """Fig 16: targets found at steps 25, 50, 100 by method, per configuration, with 95% intervals."""
    fig, axes = plt.subplots(1, len(data), figsize=(3.6 * len(data), 3.8), constrained_layout=True, squeeze=False)
    for ax, (config, by_method) in zip(axes[0], data.items()):
        methods = list(by_method)
        width = 0.8 / len(methods)
        x = np.arange(len(steps))
        for i, m in enumerate(methods):
            ivs = by_method[m]
            ax.bar(x + (i - (len(methods) - 1) / 2) * width, [v.estimate for v in ivs], width, yerr=_yerr(ivs),
                   capsize=2, label=m)
        ax.set_xticks(x, [f"k={k}" for k in steps])
        ax.set_title(config)
        ax.grid(axis="y", alpha=0.3)
    axes[0][0].set_ylabel("targets found")
    axes[0][0].legend()
    fig.suptitle("Fig 16: targets found at steps 25, 50 and 100 by search method (95% intervals)")
    return fig


def plot_heatmap(values: np.ndarray, paper: np.ndarray | None, xs, ys, xlabel: str, ylabel: str, title: str,
                 ax=None) -> Figure:
    """Table 3 as a picture: our means per cell, the paper's value below each."""
    fig, ax = _axes(ax, (5.6, 4.6))
    im = ax.imshow(values, origin="lower", cmap="viridis", aspect="auto")
    for i in range(values.shape[0]):
        for j in range(values.shape[1]):
            text = f"{values[i, j]:.2f}" + (f"\n(paper {paper[i, j]:.2f})" if paper is not None else "")
            ax.text(j, i, text, ha="center", va="center", color="white", fontsize=9)
    ax.set_xticks(range(len(xs)), [str(v) for v in xs])
    ax.set_yticks(range(len(ys)), [str(v) for v in ys])
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    _title(ax, title, 10)
    fig.colorbar(im, ax=ax, label="targets found")
    return fig


def plot_timing(data: dict[str, dict[str, Interval]], paper: dict[str, dict[str, float]], ax=None) -> Figure:
    """Table 5 as a picture: planning time per step, ours (bars, 95% intervals) and the paper's (diamonds), log scale."""
    fig = plot_grouped_bars(data, "planning time per step (ms)", "Table 5: planning time per step (log scale)",
                            paper, ax=ax)
    a = fig.axes[0]
    a.set_yscale("log")
    a.set_xlabel("N_U, N_K")
    return fig


def plot_gain(evals: np.ndarray, gains: dict[str, np.ndarray], diffs: dict[str, Interval], reference: str,
              title: str) -> Figure:
    """Fig 9, 10, 15: the mean share of the achievable gain against the
    candidates evaluated (left) and each setting's paired difference from the
    reference at the end, with its 95% interval (right)."""
    fig, (a, b) = plt.subplots(1, 2, figsize=(13, 4.6), constrained_layout=True, gridspec_kw={"width_ratios": [3, 2]})
    for i, (name, g) in enumerate(gains.items()):
        a.plot(evals, 100 * np.nanmean(g, axis=0), lw=1.8, label=name, color=f"C{i}")
    a.set_xlabel("candidates evaluated")
    a.set_ylabel(f"share of the achievable gain, % (mean of {next(iter(gains.values())).shape[0]} runs)")
    _title(a, title)
    a.grid(alpha=0.3)
    a.legend(fontsize=8, ncol=2)
    names = [n for n in gains if n != reference]
    ivs = [diffs[n] for n in names]
    y = np.arange(len(names))
    b.errorbar([100 * v.estimate for v in ivs], y, xerr=100 * _yerr(ivs), fmt="o", capsize=3, color="black")
    b.axvline(0, color="tab:red", lw=1)
    b.set_yticks(y, names)
    b.invert_yaxis()
    b.set_xlabel(f"minus {reference}, points (paired 95% interval)")
    b.grid(axis="x", alpha=0.3)
    return fig


def plot_series(x: list[float], series: dict[str, list[Interval]], xlabel: str, ylabel: str, title: str,
                xticklabels: list[str] | None = None, log: str = "", ax=None) -> Figure:
    """Lines of several series against x, each point with the table's 95% interval
    as an error bar (log: the axes on a log scale, "x", "y" or "xy")."""
    fig, ax = _axes(ax, (7, 4.2))
    for i, (name, ivs) in enumerate(series.items()):
        ax.errorbar(x, [v.estimate for v in ivs], yerr=_yerr(ivs), fmt="o-", capsize=3, color=f"C{i}", label=name)
    if "x" in log:
        ax.set_xscale("log")
    if "y" in log:
        ax.set_yscale("log")
    if xticklabels is not None:
        ax.set_xticks(x, xticklabels)
        ax.minorticks_off()
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    _title(ax, title)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return fig


def plot_comms(xs, labels, found, band, time_d, other, last: int, runs: int) -> Figure:
    """Limited communication (docs/comms.md): per scenario, targets found at step `last`
    against the direct-link range with the central planner's interval on ideal links as a
    band (left); the paired difference in mean time to find from that planner against the
    range (middle) and against loss and delay (right); 95% intervals."""
    fig, (a, b, c) = plt.subplots(1, 3, figsize=(15, 4.4), constrained_layout=True)
    for i, (tag, ivs) in enumerate(found.items()):
        colour = f"C{i}"
        # The scenarios side by side at each range (a log axis: a factor), so that their bars do not hide each other.
        dodged = [x * 1.05**i for x in xs]
        a.axhspan(band[tag].low, band[tag].high, color=colour, alpha=0.12)
        a.axhline(band[tag].estimate, color=colour, lw=1, ls="--", label=f"{tag} central, ideal links")
        a.errorbar(dodged, [v.estimate for v in ivs], yerr=_yerr(ivs), fmt="o-", capsize=3, color=colour,
                   label=f"{tag} decentralised")
        d = time_d[tag]
        b.errorbar(dodged, [v.estimate for v in d], yerr=_yerr(d), fmt="o-", capsize=3, color=colour, label=tag)
    for ax in (a, b):
        ax.set_xscale("log")
        ax.set_xticks(xs, labels)
        ax.minorticks_off()
        ax.set_xlabel("direct-link range (ideal: full links)")
        ax.grid(alpha=0.3)
    a.set_ylabel(f"targets found at step {last}")
    _title(a, f"Found at step {last} ({runs} runs)")
    a.legend(fontsize=8)
    b.axhline(0, color="black", lw=0.8)
    b.set_ylabel("time to find minus central's, steps (paired)")
    _title(b, "Time to find against the range")
    b.legend(fontsize=8)
    steps = {"loss": ["0", "0.2", "0.5"], "delay": ["0", "2", "5"]}
    tags = list(found)
    for key, d in other.items():
        tag, what = key.split(", ")
        x = np.arange(3) + (0.0 if what == "loss" else 3.6) + tags.index(tag) * 0.15  # the scenarios side by side
        c.errorbar(x, [v.estimate for v in d], yerr=_yerr(d), fmt="o-" if what == "loss" else "s-", capsize=3,
                   color=f"C{tags.index(tag)}", label=key)
    c.set_xticks(np.array([0, 1, 2, 3.6, 4.6, 5.6]) + 0.075,
                 [f"p_loss {v}" for v in steps["loss"]] + [f"delay {v}" for v in steps["delay"]], fontsize=8)
    c.axhline(0, color="black", lw=0.8)
    c.set_ylabel("time to find minus central's, steps (paired)")
    _title(c, "Time to find against loss and delay (full links)")
    c.legend(fontsize=8)
    c.grid(alpha=0.3)
    return fig


def plot_comms_range(xs, labels, axes, found, d_found, d_time, band: Interval, last: int, runs: int) -> Figure:
    """A range curve on 6:4 (docs/comms.md): per axis (a loss setting), targets found at step `last` against
    the direct-link range (left; decentralised planning on ideal links as a band, its 95% interval); the
    paired differences from it in found at step `last` (middle) and in mean time to find (right); 95%
    intervals."""
    fig, panes = plt.subplots(1, 3, figsize=(15, 4.4), constrained_layout=True)
    a, b, c = panes
    a.axhspan(band.low, band.high, color="grey", alpha=0.15, label="decentralised, ideal links (95%)")
    a.axhline(band.estimate, color="grey", lw=1, ls="--")
    for i, tag in enumerate(axes):
        px = [x for x, _ in axes[tag]]
        dodged = [x * 1.06**i for x in px]  # the axes side by side (a log axis: a factor)
        for ax, ivs in ((a, found[tag]), (b, d_found[tag]), (c, d_time[tag])):
            ax.errorbar(dodged, [v.estimate for v in ivs], yerr=_yerr(ivs), fmt="o-", capsize=3, color=f"C{i}",
                        label=tag)
    for ax in panes:
        ax.set_xscale("log")
        ax.set_xticks(xs, labels)
        ax.minorticks_off()
        ax.set_xlabel("direct-link range (ideal: full links)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    for ax in (b, c):
        ax.axhline(0, color="black", lw=0.8)
    a.set_ylabel(f"targets found at step {last}")
    _title(a, f"6:4, found at step {last} ({runs} runs)")
    b.set_ylabel("found minus ideal links' (paired)")
    _title(b, f"Found at step {last}, paired with ideal links")
    c.set_ylabel("time to find minus ideal links', steps (paired)")
    _title(c, "Time to find, paired with ideal links")
    return fig
