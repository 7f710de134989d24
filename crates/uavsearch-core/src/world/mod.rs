//! The search world: UAVs, true targets, sensing and the three maps, stepped
//! in the order written down in docs/assumptions.md:
//!
//! 1. the UAVs move;
//! 2. the targets move, reacting to the UAVs' new positions and headings;
//! 3. the probability map is predicted by Eq 10 from the same UAV state;
//! 4. each UAV senses;
//! 5. the maps are updated (Eq 11-18);
//! 6. with `[comms]`, the step's links are drawn ([`comms`]);
//! 7. with `[comms]`, each UAV's own maps take the step ([`crate::maps::beliefs`]):
//!    its readings at once, the others' as the links deliver them.
//!
//! Without `[comms]` the UAVs share one set of maps (`maps`, the paper's
//! convention (ii)); with it `maps` is still kept, the pooled belief of every
//! reading (what a central planner with ideal links would hold), beside
//! each UAV's own (`beliefs`).

pub mod comms;
pub mod placement;
pub mod sensing;
pub(crate) mod state;
pub mod targets;

use crate::error::{ScenarioError, WorldError};
use crate::grid::{heading_of, Grid, N_CONTROLS};
use crate::maps::beliefs::{Beliefs, Fusion, Message};
use crate::maps::{FieldPrediction, ForceField, Observation, RowScratch, SearchMaps, UavPose};
use crate::model::DetectionWindow;
use crate::rng::{stream, Stream};
use crate::scenario::Scenario;
use rand_pcg::Pcg64;

/// A world created from a validated scenario and a seed.
#[derive(Clone, Debug)]
pub struct World {
    pub scenario: Scenario,
    pub grid: Grid,
    /// Each UAV's detection window (Eq 6 with its own sensor; `uavs` tables).
    pub windows: Vec<DetectionWindow>,
    /// Each UAV's sensing: `sensing` with its own values ([`Scenario::uav_sensing`]).
    pub sensing: Vec<crate::scenario::SensingParams>,
    /// Mission cell of each UAV.
    pub uav_cells: Vec<usize>,
    /// Unit heading of each UAV's last move, zero when it stayed.
    pub headings: Vec<[f64; 2]>,
    /// Each UAV's last control (its heading); stay before the first step.
    pub last_controls: Vec<usize>,
    /// True target positions, metres.
    pub targets: Vec<[f64; 2]>,
    pub maps: SearchMaps,
    /// The observations of the last step, UAV by UAV.
    pub observations: Vec<Observation>,
    /// Steps taken.
    pub step: usize,
    /// With `[comms]`: the links of the last step ([`comms::draw_links`]); None before the first or without it.
    pub links: Option<comms::Links>,
    /// The exact force tables of Eq 1-3 for this grid (shared between worlds).
    pub field: std::sync::Arc<ForceField>,
    /// With `[comms]`: each UAV's own maps ([`crate::maps::beliefs`]); None without it.
    pub beliefs: Option<Beliefs>,
    /// What each UAV sends with the coming step besides its pose and readings
    /// ([`World::set_intents`]); reset after each step.
    intents: Vec<Intent>,
    rng_motion: Pcg64,
    rng_sensing: Pcg64,
    rng_comms: Pcg64,
    scratch: Vec<f64>,
    rows: RowScratch,
}

/// What a UAV sends with a step's message besides its pose and readings
/// (set by the mission before the step, [`World::set_intents`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Intent {
    /// Its plan for the step (first control applied in it); empty: none.
    pub plan: Vec<u8>,
    /// The target it tracks: it sees it, and clears its cell (Table 2, line 11).
    pub tracks: Option<usize>,
    /// The cell it holds after a false lock (it clears it as found).
    pub holds: Option<usize>,
    /// Whether it searches in the step.
    pub searching: bool,
}

/// Why a world could not be created.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CreateError {
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    #[error(transparent)]
    World(#[from] WorldError),
}

/// Bytes a world and its planner need, estimated before anything is allocated
/// (measured peak RSS of missions on grids of 6,400 to 102,400 probability
/// cells: about 580 bytes per cell for the world, most of it the nine
/// per-heading force tables of Eq 1-3, and 25-29 bytes per cell and horizon
/// step for the planner; the estimate rounds both up). `record_steps` adds the
/// per-step maps of a recorded mission. An area with a boundary or no-fly
/// zones adds its mask and the bounded cache of its distance fields
/// ([`crate::grid::mask::bytes_needed`]).
pub fn memory_needed(s: &Scenario, record_steps: Option<usize>) -> f64 {
    let g = Grid::new(&s.area);
    let (fine, cells) = (g.n_fine() as f64, g.n_cells() as f64);
    let threads = if s.planner.threads <= 0 { 2.0 } else { s.planner.threads as f64 };
    let masked = !s.area.boundary.is_empty() || !s.no_fly.is_empty();
    let mask = if masked { crate::grid::mask::bytes_needed(g.n_cells(), g.n_fine()) } else { 0.0 };
    let world = 640.0 * fine + 64.0 * cells + mask;
    let planner = 32.0 * s.horizon() as f64 * fine + 64.0 * threads * fine;
    // Each UAV's own maps, settled and current (`[comms]`, maps/beliefs.rs), and in each record.
    let own = if s.beliefs_per_uav() { s.uavs.len() as f64 * (8.0 * fine + 16.0 * cells) } else { 0.0 };
    let records = record_steps.map_or(0.0, |n| n as f64 * (8.0 * fine + 40.0 * cells + own));
    let beliefs = 2.0 * own;
    world + planner + optimizer_memory(s) + records + beliefs
}

/// Bytes the optimizers' population needs: N_P candidates of N_L genes
/// (measured peak RSS of one planning step at N_P, N_L of 2,000 to 4,000:
/// about 24 bytes per gene for IGAFA, 64 for PE-PSO with its velocities and
/// personal bests; rounded up to 80), and IGAFA's gene-location weights W, one
/// per reachable cell and gene (16 bytes each, Eq 28).
pub fn optimizer_memory(s: &Scenario) -> f64 {
    let g = Grid::new(&s.area);
    let (n_p, n_l) = (s.igafa.n_p as f64, s.igafa.n_l as f64);
    let reach = (2.0 * s.horizon() as f64 + 1.0).powi(2) * s.uavs.len().max(1) as f64;
    80.0 * n_p * n_l + 16.0 * n_l * reach.min(g.n_cells() as f64)
}

/// Refuse, before anything is allocated, what a mission or an env of `s`
/// could not run: more memory than the budget ([`check_memory`]), or a
/// target prior with no mass in the free cells (the probability map of
/// Eq 7 is computed, and cached for the world that follows).
pub fn preflight(s: &Scenario, record_steps: Option<usize>) -> Result<(), ScenarioError> {
    check_memory(s, record_steps)?;
    crate::maps::prior::initial_probability_shared(&Grid::of(s), &s.targets)?;
    Ok(())
}

/// Refuse, before any allocation, a world that would need more memory than the
/// budget (`UAVSEARCH_MEMORY_BUDGET`, default 2 GiB; see [`crate::scenario::limits`]).
pub fn check_memory(s: &Scenario, record_steps: Option<usize>) -> Result<(), ScenarioError> {
    use crate::scenario::limits::{memory_budget, show_bytes, MEMORY_BUDGET_VAR};
    let need = memory_needed(s, record_steps);
    let budget = memory_budget()?;
    if need > budget as f64 {
        let g = Grid::new(&s.area);
        let opt = optimizer_memory(s);
        if opt > need / 2.0 {
            return Err(ScenarioError::inconsistent(
                "igafa",
                format!(
                    "the optimizers' population of igafa.n_p = {} candidates of igafa.n_l = {} genes needs about {} (of {} in all), \
                     more than the memory budget of {}; use a smaller igafa.n_p or igafa.n_l, or raise the budget with {MEMORY_BUDGET_VAR}=SIZE (e.g. 8G)",
                    s.igafa.n_p, s.igafa.n_l, show_bytes(opt), show_bytes(need), show_bytes(budget as f64)
                ),
            ));
        }
        let what = if record_steps.is_some() { ", recording every step" } else { "" };
        return Err(ScenarioError::inconsistent(
            "area",
            format!(
                "a {} x {} m area at area.l_t = {} m ({} x {} probability cells{what}) needs about {}, more than the memory budget of {}; \
                 use a coarser area.l_t or a smaller area, or raise the budget with {MEMORY_BUDGET_VAR}=SIZE (e.g. 8G)",
                s.area.width, s.area.height, s.area.l_t, g.mx, g.my, show_bytes(need), show_bytes(budget as f64)
            ),
        ));
    }
    Ok(())
}

impl World {
    pub fn new(scenario: Scenario, seed: u64) -> Result<Self, CreateError> {
        scenario.validate()?;
        check_memory(&scenario, None)?;
        let grid = Grid::of(&scenario);
        let sensing: Vec<_> = (0..scenario.uavs.len()).map(|i| scenario.uav_sensing(i)).collect();
        let windows = sensing.iter().map(|s| DetectionWindow::new(s, grid.l_u)).collect();
        let prob = crate::maps::prior::initial_map(&grid, &scenario.targets, scenario.maps.prior)?;
        let uav_cells = scenario.uavs.iter().map(|u| {
            let (r, c) = grid.cell_of(u.position());
            grid.index(r, c)
        });
        let uav_cells: Vec<usize> = uav_cells.collect();
        let mut rng_place = stream(seed, Stream::Placement);
        let targets = targets::place_targets(&grid, &scenario.targets, &mut rng_place)?;
        let field = ForceField::shared(&grid, &scenario.motion);
        let maps = SearchMaps::new(grid.clone(), prob);
        let start: Vec<UavPose> = uav_cells.iter().map(|&cell| UavPose { cell, control: crate::grid::STAY }).collect();
        let beliefs = scenario.beliefs_per_uav().then(|| Beliefs::new(&maps, &start, scenario.comms.as_ref().map_or(0, |c| c.delay as usize)));
        Ok(World {
            beliefs,
            intents: Self::default_intents(&scenario),
            headings: vec![[0.0, 0.0]; uav_cells.len()],
            last_controls: vec![crate::grid::STAY; uav_cells.len()],
            field,
            rows: RowScratch::default(),
            uav_cells,
            targets,
            maps,
            observations: Vec::new(),
            step: 0,
            rng_motion: stream(seed, Stream::TargetMotion),
            rng_sensing: stream(seed, Stream::Sensing),
            rng_comms: stream(seed, Stream::Comms),
            links: None,
            scratch: vec![0.0; grid.n_fine()],
            windows,
            sensing,
            grid,
            scenario,
        })
    }

    pub fn n_uavs(&self) -> usize {
        self.uav_cells.len()
    }

    fn default_intents(s: &Scenario) -> Vec<Intent> {
        vec![Intent { searching: true, ..Intent::default() }; s.uavs.len()]
    }

    /// The maps UAV `uav` holds: its own with `[comms]`, else the shared ones.
    pub fn belief(&self, uav: usize) -> &SearchMaps {
        self.beliefs.as_ref().map_or(&self.maps, |b| b.maps(uav))
    }

    /// What each UAV sends with the coming step besides its pose and readings
    /// (read with `[comms]` only; without a call, no plan, nothing tracked or
    /// held, every UAV searching).
    pub fn set_intents(&mut self, intents: Vec<Intent>) -> Result<(), WorldError> {
        if intents.len() != self.n_uavs() {
            return Err(WorldError::ControlCount { expected: self.n_uavs(), got: intents.len() });
        }
        self.intents = intents;
        Ok(())
    }

    /// UAV `uav` locks on `cell` (Table 2, line 11): the cell is cleared in
    /// the shared maps and in the UAV's own, which sends the clear on.
    pub fn lock_cell(&mut self, uav: usize, cell: usize) {
        self.maps.clear_cell(cell);
        if let Some(b) = self.beliefs.as_mut() {
            b.lock(uav, cell);
        }
    }

    /// Whether UAV `uav` flies in the coming step (from `start_step` for
    /// `endurance` steps, `uavs` tables). An inactive UAV holds its cell
    /// (no other UAV enters it), neither moves nor senses, and the targets
    /// and Eq 10 do not see it (docs/assumptions.md, "UAVs that differ").
    pub fn is_active(&self, uav: usize) -> bool {
        self.scenario.uavs[uav].active_in(self.step)
    }

    /// [`Self::is_active`] of every UAV.
    pub fn active(&self) -> Vec<bool> {
        (0..self.n_uavs()).map(|i| self.is_active(i)).collect()
    }

    /// Whether UAV `uav` has left the mission for good (its endurance spent).
    pub fn has_left(&self, uav: usize) -> bool {
        self.scenario.uavs[uav].gone_by(self.step)
    }

    /// The side of the largest UAV window (the alarms' array).
    pub fn window_side(&self) -> usize {
        self.windows.iter().map(|w| w.side()).max().unwrap_or(1)
    }

    /// The poses of the UAVs the targets and Eq 10 see: the active ones.
    pub fn active_poses(&self) -> Vec<UavPose> {
        let mut poses = self.poses();
        if self.scenario.uavs_identical() {
            return poses;
        }
        let active = self.active();
        let mut i = 0;
        poses.retain(|_| {
            i += 1;
            active[i - 1]
        });
        poses
    }

    /// UAV positions (cell centres), metres.
    pub fn uav_positions(&self) -> Vec<[f64; 2]> {
        self.uav_cells.iter().map(|&c| self.grid.center(c)).collect()
    }

    /// Each UAV's cell and last control, as the prediction of Eq 10 needs them.
    pub fn poses(&self) -> Vec<UavPose> {
        self.uav_cells
            .iter()
            .zip(&self.last_controls)
            .map(|(&cell, &control)| UavPose { cell, control })
            .collect()
    }

    /// The mission cell of each true target.
    pub fn target_cells(&self) -> Vec<usize> {
        self.targets
            .iter()
            .map(|&t| {
                let (r, c) = self.grid.cell_of(t);
                self.grid.index(r, c)
            })
            .collect()
    }

    /// Check a set of controls, one per UAV, and return the cells they lead to.
    pub fn check_controls(&self, controls: &[i64]) -> Result<Vec<usize>, WorldError> {
        if controls.len() != self.n_uavs() {
            return Err(WorldError::ControlCount { expected: self.n_uavs(), got: controls.len() });
        }
        let mut next = Vec::with_capacity(controls.len());
        for (uav, (&u, &cell)) in controls.iter().zip(&self.uav_cells).enumerate() {
            if u < 0 || u >= N_CONTROLS as i64 {
                return Err(WorldError::ControlRange { uav, control: u });
            }
            if !self.is_active(uav) {
                // An inactive UAV's control is ignored: it holds its cell.
                next.push(cell);
                continue;
            }
            let to = self.grid.apply(cell, u as usize).ok_or_else(|| match self.grid.apply_rect(cell, u as usize) {
                Some(to) => WorldError::Masked { uav, control: u as usize, cell: to },
                None => WorldError::LeavesGrid { uav, control: u as usize },
            })?;
            if let Some(first) = next.iter().position(|&c| c == to) {
                return Err(WorldError::Collision { first, second: uav, cell: to });
            }
            next.push(to);
        }
        Ok(next)
    }

    /// Replace the true targets' positions (for experiments and tests).
    pub fn set_targets(&mut self, positions: Vec<[f64; 2]>) -> Result<(), WorldError> {
        for (j, p) in positions.iter().enumerate() {
            if !self.grid.contains(*p) {
                return Err(WorldError::OutOfRange {
                    field: format!("targets[{j}]"),
                    value: format!("[{}, {}]", p[0], p[1]),
                    allowed: format!("inside the area: x in [0, {}), y in [0, {})", self.grid.width, self.grid.height),
                });
            }
            if !self.grid.free_point(*p) {
                return Err(WorldError::OutOfRange {
                    field: format!("targets[{j}]"),
                    value: format!("[{}, {}]", p[0], p[1]),
                    allowed: "a free mission cell (inside area.boundary and outside every no_fly zone)".into(),
                });
            }
            if positions[..j].iter().any(|q| self.grid.cell_of(*q) == self.grid.cell_of(*p)) {
                return Err(WorldError::OutOfRange {
                    field: format!("targets[{j}]"),
                    value: format!("[{}, {}]", p[0], p[1]),
                    allowed: "a mission cell no other target holds".into(),
                });
            }
        }
        self.targets = positions;
        Ok(())
    }

    /// One step with one control per UAV (0-based, see [`crate::grid`]).
    pub fn step(&mut self, controls: &[i64]) -> Result<(), WorldError> {
        let next = self.check_controls(controls)?;
        // 1. The UAVs move; a heading is the direction of the last move.
        for (i, &u) in controls.iter().enumerate() {
            let u = if self.is_active(i) { u as usize } else { crate::grid::STAY };
            self.headings[i] = heading_of(u);
            self.last_controls[i] = u;
        }
        self.uav_cells = next;
        self.advance();
        Ok(())
    }

    /// Steps 2-5 of a step, after the UAVs have moved.
    fn advance(&mut self) {
        let active = self.active();
        let seen = |v: &[[f64; 2]]| v.iter().zip(&active).filter(|(_, &a)| a).map(|(p, _)| *p).collect::<Vec<_>>();
        let (uavs, headings) = (seen(&self.uav_positions()), seen(&self.headings));
        let motion = &self.scenario.motion;
        // 2. The targets move (Eq 1-5), evading the UAVs in the mission.
        targets::move_targets(&self.grid, &mut self.targets, &uavs, &headings, motion, &mut self.rng_motion);
        // 3. Eq 10, from the same UAV state.
        if self.scenario.maps.predict {
            let poses = self.active_poses();
            let eq10 = FieldPrediction { grid: &self.grid, field: &self.field, uavs: &poses, l_tmax: motion.l_tmax, cutoff: self.scenario.maps.force_cutoff };
            eq10.run_on(self.scenario.maps.threads as usize, &self.maps.prob, &mut self.scratch, &mut self.rows);
            std::mem::swap(&mut self.maps.prob, &mut self.scratch);
            // Eq 10 moves mass; where near-certain cells converge it can exceed 1,
            // which convention iii forbids (docs/assumptions.md): cap it.
            crate::maps::cap_at_one(&mut self.maps.prob);
        }
        // 4. Sensing.
        let target_cells = self.target_cells();
        let sensors = sensing::Sensors { windows: &self.windows, sensing: &self.sensing, active: &active };
        self.observations = sensing::sense(&self.grid, &sensors, &self.uav_cells, &target_cells, &mut self.rng_sensing);
        // 5. Eq 11-18.
        self.maps.update(&self.observations, &self.scenario.maps, self.scenario.sensing.likelihood);
        // 6. The links of the step, from the comms stream (no other stream moves).
        if let Some(c) = &self.scenario.comms {
            self.links = Some(comms::draw_links(c, &self.uav_positions(), &active, &mut self.rng_comms));
        }
        // 7. Each UAV's own maps.
        self.step_beliefs(&active, &target_cells);
        self.step += 1;
    }

    /// Step 7: the messages of the step and each UAV's own maps.
    fn step_beliefs(&mut self, active: &[bool], target_cells: &[usize]) {
        let intents = std::mem::replace(&mut self.intents, Self::default_intents(&self.scenario));
        let Some(beliefs) = self.beliefs.as_mut() else { return };
        let n = self.uav_cells.len();
        let hops = self.scenario.comms.as_ref().and_then(|c| c.hops).map(|h| h as usize);
        let reach = match &self.links {
            Some(l) => l.reach(hops),
            // No `[comms]` (decentralised planning alone): ideal links between the UAVs in the mission.
            None => (0..n * n).map(|k| k / n != k % n && active[k / n] && active[k % n]).collect(),
        };
        let mut msgs: Vec<Option<Message>> = vec![None; n];
        let mut obs: Vec<Vec<Observation>> = vec![Vec::new(); n];
        for o in &self.observations {
            obs[o.uav].push(*o);
        }
        for (i, it) in intents.into_iter().enumerate() {
            if !active[i] {
                continue;
            }
            let clears = it.tracks.map(|j| target_cells[j]).into_iter().chain(it.holds).collect();
            let pose = UavPose { cell: self.uav_cells[i], control: self.last_controls[i] };
            msgs[i] = Some(Message { pose, obs: std::mem::take(&mut obs[i]), clears, plan: it.plan, searching: it.searching });
        }
        let f = Fusion {
            grid: &self.grid,
            field: &self.field,
            params: &self.scenario.maps,
            model: self.scenario.sensing.likelihood,
            l_tmax: self.scenario.motion.l_tmax,
            uavs: &self.scenario.uavs,
        };
        beliefs.step(&f, self.step, msgs, reach);
    }

    /// The last step's alarms as an (N_U, gamma_D, gamma_D) row-major array:
    /// 1 alarm, 0 no alarm, -1 outside the grid or masked (not read). With
    /// UAVs of different gamma_D, the side is the largest ([`Self::window_side`]),
    /// each window centred in it; an inactive UAV's window is all -1.
    pub fn alarm_windows(&self) -> Vec<i8> {
        let side = self.window_side();
        let half = (side / 2) as i64;
        let mut out = vec![-1i8; self.n_uavs() * side * side];
        for o in &self.observations {
            let (ur, uc) = self.grid.row_col(self.uav_cells[o.uav]);
            let (r, c) = self.grid.row_col(o.cell);
            let k = ((r as i64 - ur as i64 + half) * side as i64 + (c as i64 - uc as i64 + half)) as usize;
            out[o.uav * side * side + k] = o.alarm as i8;
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn step_is_deterministic_for_a_seed() {
        let run = |seed| {
            let mut w = World::new(Scenario::paper(), seed).unwrap();
            for _ in 0..5 {
                w.step(&[1, 7, 0]).unwrap();
            }
            (w.targets.clone(), w.maps.prob.clone(), w.alarm_windows())
        };
        assert_eq!(run(7), run(7));
        assert_ne!(run(7).0, run(8).0);
    }

    #[test]
    fn bad_controls_are_refused() {
        let mut w = World::new(Scenario::paper(), 1).unwrap();
        assert!(matches!(w.step(&[1, 2]), Err(WorldError::ControlCount { .. })));
        assert!(matches!(w.step(&[1, 2, 9]), Err(WorldError::ControlRange { .. })));
        let mut s = Scenario::paper();
        s.uavs = vec![[50.0, 50.0].into(), [150.0, 50.0].into()];
        let mut w = World::new(s, 1).unwrap();
        assert!(matches!(w.step(&[5, 8]), Err(WorldError::LeavesGrid { .. })));
        assert!(matches!(w.step(&[0, 8]), Err(WorldError::Collision { .. })));
    }
}
