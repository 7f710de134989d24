"""Fig 8: the prediction of the probability map (Eq 10) for the paper's
two-target prior, in three scenarios, at k = 0, 10 and 20.

- I: no UAVs (pure Gauss-Markov diffusion);
- II: the three UAVs of Section 6.2, static (evasive force A only);
- III: the three UAVs flying straight lines across the prior (forces A and B).
  UAV 1 flies north-east, UAV 2 south-east and UAV 3 east, one mission cell a
  step; a UAV that would leave the grid stays (docs/assumptions.md).

Only Eq 10 is applied: no sensing, so the picture isolates the motion model.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .. import model
from ..scenario import Scenario
from ..world import CONTROL_STEPS, STAY, World

STEPS = (0, 10, 20)
#: Scenario III's controls: UAV 1 NE, UAV 2 SE, UAV 3 E (0-based controls).
FLYING_CONTROLS = (1, 7, 0)


@dataclass
class Fig8Result:
    steps: tuple[int, ...]
    #: maps[scenario][k]: the probability map at step k.
    maps: dict[str, dict[int, np.ndarray]] = field(default_factory=dict)
    #: uavs[scenario][k]: UAV positions (N, 2) at step k.
    uavs: dict[str, dict[int, np.ndarray]] = field(default_factory=dict)
    png: Path | None = None


def _fly(cells: list[int], controls, nx: int, ny: int) -> tuple[list[int], list[int]]:
    """Move each UAV one cell by its control, or stay at the border."""
    out, used = [], []
    for cell, u in zip(cells, controls):
        r, c = divmod(cell, nx)
        dc, dr = CONTROL_STEPS[u]
        if 0 <= r + dr < ny and 0 <= c + dc < nx:
            out.append((r + dr) * nx + c + dc)
            used.append(u)
        else:
            out.append(cell)
            used.append(STAY)
    return out, used


def run_fig8(scenario: Scenario | None = None, steps=STEPS) -> Fig8Result:
    s = scenario or Scenario.paper()
    a = s.area
    nx, ny = int(round(a.width / a.l_u)), int(round(a.height / a.l_u))
    p0 = World(s, seed=0).probability  # the prior map (UAVs do not change it)
    centre = lambda cell: ((cell % nx + 0.5) * a.l_u, (cell // nx + 0.5) * a.l_u)  # noqa: E731
    start = [int(u[1] // a.l_u) * nx + int(u[0] // a.l_u) for u in map(s.uav_position, range(s.n_uavs))]
    m = s.motion
    kw = dict(cell=a.l_t, l_tmax=m.l_tmax, a_a=m.a_a, delta_a=m.delta_a, a_b=m.a_b, delta_b1=m.delta_b1, delta_b2=m.delta_b2)
    result = Fig8Result(steps=tuple(steps))
    for name in ("I", "II", "III"):
        p = p0.copy()
        cells = [] if name == "I" else list(start)
        headings = np.zeros((len(cells), 2))
        result.maps[name], result.uavs[name] = {}, {}
        for k in range(max(steps) + 1):
            if k in steps:
                result.maps[name][k] = p.copy()
                result.uavs[name][k] = np.array([centre(c) for c in cells]).reshape(-1, 2)
            if k == max(steps):
                break
            if name == "III":
                cells, used = _fly(cells, FLYING_CONTROLS, nx, ny)
                headings = np.array([CONTROL_STEPS[u] for u in used], dtype=float)
                norms = np.linalg.norm(headings, axis=1, keepdims=True)
                headings = np.divide(headings, norms, out=np.zeros_like(headings), where=norms > 0)
            uavs = np.array([centre(c) for c in cells]).reshape(-1, 2)
            # Eq 10 from the UAVs' positions and headings after their move.
            p = model.predict(p, uavs, headings, **kw)
    return result


def write_fig8(out_dir: str | Path, scenario: Scenario | None = None) -> Fig8Result:
    from ..plots.maps import plot_fig8

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    result = run_fig8(scenario)
    plot_fig8(result, png := out / "fig8.png", scenario or Scenario.paper())
    result.png = png
    return result


def fig8(cfg) -> "Outputs":
    """Fig 8 as an experiment of the registry (no Monte Carlo runs)."""
    from .common import Outputs, markdown_table, write_markdown

    r = write_fig8(cfg.out / "fig8", cfg.scenario("paper"))
    out = Outputs("fig8", files=[r.png])
    rows = [[name, *(f"{float(r.maps[name][k].sum()):.6f}" for k in r.steps)] for name in ("I", "II", "III")]
    out.markdown = markdown_table(["scenario", *[f"mass at k = {k}" for k in r.steps]], rows)
    out.files.append(write_markdown(cfg.out / "fig8" / "fig8.md", "Fig 8: prediction of the probability map",
                                    out.markdown, "Eq 10 conserves the total existence mass in every scenario."))
    return out
