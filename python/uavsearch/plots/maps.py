"""Pictures of the search information maps.

Every function returns a matplotlib ``Figure`` (made without pyplot: no
backend is chosen here); give ``path`` to save it too.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

SCENARIO_TITLES = {"I": "I: no UAVs", "II": "II: static UAVs", "III": "III: flying UAVs"}


def plot_fig8(result, path: str | Path | None = None, scenario=None, *, axes=None, dpi: int = 110) -> Figure:
    """A 3 x 3 panel (scenario x step) of the predicted probability map, as Fig 8,
    on one colour scale. ``axes`` (3 x len(result.steps)) draws into an existing figure."""
    from ..scenario import Scenario

    a = (scenario or Scenario.paper()).area
    extent = (0, a.width, 0, a.height)
    vmax = max(float(m.max()) for maps in result.maps.values() for m in maps.values())
    if axes is None:
        fig = Figure(figsize=(4.0 * len(result.steps) + 1.4, 12.2), layout="constrained")
        axes = fig.subplots(3, len(result.steps), squeeze=False)
    else:
        axes = np.asarray(axes).reshape(3, len(result.steps))
        fig = axes[0, 0].figure
    image = None
    for i, name in enumerate(("I", "II", "III")):
        for j, k in enumerate(result.steps):
            ax = axes[i, j]
            image = ax.imshow(result.maps[name][k], origin="lower", extent=extent, cmap="viridis", vmin=0, vmax=vmax)
            uavs = result.uavs[name][k]
            if len(uavs):
                ax.scatter(uavs[:, 0], uavs[:, 1], marker="^", s=70, c="red", edgecolors="white", linewidths=0.8)
            ax.set_title(f"{SCENARIO_TITLES[name]}, k = {k}", fontsize=10)
            ax.set_xlabel("x (m)")
            ax.set_ylabel("y (m)")
    fig.colorbar(image, ax=axes, shrink=0.6, label="existence probability p (Eq 10)")
    uav = Line2D([], [], marker="^", ms=9, color="red", mec="white", ls="none", label="UAV")
    # "outside": the layout makes room for the legend, so it is never clipped.
    fig.legend(handles=[uav], loc="outside lower center", frameon=False)
    fig.suptitle("Fig 8: prediction of the probability map (Wang et al. 2023)")
    if path is not None:
        from ..files import save_figure

        save_figure(fig, path, dpi=dpi)
    return fig
