//! What the objective needs of one UAV's sensor: its window (Eq 6), its
//! likelihood (maps::likelihood) and the per-place factors of Eq 12 and 17,
//! computed once per planning problem. Each UAV has its own (`uavs` tables).

use crate::maps::{filter_false_alarm, miss_odds_factor, reading_likelihood};
use crate::model::DetectionWindow;
use crate::scenario::SensingParams;

/// One UAV's sensor as the objective reads it.
#[derive(Clone, Debug)]
pub struct Sensor {
    pub window: DetectionWindow,
    /// The UAV's sensing (for the likelihood of a virtual reading).
    pub sensing: SensingParams,
    /// Eq 17's factor 1 - (p^D)^(1 / eta_R1) of each window place (row-major).
    pub miss_response: Vec<f64>,
    /// Eq 12 as an odds factor, (1 - P(alarm | target)) / (1 - P(alarm | no
    /// target)), per window place: (1 - p^D) / (1 - p^F) with the paper's
    /// likelihood, 1 - p^D with the consistent one for every false-alarm model
    /// (maps::likelihood). Neither depends on the window's size, so one value
    /// per place serves windows cut by the area's edge too.
    pub miss_odds: Vec<f64>,
    /// p^D of each window place (row-major), as the shared evaluation reads it.
    pub window_p_d: Vec<f64>,
}

impl Sensor {
    pub fn new(sensing: SensingParams, l_u: f64, eta_r1: f64) -> Self {
        let window = DetectionWindow::new(&sensing, l_u);
        let miss_response = window.cells.iter().map(|c| 1.0 - c.p_d.powf(1.0 / eta_r1)).collect();
        let n_window = window.cells.len();
        let b = filter_false_alarm(&sensing, n_window, n_window);
        let miss_odds = window.cells.iter().map(|c| miss_odds_factor(reading_likelihood(sensing.likelihood, c.p_d, b))).collect();
        let window_p_d = window.cells.iter().map(|c| c.p_d).collect();
        Sensor { window, sensing, miss_response, miss_odds, window_p_d }
    }
}
