//! The optimizer bridge: the built-in MPC problem of one planning step (the
//! objective J of Eq 25 in the scenario's mode, the priority decoder of
//! Section 5.1.1, the shared mode's driving plan) for an optimizer that lives
//! outside the core. It evaluates batches of candidates in parallel, keeps the
//! best-so-far, the convergence curve and the count of candidates, as
//! [`crate::planner::MpcPlanner`] does for the built-in optimizers.

use crate::encoding::decode_priority;
use crate::error::PlannerError;
use crate::objective::PlanProblem;
use crate::optim::SearchSpace;
use crate::planner::mpc::shifted_plan;
use crate::planner::BatchScorer;
use crate::scenario::EvalMode;
use crate::world::World;
use std::collections::HashMap;

pub struct BridgeProblem {
    pub problem: PlanProblem,
    pub space: SearchSpace,
    cells: Vec<usize>,
    /// The scores, the best so far and the convergence curve (the MPC's scorer).
    pub scorer: BatchScorer,
}

impl BridgeProblem {
    /// The problem of planning for `searching` from the world's state;
    /// `previous` is the last step's best plan of each UAV (shared mode
    /// shifts it into the driving plan, as the built-in MPC does).
    pub fn new(world: &World, searching: &[usize], previous: &HashMap<usize, Vec<u8>>) -> Result<Self, PlannerError> {
        let s = &world.scenario;
        let nk = s.horizon() as usize;
        let driving = match s.planner.mode {
            EvalMode::Shared => shifted_plan(previous, searching, nk),
            EvalMode::Rollout => None,
        };
        if let Some((uav, _)) = previous.iter().find(|(_, p)| p.iter().any(|&u| u as usize >= crate::grid::N_CONTROLS)) {
            return Err(PlannerError::OutOfRange {
                field: format!("previous[{uav}]"),
                value: "a plan with a control > 8".into(),
                allowed: "controls in [0, 8]".into(),
            });
        }
        // As the built-in MPC: the driving plan is the last step's, shifted;
        // a move it can no longer make (another UAV stands there) is a stay.
        super::plan::check_searching(world, searching)?;
        let problem = PlanProblem::new(s, &world.grid, world.field.clone(), &world.maps, world.poses(), searching.to_vec(), &world.active(), driving.as_deref());
        let cells: Vec<usize> = searching.iter().map(|&i| world.uav_cells[i]).collect();
        let others: Vec<usize> = (0..world.n_uavs()).filter(|i| !searching.contains(i)).map(|i| world.uav_cells[i]).collect();
        let space = SearchSpace::with_obstacles(&world.grid, cells, others, nk, s.igafa.n_l as usize);
        Ok(BridgeProblem { problem, space, cells: world.uav_cells.clone(), scorer: BatchScorer::new(s.planner.threads) })
    }

    /// N_L, the genes of a priority list.
    pub fn n_genes(&self) -> usize {
        self.space.n_l
    }

    /// The plan a priority list decodes to.
    pub fn decode(&self, genes: &[u32]) -> Vec<u8> {
        let mut out = Vec::new();
        let pb = &self.problem;
        decode_priority(&pb.grid, &self.cells, &pb.searching, pb.horizon, genes, &mut out);
        out
    }

    /// J of each priority list (`genes[i * N_L..(i + 1) * N_L]`, mission cells).
    pub fn evaluate_priority(&mut self, genes: &[u32]) -> Result<Vec<f64>, PlannerError> {
        let (n_l, n_cells) = (self.n_genes(), self.problem.grid.n_cells());
        if n_l == 0 || !genes.len().is_multiple_of(n_l) {
            return Err(PlannerError::OutOfRange {
                field: "genes".into(),
                value: format!("{} values", genes.len()),
                allowed: format!("rows of N_L = {n_l} cells"),
            });
        }
        if let Some(&g) = genes.iter().find(|&&g| g as usize >= n_cells) {
            return Err(PlannerError::OutOfRange { field: "genes".into(), value: g.to_string(), allowed: format!("mission cells in [0, {n_cells})") });
        }
        let plans: Vec<Vec<u8>> = genes.chunks_exact(n_l).map(|g| self.decode(g)).collect();
        Ok(self.evaluate_plans(plans))
    }

    /// J of each real genome (`x[i * 2 N_L..]`: per gene a (column, row)
    /// position in cell units, rounded to the cell that holds it, the
    /// relaxation of PE-PSO, PE-DE and PE-ABC).
    pub fn evaluate_real(&mut self, x: &[f64]) -> Result<Vec<f64>, PlannerError> {
        let width = 2 * self.n_genes();
        if width == 0 || !x.len().is_multiple_of(width) || x.iter().any(|v| !v.is_finite()) {
            return Err(PlannerError::OutOfRange {
                field: "x".into(),
                value: format!("{} values", x.len()),
                allowed: format!("rows of 2 N_L = {width} finite numbers"),
            });
        }
        let plans: Vec<Vec<u8>> = x.chunks_exact(width).map(|r| self.decode(&self.space.real_to_priority(r))).collect();
        Ok(self.evaluate_plans(plans))
    }

    fn evaluate_plans(&mut self, plans: Vec<Vec<u8>>) -> Vec<f64> {
        let plans: Vec<Option<Vec<u8>>> = plans.into_iter().map(Some).collect();
        self.scorer.score(&self.problem, &plans)
    }
}
