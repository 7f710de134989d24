//! One MPC planning problem (Eq 19): the maps and UAV states at t_k, the
//! searching UAVs, and the objective J of Eq 20-25 over a horizon N_K.
//!
//! A candidate is the controls of every searching UAV over the horizon, laid
//! out `controls[s * N_K + q]` (s: searching UAV, q: 0-based step).

use super::influence;
use super::motion_cost::motion_cost_matrix;
use crate::grid::{Grid, N_CONTROLS, STAY};
use super::sensor::Sensor;
use crate::maps::{ForceField, SearchMaps, UavPose};
use crate::scenario::{EvalMode, Scenario};
use std::sync::Arc;

/// Everything fixed during one planning step.
#[derive(Clone, Debug)]
pub struct PlanProblem {
    pub grid: Grid,
    /// Each UAV's sensor (window, likelihood, Eq 12 and 17 factors), by UAV index.
    pub sensors: Vec<Sensor>,
    pub field: Arc<ForceField>,
    /// The maps at t_k, after the last update.
    pub maps: SearchMaps,
    /// Every UAV's cell and last control at t_k.
    pub uavs: Vec<UavPose>,
    /// The UAVs that plan (indices into `uavs`); the others (tracking) hold their cells.
    pub searching: Vec<usize>,
    /// Which UAVs the targets see in Eq 10 (those in the mission); empty: all.
    pub seen: Vec<bool>,
    /// N_K.
    pub horizon: usize,
    pub mode: EvalMode,
    pub weights: [f64; 4],
    /// lambda_G and the guidance term J_G (None when lambda_G = 0, the paper's J).
    pub lambda_g: f64,
    pub guidance: Option<super::guidance::Guidance>,
    pub cost: [[f64; N_CONTROLS]; N_CONTROLS],
    pub eta_h: f64,
    pub eta_r1: f64,
    pub eta_r2: f64,
    pub l_tmax: f64,
    pub predict: bool,
    /// `maps.force_cutoff` (0: the exact Eq 10).
    pub force_cutoff: f64,
    /// `maps.threads`: threads of each Eq 10 of the horizon (the same maps on any).
    pub prediction_threads: usize,
    /// omega_IC^q for q = 1..=N_K, at index q (index 0 unused).
    pub omega: Vec<f64>,
    /// eta_H^j and eta_R2^j for j = 0..=N_K (lazy decay, Eq 15 and 18).
    pub pow_h: Vec<f64>,
    pub pow_r2: Vec<f64>,
    /// Shared mode: the predicted map at t_{k+N_K}, the last of the shared
    /// maps (empty in rollout mode).
    pub base_end: Vec<f64>,
    /// Shared mode: the predicted maps at t_{k+q}, q = 1..=N_K, packed by
    /// mission cell and step, each fine value beside its odds p / (1 - p)
    /// ([`super::shared::Packed`]).
    pub packed: super::shared::Packed,
}

impl PlanProblem {
    /// The problem of planning for `searching` UAVs from the state of a world.
    ///
    /// `driving` (shared mode only) gives the controls that drive the shared
    /// prediction, in the candidate layout: the previous plan shifted by one
    /// step; `None` holds every UAV in place. `seen` says which UAVs are in
    /// the mission (the world's `active()`; empty: all); Eq 10 sees only those.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        scenario: &Scenario,
        grid: &Grid,
        field: Arc<ForceField>,
        maps: &SearchMaps,
        uavs: Vec<UavPose>,
        searching: Vec<usize>,
        seen: &[bool],
        driving: Option<&[u8]>,
    ) -> Self {
        let pp = &scenario.planner;
        let horizon = scenario.horizon() as usize;
        let sensors = (0..uavs.len())
            .map(|i| {
                let s = if i < scenario.uavs.len() { scenario.uav_sensing(i) } else { scenario.sensing.clone() };
                Sensor::new(s, grid.l_u, scenario.maps.eta_r1)
            })
            .collect();
        let seen = if seen.iter().all(|&a| a) { Vec::new() } else { seen.to_vec() };
        let mut prob = PlanProblem {
            grid: grid.clone(),
            sensors,
            field,
            maps: maps.clone(),
            uavs,
            searching,
            seen,
            horizon,
            mode: pp.mode,
            weights: [pp.lambda_e, pp.lambda_h, pp.lambda_r, pp.lambda_c],
            lambda_g: pp.lambda_g,
            guidance: None,
            cost: motion_cost_matrix(pp),
            eta_h: scenario.maps.eta_h,
            eta_r1: scenario.maps.eta_r1,
            eta_r2: scenario.maps.eta_r2,
            l_tmax: scenario.motion.l_tmax,
            predict: scenario.maps.predict,
            force_cutoff: scenario.maps.force_cutoff,
            prediction_threads: scenario.maps.threads.max(1) as usize,
            // Eq 21.
            omega: (0..=horizon).map(|q| influence(q as f64, horizon as f64)).collect(),
            pow_h: (0..=horizon).map(|j| scenario.maps.eta_h.powi(j as i32)).collect(),
            pow_r2: (0..=horizon).map(|j| scenario.maps.eta_r2.powi(j as i32)).collect(),
            base_end: Vec::new(),
            packed: Default::default(),
        };
        if prob.mode == EvalMode::Shared {
            let mut packed = super::shared::Packed::with_steps(&prob.grid, horizon);
            prob.base_end = super::shared::base_sequence(&prob, driving, Some(&mut packed));
            prob.packed = packed;
        }
        if prob.lambda_g > 0.0 {
            // The predicted map at t_{k+N_K}: the shared one, or (rollout) with the UAVs holding their cells.
            let held;
            let end = if prob.mode == EvalMode::Shared {
                &prob.base_end
            } else {
                held = super::shared::base_sequence(&prob, None, None);
                &held
            };
            let start: Vec<usize> = prob.searching.iter().map(|&i| prob.uavs[i].cell).collect();
            // The scenario's window sizes the guidance (docs/assumptions.md, "UAVs that differ").
            let half = (scenario.sensing.gamma_d / 2) as usize;
            let g = super::guidance::Guidance::new(&prob.grid, end, &start, horizon, half, scenario.sensing.gamma_d as usize);
            prob.guidance = Some(g);
        }
        prob
    }

    /// J_G of a plan whose searching UAVs end in cells (row, col) `end`; 0 without guidance.
    #[inline]
    pub fn guidance_term(&self, end: &[(i64, i64)]) -> f64 {
        self.guidance.as_ref().map_or(0.0, |g| g.term(end))
    }

    pub fn n_searching(&self) -> usize {
        self.searching.len()
    }

    /// Genes of a candidate: N_S * N_K controls.
    pub fn n_controls(&self) -> usize {
        self.searching.len() * self.horizon
    }

    /// Eq 24: the motion cost of a candidate, summed over searching UAVs
    /// (the 1 / N_U of Eq 24 is applied in [`Self::combine`]).
    pub fn motion_cost(&self, controls: &[u8]) -> f64 {
        let nk = self.horizon;
        let mut total = 0.0;
        for (s, &uav) in self.searching.iter().enumerate() {
            let u = &controls[s * nk..(s + 1) * nk];
            let mut prev = self.uavs[uav].control;
            for (q, &c) in u.iter().enumerate() {
                // omega^1 C(u(t_{k-1}), u(t_k)) + sum_q omega^{q+1} C(u(t_{k+q-1}), u(t_{k+q})).
                total += self.omega[q + 1] * self.cost[prev][c as usize];
                prev = c as usize;
            }
        }
        total
    }

    /// Eq 25 from the sums of Eq 20, 22 and 23 over UAVs and steps, and the
    /// guidance term J_G (added with weight lambda_G when it is on).
    pub fn combine(&self, j_e: f64, j_h: f64, j_r: f64, j_g: f64, controls: &[u8]) -> f64 {
        let n = self.searching.len().max(1) as f64;
        let [le, lh, lr, lc] = self.weights;
        if self.guidance.is_none() {
            return (le * j_e + lh * j_h + lr * j_r + lc * self.motion_cost(controls)) / n;
        }
        (le * j_e + lh * j_h + lr * j_r + lc * self.motion_cost(controls) + self.lambda_g * j_g) / n
    }

    /// J of a candidate (Eq 25), in the problem's mode.
    pub fn evaluate(&self, controls: &[u8], scratch: &mut EvalScratch) -> f64 {
        debug_assert_eq!(controls.len(), self.n_controls());
        match self.mode {
            EvalMode::Rollout => super::rollout::evaluate(self, controls, scratch),
            EvalMode::Shared => super::shared::evaluate(self, controls, scratch),
        }
    }

    /// The poses Eq 10 sees: those of the UAVs in the mission.
    pub fn visible<'a>(&self, poses: &'a [UavPose]) -> std::borrow::Cow<'a, [UavPose]> {
        if self.seen.is_empty() {
            return std::borrow::Cow::Borrowed(poses);
        }
        std::borrow::Cow::Owned(poses.iter().zip(&self.seen).filter(|(_, &a)| a).map(|(p, _)| *p).collect())
    }

    /// The products of Eq 20, 22 and 23 over the window of UAV `uav` in `cell`.
    ///
    /// `cell_products(c, fine, p_d, chi)` gives, for mission cell c (whose fine
    /// cells are `fine`), the products over its fine cells of `1 - p^- p^D`
    /// (Eq 20) and `1 - p^- (1 - chi^-)` (Eq 22); `chi` and `psi` give chi^- and psi^-.
    #[inline]
    pub(crate) fn window_terms(
        &self,
        uav: usize,
        cell: usize,
        cell_products: impl Fn(usize, FineCells, f64, f64) -> (f64, f64),
        chi: impl Fn(usize) -> f64,
        psi: impl Fn(usize) -> f64,
    ) -> (f64, f64, f64) {
        let (gt, mx) = (self.grid.gamma_t, self.grid.mx);
        let (mut e, mut h, mut r) = (1.0, 1.0, 1.0);
        for (_, c, row, col, p_d) in self.sensors[uav].window.cells_around_rc(&self.grid, cell) {
            let (x, y) = (chi(c), psi(c));
            let (ce, ch) = cell_products(c, FineCells { first: row * gt * mx + col * gt, gt, mx }, p_d, x);
            e *= ce;
            h *= ch;
            r *= 1.0 - y * p_d; // Eq 23
        }
        (e, h, r)
    }

    /// The UAV poses after each step of a candidate: `out[q][uav]` for q = 0..=N_K
    /// (q = 0 is t_k). Tracking UAVs hold their cells with a zero heading.
    pub fn poses_along(&self, controls: &[u8]) -> Vec<Vec<UavPose>> {
        let nk = self.horizon;
        let mut poses = self.uavs.clone();
        let mut out = vec![poses.clone()];
        for (i, p) in poses.iter_mut().enumerate() {
            if !self.searching.contains(&i) {
                p.control = STAY;
            }
        }
        for q in 0..nk {
            for (s, &uav) in self.searching.iter().enumerate() {
                let u = controls[s * nk + q] as usize;
                let p = &mut poses[uav];
                p.cell = self.grid.apply(p.cell, u).expect("candidate controls are legal");
                p.control = u;
            }
            out.push(poses.clone());
        }
        out
    }
}

/// The fine cells of one mission cell: `gt` rows of `gt` cells from `first`.
#[derive(Clone, Copy, Debug)]
pub struct FineCells {
    pub first: usize,
    pub gt: usize,
    pub mx: usize,
}

impl FineCells {
    /// Call `f` on each fine cell, row by row.
    #[inline(always)]
    pub fn for_each(self, mut f: impl FnMut(usize)) {
        for i in 0..self.gt {
            let b = self.first + i * self.mx;
            for j in b..b + self.gt {
                f(j);
            }
        }
    }

    /// Eq 20 and 22's products over these fine cells for the values `p`.
    #[inline(always)]
    pub fn products(self, p: &[f64], p_d: f64, chi: f64) -> (f64, f64) {
        let (mut e, mut h) = (1.0, 1.0);
        self.for_each(|f| {
            e *= 1.0 - p[f] * p_d; // Eq 20
            h *= 1.0 - p[f] * (1.0 - chi); // Eq 22
        });
        (e, h)
    }
}

/// Per-thread working memory of the evaluations.
#[derive(Clone, Debug, Default)]
pub struct EvalScratch {
    pub(crate) p: Vec<f64>,
    pub(crate) p2: Vec<f64>,
    pub(crate) chi: Vec<f64>,
    pub(crate) psi: Vec<f64>,
    pub(crate) seen: Vec<bool>,
    pub(crate) rows: crate::maps::RowScratch,
    /// Rollout mode: the fine rows of the last step's windows (`rollout::window_rows`).
    pub(crate) ranges: Vec<(usize, usize)>,
    /// Shared mode: the candidate's state of each mission cell its windows
    /// covered (lazily decayed chi and psi, Eq 12's odds factor), and which.
    pub(crate) cells: Vec<super::shared::CellState>,
    pub(crate) touched: Vec<usize>,
    /// Shared mode: whether each searching UAV's window overlaps another's this step.
    pub(crate) overlaps: Vec<bool>,
    /// Shared mode: the running sums of J_E, J_H and J_R after each step q (at q).
    pub(crate) sums: Vec<[f64; 3]>,
    /// Shared mode, resumed evaluations: every UAV's cell at each step, and
    /// the cells covered after the shared prefix (a bitset per row).
    pub(crate) path: Vec<(i64, i64)>,
    pub(crate) later: Vec<u64>,
}
