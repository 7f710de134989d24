//! Validated entry points to the objective and the priority decoder, for the
//! bindings (tests and benchmarks call them on a world's current state).

use crate::encoding::{decode_priority, motion::is_legal};
use crate::error::PlannerError;
use crate::grid::N_CONTROLS;
use crate::objective::{EvalScratch, PlanProblem};
use crate::scenario::EvalMode;
use crate::world::World;

pub(crate) fn check_searching(world: &World, searching: &[usize]) -> Result<(), PlannerError> {
    for (i, &s) in searching.iter().enumerate() {
        if s >= world.n_uavs() || searching[..i].contains(&s) {
            return Err(PlannerError::OutOfRange {
                field: format!("searching[{i}]"),
                value: s.to_string(),
                allowed: format!("distinct UAV indices in [0, {})", world.n_uavs()),
            });
        }
    }
    Ok(())
}

/// The plan problem of a world's current state.
pub fn problem(world: &World, searching: &[usize], mode: EvalMode, driving: Option<&[u8]>) -> Result<PlanProblem, PlannerError> {
    check_searching(world, searching)?;
    let mut s = world.scenario.clone();
    s.planner.mode = mode;
    let nk = s.horizon() as usize;
    if let Some(d) = driving {
        check_controls(world, searching, nk, d, "driving")?;
    }
    Ok(PlanProblem::new(&s, &world.grid, world.field.clone(), &world.maps, world.poses(), searching.to_vec(), &world.active(), driving))
}

fn check_controls(world: &World, searching: &[usize], nk: usize, controls: &[u8], field: &str) -> Result<(), PlannerError> {
    if controls.len() != searching.len() * nk {
        return Err(PlannerError::OutOfRange {
            field: field.into(),
            value: format!("{} controls", controls.len()),
            allowed: format!("{} x {} (searching UAVs x horizon)", searching.len(), nk),
        });
    }
    if let Some(&u) = controls.iter().find(|&&u| u as usize >= N_CONTROLS) {
        return Err(PlannerError::OutOfRange { field: field.into(), value: u.to_string(), allowed: "controls in [0, 8]".into() });
    }
    if !is_legal(&world.grid, &world.uav_cells, searching, nk, controls) {
        return Err(PlannerError::OutOfRange {
            field: field.into(),
            value: "a plan with an illegal move".into(),
            allowed: "moves that stay inside the grid and off other UAVs' cells".into(),
        });
    }
    Ok(())
}

/// J (Eq 25) of `controls` (`[s * N_K + q]`) from the world's current state.
pub fn objective(world: &World, searching: &[usize], controls: &[u8], mode: EvalMode, driving: Option<&[u8]>) -> Result<f64, PlannerError> {
    let pb = problem(world, searching, mode, driving)?;
    check_controls(world, searching, pb.horizon, controls, "controls")?;
    Ok(pb.evaluate(controls, &mut EvalScratch::default()))
}

/// The controls a priority list decodes to from the world's current state.
pub fn decode(world: &World, searching: &[usize], genes: &[u32]) -> Result<Vec<u8>, PlannerError> {
    check_searching(world, searching)?;
    if let Some(&g) = genes.iter().find(|&&g| g as usize >= world.grid.n_cells()) {
        return Err(PlannerError::OutOfRange {
            field: "genes".into(),
            value: g.to_string(),
            allowed: format!("mission cells in [0, {})", world.grid.n_cells()),
        });
    }
    let mut out = Vec::new();
    decode_priority(&world.grid, &world.uav_cells, searching, world.scenario.horizon() as usize, genes, &mut out);
    Ok(out)
}

/// What [`plan_once`] returns: the planner's output, and J of the plan in
/// which every searching UAV stays put (the same problem: J_stay of Fig 15).
#[derive(Clone, Debug)]
pub struct PlanOnce {
    pub output: crate::planner::PlanOutput,
    pub j_stay: f64,
}

/// One planning step of method `method` from the world's current state, by a
/// fresh planner (no previous plan: in shared mode the prediction holds the
/// UAVs in place, as at a mission's first step), with the planner, optimizer
/// and baseline parameters of `params` (the world's own if None; its other
/// sections are ignored). The random stream is the mission's for `seed` and
/// `step`. For experiments on planning problems drawn from missions (Fig 15
/// over many situations).
pub fn plan_once(
    world: &World,
    method: &str,
    searching: &[usize],
    step: usize,
    seed: u64,
    params: Option<&crate::Scenario>,
) -> Result<PlanOnce, PlannerError> {
    check_searching(world, searching)?;
    let mut s = world.scenario.clone();
    if let Some(p) = params {
        p.validate().map_err(|e| PlannerError::OutOfRange { field: "params".into(), value: e.to_string(), allowed: "a valid scenario".into() })?;
        s.planner = p.planner.clone();
        s.igafa = p.igafa.clone();
        s.baselines = p.baselines.clone();
    }
    let mut planner = crate::planner::build(method, &s)?;
    let w = if params.is_some() {
        let mut w = world.clone();
        w.scenario = s;
        std::borrow::Cow::Owned(w)
    } else {
        std::borrow::Cow::Borrowed(world)
    };
    let output = planner.plan(&crate::planner::PlanRequest { world: &w, searching, step, seed, view: None });
    let pb = PlanProblem::new(&w.scenario, &w.grid, w.field.clone(), &w.maps, w.poses(), searching.to_vec(), &w.active(), None);
    let stay = vec![crate::grid::STAY as u8; searching.len() * pb.horizon];
    let j_stay = pb.evaluate(&stay, &mut EvalScratch::default());
    Ok(PlanOnce { output, j_stay })
}
