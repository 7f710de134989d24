//! The search as a learning environment: Table 2 stepped with one requested
//! control per UAV, with rewards, episode ends, action masks and
//! observations. The mission underneath is [`crate::mission::Mission`] with
//! outside controls, so finding, locking, false locks and tracking are the
//! built-in missions' code (`mission/lock.rs`).

pub mod batch;
pub mod names;
pub mod observe;
mod state;

use crate::error::PlannerError;
use crate::grid::{N_CONTROLS, STAY};
use crate::mission::{resolve_controls, Mission, MissionOptions};
use crate::planner::PlanOutput;
use crate::world::CreateError;
use crate::Scenario;

pub use batch::{Autoreset, EnvBatch};
pub use names::Named;
pub use observe::{Layout, Maps};

/// What to do with a requested control that its mask forbids.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum InvalidAction {
    /// Resolve in UAV order ([`resolve_controls`]): apply it if legal after
    /// the earlier UAVs' moves, otherwise stay.
    #[default]
    Stay,
    /// Refuse the step with an error naming the UAV.
    Raise,
}

/// What an env's reward counts, besides the penalties.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Reward {
    /// `reward_found` per target found in the step.
    #[default]
    Found,
    /// The drop over the step of the uncertainty of the existence map, the
    /// summed binary entropy of P(T_rc) ([`crate::maps::existence_entropy`]), in nats.
    Information,
}

/// The options of an env (rewards, episode length, observation layout).
#[derive(Clone, Debug, PartialEq)]
pub struct EnvOptions {
    /// Step limit (truncation); default: the scenario's `steps`.
    pub steps: Option<usize>,
    /// Half-width r of a local observation window ((2r + 1)^2 cells centred
    /// on each UAV); None: the whole mission grid.
    pub window: Option<usize>,
    /// What the reward counts.
    pub reward: Reward,
    /// Reward per newly found target (shared by the team), with [`Reward::Found`].
    pub reward_found: f64,
    /// Penalty per false lock (a lock on a cell with no target).
    pub false_lock_penalty: f64,
    /// Penalty per step.
    pub step_penalty: f64,
    pub invalid: InvalidAction,
    /// Whose maps each agent observes with `[comms]` (layout `Agents`): its own, or the shared ones.
    pub maps: Maps,
}

impl Default for EnvOptions {
    fn default() -> Self {
        EnvOptions { steps: None, window: None, reward: Reward::Found, reward_found: 1.0, false_lock_penalty: 0.0, step_penalty: 0.0, invalid: InvalidAction::Stay, maps: Maps::Own }
    }
}

/// What one env step gives back besides the observations.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepOutcome {
    /// The team's reward for the step.
    pub reward: f64,
    /// Targets found this step, and in all.
    pub new_found: usize,
    pub found: usize,
    /// False locks this step, and in all.
    pub new_false_locks: usize,
    pub false_locks: usize,
    /// Every target found.
    pub terminated: bool,
    /// The step limit reached first.
    pub truncated: bool,
}

/// The action masks of `mission`, `out[uav * 9 + u]`: the legal controls of
/// each searching UAV given the others' cells ([`crate::grid::Grid::legal_controls`]);
/// a tracking or detached UAV's only entry is stay (the core moves it, its action is ignored).
pub fn masks(mission: &Mission, out: &mut [u8]) {
    let w = &mission.world;
    for (uav, m) in out.chunks_exact_mut(N_CONTROLS).enumerate().take(w.n_uavs()) {
        if !mission.is_searching(uav) {
            m.fill(0);
            m[STAY] = 1;
        } else {
            let legal = w.grid.legal_controls(&w.uav_cells, uav);
            for (o, &l) in m.iter_mut().zip(&legal) {
                *o = l as u8;
            }
        }
    }
}

/// Check one requested control per UAV (`actions[uav]`) for `mission`: one
/// per UAV, each in [0, 8] (a tracker's too), and, with
/// [`InvalidAction::Raise`], allowed by the searching UAV's mask.
pub fn check_requests(mission: &Mission, invalid: InvalidAction, actions: &[i64]) -> Result<(), PlannerError> {
    let k = mission.result.steps_run;
    let w = &mission.world;
    let n = w.n_uavs();
    if actions.len() != n {
        return Err(PlannerError::ControlCount { step: k, expected: n, got: actions.len(), searching: format!("all {n} UAVs") });
    }
    for (uav, &u) in actions.iter().enumerate() {
        let inside = (0..N_CONTROLS as i64).contains(&u);
        let masked = || mission.is_searching(uav) && !w.grid.legal_controls(&w.uav_cells, uav)[u as usize];
        if !inside || (invalid == InvalidAction::Raise && masked()) {
            let reason = if inside { "is masked: it leaves the grid, enters a masked cell or enters another UAV's cell" } else { "is out of range: must be an integer in [0, 8]" };
            return Err(PlannerError::IllegalControl { step: k, uav, control: u, reason: reason.into() });
        }
    }
    if invalid == InvalidAction::Raise {
        // Resolved in UAV order, as the step will resolve them: a request that the
        // earlier UAVs' moves make illegal (two UAVs into one cell) is refused too.
        let searching = mission.searching();
        let resolved = resolve_controls(&w.grid, &w.uav_cells, &searching, actions);
        for (&uav, &got) in searching.iter().zip(&resolved) {
            if got != actions[uav] {
                return Err(PlannerError::IllegalControl {
                    step: k,
                    uav,
                    control: actions[uav],
                    reason: "enters a cell that an earlier UAV moves into this step (requests are resolved in UAV order)".into(),
                });
            }
        }
    }
    Ok(())
}

/// The controls of `mission`'s searching UAVs (in `searching` order) from one
/// requested control per UAV, checked ([`check_requests`]) and resolved in UAV
/// order ([`resolve_controls`]): what an env step applies.
pub fn requested_controls(mission: &Mission, invalid: InvalidAction, actions: &[i64]) -> Result<Vec<i64>, PlannerError> {
    check_requests(mission, invalid, actions)?;
    let w = &mission.world;
    Ok(resolve_controls(&w.grid, &w.uav_cells, &mission.searching(), actions))
}

/// One env: a mission with outside controls and the env's options.
pub struct SearchEnv {
    scenario: Scenario,
    pub options: EnvOptions,
    mission: Mission,
    /// The seed of the current episode.
    pub seed: u64,
    /// With [`Reward::Information`], the existence map's entropy now (0 otherwise).
    entropy: f64,
}

impl SearchEnv {
    pub fn new(scenario: &Scenario, options: EnvOptions, seed: u64) -> Result<Self, CreateError> {
        let mission = Self::new_mission(scenario, &options, seed)?;
        let mut env = SearchEnv { scenario: scenario.clone(), options, mission, seed, entropy: 0.0 };
        env.entropy = env.map_entropy();
        Ok(env)
    }

    /// With [`Reward::Information`], the entropy of the existence map now; 0 otherwise.
    fn map_entropy(&self) -> f64 {
        match self.options.reward {
            Reward::Found => 0.0,
            Reward::Information => crate::maps::existence_entropy(&self.mission.world.maps.existence()),
        }
    }

    fn new_mission(scenario: &Scenario, options: &EnvOptions, seed: u64) -> Result<Mission, CreateError> {
        Mission::external(scenario, seed, &MissionOptions { record: false, steps: options.steps })
    }

    /// A new episode on `seed` (the world of `World::new(scenario, seed)`).
    pub fn reset(&mut self, seed: u64) -> Result<(), CreateError> {
        self.mission = Self::new_mission(&self.scenario, &self.options, seed)?;
        self.seed = seed;
        self.entropy = self.map_entropy();
        Ok(())
    }

    pub fn mission(&self) -> &Mission {
        &self.mission
    }

    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    pub fn n_uavs(&self) -> usize {
        self.mission.world.n_uavs()
    }

    /// The episode has ended (every target found or the step limit).
    pub fn done(&self) -> bool {
        self.mission.finished()
    }

    /// The action masks, `out[uav * 9 + u]` ([`masks`]).
    pub fn masks(&self, out: &mut [u8]) {
        masks(&self.mission, out)
    }

    /// Check one requested control per UAV ([`check_requests`] with the env's option).
    pub fn check(&self, actions: &[i64]) -> Result<(), PlannerError> {
        check_requests(&self.mission, self.options.invalid, actions)
    }

    /// One step with one requested control per UAV (`actions[uav]`; the
    /// trackers' are ignored), resolved by [`resolve_controls`]. On an error
    /// nothing has changed. After the episode's end it changes nothing.
    pub fn step(&mut self, actions: &[i64]) -> Result<StepOutcome, PlannerError> {
        let controls = requested_controls(&self.mission, self.options.invalid, actions)?;
        let (found0, false0) = (self.found(), self.mission.result.false_locks);
        self.mission.step_with(&controls, PlanOutput::default(), 0.0)?;
        let (found, false_locks) = (self.found(), self.mission.result.false_locks);
        let (new_found, new_false_locks) = (found - found0, false_locks - false0);
        let gain = match self.options.reward {
            Reward::Found => self.options.reward_found * new_found as f64,
            Reward::Information => {
                let before = self.entropy;
                self.entropy = self.map_entropy();
                before - self.entropy
            }
        };
        let o = &self.options;
        let terminated = self.mission.result.found_step.iter().all(Option::is_some);
        Ok(StepOutcome {
            reward: gain - o.false_lock_penalty * new_false_locks as f64 - o.step_penalty,
            new_found,
            found,
            new_false_locks,
            false_locks,
            terminated,
            truncated: !terminated && self.mission.finished(),
        })
    }

    /// Targets found so far.
    pub fn found(&self) -> usize {
        self.mission.result.found_step.iter().filter(|f| f.is_some()).count()
    }
}
