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

/// Every value of an array in its domain; the error names the element.
fn check_each(field: &str, values: &[f64], ok: impl Fn(f64) -> bool, allowed: &str) -> Result<(), ModelError> {
    match values.iter().position(|&v| !ok(v)) {
        None => Ok(()),
        Some(i) if values.len() == 1 => Err(ModelError::range(field, values[i], allowed)),
        Some(i) => Err(ModelError::range(format!("{field}[{i}]"), values[i], allowed)),
    }
}

fn unit(v: f64) -> bool {
    (0.0..=1.0).contains(&v)
}

fn check_unit_array(field: &str, values: &[f64]) -> Result<(), ModelError> {
    check_each(field, values, unit, "in [0, 1]")
}

fn check_finite_array(field: &str, values: &[f64]) -> Result<(), ModelError> {
    check_each(field, values, f64::is_finite, "a finite number")
}

fn check_amplitude(field: &str, v: f64) -> Result<(), ModelError> {
    use crate::scenario::limits::MAX_FORCE_AMPLITUDE;
    if (0.0..=MAX_FORCE_AMPLITUDE).contains(&v) {
        Ok(())
    } else {
        Err(ModelError::range(field, v, format!("in [0, {MAX_FORCE_AMPLITUDE:e}] (Eq 5 saturates from |F| = 19)")))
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
    check_non_negative("d_min", d_min)?;
    if !(d_min < d_max && d_max.is_finite()) {
        return Err(ModelError::range("d_min", d_min, format!("< d_max = {d_max} (both finite)")));
    }
    check_each("d", d, |v| v >= 0.0 && v.is_finite(), "a finite distance >= 0, metres")?;
    let s = SensingParams { p_max, p_min, d_min, d_max, ..SensingParams::default() };
    Ok(d.iter().map(|&v| eq::detection_probability(v, &s)).collect())
}

/// Evasion parameters of Eq 1-2, checked.
pub fn motion_params(l_tmax: f64, a_a: f64, delta_a: f64, a_b: f64, delta_b1: f64, delta_b2: f64) -> Result<MotionParams, ModelError> {
    check_non_negative("l_tmax", l_tmax)?;
    check_amplitude("a_a", a_a)?;
    check_positive("delta_a", delta_a)?;
    check_amplitude("a_b", a_b)?;
    check_positive("delta_b1", delta_b1)?;
    check_positive("delta_b2", delta_b2)?;
    Ok(MotionParams { l_tmax, a_a, delta_a, a_b, delta_b1, delta_b2, ..MotionParams::default() })
}

/// Eq 1-3 for each of several target positions; returns flat forces.
pub fn evasive_force(targets: &[f64], uavs: &[f64], headings: &[f64], m: &MotionParams) -> Result<Vec<f64>, ModelError> {
    let t = points("target", targets)?;
    let u = points("uavs", uavs)?;
    let h = points("headings", headings)?;
    check_finite_array("target", targets)?;
    check_finite_array("uavs", uavs)?;
    check_finite_array("headings", headings)?;
    check_same_len("headings", h.len(), u.len())?;
    Ok(t.iter().flat_map(|&x| eq::evasive_force(x, &u, &h, m)).collect())
}

/// Eq 5 for each of several forces; returns (flat shifts, sigmas).
pub fn step_distribution(forces: &[f64], l_tmax: f64) -> Result<(Vec<f64>, Vec<f64>), ModelError> {
    check_non_negative("l_tmax", l_tmax)?;
    let f = points("force", forces)?;
    check_finite_array("force", forces)?;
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
    check_finite_array("shift", shifts)?;
    check_each("sigma", sigmas, |v| v >= 0.0 && v.is_finite(), "a finite number >= 0")?;
    for (i, (sh, &sigma)) in s.iter().zip(sigmas).enumerate() {
        // Eq 5 with L_Tmax <= L_T gives |shift| + 3 sigma <= L_T: the 3 x 3
        // neighbourhood of Eq 9 then holds the step. Beyond it Eq 9 would
        // renormalise away the mass that left the neighbourhood.
        let reach = sh[0].abs().max(sh[1].abs()) + 3.0 * sigma;
        if reach > cell * (1.0 + 1e-9) {
            let name = if s.len() == 1 { "shift".to_string() } else { format!("shift[{i}]") };
            return Err(ModelError::range(
                name,
                format!("[{}, {}] with sigma = {sigma}", sh[0], sh[1]),
                format!("max(|shift_x|, |shift_y|) + 3 sigma <= cell = {cell} (a step stays within one cell, Eq 5 and 9)"),
            ));
        }
        out.extend(diffusion::stencil(*sh, sigma, cell).iter().flatten());
    }
    Ok(out)
}

/// Eq 10 over a whole map.
pub fn predict(p: &[f64], rows: usize, cols: usize, cell: f64, uavs: &[f64], headings: &[f64], m: &MotionParams) -> Result<Vec<f64>, ModelError> {
    check_positive("cell", cell)?;
    check_same_len("p", p.len(), rows * cols)?;
    if m.l_tmax > cell {
        return Err(ModelError::range("l_tmax", m.l_tmax, format!("<= cell = {cell} (a target moves at most one cell a step, Eq 9)")));
    }
    check_unit_array("p", p)?;
    let u = points("uavs", uavs)?;
    let h = points("headings", headings)?;
    check_finite_array("uavs", uavs)?;
    check_finite_array("headings", headings)?;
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
    check_unit_array("prior", prior)?;
    check_unit_array("p_d", p_d)?;
    check_unit_array("p_f", p_f)?;
    Ok((0..n).map(|i| maps::bayes_update(prior[i], p_d[i], p_f[i], alarm[i])).collect())
}

/// The likelihood of one reading (maps::likelihood): (P(alarm | target),
/// P(alarm | no target)) for detection probability `p_d` under the filter
/// `likelihood` ("paper": Eq 11-12 as printed, `p_f` is the filter's p^F;
/// "consistent": derived from false-alarm probability `p_f` of the model
/// `false_alarm` ("per_uav" | "per_cell") with edge rule `edge` ("inside" |
/// "lost"), in a window with `n_inside` of its `n_window` places inside the area).
#[allow(clippy::too_many_arguments)]
pub fn alarm_likelihood(
    p_d: f64,
    p_f: f64,
    likelihood: &str,
    false_alarm: &str,
    edge: &str,
    n_inside: usize,
    n_window: usize,
) -> Result<(f64, f64), ModelError> {
    use crate::scenario::{FalseAlarmEdge, FalseAlarmModel, LikelihoodModel};
    check_probability("p_d", p_d)?;
    check_probability("p_f", p_f)?;
    let lik = match likelihood {
        "paper" => LikelihoodModel::Paper,
        "consistent" => LikelihoodModel::Consistent,
        other => return Err(ModelError::range("likelihood", format!("{other:?}"), "\"paper\" or \"consistent\"")),
    };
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
    let l = match lik {
        LikelihoodModel::Paper => maps::paper_likelihood(p_d, p_f),
        LikelihoodModel::Consistent => maps::likelihood(p_d, maps::cell_false_alarm(p_f, model, edge, n_inside, n_window)),
    };
    Ok((l.hit, l.false_alarm))
}

/// Eq 14, elementwise.
pub fn certainty_visit(chi: &[f64], p_d: &[f64]) -> Result<Vec<f64>, ModelError> {
    check_same_len("p_d", p_d.len(), chi.len())?;
    check_unit_array("chi", chi)?;
    check_unit_array("p_d", p_d)?;
    Ok(chi.iter().zip(p_d).map(|(&c, &p)| maps::certainty_visit(c, p)).collect())
}

/// Eq 16-17, elementwise.
pub fn response_visit(psi: &[f64], p_d: &[f64], alarm: &[bool], eta_r1: f64) -> Result<Vec<f64>, ModelError> {
    check_same_len("p_d", p_d.len(), psi.len())?;
    check_same_len("alarm", alarm.len(), psi.len())?;
    if !(eta_r1 > 0.0 && eta_r1 <= 1.0) {
        return Err(ModelError::range("eta_r1", eta_r1, "in (0, 1]"));
    }
    check_unit_array("psi", psi)?;
    check_unit_array("p_d", p_d)?;
    Ok((0..psi.len()).map(|i| maps::response_visit(psi[i], p_d[i], alarm[i], eta_r1)).collect())
}

/// Eq 15, elementwise.
pub fn certainty_decay(chi: &[f64], eta_h: f64) -> Result<Vec<f64>, ModelError> {
    check_probability("eta_h", eta_h)?;
    check_unit_array("chi", chi)?;
    Ok(chi.iter().map(|&c| maps::certainty_decay(c, eta_h)).collect())
}

/// Eq 18, elementwise.
pub fn response_decay(psi: &[f64], eta_r2: f64) -> Result<Vec<f64>, ModelError> {
    check_probability("eta_r2", eta_r2)?;
    check_unit_array("psi", psi)?;
    Ok(psi.iter().map(|&c| maps::response_decay(c, eta_r2)).collect())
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
    check_unit_array("p", p)?;
    Ok(maps::cell_existence(p, rows, cols, gamma_t))
}

/// Eq 21, elementwise over q.
pub fn influence(q: &[f64], n_k: f64) -> Result<Vec<f64>, ModelError> {
    check_positive("n_k", n_k)?;
    check_each("q", q, |v| v >= 0.0 && v.is_finite(), "a finite step index >= 0 (Eq 21 counts q from 1)")?;
    Ok(q.iter().map(|&v| crate::objective::influence(v, n_k)).collect())
}

/// Eq 26-29, elementwise over xi; 0-based positions.
pub fn gene_location(xi: &[f64], t: f64, n_it: f64, n_l: usize, a_it: f64, b_it: f64) -> Result<Vec<usize>, ModelError> {
    use crate::scenario::limits::{N_IT, N_L};
    if !(n_it >= 1.0 && n_it <= N_IT.hi as f64) {
        return Err(ModelError::range("n_it", n_it, format!("in [1, {}]", N_IT.hi)));
    }
    if n_l < N_L.lo as usize || n_l > N_L.hi as usize {
        return Err(ModelError::range("n_l", n_l, N_L.allowed()));
    }
    if !(0.0..=MAX_A_IT).contains(&a_it) {
        return Err(ModelError::range("a_it", a_it, format!("in [0, {MAX_A_IT:e}]")));
    }
    if !(b_it.abs() <= MAX_B_IT) {
        return Err(ModelError::range("b_it", b_it, format!("in [-{MAX_B_IT}, {MAX_B_IT}]")));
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

/// The bounds of A_IT and B_IT (Eq 27), shared with the scenario's validation.
pub use crate::scenario::limits::{MAX_A_IT, MAX_B_IT};

/// Eq 38, elementwise over equal-length arrays of 0-based cells.
pub fn shift_cell(a: &[i64], b: &[i64], n_x: i64) -> Result<Vec<i64>, ModelError> {
    const MAX_NX: i64 = 1_000_000_000;
    const MAX_CELL: i64 = 1_000_000_000_000_000;
    if !(1..=MAX_NX).contains(&n_x) {
        return Err(ModelError::range("n_x", n_x, format!("an integer in [1, {MAX_NX}]")));
    }
    if let Some((name, v)) = a.iter().map(|&v| ("a", v)).chain(b.iter().map(|&v| ("b", v))).find(|&(_, v)| v > MAX_CELL) {
        return Err(ModelError::range(name, v, format!("a 0-based cell index <= {MAX_CELL}")));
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
