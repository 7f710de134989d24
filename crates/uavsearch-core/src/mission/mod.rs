//! The complete search process of Table 2: plan, apply the first control,
//! update the maps, lock on targets, until every target is found or the step
//! limit.

mod external;
mod lock;
mod state;

pub use external::resolve_controls;

use crate::encoding::step_towards;
use crate::grid::STAY;
use crate::planner::{PlanRequest, Planner};
use crate::scenario::Coordination;
use crate::world::{CreateError, Intent, World};
use crate::Scenario;
use std::time::Instant;

/// Options of one mission.
#[derive(Clone, Debug, Default)]
pub struct MissionOptions {
    /// Record each step's maps, positions and planned paths.
    pub record: bool,
    /// Override the scenario's step limit.
    pub steps: Option<usize>,
}

/// One step of a recorded mission (after the step's updates).
#[derive(Clone, Debug, PartialEq)]
pub struct StepRecord {
    pub step: usize,
    pub prob: Vec<f64>,
    pub certainty: Vec<f64>,
    pub response: Vec<f64>,
    pub uav_cells: Vec<usize>,
    pub targets: Vec<[f64; 2]>,
    /// The planned cells of each searching UAV over the horizon, from the
    /// plan made at this step (before the move): `planned[uav]`, empty when tracking.
    pub planned: Vec<Vec<usize>>,
    /// Which target each UAV tracks after the step.
    pub tracking: Vec<Option<usize>>,
    /// The cells where each UAV's sensor raised an alarm this step (true or false).
    pub alarms: Vec<Vec<usize>>,
    /// Per UAV, the cell of the false lock it made this step (Table 2, line 9 on an empty cell).
    pub false_locks: Vec<Option<usize>>,
    /// With `[comms]`: each UAV's own maps after the step (probability,
    /// certainty, response; maps/beliefs.rs); empty without.
    pub own: Vec<[Vec<f64>; 3]>,
    /// With `[comms]`: the step's direct links, `links[i * N_U + j]` (all
    /// false before the first step); empty without.
    pub links: Vec<bool>,
    /// With `[comms]`: where each UAV last heard of each other,
    /// `heard[i * N_U + j]` = (the cell of j's last message that reached i,
    /// the record step after which that message was sent; None before any:
    /// j's start cell), as of i's settled step (maps/beliefs.rs,
    /// `Beliefs::known`); the diagonal is the UAV's own cell at this step.
    /// Empty without.
    pub heard: Vec<(usize, Option<usize>)>,
}

/// The result of one mission.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MissionResult {
    /// Targets found after each step, index 0 the start; carried forward to
    /// the step limit after the mission ends.
    pub found_per_step: Vec<usize>,
    /// The step at which each target was found.
    pub found_step: Vec<Option<usize>>,
    /// Locks on cells that held no target (false alarms drove the belief).
    pub false_locks: usize,
    /// UAV cells at each step actually run, index 0 the start.
    pub trajectories: Vec<Vec<usize>>,
    /// True target positions at each step run.
    pub target_trajectories: Vec<Vec<[f64; 2]>>,
    /// Planning time of each step, milliseconds.
    pub planning_ms: Vec<f64>,
    /// Candidates proposed by the optimizer at each step (the budget).
    pub evaluations: Vec<usize>,
    /// The convergence curve of each step's optimisation, and the candidates
    /// proposed up to each of its points.
    pub convergence: Vec<Vec<f64>>,
    pub convergence_evaluations: Vec<Vec<usize>>,
    /// Steps run (< the limit if every target was found).
    pub steps_run: usize,
    pub records: Vec<StepRecord>,
}

/// A mission in progress: Table 2 one step at a time.
pub struct Mission {
    pub world: World,
    /// The built-in planner; `None` for a mission whose controls come from
    /// outside each step ([`Mission::external`], [`Mission::step_with`]).
    planner: Option<Box<dyn Planner>>,
    seed: u64,
    limit: usize,
    record: bool,
    tracking: Vec<Option<usize>>,
    /// The cell of the false lock each UAV detached on (`mission.false_lock =
    /// "detach"`); such a UAV holds that cell and searches no more.
    detached: Vec<Option<usize>>,
    pub result: MissionResult,
}

impl Mission {
    pub fn new(scenario: &Scenario, planner: Box<dyn Planner>, seed: u64, opts: &MissionOptions) -> Result<Self, CreateError> {
        if let Some(n) = opts.steps {
            crate::scenario::limits::STEPS.check(n as i128)?;
        }
        scenario.validate()?;
        let limit = opts.steps.unwrap_or(scenario.steps as usize);
        let world = World::new(scenario.clone(), seed)?;
        let result = MissionResult {
            found_per_step: vec![0],
            found_step: vec![None; world.targets.len()],
            trajectories: vec![world.uav_cells.clone()],
            target_trajectories: vec![world.targets.clone()],
            ..MissionResult::default()
        };
        Ok(Mission {
            tracking: vec![None; world.n_uavs()],
            detached: vec![None; world.n_uavs()],
            limit,
            record: opts.record,
            planner: Some(planner),
            seed,
            world,
            result,
        })
    }

    /// The step limit.
    pub fn limit(&self) -> usize {
        self.limit
    }

    /// Whether the mission has ended: every target found, the step limit, or
    /// every UAV gone (its endurance spent, `uavs` tables).
    pub fn finished(&self) -> bool {
        let w = &self.world;
        self.result.steps_run >= self.limit || self.result.found_step.iter().all(Option::is_some) || (0..w.n_uavs()).all(|i| w.has_left(i))
    }

    /// Which target each UAV tracks.
    pub fn tracking(&self) -> &[Option<usize>] {
        &self.tracking
    }

    /// The UAVs that search (the others track found targets, or hold the
    /// cell of a false lock they detached on), in index order.
    pub fn searching(&self) -> Vec<usize> {
        (0..self.world.n_uavs()).filter(|&i| self.is_searching(i)).collect()
    }

    /// Whether UAV `uav` searches: in the mission (`uavs` tables: from its
    /// start step for its endurance), neither tracking nor detached.
    pub fn is_searching(&self, uav: usize) -> bool {
        self.tracking[uav].is_none() && self.detached[uav].is_none() && self.world.is_active(uav)
    }

    /// The cell each UAV detached on after a false lock (None: it did not).
    pub fn detached_state(&self) -> &[Option<usize>] {
        &self.detached
    }

    /// One step of Table 2 (lines 3-14) with the built-in planner. Returns
    /// false if the mission had ended. A mission made by [`Mission::external`]
    /// has no planner: step it with [`Mission::step_with`].
    pub fn step(&mut self) -> bool {
        if self.finished() {
            return false;
        }
        let k = self.result.steps_run;
        let searching = self.searching();
        let planner = self.planner.as_mut().expect("Mission::step needs a planner: step an external mission with step_with");
        let decentralised = self.world.scenario.coordination() == Coordination::Decentralised && planner.reads_beliefs();
        let t0 = Instant::now();
        let mut out = if searching.is_empty() {
            crate::planner::PlanOutput::default()
        } else if decentralised {
            crate::planner::coordination::plan_each(planner.as_mut(), &self.world, &searching, k, self.seed)
        } else {
            planner.plan(&PlanRequest { world: &self.world, searching: &searching, step: k, seed: self.seed, view: None })
        };
        let ms = t0.elapsed().as_secs_f64() * 1e3;
        if decentralised {
            // What the UAVs did not know of each other's moves: resolved in UAV order.
            let w = &self.world;
            let mut requested = vec![STAY as i64; w.n_uavs()];
            for (&uav, &u) in searching.iter().zip(&out.controls) {
                requested[uav] = u as i64;
            }
            let resolved = resolve_controls(&w.grid, &w.uav_cells, &searching, &requested);
            let nk = out.horizon;
            for (s, &u) in resolved.iter().enumerate() {
                out.controls[s] = u as usize;
                if let Some(first) = out.plan.get_mut(s * nk).filter(|_| nk > 0) {
                    *first = u as u8;
                }
            }
        }
        self.apply(&searching, &out, ms);
        true
    }

    /// Lines 5-14 of Table 2 for a plan whose controls are legal: move, update
    /// the maps, lock, track, record.
    fn apply(&mut self, searching: &[usize], out: &crate::planner::PlanOutput, planning_ms: f64) {
        let k = self.result.steps_run;
        let searching = searching.to_vec();
        let world = &mut self.world;
        let res = &mut self.result;
        res.planning_ms.push(planning_ms);
        res.evaluations.push(out.evaluations);
        res.convergence.push(out.convergence.clone());
        res.convergence_evaluations.push(out.convergence_evaluations.clone());
        let planned = if self.record { planned_cells(world, &searching, out) } else { Vec::new() };
        let controls = joint_controls(world, &searching, &out.controls, &self.tracking, &self.detached);
        if world.beliefs.is_some() {
            let intents = intents(world, &searching, out, &self.tracking, &self.detached);
            world.set_intents(intents).expect("one intent per UAV");
        }
        world.step(&controls).expect("planned and tracking controls are legal");
        let false_locks = lock::after_step(world, &searching, &mut self.tracking, &mut self.detached, res, k + 1);
        res.found_per_step.push(res.found_step.iter().filter(|f| f.is_some()).count());
        res.trajectories.push(world.uav_cells.clone());
        res.target_trajectories.push(world.targets.clone());
        res.steps_run = k + 1;
        if self.record {
            let rec = StepRecord { planned, false_locks, ..self.snapshot() };
            self.result.records.push(rec);
        }
    }

    /// The current state as a record: the maps, positions, tracking and the
    /// last step's alarms; no plan and no false locks (those belong to a step).
    /// Before the first step this is the start (step 0, the prior maps).
    pub fn snapshot(&self) -> StepRecord {
        let w = &self.world;
        let mut alarms = vec![Vec::new(); w.n_uavs()];
        for o in w.observations.iter().filter(|o| o.alarm) {
            alarms[o.uav].push(o.cell);
        }
        StepRecord {
            step: self.result.steps_run,
            prob: w.maps.prob.clone(),
            certainty: w.maps.certainty.clone(),
            response: w.maps.response.clone(),
            uav_cells: w.uav_cells.clone(),
            targets: w.targets.clone(),
            planned: vec![Vec::new(); w.n_uavs()],
            tracking: self.tracking.clone(),
            alarms,
            false_locks: vec![None; w.n_uavs()],
            own: w.beliefs.as_ref().map_or_else(Vec::new, |b| {
                (0..w.n_uavs()).map(|i| b.maps(i)).map(|m| [m.prob.clone(), m.certainty.clone(), m.response.clone()]).collect()
            }),
            links: match (&w.scenario.comms, &w.links) {
                (None, _) => Vec::new(),
                (Some(_), Some(l)) => l.up.clone(),
                (Some(_), None) => vec![false; w.n_uavs() * w.n_uavs()],
            },
            heard: w.beliefs.as_ref().map_or_else(Vec::new, |b| {
                let n = w.n_uavs();
                (0..n * n)
                    .map(|k| {
                        let (i, j) = (k / n, k % n);
                        if i == j {
                            (w.uav_cells[i], Some(self.result.steps_run))
                        } else {
                            // The world counts its steps from 0 as it takes them: its step t ends at record step t + 1.
                            let known = &b.known(i)[j];
                            (known.pose.cell, known.step.map(|t| t + 1))
                        }
                    })
                    .collect()
            }),
        }
    }

    /// Run to the end and return the result, `found_per_step` carried to the limit.
    pub fn finish(mut self) -> MissionResult {
        while self.step() {}
        let last = *self.result.found_per_step.last().unwrap_or(&0);
        self.result.found_per_step.resize(self.limit + 1, last);
        self.result
    }
}

/// Run Table 2 with `planner` on `scenario` and `seed`.
pub fn run_mission(scenario: &Scenario, planner: Box<dyn Planner>, seed: u64, opts: &MissionOptions) -> Result<MissionResult, CreateError> {
    Ok(Mission::new(scenario, planner, seed, opts)?.finish())
}

/// Controls for every UAV: the plan's for searching UAVs, a step towards its
/// target for each tracking UAV and towards its locked cell for each detached
/// one (avoiding the cells the others will hold).
fn joint_controls(world: &World, searching: &[usize], planned: &[usize], tracking: &[Option<usize>], detached: &[Option<usize>]) -> Vec<i64> {
    let g = &world.grid;
    let mut controls = vec![STAY as i64; world.n_uavs()];
    let mut next = world.uav_cells.clone();
    for (s, &uav) in searching.iter().enumerate() {
        let u = planned.get(s).copied().unwrap_or(STAY);
        controls[uav] = u as i64;
        next[uav] = g.apply(world.uav_cells[uav], u).expect("planned controls are legal");
    }
    let target_cells = world.target_cells();
    // A UAV out of the mission holds its cell, whatever it tracked.
    let dest = |uav: usize| if world.is_active(uav) { tracking[uav].map(|j| target_cells[j]).or(detached[uav]) } else { None };
    for uav in 0..world.n_uavs() {
        if let Some(cell) = dest(uav) {
            let u = step_towards(g, &next, uav, cell);
            controls[uav] = u as i64;
            next[uav] = g.apply(world.uav_cells[uav], u).expect("tracking moves are legal");
        }
    }
    if world.check_controls(&controls).is_err() {
        // A tracker's step collided with a searcher's move: the tracker waits.
        for uav in 0..world.n_uavs() {
            if dest(uav).is_some() {
                controls[uav] = STAY as i64;
            }
        }
    }
    controls
}

/// What each UAV sends with the step (`[comms]`): its plan, the target it
/// tracks or the cell it holds, whether it searches.
fn intents(world: &World, searching: &[usize], out: &crate::planner::PlanOutput, tracking: &[Option<usize>], detached: &[Option<usize>]) -> Vec<Intent> {
    let nk = out.horizon;
    (0..world.n_uavs())
        .map(|uav| {
            let s = searching.iter().position(|&i| i == uav);
            let plan = match s {
                Some(s) if nk > 0 && out.plan.len() >= (s + 1) * nk => out.plan[s * nk..(s + 1) * nk].to_vec(),
                _ => Vec::new(),
            };
            Intent { plan, tracks: tracking[uav], holds: detached[uav], searching: s.is_some() }
        })
        .collect()
}

/// The cells each searching UAV plans to visit (for pictures and replays).
fn planned_cells(world: &World, searching: &[usize], out: &crate::planner::PlanOutput) -> Vec<Vec<usize>> {
    let mut planned = vec![Vec::new(); world.n_uavs()];
    let nk = out.horizon;
    if nk == 0 || out.plan.len() != searching.len() * nk {
        return planned;
    }
    for (s, &uav) in searching.iter().enumerate() {
        let mut cell = world.uav_cells[uav];
        for q in 0..nk {
            if let Some(c) = world.grid.apply(cell, out.plan[s * nk + q] as usize) {
                cell = c;
            }
            planned[uav].push(cell);
        }
    }
    planned
}
