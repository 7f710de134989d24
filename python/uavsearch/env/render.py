"""rgb_array pictures of an env: P(T_rc) as colour, UAVs, their windows and the true targets."""

from __future__ import annotations

import numpy as np

#: Distinct UAV colours (RGB).
UAV_COLOURS = np.array([[230, 25, 75], [60, 180, 75], [255, 225, 25], [0, 130, 200], [245, 130, 48],
                        [145, 30, 180], [70, 240, 240], [240, 50, 230]], dtype=np.uint8)


def _palette(p: np.ndarray) -> np.ndarray:
    """Dark blue (0) to yellow (1), through teal."""
    p = np.clip(p, 0.0, 1.0) ** 0.5
    lo, mid, hi = np.array([20, 20, 60.0]), np.array([30, 150, 140.0]), np.array([250, 230, 40.0])
    a = np.clip(2 * p, 0, 1)[..., None]
    b = np.clip(2 * p - 1, 0, 1)[..., None]
    return ((1 - a) * lo + a * (1 - b) * mid + b * hi).astype(np.uint8)


#: The colour of a masked cell (outside area.boundary or in a no-fly zone).
MASKED = np.array([128, 128, 128], dtype=np.uint8)


def free_cells(scenario) -> np.ndarray | None:
    """The free mission cells of a scenario with a boundary or no-fly zones (None: all free)."""
    if not scenario.area.boundary and not scenario.no_fly:
        return None
    from .. import _core

    return _core.free_mask(scenario.to_json())


def render_world(world, tracking, l_u: float, free: np.ndarray | None = None, scale: int = 8) -> np.ndarray:
    """An (N_y * scale, N_x * scale, 3) uint8 picture, north up: P(T_rc) relative to
    its largest value (dark blue to yellow), masked cells grey (``free``: the
    free cells, None: all), each UAV (a filled square, full when it tracks)
    with its detection window, the true targets (red dots)."""
    ex = world.existence
    ny, nx = ex.shape
    # Colour: P(T_rc) relative to its largest value on the map; masked cells grey.
    colours = _palette(ex / max(float(ex.max()), 1e-6))
    if free is not None:
        colours[~free] = MASKED
    img = np.repeat(np.repeat(colours, scale, axis=0), scale, axis=1)
    half = world.alarms.shape[1] // 2
    for i, cell in enumerate(world.uav_cells):
        r, c = divmod(int(cell), nx)
        col = UAV_COLOURS[i % len(UAV_COLOURS)]
        # The detection window's outline.
        r0, r1 = max(r - half, 0) * scale, min(r + half + 1, ny) * scale - 1
        c0, c1 = max(c - half, 0) * scale, min(c + half + 1, nx) * scale - 1
        img[r0:r1 + 1, [c0, c1]] = col
        img[[r0, r1], c0:c1 + 1] = col
        pad = 1 if tracking[i] is None else 0
        img[r * scale + pad:(r + 1) * scale - pad, c * scale + pad:(c + 1) * scale - pad] = col
    for x, y in world.target_positions:
        r, c = int(y / l_u * scale), int(x / l_u * scale)
        img[max(r - 2, 0):r + 3, max(c - 2, 0):c + 3] = (255, 255, 255)
        img[max(r - 1, 0):r + 2, max(c - 1, 0):c + 2] = (220, 0, 0)
    return np.ascontiguousarray(img[::-1])
