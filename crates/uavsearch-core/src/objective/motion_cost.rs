//! The motion-cost matrix C of Eq 24 (not given in the paper; docs/assumptions.md).

use crate::grid::{CONTROL_STEPS, N_CONTROLS, STAY};

/// The turn between two moves, in units of 180 degrees (0, 0.25, 0.5, 0.75, 1).
pub fn turn(m: usize, n: usize) -> f64 {
    let (a, b) = (CONTROL_STEPS[m], CONTROL_STEPS[n]);
    let ta = (a.1 as f64).atan2(a.0 as f64);
    let tb = (b.1 as f64).atan2(b.0 as f64);
    let mut d = (ta - tb).abs();
    if d > std::f64::consts::PI {
        d = 2.0 * std::f64::consts::PI - d;
    }
    (d / std::f64::consts::PI * 4.0).round() / 4.0
}

/// The default C, rows the previous control `m`, columns the next `n`:
///
/// - a move after a move costs its turn angle / 180 degrees (0 straight on, 1 a U-turn);
/// - a stay, after a move or after a stay, costs `stay_cost`: every step spent
///   in place is charged, so "stay" is never an absorbing free state;
/// - a move after a stay costs `start_cost` (every direction alike: a UAV in
///   place has no heading).
pub fn turn_cost_matrix(stay_cost: f64, start_cost: f64) -> [[f64; N_CONTROLS]; N_CONTROLS] {
    let mut c = [[0.0; N_CONTROLS]; N_CONTROLS];
    for (m, row) in c.iter_mut().enumerate() {
        for (n, v) in row.iter_mut().enumerate() {
            *v = match (m == STAY, n == STAY) {
                (_, true) => stay_cost,
                (true, false) => start_cost,
                (false, false) => turn(m, n),
            };
        }
    }
    c
}

/// C from the planner parameters: the user's matrix, or the default.
pub fn motion_cost_matrix(p: &crate::scenario::PlannerParams) -> [[f64; N_CONTROLS]; N_CONTROLS] {
    if p.motion_cost.is_empty() {
        return turn_cost_matrix(p.stay_cost, p.start_cost);
    }
    std::array::from_fn(|m| std::array::from_fn(|n| p.motion_cost[m][n]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_grows_with_the_turn_and_charges_every_stay() {
        let c = turn_cost_matrix(0.25, 0.0);
        assert_eq!(c[0][0], 0.0); // E then E
        assert_eq!(c[0][1], 0.25); // E then NE: 45 degrees
        assert_eq!(c[0][2], 0.5);
        assert_eq!(c[0][4], 1.0); // E then W
        assert_eq!(c[1][5], 1.0);
        assert_eq!(c[0][STAY], 0.25); // stop
        assert_eq!(c[STAY][STAY], 0.25); // stay again: never free
        assert_eq!(c[STAY][3], 0.0); // start
        for m in 0..8 {
            for n in 0..8 {
                assert_eq!(c[m][n], c[n][m]);
            }
            // After a stay, moving off is cheaper than staying again.
            assert!(c[STAY][m] < c[STAY][STAY]);
        }
    }
}
