//! Many envs stepped together across threads (rayon), for learning: one call
//! steps every env, the caller (the binding) releases the GIL around it.

use super::{Layout, SearchEnv, StepOutcome};
use crate::error::PlannerError;
use crate::world::CreateError;
use crate::Scenario;
use rayon::prelude::*;

/// N envs of one scenario and options, each with its own seed.
pub struct EnvBatch {
    pub envs: Vec<SearchEnv>,
    /// Envs whose episode ended at the last step: the next step resets them.
    pending: Vec<bool>,
}

/// The seed of an env's next episode after an automatic reset: SplitMix64 of
/// the previous one (a fixed chain, so a batch's episodes follow from its seeds).
pub fn next_seed(seed: u64) -> u64 {
    crate::rng::splitmix(seed)
}

/// Bytes a batch of `n` envs of `s` needs: one world's share (the force
/// tables every world shares, [`crate::world::memory_needed`]) and, per env,
/// its maps, scratch and observation (measured peak RSS of batches of 100 and
/// 400 envs on the paper's grid: about 42 bytes per probability cell an env;
/// rounded up to 64, and 64 per mission cell).
pub fn batch_memory(s: &Scenario, n: usize) -> f64 {
    let g = crate::grid::Grid::new(&s.area);
    let per = 64.0 * g.n_fine() as f64 + 64.0 * g.n_cells() as f64 + 8.0 * (3 + s.uavs.len()) as f64 * g.n_cells() as f64;
    crate::world::memory_needed(s, None) + n as f64 * per
}

/// Refuse a batch that would need more memory than the budget, before any env is made.
pub fn check_batch_memory(s: &Scenario, n: usize) -> Result<(), crate::error::ScenarioError> {
    use crate::scenario::limits::{memory_budget, show_bytes, MEMORY_BUDGET_VAR};
    let (need, budget) = (batch_memory(s, n), memory_budget()?);
    if need > budget as f64 {
        return Err(crate::error::ScenarioError::range(
            "num_envs",
            n,
            format!(
                "a batch that fits the memory budget of {}: {n} envs of this scenario need about {}; use fewer envs, or raise the budget with {MEMORY_BUDGET_VAR}=SIZE (e.g. 8G)",
                show_bytes(budget as f64),
                show_bytes(need)
            ),
        ));
    }
    Ok(())
}

impl EnvBatch {
    pub fn new(scenario: &Scenario, options: super::EnvOptions, seeds: &[u64]) -> Result<Self, CreateError> {
        check_batch_memory(scenario, seeds.len())?;
        let envs = seeds
            .par_iter()
            .map(|&s| SearchEnv::new(scenario, options.clone(), s))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(EnvBatch { pending: vec![false; envs.len()], envs })
    }

    pub fn len(&self) -> usize {
        self.envs.len()
    }

    pub fn is_empty(&self) -> bool {
        self.envs.is_empty()
    }

    /// Reset every env, env i on `seeds[i]`.
    pub fn reset(&mut self, seeds: &[u64]) -> Result<(), CreateError> {
        self.envs.par_iter_mut().zip(seeds).try_for_each(|(e, &s)| e.reset(s))?;
        self.pending.fill(false);
        Ok(())
    }

    /// Step every env, env i with `actions[i * N_U..(i + 1) * N_U]`. An env
    /// whose episode ended at the previous step is reset instead (its
    /// actions ignored, the seed [`next_seed`] of its last), Gymnasium's
    /// next-step autoreset; its entry of the result is `(default, true)`.
    /// Every env's actions are checked before any env steps: on an error
    /// (the env's index and the error) nothing has changed.
    pub fn step(&mut self, actions: &[i64]) -> Result<Vec<(StepOutcome, bool)>, (usize, PlannerError)> {
        self.step_observe(actions, None)
    }

    /// [`Self::step`], and with `observe = Some((layout, out))` each env's
    /// observation written into its part of `out` (all zeros on entry) by the
    /// thread that stepped it, while its maps are in that core's cache.
    pub fn step_observe(&mut self, actions: &[i64], observe: Option<(Layout, &mut [f32])>) -> Result<Vec<(StepOutcome, bool)>, (usize, PlannerError)> {
        let n_u = self.envs.first().map_or(0, SearchEnv::n_uavs);
        if actions.len() != n_u * self.envs.len() {
            let got = actions.len();
            let expected = n_u * self.envs.len();
            return Err((0, PlannerError::ControlCount { step: 0, expected, got, searching: format!("{} envs x {n_u} UAVs", self.envs.len()) }));
        }
        for (i, e) in self.envs.iter().enumerate() {
            if !self.pending[i] {
                e.check(&actions[i * n_u..(i + 1) * n_u]).map_err(|err| (i, err))?;
            }
        }
        let one = |e: &mut SearchEnv, pending: bool, a: &[i64]| {
            if pending {
                let s = next_seed(e.seed);
                e.reset(s).expect("a scenario that made an env makes another");
                (StepOutcome::default(), true)
            } else {
                (e.step(a).expect("checked actions"), false)
            }
        };
        let per = self.envs.first().map_or(1, |e| observe.as_ref().map_or(1, |(l, _)| e.obs_len(*l))).max(1);
        let work = self.envs.par_iter_mut().zip(self.pending.par_iter()).zip(actions.par_chunks(n_u.max(1)));
        let out: Vec<(StepOutcome, bool)> = match observe {
            None => work.map(|((e, &p), a)| one(e, p, a)).collect(),
            Some((layout, obs)) => {
                work.zip(obs.par_chunks_mut(per))
                    .map(|(((e, &p), a), o)| {
                        let r = one(e, p, a);
                        e.observe(layout, o);
                        r
                    })
                    .collect()
            }
        };
        for (p, (o, reset)) in self.pending.iter_mut().zip(&out) {
            *p = !reset && (o.terminated || o.truncated);
        }
        Ok(out)
    }

    /// Every env's observation, env after env, into `out` (all zeros on entry).
    pub fn observe(&self, layout: Layout, out: &mut [f32]) {
        let per = self.envs.first().map_or(0, |e| e.obs_len(layout));
        if per == 0 {
            return;
        }
        self.envs.par_iter().zip(out.par_chunks_mut(per)).for_each(|(e, o)| e.observe(layout, o));
    }

    /// Every env's action masks, env after env (`N_U * 9` each).
    pub fn masks(&self, out: &mut [u8]) {
        let per = self.envs.first().map_or(0, |e| e.n_uavs() * crate::grid::N_CONTROLS);
        for (e, o) in self.envs.iter().zip(out.chunks_mut(per.max(1))) {
            e.masks(o);
        }
    }
}
