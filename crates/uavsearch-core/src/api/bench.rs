//! Timing of the core's hot paths, for `uavsearch bench` (the numpy yardstick
//! is timed by the Python side in the same run).

use crate::grid::heading_of;
use crate::maps::{predict, FieldPrediction, FineShape, RowScratch, UavPose};
use crate::world::{CreateError, World};
use crate::Scenario;
use std::time::Instant;

/// Which implementation of Eq 10 to time.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PredictPath {
    /// The world's path: UAVs at cell centres, forces from the exact tables.
    Field,
    /// UAVs anywhere: forces evaluated per cell (the `model.predict` path).
    Generic,
}

/// Seconds per Eq 10 step on the scenario's initial map, with UAV `i` having
/// last applied `controls[i % len]`, one sample per repeat.
pub fn time_predict(scenario: &Scenario, controls: &[usize], repeats: usize, path: PredictPath) -> Result<Vec<f64>, CreateError> {
    let w = World::new(scenario.clone(), 0)?;
    let poses: Vec<UavPose> = w
        .uav_cells
        .iter()
        .enumerate()
        .map(|(i, &cell)| UavPose { cell, control: controls.get(i % controls.len().max(1)).copied().unwrap_or(8) })
        .collect();
    let uavs: Vec<[f64; 2]> = poses.iter().map(|p| w.grid.center(p.cell)).collect();
    let headings: Vec<[f64; 2]> = poses.iter().map(|p| heading_of(p.control)).collect();
    let shape = FineShape { rows: w.grid.my, cols: w.grid.mx, cell: w.grid.l_t };
    let mut out = vec![0.0; w.maps.prob.len()];
    let mut rows = RowScratch::default();
    let mut step = || {
        match path {
            PredictPath::Field => {
                let m = &w.scenario;
                let eq10 = FieldPrediction { grid: &w.grid, field: &w.field, uavs: &poses, l_tmax: m.motion.l_tmax, cutoff: m.maps.force_cutoff };
                eq10.run(&w.maps.prob, &mut out, &mut rows)
            }
            PredictPath::Generic => predict(&w.maps.prob, shape, &uavs, &headings, &w.scenario.motion, &mut out),
        }
        std::hint::black_box(&out);
    };
    // Warm-up steps (caches, lazily built tables, clock ramp) are not timed.
    for _ in 0..(repeats / 10).max(3) {
        step();
    }
    let samples = (0..repeats)
        .map(|_| {
            let t = Instant::now();
            step();
            t.elapsed().as_secs_f64()
        })
        .collect();
    Ok(samples)
}

/// Timing of planning steps for `uavsearch bench` (Table 5's grid).
#[derive(Clone, Debug, Default)]
pub struct PlanTiming {
    /// Seconds per planning step, one per repeat.
    pub seconds: Vec<f64>,
    /// Candidates proposed per step.
    pub evaluations: usize,
    /// Objective evaluations computed per step (distinct decoded plans).
    pub objective_calls: usize,
    /// The share of those evaluations' steps resumed from a shared prefix.
    pub steps_shared: f64,
    /// Seconds per objective evaluation (timed alone, on random candidates).
    pub seconds_per_objective: f64,
}

/// Time the planning step of `method` at the scenario's start, `repeats` times.
pub fn time_plan(scenario: &Scenario, method: &str, repeats: usize) -> Result<PlanTiming, String> {
    use crate::objective::EvalScratch;
    use crate::optim::SearchSpace;
    use crate::planner::{build, PlanRequest};
    let w = World::new(scenario.clone(), 0).map_err(|e| e.to_string())?;
    let searching: Vec<usize> = (0..w.n_uavs()).collect();
    let mut out = PlanTiming::default();
    for r in 0..repeats {
        let mut p = build(method, scenario).map_err(|e| e.to_string())?;
        let t = Instant::now();
        let o = p.plan(&PlanRequest { world: &w, searching: &searching, step: r, seed: r as u64, view: None });
        out.seconds.push(t.elapsed().as_secs_f64());
        out.evaluations = o.evaluations;
        out.objective_calls = o.objective_calls;
        out.steps_shared = o.steps_shared as f64 / (o.steps_shared + o.steps_computed).max(1) as f64;
    }
    // The objective alone, on random decoded candidates.
    let pb = crate::api::plan::problem(&w, &searching, scenario.planner.mode, None).map_err(|e| e.to_string())?;
    let space = SearchSpace::new(&w.grid, w.uav_cells.clone(), pb.horizon, scenario.igafa.n_l as usize);
    let mut rng = crate::rng::from_seed(7);
    let candidates: Vec<Vec<u8>> = (0..64)
        .map(|_| crate::api::plan::decode(&w, &searching, &space.random_priority(&mut rng)).expect("valid genes"))
        .collect();
    let mut scratch = EvalScratch::default();
    let (n, rounds) = if scenario.planner.mode == crate::scenario::EvalMode::Rollout { (4, 3) } else { (64, 9) };
    // The median round: the machine is shared and noisy.
    let mut per: Vec<f64> = (0..rounds)
        .map(|_| {
            let t = Instant::now();
            for c in candidates.iter().take(n) {
                std::hint::black_box(pb.evaluate(c, &mut scratch));
            }
            t.elapsed().as_secs_f64() / n as f64
        })
        .collect();
    per.sort_by(f64::total_cmp);
    out.seconds_per_objective = per[per.len() / 2];
    Ok(out)
}
