//! A world's whole state as text, for pickling and multiprocessing: what the
//! world has become (positions, maps, last readings, random streams); what
//! follows from the scenario (grid, window, force tables) is rebuilt. Floats
//! are stored by their bits, so a restored world steps exactly as the original.

use super::{CreateError, World};
use crate::error::WorldError;
use crate::maps::beliefs::{BeliefParts, Beliefs, Known, Message};
use crate::maps::{Observation, SearchMaps, UavPose};
use crate::Scenario;
use rand_pcg::Pcg64;
use serde::{Deserialize, Serialize};

#[derive(Serialize, Deserialize)]
struct State {
    scenario: String,
    uav_cells: Vec<usize>,
    headings: Vec<[u64; 2]>,
    last_controls: Vec<usize>,
    targets: Vec<[u64; 2]>,
    prob: Vec<u64>,
    certainty: Vec<u64>,
    response: Vec<u64>,
    /// (uav, cell, p_d bits, p_false bits, alarm) per reading of the last step.
    observations: Vec<(usize, usize, u64, u64, bool)>,
    step: usize,
    rng_motion: Pcg64,
    rng_sensing: Pcg64,
    /// `[comms]` (absent in states written before it).
    #[serde(default)]
    rng_comms: Option<Pcg64>,
    #[serde(default)]
    links: Option<Vec<bool>>,
    /// Each UAV's own maps (`[comms]`; absent in states written before them).
    #[serde(default)]
    beliefs: Option<BeliefState>,
}

/// Maps by their bits: probability, certainty, response.
type MapBits = (Vec<u64>, Vec<u64>, Vec<u64>);
/// (uav, cell, p_d bits, p_false bits, alarm).
type ObsBits = (usize, usize, u64, u64, bool);
/// (cell, control).
type PoseBits = (usize, usize);

#[derive(Serialize, Deserialize)]
struct BeliefState {
    delay: usize,
    /// Per UAV: settled maps, current maps, known (pose, step, plan, searching) of each UAV.
    uavs: Vec<(MapBits, Option<MapBits>, Vec<(PoseBits, Option<usize>, Vec<u8>, bool)>)>,
    /// Per pending step: step, messages (pose, readings, clears, plan, searching), reach.
    sent: Vec<(usize, Vec<Option<(PoseBits, Vec<ObsBits>, Vec<usize>, Vec<u8>, bool)>>, Vec<bool>)>,
    last_reach: Vec<bool>,
    last_step: Option<usize>,
}

fn map_bits(m: &SearchMaps) -> MapBits {
    (bits(&m.prob), bits(&m.certainty), bits(&m.response))
}

fn map_of(grid: &crate::grid::Grid, m: &MapBits) -> Option<SearchMaps> {
    let ok = m.0.len() == grid.n_fine() && m.1.len() == grid.n_cells() && m.2.len() == grid.n_cells();
    ok.then(|| SearchMaps { grid: grid.clone(), prob: floats(&m.0), certainty: floats(&m.1), response: floats(&m.2) })
}

fn obs_bits(o: &Observation) -> ObsBits {
    (o.uav, o.cell, o.p_d.to_bits(), o.p_false.to_bits(), o.alarm)
}

fn obs_of(o: &ObsBits) -> Observation {
    Observation { uav: o.0, cell: o.1, p_d: f64::from_bits(o.2), p_false: f64::from_bits(o.3), alarm: o.4 }
}

fn pose_of(p: PoseBits) -> UavPose {
    UavPose { cell: p.0, control: p.1 }
}

impl BeliefState {
    fn of(b: &Beliefs) -> Self {
        let p = b.parts();
        let known = |k: &[Known]| k.iter().map(|k| ((k.pose.cell, k.pose.control), k.step, k.plan.clone(), k.searching)).collect();
        let msg = |m: &Message| ((m.pose.cell, m.pose.control), m.obs.iter().map(obs_bits).collect(), m.clears.clone(), m.plan.clone(), m.searching);
        BeliefState {
            delay: p.delay,
            uavs: p.maps.iter().map(|(s, c, k)| (map_bits(s), c.as_ref().map(map_bits), known(k))).collect(),
            sent: p.sent.iter().map(|(step, msgs, reach)| (*step, msgs.iter().map(|m| m.as_ref().map(msg)).collect(), reach.clone())).collect(),
            last_reach: p.last_reach,
            last_step: p.last_step,
        }
    }

    /// The beliefs, if every size fits the grid and the UAVs.
    fn beliefs(self, grid: &crate::grid::Grid, n_u: usize) -> Option<Beliefs> {
        let (n_cells, fits_pose) = (grid.n_cells(), |p: &PoseBits| p.0 < grid.n_cells() && p.1 < crate::grid::N_CONTROLS);
        if self.uavs.len() != n_u || self.last_reach.len() != n_u * n_u && !self.last_reach.is_empty() {
            return None;
        }
        let mut maps = Vec::with_capacity(n_u);
        for (s, c, k) in &self.uavs {
            let current = match c {
                Some(c) => Some(map_of(grid, c)?),
                None => None,
            };
            if k.len() != n_u || !k.iter().all(|k| fits_pose(&k.0)) {
                return None;
            }
            let known = k.iter().map(|k| Known { pose: pose_of(k.0), step: k.1, plan: k.2.clone(), searching: k.3 }).collect();
            maps.push((map_of(grid, s)?, current, known));
        }
        let mut sent = Vec::with_capacity(self.sent.len());
        for (step, msgs, reach) in self.sent {
            if msgs.len() != n_u || reach.len() != n_u * n_u {
                return None;
            }
            let mut out = Vec::with_capacity(n_u);
            for m in msgs {
                let m = match m {
                    Some((pose, obs, clears, plan, searching)) => {
                        let ok = fits_pose(&pose) && obs.iter().all(|o| o.0 < n_u && o.1 < n_cells) && clears.iter().all(|&c| c < n_cells);
                        if !ok {
                            return None;
                        }
                        Some(Message { pose: pose_of(pose), obs: obs.iter().map(obs_of).collect(), clears, plan, searching })
                    }
                    None => None,
                };
                out.push(m);
            }
            sent.push((step, out, reach));
        }
        Some(Beliefs::from_parts(BeliefParts { delay: self.delay, maps, sent, last_reach: self.last_reach, last_step: self.last_step }))
    }
}

pub(crate) fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

pub(crate) fn floats(v: &[u64]) -> Vec<f64> {
    v.iter().map(|&b| f64::from_bits(b)).collect()
}

pub(crate) fn pairs(v: &[[f64; 2]]) -> Vec<[u64; 2]> {
    v.iter().map(|p| [p[0].to_bits(), p[1].to_bits()]).collect()
}

pub(crate) fn unpairs(v: &[[u64; 2]]) -> Vec<[f64; 2]> {
    v.iter().map(|p| [f64::from_bits(p[0]), f64::from_bits(p[1])]).collect()
}

impl World {
    /// The whole state as JSON ([`World::from_state`] restores it).
    pub fn to_state(&self) -> String {
        let s = State {
            scenario: self.scenario.to_json(),
            uav_cells: self.uav_cells.clone(),
            headings: pairs(&self.headings),
            last_controls: self.last_controls.clone(),
            targets: pairs(&self.targets),
            prob: bits(&self.maps.prob),
            certainty: bits(&self.maps.certainty),
            response: bits(&self.maps.response),
            observations: self.observations.iter().map(|o| (o.uav, o.cell, o.p_d.to_bits(), o.p_false.to_bits(), o.alarm)).collect(),
            step: self.step,
            rng_motion: self.rng_motion.clone(),
            rng_sensing: self.rng_sensing.clone(),
            rng_comms: Some(self.rng_comms.clone()),
            links: self.links.as_ref().map(|l| l.up.clone()),
            beliefs: self.beliefs.as_ref().map(BeliefState::of),
        };
        serde_json::to_string(&s).expect("a world's state serialises")
    }

    /// A world from [`World::to_state`]'s text.
    pub fn from_state(text: &str) -> Result<World, CreateError> {
        let bad = |why: String| WorldError::OutOfRange { field: "state".into(), value: "the given text".into(), allowed: why };
        let s: State = serde_json::from_str(text).map_err(|e| bad(format!("a world state written by World.to_state ({e})")))?;
        let scenario = Scenario::from_json(&s.scenario)?;
        let mut w = World::new(scenario, 0)?;
        let (n_u, n_fine, n_cells) = (w.n_uavs(), w.grid.n_fine(), w.grid.n_cells());
        let fits = s.uav_cells.len() == n_u
            && s.headings.len() == n_u
            && s.last_controls.len() == n_u
            && s.targets.len() == w.targets.len()
            && s.prob.len() == n_fine
            && s.certainty.len() == n_cells
            && s.response.len() == n_cells
            && s.uav_cells.iter().all(|&c| c < n_cells)
            && s.last_controls.iter().all(|&u| u < crate::grid::N_CONTROLS)
            && s.observations.iter().all(|o| o.0 < n_u && o.1 < n_cells)
            && s.links.as_ref().is_none_or(|l| l.len() == n_u * n_u);
        if !fits {
            return Err(bad("a state whose sizes match its scenario".into()).into());
        }
        w.uav_cells = s.uav_cells;
        w.headings = unpairs(&s.headings);
        w.last_controls = s.last_controls;
        w.targets = unpairs(&s.targets);
        w.maps.prob = floats(&s.prob);
        w.maps.certainty = floats(&s.certainty);
        w.maps.response = floats(&s.response);
        w.observations = s
            .observations
            .into_iter()
            .map(|(uav, cell, p_d, p_false, alarm)| Observation { uav, cell, p_d: f64::from_bits(p_d), p_false: f64::from_bits(p_false), alarm })
            .collect();
        w.step = s.step;
        w.rng_motion = s.rng_motion;
        w.rng_sensing = s.rng_sensing;
        if let Some(r) = s.rng_comms {
            w.rng_comms = r;
        }
        w.links = s.links.map(|up| super::comms::Links { n: n_u, up });
        if w.beliefs.is_some() {
            // A state written before per-UAV maps, or one that does not fit, is refused.
            let b = s.beliefs.and_then(|b| b.beliefs(&w.grid, n_u));
            w.beliefs = Some(b.ok_or_else(|| bad("a state with each UAV's maps, as World.to_state writes with [comms]".into()))?);
        }
        Ok(w)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_restored_world_steps_as_the_original() {
        let mut a = World::new(Scenario::paper(), 11).unwrap();
        for _ in 0..4 {
            a.step(&[0, 2, 4]).unwrap();
        }
        let mut b = World::from_state(&a.to_state()).unwrap();
        for _ in 0..6 {
            a.step(&[1, 8, 5]).unwrap();
            b.step(&[1, 8, 5]).unwrap();
        }
        assert_eq!(a.maps, b.maps);
        assert_eq!(a.targets, b.targets);
        assert_eq!(a.alarm_windows(), b.alarm_windows());
        assert!(World::from_state("{}").is_err());
    }
}
