"""Pictures of the experiments of Section 6 (Fig 9, 10, 12, 13, 14, 15, 16)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def _save(fig, path: str | Path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_found_curve(curves: np.ndarray, paper: dict[int, float], path) -> Path:
    """Fig 12: the mean number of targets found against the step, with a 95% band."""
    steps = np.arange(curves.shape[1])
    mean = curves.mean(axis=0)
    half = 1.96 * curves.std(axis=0, ddof=1) / np.sqrt(len(curves)) if len(curves) > 1 else np.zeros_like(mean)
    fig, ax = plt.subplots(figsize=(7, 4.2), constrained_layout=True)
    for c in curves:
        ax.step(steps, c, where="post", color="0.8", lw=0.6)
    ax.fill_between(steps, mean - half, mean + half, color="tab:blue", alpha=0.25, step="post")
    ax.step(steps, mean, where="post", color="tab:blue", lw=2, label=f"ours, mean of {len(curves)} runs")
    ks = [k for k in paper if k < len(steps)]
    ax.plot(ks, [paper[k] for k in ks], "o", color="tab:red", ms=8, label="paper (Fig 12)")
    ax.set_xlabel("simulation step k")
    ax.set_ylabel("targets found")
    ax.set_title("Fig 12: targets found against the step (3 UAVs, 2 targets)")
    ax.legend(loc="lower right")
    ax.grid(alpha=0.3)
    return _save(fig, path)


def plot_configurations(cases: dict, path) -> Path:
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
    fig.suptitle("Fig 13: UAVs (triangles) and targets (stars) when the search ended; background: the prior")
    return _save(fig, path)


def plot_grouped_bars(data: dict[str, dict[str, float]], ylabel: str, title: str, path) -> Path:
    """Bars of several series for each group (Fig 14; Tables 6-8 as pictures)."""
    groups = list(data)
    series = list(next(iter(data.values())))
    width = 0.8 / len(series)
    fig, ax = plt.subplots(figsize=(1.6 + 1.5 * len(groups), 4.2), constrained_layout=True)
    x = np.arange(len(groups))
    for i, s in enumerate(series):
        ax.bar(x + (i - (len(series) - 1) / 2) * width, [data[g][s] for g in groups], width, label=s)
    ax.set_xticks(x, groups)
    ax.set_xlabel("N_U : N_T")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.legend()
    ax.grid(axis="y", alpha=0.3)
    return _save(fig, path)


def plot_steps_bars(data: dict[str, dict[str, list[float]]], steps, path) -> Path:
    """Fig 16: targets found at steps 25, 50, 100 by method, per configuration."""
    fig, axes = plt.subplots(1, len(data), figsize=(3.6 * len(data), 3.8), constrained_layout=True, squeeze=False)
    for ax, (config, by_method) in zip(axes[0], data.items()):
        methods = list(by_method)
        width = 0.8 / len(methods)
        x = np.arange(len(steps))
        for i, m in enumerate(methods):
            ax.bar(x + (i - (len(methods) - 1) / 2) * width, by_method[m], width, label=m)
        ax.set_xticks(x, [f"k={k}" for k in steps])
        ax.set_title(config)
        ax.grid(axis="y", alpha=0.3)
    axes[0][0].set_ylabel("targets found")
    axes[0][0].legend()
    fig.suptitle("Fig 16: targets found at steps 25, 50 and 100 by search method")
    return _save(fig, path)


def plot_convergence(iters: np.ndarray, curves: dict[str, np.ndarray], title: str, path, zoom: int = 0) -> Path:
    """Fig 9, 10, 15: the mean best J against the iteration. With `zoom`, a
    second panel shows the `zoom` curves that end lowest, on their own scale."""
    means = {name: np.nanmean(c, axis=0) for name, c in curves.items()}
    panels = 2 if zoom else 1
    fig, axes = plt.subplots(1, panels, figsize=(7.5 * panels, 4.5), constrained_layout=True, squeeze=False)
    best = sorted(means, key=lambda n: means[n][-1])[:zoom] if zoom else []
    for k, ax in enumerate(axes[0]):
        for i, (name, m) in enumerate(means.items()):
            if k == 0 or name in best:
                ax.plot(iters, m, lw=1.8, label=name, color=f"C{i}")
        ax.set_xlabel("iteration (N_P evaluations each)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, ncol=2)
    axes[0][0].set_ylabel(f"best J (mean of {next(iter(curves.values())).shape[0]} runs)")
    axes[0][0].set_title(title)
    if zoom:
        axes[0][1].set_title(f"the {zoom} lowest, zoomed")
    return _save(fig, path)
