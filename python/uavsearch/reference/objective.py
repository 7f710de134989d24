"""Eq 20-25 in numpy (rollout mode): the yardstick of the objective benchmark."""

from __future__ import annotations

import numpy as np

from .predict import predict_numpy

_STEPS = np.array([(1, 0), (1, 1), (0, 1), (-1, 1), (-1, 0), (-1, -1), (0, -1), (1, -1), (0, 0)])


def _turn_costs(stay_cost: float, start_cost: float) -> np.ndarray:
    """The default C: turn angle / 180 degrees; a step in place costs stay_cost; moving off, start_cost."""
    ang = np.arctan2(_STEPS[:8, 1], _STEPS[:8, 0])
    d = np.abs(ang[:, None] - ang[None, :])
    d = np.minimum(d, 2 * np.pi - d)
    c = np.full((9, 9), stay_cost)
    c[:8, :8] = np.round(d / np.pi * 4) / 4
    c[8, :8] = start_cost
    return c


def objective_numpy(scenario, p, chi, psi, cells, last, controls):
    """J of Eq 25 for ``controls`` (N_U, N_K), all UAVs searching, rollout mode."""
    a, s, m, mp, pl = scenario.area, scenario.sensing, scenario.motion, scenario.maps, scenario.planner
    nx, ny = int(round(a.width / a.l_u)), int(round(a.height / a.l_u))
    gt = int(round(a.l_u / a.l_t))
    h = s.gamma_d // 2
    off = np.arange(-h, h + 1)
    dist = a.l_u * np.hypot(off[:, None], off[None, :])
    pd = np.where(dist < s.d_min, s.p_max,
                  np.where(dist < s.d_max, s.p_min + (s.p_max - s.p_min) * (s.d_max - dist) / (s.d_max - s.d_min), s.p_min))
    kw = dict(cell=a.l_t, l_tmax=m.l_tmax, a_a=m.a_a, delta_a=m.delta_a, a_b=m.a_b, delta_b1=m.delta_b1, delta_b2=m.delta_b2)
    p, chi, psi = p.copy(), chi.copy(), psi.copy()
    rows, cols = np.divmod(np.asarray(cells), nx)
    n_u, n_k = controls.shape
    J = np.zeros(3)
    for q in range(1, n_k + 1):
        step = _STEPS[controls[:, q - 1]]
        cols, rows = cols + step[:, 0], rows + step[:, 1]
        norm = np.linalg.norm(step, axis=1, keepdims=True)
        heads = np.divide(step, norm, out=np.zeros(step.shape), where=norm > 0)
        xy = np.stack([(cols + 0.5) * a.l_u, (rows + 0.5) * a.l_u], axis=1)
        p = np.minimum(predict_numpy(p, xy, heads, **kw), 1.0)  # Eq 10
        w = np.exp(-2 * q / n_k)  # Eq 21
        seen = np.zeros((ny, nx), dtype=bool)
        updates = []
        for i in range(n_u):
            r0, r1 = max(rows[i] - h, 0), min(rows[i] + h + 1, ny)
            c0, c1 = max(cols[i] - h, 0), min(cols[i] + h + 1, nx)
            win_pd = pd[r0 - rows[i] + h:r1 - rows[i] + h, c0 - cols[i] + h:c1 - cols[i] + h]
            fine = p[r0 * gt:r1 * gt, c0 * gt:c1 * gt]
            pd_f = np.kron(win_pd, np.ones((gt, gt)))
            chi_f = np.kron(chi[r0:r1, c0:c1], np.ones((gt, gt)))
            J += w * np.array([np.prod(1 - fine * pd_f), np.prod(1 - fine * (1 - chi_f)),
                               np.prod(1 - psi[r0:r1, c0:c1] * win_pd)])  # Eq 20, 22, 23
            updates.append((r0, r1, c0, c1, win_pd, pd_f))
        for r0, r1, c0, c1, win_pd, pd_f in updates:
            fine = p[r0 * gt:r1 * gt, c0 * gt:c1 * gt]
            # Eq 12 with the reading's likelihood: P(alarm | T) = 1 - (1 - p^D)(1 - b), P(alarm | no T) = b.
            n_in = (r1 - r0) * (c1 - c0)
            b = s.p_false if s.false_alarm == "per_cell" else s.p_false / (
                n_in if s.false_alarm_edge == "inside" else s.gamma_d ** 2)
            hit = 1 - (1 - pd_f) * (1 - b)
            p[r0 * gt:r1 * gt, c0 * gt:c1 * gt] = (1 - hit) * fine / (1 + (b - hit) * fine - b)  # Eq 12
            chi[r0:r1, c0:c1] += win_pd * (1 - chi[r0:r1, c0:c1])  # Eq 14
            psi[r0:r1, c0:c1] *= 1 - win_pd ** (1 / mp.eta_r1)  # Eq 17
            seen[r0:r1, c0:c1] = True
        chi[~seen] *= mp.eta_h  # Eq 15
        psi[~seen] *= mp.eta_r2  # Eq 18
    cost = _turn_costs(pl.stay_cost, pl.start_cost) if not pl.motion_cost else np.asarray(pl.motion_cost)
    prev = np.concatenate([np.asarray(last)[:, None], controls[:, :-1]], axis=1)
    jc = np.sum(np.exp(-2 * np.arange(1, n_k + 1) / n_k) * cost[prev, controls])  # Eq 24
    return (pl.lambda_e * J[0] + pl.lambda_h * J[1] + pl.lambda_r * J[2] + pl.lambda_c * jc) / n_u
