//! Validation of a scenario. Every check names its field and the allowed range.

use super::limits::{self, MAX_FINE_CELLS, MAX_FORCE_AMPLITUDE, MAX_MASKED_CELLS, MAX_NO_FLY};
use super::{Prior, Scenario};
use crate::error::ScenarioError;

/// Relative tolerance for "a whole number of cells".
const WHOLE_TOL: f64 = 1e-9;

fn finite(field: &str, v: f64) -> Result<(), ScenarioError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(ScenarioError::range(field, v, "a finite number"))
    }
}

fn positive(field: &str, v: f64) -> Result<(), ScenarioError> {
    finite(field, v)?;
    if v > 0.0 {
        Ok(())
    } else {
        Err(ScenarioError::range(field, v, "> 0"))
    }
}

/// The largest `maps.force_cutoff`: a force of 0.1 still moves a target 4% of L_Tmax.
const MAX_FORCE_CUTOFF: f64 = 0.1;

fn non_negative(field: &str, v: f64) -> Result<(), ScenarioError> {
    finite(field, v)?;
    if v >= 0.0 {
        Ok(())
    } else {
        Err(ScenarioError::range(field, v, ">= 0"))
    }
}

fn amplitude(field: &str, v: f64) -> Result<(), ScenarioError> {
    if (0.0..=MAX_FORCE_AMPLITUDE).contains(&v) {
        Ok(())
    } else {
        Err(ScenarioError::range(field, v, format!("in [0, {MAX_FORCE_AMPLITUDE:e}] (Eq 5 saturates from |F| = 19)")))
    }
}

fn probability(field: &str, v: f64) -> Result<(), ScenarioError> {
    if (0.0..=1.0).contains(&v) {
        Ok(())
    } else {
        Err(ScenarioError::range(field, v, "in [0, 1]"))
    }
}

fn open_unit(field: &str, v: f64) -> Result<(), ScenarioError> {
    if v > 0.0 && v <= 1.0 {
        Ok(())
    } else {
        Err(ScenarioError::range(field, v, "in (0, 1]"))
    }
}

/// `num / den` must be a whole number >= 1.
fn whole_ratio(field: &str, num: f64, den: f64, what: &str) -> Result<usize, ScenarioError> {
    let r = num / den;
    let n = r.round();
    if !(n <= MAX_FINE_CELLS) {
        return Err(ScenarioError::inconsistent(
            field,
            format!("{num} m is {r:e} {what} ({den:e} m each): at most {MAX_FINE_CELLS:e} cells are allowed"),
        ));
    }
    if n < 1.0 || (r - n).abs() > WHOLE_TOL * r.max(1.0) {
        return Err(ScenarioError::inconsistent(
            field,
            format!("{num} is not a whole number of {what} ({den} m each): the ratio is {r}"),
        ));
    }
    Ok(n as usize)
}

fn lon_lat(field: &str, v: [f64; 2]) -> Result<(), ScenarioError> {
    if !(-180.0..=180.0).contains(&v[0]) {
        return Err(ScenarioError::range(format!("{field}[0]"), v[0], "a longitude in [-180, 180] degrees"));
    }
    if !(-90.0..=90.0).contains(&v[1]) {
        return Err(ScenarioError::range(format!("{field}[1]"), v[1], "a latitude in [-90, 90] degrees"));
    }
    Ok(())
}

pub(super) fn validate(s: &Scenario) -> Result<(), ScenarioError> {
    let a = &s.area;
    if let Some(g) = &a.geo {
        lon_lat("area.geo.centre", g.centre)?;
        lon_lat("area.geo.origin", g.origin)?;
    }
    positive("area.width", a.width)?;
    positive("area.height", a.height)?;
    positive("area.l_u", a.l_u)?;
    positive("area.l_t", a.l_t)?;
    let nx = whole_ratio("area.width", a.width, a.l_u, "mission cells (area.l_u)")?;
    let ny = whole_ratio("area.height", a.height, a.l_u, "mission cells (area.l_u)")?;
    let gt = whole_ratio("area.l_u", a.l_u, a.l_t, "probability cells (area.l_t)")?;
    let fine = (nx as f64) * (ny as f64) * (gt as f64).powi(2);
    if fine > MAX_FINE_CELLS {
        return Err(ScenarioError::inconsistent(
            "area",
            format!("{} x {} m at area.l_t = {} m is {fine:e} probability cells: at most {MAX_FINE_CELLS:e} are allowed", a.width, a.height, a.l_t),
        ));
    }

    let m = &s.motion;
    non_negative("motion.l_tmax", m.l_tmax)?;
    if m.l_tmax > a.l_t {
        return Err(ScenarioError::range(
            "motion.l_tmax",
            m.l_tmax,
            format!("<= area.l_t = {} (a target moves at most one probability cell a step, Eq 9)", a.l_t),
        ));
    }
    amplitude("motion.a_a", m.a_a)?;
    positive("motion.delta_a", m.delta_a)?;
    amplitude("motion.a_b", m.a_b)?;
    positive("motion.delta_b1", m.delta_b1)?;
    positive("motion.delta_b2", m.delta_b2)?;
    limits::MAX_RESAMPLE.check(m.max_resample as i128)?;

    let d = &s.sensing;
    validate_sensor("sensing", d)?;
    if let Some(p_f) = d.p_filter {
        probability("sensing.p_filter", p_f)?;
    }
    open_unit("sensing.p_thold", d.p_thold)?;

    let mp = &s.maps;
    probability("maps.eta_h", mp.eta_h)?;
    open_unit("maps.eta_r1", mp.eta_r1)?;
    probability("maps.eta_r2", mp.eta_r2)?;
    non_negative("maps.force_cutoff", mp.force_cutoff)?;
    if mp.force_cutoff > MAX_FORCE_CUTOFF {
        return Err(ScenarioError::range("maps.force_cutoff", mp.force_cutoff, format!("in [0, {MAX_FORCE_CUTOFF}] (0: the exact Eq 10)")));
    }
    if !(1..=2).contains(&mp.threads) {
        return Err(ScenarioError::range("maps.threads", mp.threads, "1 or 2 (threads of each Eq 10)"));
    }

    limits::STEPS.check(s.steps as i128)?;

    if s.uavs.is_empty() {
        return Err(ScenarioError::inconsistent("uavs", "at least one UAV is needed (a list of [x, y] start positions, metres, or of { position = [x, y], ... } tables)"));
    }
    if s.targets.is_empty() {
        return Err(ScenarioError::inconsistent("targets", "at least one target prior is needed (a [[targets]] table with kind = \"normal\" or \"uniform\")"));
    }

    let zones: Vec<&[[f64; 2]]> = s.no_fly.iter().map(|z| z.polygon.as_slice()).collect();
    let shapes = crate::grid::mask::Shapes { boundary: &a.boundary, no_fly: &zones };
    let n_free = validate_shapes(s, &shapes, nx, ny)?;

    let mut taken = std::collections::HashMap::new();
    for (i, spec) in s.uavs.iter().enumerate() {
        let field = format!("uavs[{i}]");
        let u = spec.position();
        if let super::UavSpec::Table(t) = spec {
            validate_uav(&field, t, &spec.sensing(&s.sensing))?;
        }
        let field = if matches!(spec, super::UavSpec::Table(_)) { format!("{field}.position") } else { field };
        if !(u[0].is_finite() && u[1].is_finite() && u[0] >= 0.0 && u[0] < a.width && u[1] >= 0.0 && u[1] < a.height) {
            return Err(ScenarioError::range(
                field,
                format!("[{}, {}]", u[0], u[1]),
                format!("inside the area: x in [0, area.width = {}), y in [0, area.height = {})", a.width, a.height),
            ));
        }
        let col = ((u[0] / a.l_u) as usize).min(nx - 1);
        let row = ((u[1] / a.l_u) as usize).min(ny - 1);
        if let Some(why) = shapes.masked_by(a.l_u, row, col) {
            return Err(ScenarioError::inconsistent(
                field,
                format!("[{}, {}] starts in mission cell (row {row}, col {col}), which is masked: its centre lies {why}", u[0], u[1]),
            ));
        }
        if let Some(j) = taken.insert(row * nx + col, i) {
            return Err(ScenarioError::inconsistent(
                field,
                format!("UAVs {j} and {i} start in the same mission cell (row {row}, col {col}, cells of area.l_u = {} m); at most one UAV may hold a cell", a.l_u),
            ));
        }
    }
    if s.targets.len() > n_free {
        return Err(ScenarioError::range(
            "targets",
            format!("{} targets", s.targets.len()),
            format!("at most {n_free} (one per free mission cell of area.l_u = {} m)", a.l_u),
        ));
    }
    for (j, t) in s.targets.iter().enumerate() {
        if let Prior::Normal { mean, cov } = t {
            let field = format!("targets[{j}]");
            if !(mean[0].is_finite() && mean[1].is_finite()) {
                return Err(ScenarioError::range(
                    format!("{field}.mean"),
                    format!("[{}, {}]", mean[0], mean[1]),
                    "finite",
                ));
            }
            check_spd(&format!("{field}.cov"), cov)?;
        }
    }
    if let Some(c) = &s.comms {
        validate_comms(c)?;
    }
    validate_planner(&s.planner)?;
    validate_igafa(&s.igafa)?;
    validate_baselines(&s.baselines)
}

/// A sensor's Eq 6 and p^F: `sensing`, or a UAV's own (`prefix` = "uavs[i]").
fn validate_sensor(prefix: &str, d: &super::SensingParams) -> Result<(), ScenarioError> {
    if d.gamma_d < 1 || d.gamma_d % 2 == 0 || d.gamma_d > 99 {
        return Err(ScenarioError::range(format!("{prefix}.gamma_d"), d.gamma_d, "an odd integer in [1, 99]"));
    }
    probability(&format!("{prefix}.p_max"), d.p_max)?;
    probability(&format!("{prefix}.p_min"), d.p_min)?;
    if d.p_min > d.p_max {
        return Err(ScenarioError::range(format!("{prefix}.p_min"), d.p_min, format!("<= {prefix}.p_max = {}", d.p_max)));
    }
    non_negative(&format!("{prefix}.d_min"), d.d_min)?;
    finite(&format!("{prefix}.d_max"), d.d_max)?;
    if d.d_min >= d.d_max {
        return Err(ScenarioError::range(format!("{prefix}.d_min"), d.d_min, format!("< {prefix}.d_max = {}", d.d_max)));
    }
    probability(&format!("{prefix}.p_false"), d.p_false)
}

/// A UAV's table: its sensor with the scenario's values where unset (a
/// message names `uavs[i].field`; for a pair such as p_min <= p_max the other
/// value may be the scenario's), its start step and endurance.
fn validate_uav(field: &str, t: &super::UavParams, merged: &super::SensingParams) -> Result<(), ScenarioError> {
    validate_sensor(field, merged)?;
    if let Some(k) = t.start_step {
        limits::STEPS.check_as(&format!("{field}.start_step"), k as i128)?;
    }
    if let Some(n) = t.endurance {
        if !(1..=limits::STEPS.hi as i64).contains(&n) {
            return Err(ScenarioError::range(format!("{field}.endurance"), n, format!("an integer in [1, {}] (steps of flight)", limits::STEPS.hi)));
        }
    }
    Ok(())
}

/// The boundary and the no-fly polygons; returns the free mission cells.
fn validate_shapes(s: &Scenario, shapes: &crate::grid::mask::Shapes<'_>, nx: usize, ny: usize) -> Result<usize, ScenarioError> {
    let a = &s.area;
    if shapes.is_empty() {
        return Ok(nx * ny);
    }
    if !a.boundary.is_empty() {
        crate::grid::polygon::check("area.boundary", &a.boundary, a.width, a.height)?;
    }
    if s.no_fly.len() > MAX_NO_FLY {
        return Err(ScenarioError::range("no_fly", format!("{} zones", s.no_fly.len()), format!("at most {MAX_NO_FLY} no-fly zones")));
    }
    for (k, z) in s.no_fly.iter().enumerate() {
        crate::grid::polygon::check(&format!("no_fly[{k}].polygon"), &z.polygon, a.width, a.height)?;
    }
    let cells = nx as f64 * ny as f64;
    if cells > MAX_MASKED_CELLS {
        return Err(ScenarioError::inconsistent(
            "area",
            format!("{nx} x {ny} mission cells: an area with a boundary or no-fly zones may have at most {MAX_MASKED_CELLS:e} (use a larger area.l_u)"),
        ));
    }
    let n_free = shapes.count_free(nx, ny, a.l_u);
    if n_free == 0 {
        let field = if a.boundary.is_empty() { "no_fly" } else { "area.boundary" };
        return Err(ScenarioError::inconsistent(
            field,
            "the boundary and the no-fly zones leave no free mission cell (a cell is free when its centre lies inside area.boundary and outside every no_fly polygon)",
        ));
    }
    Ok(n_free)
}

fn validate_comms(c: &super::CommsParams) -> Result<(), ScenarioError> {
    positive("comms.range", c.range)?;
    probability("comms.p_loss", c.p_loss)?;
    limits::DELAY.check(c.delay as i128)?;
    if let Some(h) = c.hops {
        limits::HOPS.check(h as i128)?;
    }
    Ok(())
}

fn validate_baselines(b: &super::BaselineParams) -> Result<(), ScenarioError> {
    probability("baselines.ga_pc", b.ga_pc)?;
    probability("baselines.ga_pm", b.ga_pm)?;
    if b.ga_parents < 2 || b.ga_parents > 16 {
        return Err(ScenarioError::range("baselines.ga_parents", b.ga_parents, "an integer in [2, 16]"));
    }
    for (field, v) in [
        ("baselines.pso_w", b.pso_w),
        ("baselines.pso_c1", b.pso_c1),
        ("baselines.pso_c2", b.pso_c2),
        ("baselines.pso_vmax", b.pso_vmax),
        ("baselines.de_f", b.de_f),
    ] {
        non_negative(field, v)?;
    }
    probability("baselines.pso_w_damp", b.pso_w_damp)?;
    probability("baselines.de_cr", b.de_cr)?;
    if b.abc_limit < 1 || b.abc_limit > 100_000 {
        return Err(ScenarioError::range("baselines.abc_limit", b.abc_limit, "an integer in [1, 100000]"));
    }
    Ok(())
}

fn validate_planner(p: &super::PlannerParams) -> Result<(), ScenarioError> {
    if let Some(h) = p.horizon {
        if !(1..=200).contains(&h) {
            return Err(ScenarioError::range("planner.horizon", h, "an integer in [1, 200]"));
        }
    }
    if p.horizon_flat < 1 || p.horizon_flat > 200 {
        return Err(ScenarioError::range("planner.horizon_flat", p.horizon_flat, "an integer in [1, 200]"));
    }
    for (field, v) in [
        ("planner.lambda_e", p.lambda_e),
        ("planner.lambda_h", p.lambda_h),
        ("planner.lambda_r", p.lambda_r),
        ("planner.lambda_c", p.lambda_c),
        ("planner.lambda_g", p.lambda_g),
        ("planner.stay_cost", p.stay_cost),
        ("planner.start_cost", p.start_cost),
    ] {
        non_negative(field, v)?;
    }
    if !p.motion_cost.is_empty() {
        let square = p.motion_cost.len() == 9 && p.motion_cost.iter().all(|r| r.len() == 9);
        if !square {
            return Err(ScenarioError::inconsistent(
                "planner.motion_cost",
                "must be empty (the default) or a 9 x 9 matrix: rows = previous control, columns = next control",
            ));
        }
        for (i, row) in p.motion_cost.iter().enumerate() {
            for (j, &v) in row.iter().enumerate() {
                non_negative(&format!("planner.motion_cost[{i}][{j}]"), v)?;
            }
        }
    }
    if p.threads < 0 || p.threads > 1024 {
        return Err(ScenarioError::range("planner.threads", p.threads, "an integer in [0, 1024] (0: all cores)"));
    }
    Ok(())
}

/// A covariance must be symmetric positive definite.
fn check_spd(field: &str, c: &[[f64; 2]; 2]) -> Result<(), ScenarioError> {
    let shown = format!("[[{}, {}], [{}, {}]]", c[0][0], c[0][1], c[1][0], c[1][1]);
    let all_finite = c.iter().flatten().all(|v| v.is_finite());
    let scale = c[0][0].abs().max(c[1][1].abs()).max(1.0);
    let symmetric = (c[0][1] - c[1][0]).abs() <= 1e-12 * scale;
    let det = c[0][0] * c[1][1] - c[0][1] * c[1][0];
    if all_finite && symmetric && c[0][0] > 0.0 && det > 1e-12 * scale * scale {
        Ok(())
    } else {
        Err(ScenarioError::range(field, shown, "a symmetric positive definite 2x2 matrix"))
    }
}

pub(super) fn validate_igafa(p: &super::IgafaParams) -> Result<(), ScenarioError> {
    for (range, v) in [(limits::N_P, p.n_p), (limits::N_IT, p.n_it), (limits::N_L, p.n_l)] {
        range.check(v as i128)?;
    }
    probability("igafa.p_c1", p.p_c1)?;
    probability("igafa.p_c2", p.p_c2)?;
    probability("igafa.p_m", p.p_m)?;
    if !(0.0..=limits::MAX_A_IT).contains(&p.a_it) {
        return Err(ScenarioError::range("igafa.a_it", p.a_it, format!("in [0, {:e}]", limits::MAX_A_IT)));
    }
    if !(p.b_it.abs() <= limits::MAX_B_IT) {
        return Err(ScenarioError::range("igafa.b_it", p.b_it, format!("in [-{0}, {0}]", limits::MAX_B_IT)));
    }
    non_negative("igafa.eta_w", p.eta_w)?;
    Ok(())
}
