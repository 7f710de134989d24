//! A random walk, the floor of the search methods: every step each UAV takes
//! one of its legal controls (stay included) uniformly at random.

use super::{PlanOutput, PlanRequest, Planner};
use crate::grid::N_CONTROLS;
use crate::rng::sub_stream;
use rand::RngExt;

#[derive(Default)]
pub struct RandomWalk;

impl Planner for RandomWalk {
    fn name(&self) -> &str {
        "random"
    }

    fn plan(&mut self, req: &PlanRequest<'_>) -> PlanOutput {
        let w = req.world;
        let mut rng = sub_stream(req.seed, 0x7A4D_0000 + req.step as u64);
        let mut cells = w.uav_cells.clone();
        let mut out = PlanOutput { horizon: 1, ..PlanOutput::default() };
        for &uav in req.searching {
            let legal: Vec<usize> = (0..N_CONTROLS).filter(|&u| w.grid.legal(&cells, uav, u)).collect();
            let u = legal[rng.random_range(0..legal.len())];
            cells[uav] = w.grid.apply(cells[uav], u).expect("a legal move");
            out.controls.push(u);
            out.plan.push(u as u8);
        }
        out
    }
}
