//! Many envs stepped together across threads, for learning: one call steps
//! every env, on the calling thread and the workers of a pool, each env taken
//! by whichever is free next ([`crate::threads::map_with_caller`]); the caller
//! (the binding) releases the GIL around it.

use super::{Layout, SearchEnv, StepOutcome};
use crate::error::PlannerError;
use crate::world::CreateError;
use crate::Scenario;

/// When an env of a batch whose episode ended starts its next one
/// (Gymnasium 1.x's autoreset modes `NEXT_STEP` and `SAME_STEP`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Autoreset {
    /// At the next step, which resets it instead of stepping it (its actions
    /// ignored, reward 0): Gymnasium's default.
    #[default]
    NextStep,
    /// At once, in the step that ended it: the step's observation is the new
    /// episode's first, the last one of the old is kept aside
    /// ([`EnvBatch::final_observations`]); Stable-Baselines3's convention.
    SameStep,
}

/// N envs of one scenario and options, each with its own seed.
pub struct EnvBatch {
    pub envs: Vec<SearchEnv>,
    /// Envs whose episode ended at the last step: the next step resets them ([`Autoreset::NextStep`]).
    pub(super) pending: Vec<bool>,
    pub(super) autoreset: Autoreset,
    /// With [`Autoreset::SameStep`], the last observation of each episode that
    /// ended at the last step (observed steps only); None for the others.
    finals: Vec<Option<Vec<f32>>>,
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
        let envs = crate::threads::map_with_caller(0, seeds.to_vec(), |s| SearchEnv::new(scenario, options.clone(), s)).into_iter().collect::<Result<Vec<_>, _>>()?;
        Ok(Self::of(envs, Autoreset::NextStep))
    }

    pub(super) fn of(envs: Vec<SearchEnv>, autoreset: Autoreset) -> Self {
        EnvBatch { pending: vec![false; envs.len()], finals: vec![None; envs.len()], autoreset, envs }
    }

    /// The batch with autoreset mode `mode` (before its first step).
    pub fn with_autoreset(mut self, mode: Autoreset) -> Self {
        self.autoreset = mode;
        self
    }

    pub fn autoreset(&self) -> Autoreset {
        self.autoreset
    }

    /// With [`Autoreset::SameStep`], the last observation of each env whose
    /// episode ended at the last observed step (None for the others).
    pub fn final_observations(&self) -> &[Option<Vec<f32>>] {
        &self.finals
    }

    pub fn len(&self) -> usize {
        self.envs.len()
    }

    pub fn is_empty(&self) -> bool {
        self.envs.is_empty()
    }

    /// Reset every env, env i on `seeds[i]`.
    pub fn reset(&mut self, seeds: &[u64]) -> Result<(), CreateError> {
        let work: Vec<_> = self.envs.iter_mut().zip(seeds.iter().copied()).collect();
        crate::threads::map_with_caller(0, work, |(e, s)| e.reset(s)).into_iter().collect::<Result<(), _>>()?;
        self.pending.fill(false);
        self.finals.fill(None);
        Ok(())
    }

    /// Step every env, env i with `actions[i * N_U..(i + 1) * N_U]`. An env
    /// whose episode ends is reset on the seed [`next_seed`] of its last, as
    /// the batch's [`Autoreset`] mode says. With [`Autoreset::NextStep`], an
    /// env whose episode ended at the previous step is reset instead of
    /// stepped (its actions ignored); its entry of the result is `(default,
    /// true)`. With [`Autoreset::SameStep`] an env whose episode ends is
    /// stepped and reset at once: its entry is `(the step's outcome, true)`.
    /// Every env's actions are checked before any env steps: on an error
    /// (the env's index and the error) nothing has changed.
    pub fn step(&mut self, actions: &[i64]) -> Result<Vec<(StepOutcome, bool)>, (usize, PlannerError)> {
        self.step_observe(actions, None)
    }

    /// [`Self::step`], and with `observe = Some((layout, out))` each env's
    /// observation written into its part of `out` (all zeros on entry) by the
    /// thread that stepped it, while its maps are in that core's cache (and
    /// with [`Autoreset::SameStep`] the last observation of each episode that
    /// ended kept for [`Self::final_observations`]).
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
        let mode = self.autoreset;
        let layout = observe.as_ref().map(|(l, _)| *l);
        let restart = |e: &mut SearchEnv| {
            let s = next_seed(e.seed);
            e.reset(s).expect("a scenario that made an env makes another");
        };
        let one = |e: &mut SearchEnv, pending: bool, a: &[i64], obs: Option<&mut [f32]>| {
            let mut last = None;
            let r = if pending {
                restart(e);
                (StepOutcome::default(), true)
            } else {
                let o = e.step(a).expect("checked actions");
                let ended = o.terminated || o.truncated;
                if ended && mode == Autoreset::SameStep {
                    if let Some(l) = layout {
                        let mut f = vec![0f32; e.obs_len(l)];
                        e.observe(l, &mut f);
                        last = Some(f);
                    }
                    restart(e);
                }
                (o, ended && mode == Autoreset::SameStep)
            };
            if let (Some(l), Some(o)) = (layout, obs) {
                e.observe(l, o);
            }
            (r, last)
        };
        let per = self.envs.first().map_or(1, |e| layout.map_or(1, |l| e.obs_len(l))).max(1);
        let (envs, pending) = (&mut self.envs, &self.pending);
        let mut obs = observe.map(|(_, o)| o.chunks_mut(per));
        let work: Vec<_> = envs.iter_mut().zip(pending.iter()).zip(actions.chunks(n_u.max(1))).map(|((e, &p), a)| (e, p, a, obs.as_mut().and_then(Iterator::next))).collect();
        let out = crate::threads::map_with_caller(0, work, |(e, p, a, o)| one(e, p, a, o));
        let (out, finals): (Vec<_>, Vec<_>) = out.into_iter().unzip();
        self.finals = finals;
        for (p, (o, reset)) in self.pending.iter_mut().zip(&out) {
            *p = mode == Autoreset::NextStep && !reset && (o.terminated || o.truncated);
        }
        Ok(out)
    }

    /// Every env's observation, env after env, into `out` (all zeros on entry).
    pub fn observe(&self, layout: Layout, out: &mut [f32]) {
        let per = self.envs.first().map_or(0, |e| e.obs_len(layout));
        if per == 0 {
            return;
        }
        let work: Vec<_> = self.envs.iter().zip(out.chunks_mut(per)).collect();
        crate::threads::map_with_caller(0, work, |(e, o)| e.observe(layout, o));
    }

    /// Every env's action masks, env after env (`N_U * 9` each).
    pub fn masks(&self, out: &mut [u8]) {
        let per = self.envs.first().map_or(0, |e| e.n_uavs() * crate::grid::N_CONTROLS);
        for (e, o) in self.envs.iter().zip(out.chunks_mut(per.max(1))) {
            e.masks(o);
        }
    }
}
