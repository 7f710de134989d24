//! The one batch scorer of the MPC step (Eq 19): J (Eq 25) of a batch of
//! decoded candidates, each distinct plan computed once per planning step,
//! the best so far and the convergence curve. Both the built-in MPC
//! ([`super::MpcPlanner`]) and the optimizer bridge
//! ([`crate::api::bridge::BridgeProblem`]) score their batches here.
//!
//! Threads: with `planner.threads = 1` (the default) the plans are scored on
//! the calling thread, in order, with one scratch kept across batches: no
//! thread pool and no wake-ups. With N > 1, on the calling thread and N - 1
//! workers of the process's pools; with 0, as many threads as cores
//! ([`crate::threads::map_with_caller`], the pool looked up at each batch, so
//! a scorer made before a `fork` works in the child). The sorted batch is cut
//! into a few runs of neighbours per thread, each taken by the next thread
//! free and scored with that thread's lane: a prefix tree ([`Prefixes`]) and
//! a scratch, kept across the step's batches, so plans share their first
//! steps on any thread count (one thread: every run in order, with lane 0).
//! A plan's J does not depend on where it is computed, nor on which plans
//! were computed before it, so the results are the same on any thread count.

use crate::objective::{EvalScratch, PlanProblem, Prefixes};
use crate::fasthash::FastMap;

type PlanCache = FastMap<Vec<u8>, f64>;

/// Runs of a batch per thread (so that a thread that starts late or runs
/// slower takes fewer), and the fewest plans a run holds.
const RUNS_PER_THREAD: usize = 4;
const MIN_RUN: usize = 2;

/// A plan's controls step by step: `[s * N_K + q]` read q-major.
fn step_major(plan: &[u8], nk: usize) -> impl Iterator<Item = u8> + '_ {
    let ns = plan.len() / nk;
    (0..nk).flat_map(move |q| (0..ns).map(move |s| plan[s * nk + q]))
}

/// Scores batches of plans for one planning step and keeps the best.
pub struct BatchScorer {
    /// `planner.threads` (0: every core).
    threads: usize,
    cache: PlanCache,
    /// Each thread's scratch and the step's prefixes ([`Prefixes`]): one lane
    /// per thread ([`crate::threads::map_on_lanes`]; lane 0, the calling thread's).
    lanes: Vec<std::sync::Mutex<(EvalScratch, Prefixes)>>,
    /// Candidates scored (the budget used), distinct plans computed.
    pub evaluations: usize,
    pub objective_calls: usize,
    /// The best J so far and its plan (`[s * N_K + q]`, empty before any).
    pub best: f64,
    pub best_plan: Vec<u8>,
    /// The best after each batch, and the candidates scored up to it.
    pub convergence: Vec<f64>,
    pub convergence_evaluations: Vec<usize>,
}

impl BatchScorer {
    /// A scorer on `threads` threads (`planner.threads`: 0 all cores).
    pub fn new(threads: i64) -> Self {
        BatchScorer {
            threads: threads.max(0) as usize,
            cache: PlanCache::default(),
            lanes: Vec::new(),
            evaluations: 0,
            objective_calls: 0,
            best: f64::INFINITY,
            best_plan: Vec::new(),
            convergence: Vec::new(),
            convergence_evaluations: Vec::new(),
        }
    }

    /// Steps of the step's plans resumed from a shared prefix, and steps
    /// computed, over every thread's prefix tree ([`Prefixes`]).
    pub fn steps_shared_and_computed(&self) -> (usize, usize) {
        self.lanes.iter().fold((0, 0), |(s, c), l| {
            let l = l.lock().unwrap_or_else(|e| e.into_inner());
            (s + l.1.steps_shared, c + l.1.steps_computed)
        })
    }

    /// Start a new planning step (forget the plans scored and the best).
    pub fn reset(&mut self) {
        self.cache.clear();
        for l in &mut self.lanes {
            l.get_mut().unwrap_or_else(|e| e.into_inner()).1.clear();
        }
        self.evaluations = 0;
        self.objective_calls = 0;
        self.best = f64::INFINITY;
        self.best_plan.clear();
        self.convergence.clear();
        self.convergence_evaluations.clear();
    }

    /// J of each plan of a batch (`None`, an illegal candidate: infinity),
    /// in order; the best so far and the convergence curve are updated.
    pub fn score(&mut self, pb: &PlanProblem, plans: &[Option<Vec<u8>>]) -> Vec<f64> {
        // Each new plan once; sorted, so that the work does not depend on the
        // batch's order, step by step (every UAV's control at the first step,
        // then the second, ...), so that plans sharing first steps are neighbours.
        let mut todo: Vec<&Vec<u8>> = plans.iter().flatten().filter(|c| !self.cache.contains_key(*c)).collect();
        let nk = pb.horizon.max(1);
        todo.sort_by(|a, b| step_major(a, nk).cmp(step_major(b, nk)));
        todo.dedup();
        let parts = crate::threads::lanes(self.threads, usize::MAX);
        if self.lanes.len() != parts {
            self.lanes = (0..parts).map(|_| Default::default()).collect();
        }
        // Runs of sorted neighbours, a few per thread, each taken by the next
        // thread free and scored with that thread's lane (one thread: all of
        // them in order on the calling thread, with lane 0).
        let size = todo.len().div_ceil(RUNS_PER_THREAD * parts).max(MIN_RUN);
        let lanes = &self.lanes;
        let runs = crate::threads::map_on_lanes(self.threads, todo.chunks(size).collect(), |l, run| {
            let mut lane = lanes[l].lock().unwrap_or_else(|e| e.into_inner());
            let (sc, pre) = &mut *lane;
            run.iter().map(|c| pre.evaluate(pb, c, sc)).collect::<Vec<f64>>()
        });
        let values = runs.concat();
        self.objective_calls += todo.len();
        for (c, v) in todo.into_iter().zip(values) {
            self.cache.insert(c.clone(), v);
        }
        let fitness: Vec<f64> = plans.iter().map(|c| c.as_ref().map_or(f64::INFINITY, |c| self.cache[c])).collect();
        for (c, &f) in plans.iter().zip(&fitness) {
            if let Some(c) = c {
                if f < self.best {
                    self.best = f;
                    self.best_plan.clone_from(c);
                }
            }
        }
        self.evaluations += plans.len();
        self.convergence.push(self.best);
        self.convergence_evaluations.push(self.evaluations);
        fitness
    }
}

#[cfg(test)]
mod tests {
    use crate::planner::{build, PlanRequest};
    use crate::{Scenario, World};

    /// The 6v2 case at N_K 20 (the bench's), its first planning step: the
    /// prefixes are shared (a step logged on Dec 24 shared 37% of its steps),
    /// and on 2 and 3 threads, each with its own tree, too, with the same plan.
    #[test]
    fn a_planning_step_shares_the_first_steps_of_its_plans() {
        let mut s = Scenario::paper();
        for p in [[3150.0, 650.0], [3550.0, 2050.0], [2750.0, 3650.0]] {
            s.uavs.push(p.into());
        }
        s.planner.horizon = Some(20);
        let w = World::new(s.clone(), 0).unwrap();
        let searching: Vec<usize> = (0..w.n_uavs()).collect();
        let req = PlanRequest { world: &w, searching: &searching, step: 0, seed: 1, view: None };
        let o = build("csmtpe", &s).unwrap().plan(&req);
        assert_eq!(o.steps_shared + o.steps_computed, o.objective_calls * 20);
        assert!(o.steps_shared * 5 > o.steps_computed, "shared {} of {}", o.steps_shared, o.steps_shared + o.steps_computed);
        for threads in [2, 3] {
            s.planner.threads = threads;
            let p = build("csmtpe", &s).unwrap().plan(&req);
            assert_eq!((p.best.to_bits(), &p.plan, &p.convergence), (o.best.to_bits(), &o.plan, &o.convergence));
            assert_eq!((p.objective_calls, p.steps_shared + p.steps_computed), (o.objective_calls, o.objective_calls * 20));
            // Cut into runs, a thread's tree misses the prefixes of the others'.
            assert!(p.steps_shared * 5 > p.steps_computed && p.steps_shared <= o.steps_shared, "{threads} threads: shared {}", p.steps_shared);
        }
    }
}
