//! Greedy search (Section 6.5): every step each UAV takes the neighbouring
//! cell (or stays) with the best objective at N_K = 1. Collisions are resolved
//! in UAV order: a UAV cannot take a cell an earlier UAV has just taken.

use super::{PlanOutput, PlanRequest, Planner};
use crate::grid::N_CONTROLS;
use crate::objective::{EvalScratch, PlanProblem};
use crate::scenario::{EvalMode, Scenario};

pub struct Greedy {
    scenario: Scenario,
}

impl Greedy {
    /// J at N_K = 1, faithful (rollout) evaluation: Eq 10 from each move.
    pub fn new(scenario: &Scenario) -> Self {
        let mut s = scenario.clone();
        s.planner.horizon = Some(1);
        s.planner.mode = EvalMode::Rollout;
        Greedy { scenario: s }
    }
}

impl Planner for Greedy {
    fn name(&self) -> &str {
        "greedy"
    }

    fn reads_beliefs(&self) -> bool {
        true
    }

    /// Decentralised ([`PlanRequest::view`]): the one UAV on its own maps,
    /// the others held at the cells it expects them in.
    fn plan(&mut self, req: &PlanRequest<'_>) -> PlanOutput {
        let w = req.world;
        let g = &w.grid;
        let (maps, poses, active) = match req.view {
            Some(v) => (v.maps, v.poses.clone(), v.active.clone()),
            None => (&w.maps, w.poses(), w.active()),
        };
        let mut cells: Vec<usize> = poses.iter().map(|p| p.cell).collect();
        if let Some(v) = req.view {
            // Another expected in this UAV's own cell is a stale estimate: not an obstacle.
            let here = cells[v.uav];
            for (j, c) in cells.iter_mut().enumerate() {
                if j != v.uav && *c == here {
                    *c = usize::MAX;
                }
            }
        }
        let mut out = PlanOutput { horizon: 1, best: 0.0, ..PlanOutput::default() };
        let mut scratch = EvalScratch::default();
        for &uav in req.searching {
            let pb = PlanProblem::new(&self.scenario, g, w.field.clone(), maps, poses.clone(), vec![uav], &active, None);
            let mut best = (f64::INFINITY, crate::grid::STAY);
            for u in 0..N_CONTROLS {
                if !g.legal(&cells, uav, u) {
                    continue;
                }
                let j = pb.evaluate(&[u as u8], &mut scratch);
                out.evaluations += 1;
                out.objective_calls += 1;
                if j < best.0 {
                    best = (j, u);
                }
            }
            cells[uav] = g.apply(cells[uav], best.1).expect("a legal move");
            out.controls.push(best.1);
            out.plan.push(best.1 as u8);
            out.best += best.0;
        }
        out.convergence = vec![out.best];
        out.convergence_evaluations = vec![out.evaluations];
        out
    }
}
