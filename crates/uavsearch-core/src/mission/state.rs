//! The state of a mission whose controls come from outside ([`Mission::external`],
//! the envs) as text, for pickling: the world's state ([`World::to_state`])
//! and the bookkeeping of Table 2 (tracking, detached UAVs, the result so
//! far). Floats are stored by their bits, so a restored mission steps exactly
//! as the original.

use super::{Mission, MissionResult};
use crate::error::WorldError;
use crate::world::state::{bits, floats, pairs, unpairs};
use crate::world::{CreateError, World};
use serde::{Deserialize, Serialize};

#[derive(Serialize, Deserialize)]
struct State {
    world: String,
    seed: u64,
    limit: usize,
    tracking: Vec<Option<usize>>,
    detached: Vec<Option<usize>>,
    found_per_step: Vec<usize>,
    found_step: Vec<Option<usize>>,
    false_locks: usize,
    trajectories: Vec<Vec<usize>>,
    target_trajectories: Vec<Vec<[u64; 2]>>,
    planning_ms: Vec<u64>,
    evaluations: Vec<usize>,
    convergence: Vec<Vec<u64>>,
    convergence_evaluations: Vec<Vec<usize>>,
    steps_run: usize,
}

fn bad(why: &str) -> CreateError {
    WorldError::OutOfRange { field: "state".into(), value: "the given text".into(), allowed: why.into() }.into()
}

impl Mission {
    /// The whole state as JSON ([`Mission::from_state`] restores it), for a
    /// mission without a built-in planner that records no steps; None for any
    /// other (a planner's own state and the step records are not part of it).
    pub fn to_state(&self) -> Option<String> {
        if self.planner.is_some() || self.record {
            return None;
        }
        let r = &self.result;
        let s = State {
            world: self.world.to_state(),
            seed: self.seed,
            limit: self.limit,
            tracking: self.tracking.clone(),
            detached: self.detached.clone(),
            found_per_step: r.found_per_step.clone(),
            found_step: r.found_step.clone(),
            false_locks: r.false_locks,
            trajectories: r.trajectories.clone(),
            target_trajectories: r.target_trajectories.iter().map(|t| pairs(t)).collect(),
            planning_ms: bits(&r.planning_ms),
            evaluations: r.evaluations.clone(),
            convergence: r.convergence.iter().map(|c| bits(c)).collect(),
            convergence_evaluations: r.convergence_evaluations.clone(),
            steps_run: r.steps_run,
        };
        Some(serde_json::to_string(&s).expect("a mission's state serialises"))
    }

    /// A mission (without a built-in planner, recording nothing) from
    /// [`Mission::to_state`]'s text; an error naming the state if it is not
    /// one or its sizes do not match its scenario.
    pub fn from_state(text: &str) -> Result<Mission, CreateError> {
        let s: State = serde_json::from_str(text).map_err(|e| bad(&format!("a mission state written by to_state ({e})")))?;
        let world = World::from_state(&s.world)?;
        let (n_u, n_t, n_cells) = (world.n_uavs(), world.targets.len(), world.grid.n_cells());
        let fits = s.tracking.len() == n_u
            && s.detached.len() == n_u
            && s.found_step.len() == n_t
            && s.tracking.iter().flatten().all(|&j| j < n_t)
            && s.detached.iter().flatten().all(|&c| c < n_cells)
            && s.found_per_step.len() == s.steps_run + 1
            && s.trajectories.len() == s.steps_run + 1
            && s.steps_run == world.step;
        if !fits {
            return Err(bad("a mission state whose sizes match its scenario"));
        }
        let result = MissionResult {
            found_per_step: s.found_per_step,
            found_step: s.found_step,
            false_locks: s.false_locks,
            trajectories: s.trajectories,
            target_trajectories: s.target_trajectories.iter().map(|t| unpairs(t)).collect(),
            planning_ms: floats(&s.planning_ms),
            evaluations: s.evaluations,
            convergence: s.convergence.iter().map(|c| floats(c)).collect(),
            convergence_evaluations: s.convergence_evaluations,
            steps_run: s.steps_run,
            records: Vec::new(),
        };
        Ok(Mission {
            world,
            planner: None,
            seed: s.seed,
            limit: s.limit,
            record: false,
            tracking: s.tracking,
            detached: s.detached,
            result,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mission::MissionOptions;
    use crate::Scenario;

    fn step(m: &mut Mission, requested: &[i64]) {
        let w = &m.world;
        let c = crate::mission::resolve_controls(&w.grid, &w.uav_cells, &m.searching(), requested);
        m.step_with(&c, Default::default(), 0.5).unwrap();
    }

    #[test]
    fn a_restored_mission_steps_as_the_original() {
        let s = Scenario::paper();
        let mut a = Mission::external(&s, 7, &MissionOptions::default()).unwrap();
        for _ in 0..5 {
            step(&mut a, &[0, 2, 4]);
        }
        let mut b = Mission::from_state(&a.to_state().unwrap()).unwrap();
        for _ in 0..8 {
            step(&mut a, &[1, 8, 5]);
            step(&mut b, &[1, 8, 5]);
        }
        assert_eq!(a.result, b.result);
        assert_eq!(a.world.maps, b.world.maps);
        assert_eq!((a.tracking(), a.detached_state()), (b.tracking(), b.detached_state()));
        assert!(Mission::from_state("{}").is_err());
        let planned = Mission::new(&s, Box::new(crate::planner::RandomWalk), 1, &MissionOptions::default()).unwrap();
        assert!(planned.to_state().is_none());
    }
}
