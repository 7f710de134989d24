"""The equation-level API: one function per equation of the paper.

Conventions: functions are vectorised over numpy arrays; units are metres; x
runs along the columns and y along the rows, with row 0 at y = 0; a cell's
index is ``row * n_cols + col``, 0-based (the paper counts from 1). Keyword
defaults are the paper's values, read from the one definition in the core.

Every function computes in the Rust core (``uavsearch._core``); this module
only shapes arrays.
"""

from __future__ import annotations

import numpy as np

from . import _core
from .scenario import Scenario

_P = Scenario.paper()
_A, _M, _S, _MAPS, _G = _P.area, _P.motion, _P.sensing, _P.maps, _P.igafa

__all__ = [
    "detection_probability",
    "evasive_force",
    "step_distribution",
    "diffusion_stencil",
    "predict",
    "bayes_update",
    "alarm_likelihood",
    "certainty_visit",
    "certainty_decay",
    "response_visit",
    "response_decay",
    "cell_existence",
    "influence",
    "gene_location",
    "shift_cell",
]


def _f64(a) -> np.ndarray:
    return np.require(np.asarray(a, dtype=np.float64), requirements="C")


def _i64(a, name: str) -> np.ndarray:
    """Integers as given (Python or numpy), never a float or a boolean truncated to one."""
    arr = np.asarray(a)
    if arr.dtype.kind not in "iu":
        raise _core.ModelError(f"{name}: expected integers (cell indices), got {arr.dtype} {a!r:.60}")
    return arr.astype(np.int64)


def _scalar(a: np.ndarray):
    return a[()] if a.ndim == 0 else a


def _points(a, name: str = "uavs") -> np.ndarray:
    """Points of shape (N, 2) (or one point of shape (2,)); anything else is refused, not reshaped."""
    p = _f64(a)
    if p.ndim == 1 and p.shape == (2,):
        return p.reshape(1, 2)
    if p.ndim != 2 or p.shape[1] != 2:
        raise _core.ModelError(f"{name}: expected shape (N, 2), got {p.shape}")
    return p


def detection_probability(d, *, p_max=_S.p_max, p_min=_S.p_min, d_min=_S.d_min, d_max=_S.d_max):
    """Eq 6: the detection probability p^D at distance ``d`` (metres)."""
    return _scalar(_core.detection_probability(_f64(d), p_max, p_min, d_min, d_max))


def evasive_force(
    target, uavs, headings, *, a_a=_M.a_a, delta_a=_M.delta_a, a_b=_M.a_b, delta_b1=_M.delta_b1, delta_b2=_M.delta_b2
):
    """Eq 1-3: the total virtual evasive force on a target.

    ``target`` has shape (2,) (or (..., 2) for several); ``uavs`` and
    ``headings`` have shape (N, 2). A zero heading means no force B; a UAV at
    distance 0 adds no force; a target exactly on a UAV's forward path takes the
    left-hand perpendicular of the heading as e_ib. Returns shape (2,).
    """
    t = _f64(target)
    if t.shape[-1:] != (2,):
        raise _core.ModelError(f"target: expected shape (2,) or (..., 2), got {t.shape}")
    return _core.evasive_force(t, _points(uavs), _points(headings, "headings"), a_a, delta_a, a_b, delta_b1, delta_b2)


def step_distribution(force, *, l_tmax=_M.l_tmax):
    """Eq 5: ``(shift, sigma)`` of one Gauss-Markov step; ``shift = mu - x``."""
    f = _f64(force)
    if f.shape[-1:] != (2,):
        raise _core.ModelError(f"force: expected shape (2,) or (..., 2), got {f.shape}")
    shift, sigma = _core.step_distribution(f, l_tmax)
    return shift, _scalar(sigma)


def diffusion_stencil(shift, sigma, *, cell=_A.l_t):
    """Eq 8-9: the 3 x 3 diffusion coefficients of one source cell, entry [dy+1, dx+1].

    The cell's mass, spread uniformly over the cell and moved by
    N(shift, sigma^2 I), integrated exactly over each neighbour and renormalised
    over the 3 x 3 neighbourhood.
    """
    s = _f64(shift)
    sg = _f64(sigma)
    if s.shape[-1:] != (2,) or s.shape[:-1] != sg.shape:
        raise _core.ModelError(f"shift: expected shape {sg.shape + (2,)} to match sigma, got {s.shape}")
    return _core.diffusion_stencil(s, sg, cell)


def predict(
    p,
    uavs,
    headings,
    *,
    cell=_A.l_t,
    l_tmax=_M.l_tmax,
    a_a=_M.a_a,
    delta_a=_M.delta_a,
    a_b=_M.a_b,
    delta_b1=_M.delta_b1,
    delta_b2=_M.delta_b2,
):
    """Eq 10 over a whole probability map ``p`` (shape (M_y, M_x)).

    The force is evaluated at each source cell's centre; at the border the
    stencil is renormalised over the cells inside the map, so mass is conserved.
    """
    return _core.predict(
        _f64(p), _points(uavs), _points(headings, "headings"), cell, l_tmax, a_a, delta_a, a_b, delta_b1, delta_b2
    )


def bayes_update(prior, p_d, p_f, alarm):
    """Eq 11 (alarm) and Eq 12 (no alarm); arguments broadcast together."""
    a, b, c, d = np.broadcast_arrays(_f64(prior), _f64(p_d), _f64(p_f), np.asarray(alarm, dtype=bool))
    return _scalar(_core.bayes_update(_f64(a), _f64(b), _f64(c), np.require(d, requirements="C")))


def alarm_likelihood(p_d, p_f=_S.p_false, *, likelihood=_S.likelihood, false_alarm=_S.false_alarm,
                     edge=_S.false_alarm_edge, n_inside=None, n_window=_S.gamma_d ** 2):
    """The likelihood of one reading: ``(P(alarm | target), P(alarm | no target))``.

    ``likelihood="paper"`` (the default): Eq 11-12 as printed, ``(p_d, p_f)``
    with ``p_f`` the filter's p^F. ``"consistent"``: derived from the false-alarm
    model. ``false_alarm="per_uav"``: a UAV raises at most one false alarm a step,
    with probability ``p_f``, in a uniformly drawn cell of its window (``n_inside``
    of ``n_window`` places inside the area; ``edge="lost"`` draws among all
    places), so a cell's false-alarm probability is ``p_f / n``. ``"per_cell"``:
    ``p_f`` per cell. A target raises an alarm with ``p_d``, independently of
    false alarms. Eq 11-12 with these two in place of p^D and p^F are the world's
    map update.
    """
    n_inside = n_window if n_inside is None else int(n_inside)
    return _core.alarm_likelihood(float(p_d), float(p_f), str(likelihood), str(false_alarm), str(edge), n_inside,
                                  int(n_window))


def certainty_visit(chi, p_d):
    """Eq 14: certainty after a UAV's window covers the cell."""
    a, b = np.broadcast_arrays(_f64(chi), _f64(p_d))
    return _scalar(_core.certainty_visit(_f64(a), _f64(b)))


def certainty_decay(chi, *, eta_h=_MAPS.eta_h):
    """Eq 15: certainty of a cell no UAV covers."""
    return _scalar(_core.certainty_decay(_f64(chi), eta_h))


def response_visit(psi, p_d, alarm, *, eta_r1=_MAPS.eta_r1):
    """Eq 16 (alarm) and Eq 17 (no alarm): response after a UAV's window covers the cell."""
    a, b, c = np.broadcast_arrays(_f64(psi), _f64(p_d), np.asarray(alarm, dtype=bool))
    return _scalar(_core.response_visit(_f64(a), _f64(b), np.require(c, requirements="C"), eta_r1))


def response_decay(psi, *, eta_r2=_MAPS.eta_r2):
    """Eq 18: response of a cell no UAV covers."""
    return _scalar(_core.response_decay(_f64(psi), eta_r2))


def cell_existence(p, *, gamma_t=int(round(_A.l_u / _A.l_t))):
    """Eq 7 over a whole fine map: P(T_rc) on the mission grid."""
    return _core.cell_existence(_f64(p), gamma_t)


def influence(q, n_k):
    """Eq 21: omega_IC^q = exp(-2 q / N_K), with q counted from 1."""
    return _scalar(_core.influence(_f64(q), float(n_k)))


def gene_location(xi, t, n_it, n_l, *, a_it=_G.a_it, b_it=_G.b_it):
    """Eq 26-29: the 0-based position of a gene selected by ``xi`` ~ U[0, 1).

    ``t`` is the iteration counter of Table 1 (1..N_IT, as in the paper). The
    paper's 1-based r_t is the returned value plus one.
    """
    return _scalar(_core.gene_location(_f64(xi), float(t), float(n_it), n_l, a_it, b_it))


def shift_cell(a, b, n_x):
    """Eq 38 on 0-based cell indices: ``a`` moved one cell towards ``b``."""
    x, y = np.broadcast_arrays(_i64(a, "a"), _i64(b, "b"))
    return _scalar(_core.shift_cell(np.require(x, requirements="C"), np.require(y, requirements="C"), n_x))
