//! Table 2 with the searching UAVs' controls given from outside the core each
//! step (Python planners, the envs). Everything after the choice of controls
//! is the built-in missions' code: the trackers' moves, the world's step, the
//! lock rule (lock.rs), the bookkeeping and the records.

use super::{joint_controls, Mission, MissionOptions};
use crate::error::{PlannerError, WorldError};
use crate::grid::{Grid, N_CONTROLS, STAY};
use crate::planner::PlanOutput;
use crate::world::CreateError;
use crate::Scenario;

impl Mission {
    /// A mission without a built-in planner: step it with [`Mission::step_with`].
    pub fn external(scenario: &Scenario, seed: u64, opts: &MissionOptions) -> Result<Self, CreateError> {
        // The same construction as a planned mission; the placeholder planner is dropped.
        let mut m = Mission::new(scenario, Box::new(crate::planner::RandomWalk), seed, opts)?;
        m.planner = None;
        Ok(m)
    }

    /// The joint controls (one per UAV, trackers' moves added) that `controls`,
    /// one per searching UAV in [`Mission::searching`] order, lead to; an
    /// error naming the step, the UAV and the control if they cannot be applied.
    pub fn check_controls(&self, controls: &[i64]) -> Result<Vec<i64>, PlannerError> {
        let step = self.result.steps_run;
        let searching = self.searching();
        if controls.len() != searching.len() {
            let list: Vec<String> = searching.iter().map(usize::to_string).collect();
            return Err(PlannerError::ControlCount {
                step,
                expected: searching.len(),
                got: controls.len(),
                searching: format!("[{}]", list.join(", ")),
            });
        }
        let w = &self.world;
        let bad = |uav: usize, control: i64, reason: String| PlannerError::IllegalControl { step, uav, control, reason };
        for (&uav, &u) in searching.iter().zip(controls) {
            if u < 0 || u >= N_CONTROLS as i64 {
                return Err(bad(uav, u, "is out of range: must be an integer in [0, 8]".into()));
            }
            if w.grid.apply(w.uav_cells[uav], u as usize).is_none() {
                let why = match w.grid.apply_rect(w.uav_cells[uav], u as usize) {
                    Some(cell) => format!("moves UAV {uav} into mission cell {cell}, which is masked (outside area.boundary or inside a no_fly zone)"),
                    None => format!("moves UAV {uav} out of the mission grid"),
                };
                return Err(bad(uav, u, why));
            }
        }
        let planned: Vec<usize> = controls.iter().map(|&u| u as usize).collect();
        let joint = joint_controls(w, &searching, &planned, &self.tracking, &self.detached);
        match w.check_controls(&joint) {
            Ok(_) => Ok(joint),
            Err(WorldError::Collision { first, second, cell }) => {
                // Blame a searching UAV that moved (trackers wait, a stay
                // cannot collide first), the later one of two.
                let moved = |i: usize| searching.contains(&i) && joint[i] != STAY as i64;
                let uav = if moved(second) || !moved(first) { second } else { first };
                let other = if uav == second { first } else { second };
                Err(bad(uav, joint[uav], format!("moves UAV {uav} into mission cell {cell}, which UAV {other} holds or takes")))
            }
            Err(e) => Err(bad(0, -1, e.to_string())),
        }
    }

    /// One step of Table 2 with `controls` for the searching UAVs (in
    /// [`Mission::searching`] order) instead of the built-in planner's.
    /// `report` carries what the outside planner wants recorded (its plan over
    /// the horizon, evaluations, convergence; its `controls` are ignored) and
    /// `planning_ms` its planning time. Returns Ok(false) if the mission had
    /// ended; on an error nothing has changed.
    pub fn step_with(&mut self, controls: &[i64], mut report: PlanOutput, planning_ms: f64) -> Result<bool, PlannerError> {
        if self.finished() {
            return Ok(false);
        }
        self.check_controls(controls)?;
        report.controls = controls.iter().map(|&u| u as usize).collect();
        let searching = self.searching();
        self.apply(&searching, &report, planning_ms);
        Ok(true)
    }

    /// Whether the mission has a built-in planner ([`Mission::step`]) or
    /// takes its controls from outside ([`Mission::step_with`]).
    pub fn has_planner(&self) -> bool {
        self.planner.is_some()
    }

    /// Which target each UAV tracks (None: it searches), as a slice.
    pub fn tracking_state(&self) -> &[Option<usize>] {
        &self.tracking
    }
}

/// Controls for the searching UAVs from requested controls of every UAV
/// (`requested[uav]`; the trackers' entries are ignored), resolved in UAV
/// order: a UAV's request is applied if it is legal ([`Grid::legal_controls`])
/// given the cells of the UAVs already moved and of those still to move;
/// otherwise the UAV stays. The result always passes [`Mission::check_controls`].
pub fn resolve_controls(grid: &Grid, cells: &[usize], searching: &[usize], requested: &[i64]) -> Vec<i64> {
    let mut next = cells.to_vec();
    let mut out = Vec::with_capacity(searching.len());
    for &uav in searching {
        let u = requested.get(uav).copied().unwrap_or(STAY as i64);
        let ok = (0..N_CONTROLS as i64).contains(&u) && grid.legal_controls(&next, uav)[u as usize];
        let u = if ok { u as usize } else { STAY };
        next[uav] = grid.apply(next[uav], u).expect("a legal control");
        out.push(u as i64);
    }
    out
}
