//! An env's and a batch's state as text, for pickling and deep copies
//! (SuperSuit's vector envs, multiprocessing, Ray workers): the options, the
//! episode's seed and the mission's state ([`Mission::to_state`], which holds
//! the world's maps and random streams). Floats are stored by their bits, so
//! a restored env steps exactly as the original.

use super::batch::{Autoreset, EnvBatch};
use super::{EnvOptions, InvalidAction, Maps, Named, Reward, SearchEnv};
use crate::error::WorldError;
use crate::mission::Mission;
use crate::world::CreateError;
use serde::{Deserialize, Serialize};

#[derive(Serialize, Deserialize)]
struct Options {
    steps: Option<usize>,
    window: Option<usize>,
    reward: String,
    reward_found: u64,
    false_lock_penalty: u64,
    step_penalty: u64,
    invalid: String,
    /// "own" or "shared" (a state written before the option: "own").
    #[serde(default = "own")]
    maps: String,
}

fn own() -> String {
    Maps::Own.name().into()
}

#[derive(Serialize, Deserialize)]
struct EnvState {
    options: Options,
    seed: u64,
    mission: String,
}

#[derive(Serialize, Deserialize)]
struct BatchState {
    envs: Vec<String>,
    pending: Vec<bool>,
    autoreset: String,
}

fn bad(why: String) -> CreateError {
    WorldError::OutOfRange { field: "state".into(), value: "the given text".into(), allowed: why }.into()
}

/// A named choice of a state's text.
fn state_choice<T: Named>(name: &str) -> Result<T, CreateError> {
    T::parse(name).ok_or_else(|| bad(format!("a state whose {} is {}", T::FIELD, T::allowed())))
}

impl SearchEnv {
    /// The whole state as JSON ([`SearchEnv::from_state`] restores it).
    pub fn to_state(&self) -> String {
        let o = &self.options;
        let options = Options {
            steps: o.steps,
            window: o.window,
            reward: o.reward.name().into(),
            reward_found: o.reward_found.to_bits(),
            false_lock_penalty: o.false_lock_penalty.to_bits(),
            step_penalty: o.step_penalty.to_bits(),
            invalid: o.invalid.name().into(),
            maps: o.maps.name().into(),
        };
        let mission = self.mission.to_state().expect("an env's mission has no planner and records nothing");
        serde_json::to_string(&EnvState { options, seed: self.seed, mission }).expect("an env's state serialises")
    }

    /// An env from [`SearchEnv::to_state`]'s text.
    pub fn from_state(text: &str) -> Result<SearchEnv, CreateError> {
        let s: EnvState = serde_json::from_str(text).map_err(|e| bad(format!("an env state written by to_state ({e})")))?;
        let o = s.options;
        let reward = state_choice::<Reward>(&o.reward)?;
        let invalid = state_choice::<InvalidAction>(&o.invalid)?;
        let maps = state_choice::<Maps>(&o.maps)?;
        let options = EnvOptions {
            maps,
            steps: o.steps,
            window: o.window,
            reward,
            reward_found: f64::from_bits(o.reward_found),
            false_lock_penalty: f64::from_bits(o.false_lock_penalty),
            step_penalty: f64::from_bits(o.step_penalty),
            invalid,
        };
        let mission = Mission::from_state(&s.mission)?;
        let scenario = mission.world.scenario.clone();
        let mut env = SearchEnv { scenario, options, mission, seed: s.seed, entropy: 0.0 };
        env.entropy = env.map_entropy();
        Ok(env)
    }
}

impl EnvBatch {
    /// The whole state of the batch as JSON ([`EnvBatch::from_state`] restores it).
    pub fn to_state(&self) -> String {
        let autoreset = self.autoreset.name().into();
        let s = BatchState { envs: self.envs.iter().map(SearchEnv::to_state).collect(), pending: self.pending.clone(), autoreset };
        serde_json::to_string(&s).expect("a batch's state serialises")
    }

    /// A batch from [`EnvBatch::to_state`]'s text.
    pub fn from_state(text: &str) -> Result<EnvBatch, CreateError> {
        let s: BatchState = serde_json::from_str(text).map_err(|e| bad(format!("a batch state written by to_state ({e})")))?;
        let autoreset = state_choice::<Autoreset>(&s.autoreset)?;
        if s.envs.is_empty() || s.pending.len() != s.envs.len() {
            return Err(bad("a batch state with one pending flag per env".into()));
        }
        let envs = crate::threads::map_with_caller(0, s.envs.iter().collect(), |t: &String| SearchEnv::from_state(t)).into_iter().collect::<Result<Vec<_>, _>>()?;
        let mut b = EnvBatch::of(envs, autoreset);
        b.pending = s.pending;
        Ok(b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Scenario;

    fn drive(e: &mut SearchEnv, k: usize) -> Vec<super::super::StepOutcome> {
        (0..k).map(|i| e.step(&[(i % 9) as i64, ((i + 3) % 9) as i64, 8]).unwrap()).collect()
    }

    #[test]
    fn a_restored_env_steps_as_the_original() {
        for reward in [Reward::Found, Reward::Information] {
            let o = EnvOptions { reward, step_penalty: 0.1, steps: Some(30), ..EnvOptions::default() };
            let mut a = SearchEnv::new(&Scenario::paper(), o, 5).unwrap();
            drive(&mut a, 7);
            let mut b = SearchEnv::from_state(&a.to_state()).unwrap();
            assert_eq!(b.scenario(), a.scenario());
            assert_eq!(b.options, a.options);
            assert_eq!(drive(&mut a, 30), drive(&mut b, 30));
            assert_eq!(a.mission().result, b.mission().result);
            a.reset(9).unwrap();
            b.reset(9).unwrap();
            assert_eq!(drive(&mut a, 5), drive(&mut b, 5));
        }
        assert!(SearchEnv::from_state("{}").is_err());
    }
}
