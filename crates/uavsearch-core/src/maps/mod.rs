//! The three search information maps and their updates (Section 3, Eq 7-18).

pub mod beliefs;
pub mod certainty;
pub mod force_field;
pub mod likelihood;
pub mod prediction;
#[cfg(test)]
mod prediction_reference;
pub mod prior;
pub mod probability;
pub mod response;

pub use certainty::{certainty_decay, certainty_visit};
pub use force_field::ForceField;
pub use likelihood::{
    cell_false_alarm, filter_false_alarm, likelihood, miss_odds_factor, paper_likelihood, reading_likelihood, Likelihood,
};
pub use prediction::{predict, FieldPrediction, FineShape, RowScratch, UavPose};
pub use probability::{bayes_update, cell_existence, existence_entropy, existence_of};
pub use response::{response_decay, response_power, response_visit, response_visit_with};

use crate::grid::Grid;
use crate::scenario::{LikelihoodModel, MapParams};

/// Cap existence probabilities at 1 after a prediction (Eq 10 transports mass
/// and may pile more than one target's worth into a cell). Returns the mass removed.
pub fn cap_at_one(prob: &mut [f64]) -> f64 {
    // Most maps hold no value above 1: a scan that the compiler vectorises
    // (eight cells at a time, no branch per cell) finds those, which change
    // nothing and remove 0.
    if !prob.chunks(8).any(|c| c.iter().fold(false, |a, &v| a | (v > 1.0))) {
        return 0.0;
    }
    let mut removed = 0.0;
    for v in prob.iter_mut() {
        if *v > 1.0 {
            removed += *v - 1.0;
            *v = 1.0;
        }
    }
    removed
}

/// One UAV's reading of one mission cell of its window.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Observation {
    /// The UAV that observed.
    pub uav: usize,
    /// The mission cell observed.
    pub cell: usize,
    /// p^D of the cell's place in the window (Eq 6).
    pub p_d: f64,
    /// P(alarm | no target) of this reading as the filter takes it
    /// ([`filter_false_alarm`]): p^F with the paper's likelihood, the cell's
    /// false-alarm probability with the consistent one.
    pub p_false: f64,
    pub alarm: bool,
}

/// The probability map (fine grid) and the certainty and response maps (mission grid).
#[derive(Clone, Debug, PartialEq)]
pub struct SearchMaps {
    pub grid: Grid,
    /// p_mn, row-major on the M_y x M_x probability grid.
    pub prob: Vec<f64>,
    /// chi_mn, row-major on the N_y x N_x mission grid.
    pub certainty: Vec<f64>,
    /// psi_mn, row-major on the mission grid.
    pub response: Vec<f64>,
}

impl SearchMaps {
    /// Table 2, line 1: the given probability map, and certainty and response zero.
    pub fn new(grid: Grid, prob: Vec<f64>) -> Self {
        let n = grid.n_cells();
        SearchMaps {
            grid,
            prob,
            certainty: vec![0.0; n],
            response: vec![0.0; n],
        }
    }

    /// Eq 7 over the whole map.
    pub fn existence(&self) -> Vec<f64> {
        cell_existence(&self.prob, self.grid.my, self.grid.mx, self.grid.gamma_t)
    }

    /// P(T_rc) of one mission cell (Eq 7).
    pub fn existence_at(&self, cell: usize) -> f64 {
        let (r, c) = self.grid.row_col(cell);
        existence_of(&self.prob, self.grid.mx, self.grid.gamma_t, r, c)
    }

    /// The fine cells inside a mission cell.
    pub fn fine_cells(&self, cell: usize) -> impl Iterator<Item = usize> + '_ {
        let (r, c) = self.grid.row_col(cell);
        let (gt, mx) = (self.grid.gamma_t, self.grid.mx);
        (r * gt..(r + 1) * gt).flat_map(move |fr| (c * gt..(c + 1) * gt).map(move |fc| fr * mx + fc))
    }

    /// The map updates of one step, after sensing (Eq 11-18).
    ///
    /// Observations are applied one after the other, in the order given, so a
    /// cell seen by several UAVs gets each UAV's reading in turn. Cells that no
    /// UAV observed follow Eq 13 (unchanged), Eq 15 and Eq 18. Eq 11-12 take
    /// the reading's likelihood under `model` ([`reading_likelihood`]).
    pub fn update(&mut self, obs: &[Observation], params: &MapParams, model: LikelihoodModel) {
        let mut seen = vec![false; self.grid.n_cells()];
        for o in obs {
            seen[o.cell] = true;
        }
        for (cell, s) in seen.iter().enumerate() {
            if !s {
                self.certainty[cell] = certainty_decay(self.certainty[cell], params.eta_h);
                self.response[cell] = response_decay(self.response[cell], params.eta_r2);
            }
        }
        // Eq 16-17's power of each (p^D, alarm) of the step, computed once:
        // a window has few distinct p^D (its places at the same distance).
        let mut powers: Vec<(u64, bool, f64)> = Vec::with_capacity(16);
        for o in obs {
            let l = reading_likelihood(model, o.p_d, o.p_false);
            let (r, c) = self.grid.row_col(o.cell);
            let (gt, mx) = (self.grid.gamma_t, self.grid.mx);
            for fr in r * gt..(r + 1) * gt {
                for fc in c * gt..(c + 1) * gt {
                    let i = fr * mx + fc;
                    self.prob[i] = l.posterior(self.prob[i], o.alarm); // Eq 11-12
                }
            }
            self.certainty[o.cell] = certainty_visit(self.certainty[o.cell], o.p_d);
            let key = (o.p_d.to_bits(), o.alarm);
            let power = match powers.iter().find(|e| (e.0, e.1) == key) {
                Some(e) => e.2,
                None => {
                    let w = response_power(o.p_d, o.alarm, params.eta_r1);
                    powers.push((key.0, key.1, w));
                    w
                }
            };
            self.response[o.cell] = response_visit_with(self.response[o.cell], o.alarm, power);
        }
    }

    /// Table 2, line 11: clear a found target's cell in the probability and response maps.
    pub fn clear_cell(&mut self, cell: usize) {
        let fine: Vec<usize> = self.fine_cells(cell).collect();
        for i in fine {
            self.prob[i] = 0.0;
        }
        self.response[cell] = 0.0;
    }
}
