"""A Python planner in a few lines: each searching UAV heads for the most
promising cell near it, P(T_rc) x (1 - chi) (likely and not yet well seen),
one UAV after the other so that two never take one cell.

    uavsearch run paper --method uavsearch.examples.planners:Frontier
"""

from __future__ import annotations

import numpy as np

from ..world import CONTROL_STEPS, STAY


class Frontier:
    name = "frontier"

    def __init__(self, reach: int = 6):
        self.reach = reach

    def plan(self, view):
        score = view.existence * (1.0 - view.certainty)
        ny, nx = score.shape
        cells = [int(c) for c in view.uav_cells]
        out = []
        for uav in view.searching:
            r, c = divmod(cells[uav], nx)
            r0, r1, c0, c1 = max(r - self.reach, 0), min(r + self.reach + 1, ny), max(c - self.reach, 0), min(c + self.reach + 1, nx)
            box = score[r0:r1, c0:c1]
            tr, tc = np.unravel_index(int(np.argmax(box)), box.shape)
            tr, tc = tr + r0, tc + c0
            best, best_d = STAY, None
            for u in view.legal_controls(uav, cells):
                dc, dr = CONTROL_STEPS[u]
                d = (tr - r - dr) ** 2 + (tc - c - dc) ** 2
                if best_d is None or d < best_d:
                    best, best_d = u, d
            dc, dr = CONTROL_STEPS[best]
            cells[uav] = (r + dr) * nx + (c + dc)
            out.append(best)
        return out
