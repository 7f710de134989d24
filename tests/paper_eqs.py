"""Direct numpy transcriptions of the paper's equations, written for the tests.

Each function follows the text of Wang et al. (2023) as literally as possible,
with loops where the paper sums, so that the Rust core is checked against an
independent reading of the equations. Indices here are 0-based.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import quad
from scipy.special import ndtr



def eq6(d, p_max=0.95, p_min=0.2, d_min=100.0, d_max=400.0):
    if d < d_min:
        return p_max
    if d < d_max:
        return p_min + (p_max - p_min) * (d_max - d) / (d_max - d_min)
    return p_min


def eq1_3(target, uavs, headings, a_a=1.0, delta_a=600.0, a_b=0.8, delta_b1=500.0, delta_b2=300.0):
    """Sum over UAVs of F_ia (Eq 1) and F_ib (Eq 2)."""
    F = np.zeros(2)
    for u, h in zip(np.asarray(uavs, float).reshape(-1, 2), np.asarray(headings, float).reshape(-1, 2)):
        r = np.asarray(target, float) - u
        d_ia = np.linalg.norm(r)
        if d_ia == 0:
            continue
        e_ia = r / d_ia
        F += a_a * math.exp(-3 * d_ia / delta_a) * e_ia
        if np.linalg.norm(h) == 0:
            continue
        e_i = h / np.linalg.norm(h)
        # "Ahead" (e_ia . e_i > 0) with a margin against rounding: lattice cells
        # lie exactly abeam of diagonal headings.
        if float(r[0]) * float(e_i[0]) + float(r[1]) * float(e_i[1]) <= 1e-12 * d_ia:
            continue
        perp = r - (r @ e_i) * e_i
        d_ib = np.linalg.norm(perp)
        if d_ib <= 1e-12 * d_ia:
            e_ib, d_ib = np.array([-e_i[1], e_i[0]]), 0.0
        else:
            e_ib = perp / d_ib
        F += a_b * math.exp(-(3 * d_ia / delta_b1 + 3 * d_ib / delta_b2)) * e_ib
    return F


def eq5(F, l_tmax=40.0):
    n = np.linalg.norm(F)
    w = math.tanh(n)
    shift = np.zeros(2) if n == 0 else l_tmax * w * np.asarray(F) / n
    return shift, (1 - w) * l_tmax / 3


def _axis_eq8(s, sigma, L):
    """Mass moved from a uniform source cell [-L/2, L/2] by N(s, sigma^2) into
    the cells at offsets -1, 0, 1 (Eq 8 along one axis), by quadrature over the source."""
    out = []
    for dx in (-1, 0, 1):
        a, b = (dx - 0.5) * L, (dx + 0.5) * L
        if sigma > 0:
            f = lambda x: ndtr((b - x - s) / sigma) - ndtr((a - x - s) / sigma)  # noqa: E731
            # The integrand steps (over a few sigma) where the source point
            # crosses a cell edge: integrate piecewise around those places.
            cuts = {-0.5 * L, 0.5 * L}
            for e in (a - s, b - s):
                cuts.update(e + k * sigma for k in (-12, -6, -3, -1, 0, 1, 3, 6, 12))
            cuts = sorted(v for v in cuts if -0.5 * L <= v <= 0.5 * L)
            val = sum(quad(f, lo, hi, epsabs=1e-15, epsrel=1e-12, limit=200)[0] for lo, hi in zip(cuts, cuts[1:]))
            out.append(val / L)
        else:
            # No spread: the overlap of the shifted source cell with the target cell.
            out.append(max(0.0, min(b, s + 0.5 * L) - max(a, s - 0.5 * L)) / L)
    return np.array(out)


def eq8_9(shift, sigma, L):
    """The 3 x 3 diffusion coefficients, renormalised to 1 over the neighbourhood."""
    wx, wy = _axis_eq8(shift[0], sigma, L), _axis_eq8(shift[1], sigma, L)
    phi = np.outer(wy, wx)
    return phi / phi.sum()


def eq10(p, uavs, headings, cell=50.0, l_tmax=40.0, **force_kw):
    """p^-(m, n) = sum_rc Phi_rc^mn p_rc, with the stencil renormalised inside the map.

    The renormalisation is per axis (the stencil is a product of the two axes'
    weights). Where an axis's weight inside the map is zero (a saturated step
    of exactly L_Tmax = L_T pointing out of the map), that axis keeps the mass
    in place: the limit of steps just shorter, and what reflection at the
    border gives."""
    rows, cols = p.shape
    out = np.zeros_like(p)
    for r in range(rows):
        for c in range(cols):
            centre = np.array([(c + 0.5) * cell, (r + 0.5) * cell])
            shift, sigma = eq5(eq1_3(centre, uavs, headings, **force_kw), l_tmax)
            w = []
            for k, (i, n) in enumerate(((c, cols), (r, rows))):
                a = _axis_eq8(shift[k], sigma, cell) * np.array([i > 0, True, i + 1 < n])
                w.append(a / a.sum() if a.sum() > 0 else np.array([0.0, 1.0, 0.0]))
            phi = np.outer(w[1], w[0])
            for dy in range(3):
                for dx in range(3):
                    if phi[dy, dx] > 0:
                        out[r + dy - 1, c + dx - 1] += phi[dy, dx] * p[r, c]
    return out


def eq7(p, gamma_t):
    rows, cols = p.shape
    out = np.ones((rows // gamma_t, cols // gamma_t))
    for m in range(rows):
        for n in range(cols):
            out[m // gamma_t, n // gamma_t] *= 1 - p[m, n]
    return 1 - out


def eq11(p, p_d, p_f):
    return p_d * p / ((p_d - p_f) * p + p_f)


def eq12(p, p_d, p_f):
    return (1 - p_d) * p / (1 + (p_f - p_d) * p - p_f)


def eq14(chi, p_d):
    return chi + p_d * (1 - chi)


def eq16(psi, p_d, eta_r1):
    return psi + p_d**eta_r1 * (1 - psi)


def eq17(psi, p_d, eta_r1):
    return (1 - p_d ** (1 / eta_r1)) * psi


def eq21(q, n_k):
    return math.exp(-2 * q / n_k)


def eq26_29(xi, t, n_it, n_l, a_it=1.0, b_it=1.0):
    """The paper's 1-based r_t."""
    c_t = a_it * math.exp(b_it * (t / n_it - 1))
    y = -1 / c_t * math.log(1 - (1 - math.exp(-c_t)) * xi)
    return math.floor(n_l * y) + 1


def eq38(p_a, p_b, n_x):
    """On the paper's 1-based indices."""
    sgn = lambda v: (v > 0) - (v < 0)  # noqa: E731
    return p_a + sgn((p_b - 1) % n_x - (p_a - 1) % n_x) + n_x * sgn((p_b - 1) // n_x - (p_a - 1) // n_x)


# --- Section 4.2: the objective (Eq 20-25) -------------------------------------

STEPS = [(1, 0), (1, 1), (0, 1), (-1, 1), (-1, 0), (-1, -1), (0, -1), (1, -1), (0, 0)]  # (d_col, d_row), 0-based


def heading(u):
    dc, dr = STEPS[u]
    n = math.hypot(dc, dr)
    return np.zeros(2) if n == 0 else np.array([dc, dr]) / n


def turn_cost(m, n, stay_cost=0.25, start_cost=0.0):
    """The default motion-cost matrix C: the turn angle / 180 degrees; a step in place
    (stop or stay again) costs stay_cost; moving off after a stay costs start_cost."""
    if n == 8:
        return stay_cost
    if m == 8:
        return start_cost
    ang = abs(math.atan2(STEPS[m][1], STEPS[m][0]) - math.atan2(STEPS[n][1], STEPS[n][0]))
    ang = min(ang, 2 * math.pi - ang)
    return round(ang / math.pi * 4) / 4


def window(cell, nx, ny, gamma_d=5, l_u=100.0, **eq6_args):
    """The window's cells and their p^D (Eq 6 with ``eq6_args``: a UAV's own p_max, p_min, d_min, d_max)."""
    r0, c0 = divmod(cell, nx)
    h = gamma_d // 2
    for dr in range(-h, h + 1):
        for dc in range(-h, h + 1):
            r, c = r0 + dr, c0 + dc
            if 0 <= r < ny and 0 <= c < nx:
                yield r * nx + c, eq6(l_u * math.hypot(dr, dc), **eq6_args)


def cell_false_alarm(p_f, n_inside, n_window=25, model="per_uav", edge="inside"):
    """P(alarm | no target) of one reading: p^F per cell, or p^F spread over the window."""
    if model == "per_cell":
        return p_f
    return p_f / (n_inside if edge == "inside" else n_window)


def alarm_likelihood(p_d, b):
    """(P(alarm | target), P(alarm | no target)): detection or an independent false alarm."""
    return 1 - (1 - p_d) * (1 - b), b


def reading(p_d, p_f, n_inside, n_window=25, likelihood="paper", model="per_uav", edge="inside"):
    """(P(alarm | T), P(alarm | no T)) the filter takes: Eq 11-12 as printed, p^D and p^F
    ("paper"), or the likelihood derived from the false-alarm model ("consistent")."""
    if likelihood == "paper":
        return p_d, p_f
    return alarm_likelihood(p_d, cell_false_alarm(p_f, n_inside, n_window, model=model, edge=edge))


def objective(p, chi, psi, cells, last, searching, controls, mode, *, nx, ny, gt=2, l_u=100.0, p_f=0.01,
              eta_h=0.95, eta_r1=0.67, eta_r2=0.9, lam=(1.0, 0.5, 0.8, 0.1), false_alarm="per_uav",
              likelihood="paper", sensors=None):
    """J of Eq 25 for a plan `controls[s][q]`, with the virtual search of Section 4.2
    (no target found): Eq 12, 14, 17 in the windows, Eq 13, 15, 18 elsewhere.

    rollout: each step, Eq 10 from the candidate's own UAV positions and headings.
    shared: Eq 10 from UAVs holding their cells, with the candidate's no-detection
    evidence applied as odds factors (1 - P(alarm | T)) / (1 - P(alarm | no T)) on the shared map.
    Eq 12 takes the reading's likelihood (p^D -> P(alarm | T), p^F -> P(alarm | no T)).
    ``sensors[i]`` (UAVs that differ): UAV i's own gamma_d, Eq 6 (p_max, p_min, d_min, d_max) and p_f.
    """
    own = lambda i: dict((sensors or {}).get(i, {}))  # noqa: E731
    gamma = lambda i: own(i).get("gamma_d", 5)  # noqa: E731
    pf = lambda i: own(i).get("p_f", p_f)  # noqa: E731
    eq6_of = lambda i: {k: v for k, v in own(i).items() if k in ("p_max", "p_min", "d_min", "d_max")}  # noqa: E731
    K = len(controls[0])
    fine = lambda c: [(c // nx * gt + a) * nx * gt + c % nx * gt + b for a in range(gt) for b in range(gt)]  # noqa: E731
    centre = lambda c: np.array([(c % nx + 0.5) * l_u, (c // nx + 0.5) * l_u])  # noqa: E731
    p, chi, psi = p.copy().ravel(), chi.copy().ravel(), psi.copy().ravel()
    shape = (ny * gt, nx * gt)
    cells = list(cells)
    hold = [centre(c) for c in cells]
    heads = [np.zeros(2) for _ in cells]
    base = p.copy()
    factor = np.ones(nx * ny)
    JE = JH = JR = 0.0
    for q in range(1, K + 1):
        for s, i in enumerate(searching):
            u = controls[s][q - 1]
            dc, dr = STEPS[u]
            cells[i] += dr * nx + dc
            heads[i] = heading(u)
        xy = [centre(c) for c in cells]
        if mode == "rollout":
            p = np.minimum(eq10(p.reshape(shape), xy, heads, cell=l_u / gt).ravel(), 1.0)
            p_minus = p
        else:
            # The shared prediction: every UAV holds its cell (no driving plan).
            base = np.minimum(eq10(base.reshape(shape), hold, [np.zeros(2)] * len(cells), cell=l_u / gt).ravel(), 1.0)
            p_minus = base.copy()
            for c in range(nx * ny):
                if factor[c] != 1.0:
                    for f in fine(c):
                        o = factor[c] * base[f] / (1 - base[f])
                        p_minus[f] = o / (1 + o)
        w = eq21(q, K)
        for i in searching:
            e = h = r = 1.0
            for c, pd in window(cells[i], nx, ny, gamma_d=gamma(i), l_u=l_u, **eq6_of(i)):
                for f in fine(c):
                    e *= 1 - p_minus[f] * pd  # Eq 20
                    h *= 1 - p_minus[f] * (1 - chi[c])  # Eq 22
                r *= 1 - psi[c] * pd  # Eq 23
            JE, JH, JR = JE + w * e, JH + w * h, JR + w * r
        seen = np.zeros(nx * ny, dtype=bool)
        for i in searching:
            win = list(window(cells[i], nx, ny, gamma_d=gamma(i), l_u=l_u, **eq6_of(i)))
            for c, pd in win:
                seen[c] = True
                hit, b = reading(pd, pf(i), len(win), gamma(i) ** 2, likelihood=likelihood, model=false_alarm)
                if mode == "rollout":
                    for f in fine(c):
                        p[f] = eq12(p[f], hit, b)
                else:
                    factor[c] *= (1 - hit) / (1 - b)
                chi[c] = eq14(chi[c], pd)
                psi[c] = (1 - pd ** (1 / eta_r1)) * psi[c]
        chi[~seen] *= eta_h
        psi[~seen] *= eta_r2
    # Eq 24.
    JC = 0.0
    for s, i in enumerate(searching):
        prev = last[i]
        for q in range(K):
            JC += eq21(q + 1, K) * turn_cost(prev, controls[s][q])
            prev = controls[s][q]
    le, lh, lr, lc = lam
    return (le * JE + lh * JH + lr * JR + lc * JC) / len(searching)
