//! The detection response map (Section 3.3, Eq 16-18).

/// Eq 16 (alarm) and Eq 17 (no alarm): a UAV's window covers the cell.
#[inline]
pub fn response_visit(psi: f64, p_d: f64, alarm: bool, eta_r1: f64) -> f64 {
    response_visit_with(psi, alarm, response_power(p_d, alarm, eta_r1))
}

/// The power of p^D that Eq 16 (alarm: (p^D)^eta_R1) or Eq 17 (no alarm:
/// (p^D)^(1 / eta_R1)) takes.
#[inline]
pub fn response_power(p_d: f64, alarm: bool, eta_r1: f64) -> f64 {
    if alarm {
        p_d.powf(eta_r1)
    } else {
        p_d.powf(1.0 / eta_r1)
    }
}

/// Eq 16-17 given their power of p^D ([`response_power`]).
#[inline]
pub fn response_visit_with(psi: f64, alarm: bool, power: f64) -> f64 {
    if alarm {
        psi + power * (1.0 - psi)
    } else {
        (1.0 - power) * psi
    }
}

/// Eq 18: no UAV's window covers the cell.
#[inline]
pub fn response_decay(psi: f64, eta_r2: f64) -> f64 {
    eta_r2 * psi
}
