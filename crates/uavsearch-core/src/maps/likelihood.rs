//! The likelihood of one UAV's reading of one mission cell, for the false-alarm
//! model of the scenario (Section 2.3). Eq 11-12 are Bayes' rule with
//! P(alarm | target) and P(alarm | no target); this module is the one place
//! that says what those two are. The world's map update (Eq 11-12), the
//! objective's virtual updates (both modes) and hence the lock rule, which reads
//! the map, all use it. The derivation is in docs/assumptions.md.

use crate::scenario::{FalseAlarmEdge, FalseAlarmModel, SensingParams};

/// P(alarm | target in the cell) and P(alarm | no target in the cell) of one
/// reading, and their complements (kept as products, so that Eq 12 does not
/// cancel when b is near 1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Likelihood {
    /// P(alarm | target).
    pub hit: f64,
    /// P(alarm | no target): the cell's false-alarm probability b.
    pub false_alarm: f64,
    /// P(no alarm | target) = (1 - p^D)(1 - b).
    pub miss_hit: f64,
    /// P(no alarm | no target) = 1 - b.
    pub miss_false: f64,
}

impl Likelihood {
    /// Eq 11 (alarm) and Eq 12 (no alarm) with this likelihood: p^D there is
    /// P(alarm | target) and p^F is P(alarm | no target). Written as sums of
    /// non-negative terms; where the reading has zero probability the prior is kept.
    #[inline]
    pub fn posterior(&self, prior: f64, alarm: bool) -> f64 {
        let (a, b) = if alarm { (self.hit, self.false_alarm) } else { (self.miss_hit, self.miss_false) };
        let num = a * prior;
        let den = num + b * (1.0 - prior);
        if den > 0.0 {
            (num / den).clamp(0.0, 1.0)
        } else {
            prior
        }
    }
}

/// The probability that one reading of one window cell is a false alarm, for
/// a UAV whose window has `n_inside` of its `n_window` (= gamma_D^2) places
/// inside the area.
///
/// - per cell: every cell independently, b = p^F;
/// - per UAV, edge "inside": at most one false alarm, with probability p^F, in
///   a cell drawn uniformly from the n_inside cells, so b = p^F / n_inside;
/// - per UAV, edge "lost": the cell is drawn from all n_window places and one
///   outside the area is not raised, so b = p^F / n_window.
#[inline]
pub fn cell_false_alarm(p_f: f64, model: FalseAlarmModel, edge: FalseAlarmEdge, n_inside: usize, n_window: usize) -> f64 {
    match model {
        FalseAlarmModel::PerCell => p_f,
        FalseAlarmModel::PerUav => match edge {
            FalseAlarmEdge::Inside => p_f / n_inside.max(1) as f64,
            FalseAlarmEdge::Lost => p_f / n_window.max(1) as f64,
        },
    }
}

/// The same, from the scenario's sensing parameters.
#[inline]
pub fn cell_false_alarm_for(s: &SensingParams, n_inside: usize, n_window: usize) -> f64 {
    cell_false_alarm(s.p_false, s.false_alarm, s.false_alarm_edge, n_inside, n_window)
}

/// The likelihood of a reading with detection probability `p_d` (Eq 6) and
/// false-alarm probability `b`: a target raises an alarm with probability p^D
/// and, independently, a false alarm may land on the cell, so
/// P(alarm | target) = 1 - (1 - p^D)(1 - b) = p^D + b - p^D b.
#[inline]
pub fn likelihood(p_d: f64, b: f64) -> Likelihood {
    Likelihood { hit: p_d + b - p_d * b, false_alarm: b, miss_hit: (1.0 - p_d) * (1.0 - b), miss_false: 1.0 - b }
}

/// Eq 12 as a factor on the odds p / (1 - p): P(no alarm | target) / P(no
/// alarm | no target). With the independent false alarms above this is 1 - p^D,
/// whatever b is. (At b = 1 every reading is an alarm and a miss cannot
/// happen; the factor is then 1, no evidence.)
#[inline]
pub fn miss_odds_factor(l: Likelihood) -> f64 {
    if l.miss_false > 0.0 {
        l.miss_hit / l.miss_false
    } else {
        1.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn per_uav_spreads_p_f_over_the_window() {
        let (m, e) = (FalseAlarmModel::PerUav, FalseAlarmEdge::Inside);
        assert_eq!(cell_false_alarm(0.01, m, e, 25, 25), 0.0004);
        assert_eq!(cell_false_alarm(0.01, m, e, 9, 25), 0.01 / 9.0);
        assert_eq!(cell_false_alarm(0.01, m, FalseAlarmEdge::Lost, 9, 25), 0.0004);
        assert_eq!(cell_false_alarm(0.01, FalseAlarmModel::PerCell, e, 9, 25), 0.01);
    }

    #[test]
    fn the_miss_factor_is_one_minus_p_d() {
        for &b in &[0.0, 0.0004, 0.01, 0.3, 0.99, 0.999999] {
            for &p_d in &[0.0, 0.2, 0.7, 0.95, 1.0] {
                let f = miss_odds_factor(likelihood(p_d, b));
                assert!((f - (1.0 - p_d)).abs() < 1e-15, "{p_d} {b}: {f}");
                // Eq 11-12 with the likelihood are Bayes' rule.
                let l = likelihood(p_d, b);
                for &p in &[0.0, 0.1, 0.5, 0.9] {
                    let post = l.posterior(p, true);
                    let bayes = l.hit * p / (l.hit * p + b * (1.0 - p));
                    if (l.hit * p + b * (1.0 - p)) > 0.0 {
                        assert!((post - bayes).abs() < 1e-14);
                    }
                }
            }
        }
    }
}
