//! The likelihood of one UAV's reading of one mission cell (Section 2.3).
//! Eq 11-12 are Bayes' rule with P(alarm | target) and P(alarm | no target);
//! this module is the one place that says what those two are, for the
//! scenario's `sensing.likelihood`:
//!
//! - `paper`: Eq 11-12 as printed, p^D and p^F (`sensing.p_filter`);
//! - `consistent`: derived from the false-alarm model (b below).
//!
//! The world's map update (Eq 11-12), the objective's virtual updates (both
//! modes) and hence the lock rule, which reads the map, all use it. The
//! derivation is in docs/assumptions.md.

use crate::scenario::{FalseAlarmEdge, FalseAlarmModel, LikelihoodModel, SensingParams};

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

/// The P(alarm | no target) the filter takes for one reading in a window
/// with `n_inside` of its `n_window` places inside the area: p^F
/// (`sensing.p_filter`) with the paper's likelihood, the cell's false-alarm
/// probability b ([`cell_false_alarm`]) with the consistent one.
#[inline]
pub fn filter_false_alarm(s: &SensingParams, n_inside: usize, n_window: usize) -> f64 {
    match s.likelihood {
        LikelihoodModel::Paper => s.p_filter(),
        LikelihoodModel::Consistent => cell_false_alarm(s.p_false, s.false_alarm, s.false_alarm_edge, n_inside, n_window),
    }
}

/// The likelihood of a reading with detection probability `p_d` (Eq 6) and
/// the filter's P(alarm | no target) `b` ([`filter_false_alarm`]), for the model.
#[inline]
pub fn reading_likelihood(model: LikelihoodModel, p_d: f64, b: f64) -> Likelihood {
    match model {
        LikelihoodModel::Paper => paper_likelihood(p_d, b),
        LikelihoodModel::Consistent => likelihood(p_d, b),
    }
}

/// Eq 11-12 as printed: P(alarm | target) = p^D and P(alarm | no target) =
/// p^F, so Eq 11 is p^D p / ((p^D - p^F) p + p^F) and Eq 12 is
/// (1 - p^D) p / (1 + (p^F - p^D) p - p^F).
#[inline]
pub fn paper_likelihood(p_d: f64, p_f: f64) -> Likelihood {
    Likelihood { hit: p_d, false_alarm: p_f, miss_hit: 1.0 - p_d, miss_false: 1.0 - p_f }
}

/// The likelihood of a reading with detection probability `p_d` (Eq 6) and
/// false-alarm probability `b`: a target raises an alarm with probability p^D
/// and, independently, a false alarm may land on the cell, so
/// P(alarm | target) = 1 - (1 - p^D)(1 - b) = p^D + b - p^D b.
#[inline]
pub fn likelihood(p_d: f64, b: f64) -> Likelihood {
    // In exact arithmetic hit >= b; `max` keeps it so where rounding would not (b = 1).
    Likelihood { hit: (p_d + b - p_d * b).max(b), false_alarm: b, miss_hit: (1.0 - p_d) * (1.0 - b), miss_false: 1.0 - b }
}

/// Eq 12 as a factor on the odds p / (1 - p): P(no alarm | target) / P(no
/// alarm | no target). With the consistent likelihood this is 1 - p^D,
/// whatever b is; with the paper's, (1 - p^D) / (1 - p^F). (Where P(no alarm
/// | no target) is 0 a miss cannot happen; the factor is then 1, no evidence.)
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
    fn the_paper_likelihood_is_eq_11_and_12_as_printed() {
        for &p_f in &[0.0, 0.01, 0.05, 0.2, 0.9] {
            for &p_d in &[0.0, 0.2, 0.7, 0.95, 1.0] {
                let l = paper_likelihood(p_d, p_f);
                for &p in &[0.0, 0.001, 0.1, 0.5, 0.9, 1.0] {
                    let den11 = (p_d - p_f) * p + p_f;
                    if den11 > 1e-12 {
                        let eq11 = p_d * p / den11;
                        assert!((l.posterior(p, true) - eq11).abs() < 1e-12, "Eq 11 {p_d} {p_f} {p}");
                    }
                    let den12 = 1.0 + (p_f - p_d) * p - p_f;
                    if den12 > 1e-12 {
                        let eq12 = (1.0 - p_d) * p / den12;
                        assert!((l.posterior(p, false) - eq12).abs() < 1e-12, "Eq 12 {p_d} {p_f} {p}");
                    }
                }
                if p_f < 1.0 {
                    assert!((miss_odds_factor(l) - (1.0 - p_d) / (1.0 - p_f)).abs() < 1e-15);
                }
            }
        }
        let s = SensingParams::default();
        assert_eq!(s.likelihood, LikelihoodModel::Paper);
        assert_eq!(filter_false_alarm(&s, 9, 25), s.p_false);
        let s = SensingParams { p_filter: Some(0.07), ..s };
        assert_eq!(filter_false_alarm(&s, 25, 25), 0.07);
        let s = SensingParams { likelihood: LikelihoodModel::Consistent, ..s };
        assert_eq!(filter_false_alarm(&s, 25, 25), s.p_false / 25.0);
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
