//! Array forms of the equations of Sections 2-3 (and Eq 21, 26-29, 38).
//!
//! Points are flat `[x0, y0, x1, y1, ...]` slices; maps are row-major.

use crate::error::ModelError;
use crate::maps::{self, FineShape};
use crate::model::{self as eq, diffusion};
use crate::scenario::{MotionParams, SensingParams};

fn check_probability(field: &str, v: f64) -> Result<(), ModelError> {
    if (0.0..=1.0).contains(&v) {
        Ok(())
    } else {
        Err(ModelError::range(field, v, "in [0, 1]"))
    }
}

fn check_positive(field: &str, v: f64) -> Result<(), ModelError> {
    if v > 0.0 && v.is_finite() {
        Ok(())
    } else {
        Err(ModelError::range(field, v, "a finite number > 0"))
    }
}

fn check_non_negative(field: &str, v: f64) -> Result<(), ModelError> {
    if v >= 0.0 && v.is_finite() {
        Ok(())
    } else {
        Err(ModelError::range(field, v, "a finite number >= 0"))
    }
}

fn check_same_len(field: &str, got: usize, expected: usize) -> Result<(), ModelError> {
    if got == expected {
        Ok(())
    } else {
        Err(ModelError::shape(field, format!("{expected} values"), format!("{got} values")))
    }
}

fn points(field: &str, flat: &[f64]) -> Result<Vec<[f64; 2]>, ModelError> {
    if flat.len() % 2 != 0 {
        return Err(ModelError::shape(field, "shape (N, 2)", format!("{} values", flat.len())));
    }
    Ok(flat.chunks_exact(2).map(|c| [c[0], c[1]]).collect())
}

/// Eq 6 over an array of distances.
pub fn detection_probability(d: &[f64], p_max: f64, p_min: f64, d_min: f64, d_max: f64) -> Result<Vec<f64>, ModelError> {
    check_probability("p_max", p_max)?;
    check_probability("p_min", p_min)?;
    if p_min > p_max {
        return Err(ModelError::range("p_min", p_min, format!("<= p_max = {p_max}")));
    }
    if !(d_min < d_max) {
        return Err(ModelError::range("d_min", d_min, format!("< d_max = {d_max}")));
    }
    let s = SensingParams { p_max, p_min, d_min, d_max, ..SensingParams::default() };
    Ok(d.iter().map(|&v| eq::detection_probability(v, &s)).collect())
}

/// Evasion parameters of Eq 1-2, checked.
pub fn motion_params(l_tmax: f64, a_a: f64, delta_a: f64, a_b: f64, delta_b1: f64, delta_b2: f64) -> Result<MotionParams, ModelError> {
    check_non_negative("l_tmax", l_tmax)?;
    check_non_negative("a_a", a_a)?;
    check_positive("delta_a", delta_a)?;
    check_non_negative("a_b", a_b)?;
    check_positive("delta_b1", delta_b1)?;
    check_positive("delta_b2", delta_b2)?;
    Ok(MotionParams { l_tmax, a_a, delta_a, a_b, delta_b1, delta_b2, ..MotionParams::default() })
}

/// Eq 1-3 for each of several target positions; returns flat forces.
pub fn evasive_force(targets: &[f64], uavs: &[f64], headings: &[f64], m: &MotionParams) -> Result<Vec<f64>, ModelError> {
    let t = points("target", targets)?;
    let u = points("uavs", uavs)?;
    let h = points("headings", headings)?;
    check_same_len("headings", h.len(), u.len())?;
    Ok(t.iter().flat_map(|&x| eq::evasive_force(x, &u, &h, m)).collect())
}

/// Eq 5 for each of several forces; returns (flat shifts, sigmas).
pub fn step_distribution(forces: &[f64], l_tmax: f64) -> Result<(Vec<f64>, Vec<f64>), ModelError> {
    check_non_negative("l_tmax", l_tmax)?;
    let f = points("force", forces)?;
    let mut shifts = Vec::with_capacity(forces.len());
    let mut sigmas = Vec::with_capacity(f.len());
    for x in f {
        let (s, sigma) = eq::step_distribution(x, l_tmax);
        shifts.extend(s);
        sigmas.push(sigma);
    }
    Ok((shifts, sigmas))
}

/// Eq 8-9 for each (shift, sigma); returns 9 values per stencil, [dy+1][dx+1].
pub fn diffusion_stencil(shifts: &[f64], sigmas: &[f64], cell: f64) -> Result<Vec<f64>, ModelError> {
    check_positive("cell", cell)?;
    let s = points("shift", shifts)?;
    check_same_len("sigma", sigmas.len(), s.len())?;
    let mut out = Vec::with_capacity(9 * s.len());
    for (sh, &sigma) in s.iter().zip(sigmas) {
        check_non_negative("sigma", sigma)?;
        out.extend(diffusion::stencil(*sh, sigma, cell).iter().flatten());
    }
    Ok(out)
}

/// Eq 10 over a whole map.
pub fn predict(p: &[f64], rows: usize, cols: usize, cell: f64, uavs: &[f64], headings: &[f64], m: &MotionParams) -> Result<Vec<f64>, ModelError> {
    check_positive("cell", cell)?;
    check_same_len("p", p.len(), rows * cols)?;
    let u = points("uavs", uavs)?;
    let h = points("headings", headings)?;
    check_same_len("headings", h.len(), u.len())?;
    let mut out = vec![0.0; p.len()];
    maps::predict(p, FineShape { rows, cols, cell }, &u, &h, m, &mut out);
    Ok(out)
}

/// Eq 11-12, elementwise over equal-length arrays.
pub fn bayes_update(prior: &[f64], p_d: &[f64], p_f: &[f64], alarm: &[bool]) -> Result<Vec<f64>, ModelError> {
    let n = prior.len();
    check_same_len("p_d", p_d.len(), n)?;
    check_same_len("p_f", p_f.len(), n)?;
    check_same_len("alarm", alarm.len(), n)?;
    Ok((0..n).map(|i| maps::bayes_update(prior[i], p_d[i], p_f[i], alarm[i])).collect())
}

/// The likelihood of one reading (maps::likelihood): (P(alarm | target),
/// P(alarm | no target)) for detection probability `p_d`, false-alarm
/// probability `p_f` of the model `false_alarm` ("per_uav" | "per_cell") with
/// edge rule `edge` ("inside" | "lost"), in a window with `n_inside` of its
/// `n_window` places inside the area.
pub fn alarm_likelihood(p_d: f64, p_f: f64, false_alarm: &str, edge: &str, n_inside: usize, n_window: usize) -> Result<(f64, f64), ModelError> {
    use crate::scenario::{FalseAlarmEdge, FalseAlarmModel};
    check_probability("p_d", p_d)?;
    check_probability("p_f", p_f)?;
    let model = match false_alarm {
        "per_uav" => FalseAlarmModel::PerUav,
        "per_cell" => FalseAlarmModel::PerCell,
        other => return Err(ModelError::range("false_alarm", format!("{other:?}"), "\"per_uav\" or \"per_cell\"")),
    };
    let edge = match edge {
        "inside" => FalseAlarmEdge::Inside,
        "lost" => FalseAlarmEdge::Lost,
        other => return Err(ModelError::range("edge", format!("{other:?}"), "\"inside\" or \"lost\"")),
    };
    if n_window == 0 || n_inside == 0 || n_inside > n_window {
        return Err(ModelError::range("n_inside", n_inside, format!("an integer in [1, n_window = {n_window}], n_window >= 1")));
    }
    let l = maps::likelihood(p_d, maps::cell_false_alarm(p_f, model, edge, n_inside, n_window));
    Ok((l.hit, l.false_alarm))
}

/// Eq 14, elementwise.
pub fn certainty_visit(chi: &[f64], p_d: &[f64]) -> Result<Vec<f64>, ModelError> {
    check_same_len("p_d", p_d.len(), chi.len())?;
    Ok(chi.iter().zip(p_d).map(|(&c, &p)| maps::certainty_visit(c, p)).collect())
}

/// Eq 16-17, elementwise.
pub fn response_visit(psi: &[f64], p_d: &[f64], alarm: &[bool], eta_r1: f64) -> Result<Vec<f64>, ModelError> {
    check_same_len("p_d", p_d.len(), psi.len())?;
    check_same_len("alarm", alarm.len(), psi.len())?;
    if !(eta_r1 > 0.0 && eta_r1 <= 1.0) {
        return Err(ModelError::range("eta_r1", eta_r1, "in (0, 1]"));
    }
    Ok((0..psi.len()).map(|i| maps::response_visit(psi[i], p_d[i], alarm[i], eta_r1)).collect())
}

/// Eq 7 over a whole fine map; returns the mission-grid map (rows / gamma_t, cols / gamma_t).
pub fn cell_existence(p: &[f64], rows: usize, cols: usize, gamma_t: usize) -> Result<Vec<f64>, ModelError> {
    check_same_len("p", p.len(), rows * cols)?;
    if gamma_t == 0 || rows % gamma_t != 0 || cols % gamma_t != 0 {
        return Err(ModelError::range(
            "gamma_t",
            gamma_t,
            format!("an integer >= 1 that divides the map's shape ({rows}, {cols})"),
        ));
    }
    Ok(maps::cell_existence(p, rows, cols, gamma_t))
}

/// Eq 21, elementwise over q.
pub fn influence(q: &[f64], n_k: f64) -> Result<Vec<f64>, ModelError> {
    check_positive("n_k", n_k)?;
    Ok(q.iter().map(|&v| crate::objective::influence(v, n_k)).collect())
}

/// Eq 26-29, elementwise over xi; 0-based positions.
pub fn gene_location(xi: &[f64], t: f64, n_it: f64, n_l: usize, a_it: f64, b_it: f64) -> Result<Vec<usize>, ModelError> {
    check_positive("n_it", n_it)?;
    if n_l == 0 {
        return Err(ModelError::range("n_l", n_l, "an integer >= 1"));
    }
    if !(t >= 0.0 && t <= n_it) {
        return Err(ModelError::range("t", t, format!("in [0, n_it = {n_it}]")));
    }
    for &x in xi {
        if !(0.0..1.0).contains(&x) {
            return Err(ModelError::range("xi", x, "in [0, 1)"));
        }
    }
    Ok(xi.iter().map(|&x| crate::optim::gene_location(x, t, n_it, n_l, a_it, b_it)).collect())
}

/// Eq 38, elementwise over equal-length arrays of 0-based cells.
pub fn shift_cell(a: &[i64], b: &[i64], n_x: i64) -> Result<Vec<i64>, ModelError> {
    if n_x < 1 {
        return Err(ModelError::range("n_x", n_x, "an integer >= 1"));
    }
    check_same_len("b", b.len(), a.len())?;
    let mut out = Vec::with_capacity(a.len());
    for (&x, &y) in a.iter().zip(b) {
        if x < 0 || y < 0 {
            return Err(ModelError::range(if x < 0 { "a" } else { "b" }, x.min(y), "a 0-based cell index >= 0"));
        }
        out.push(crate::encoding::shift_cell(x as usize, y as usize, n_x as usize) as i64);
    }
    Ok(out)
}
