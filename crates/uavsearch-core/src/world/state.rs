//! A world's whole state as text, for pickling and multiprocessing: what the
//! world has become (positions, maps, last readings, random streams); what
//! follows from the scenario (grid, window, force tables) is rebuilt. Floats
//! are stored by their bits, so a restored world steps exactly as the original.

use super::{CreateError, World};
use crate::error::WorldError;
use crate::maps::Observation;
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
