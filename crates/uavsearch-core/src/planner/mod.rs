//! Planners: each step they choose the searching UAVs' next controls.
//!
//! [`MpcPlanner`] is the MPC of Section 4 with any [`crate::optim::Optimizer`];
//! the search methods of Section 6.5 implement the same [`Planner`] trait.

pub mod coordination;
pub mod coverage;
pub mod coverage_masked;
pub mod greedy;
pub mod mpc;
pub mod random_walk;
pub mod registry;
pub mod scorer;

pub use coverage::Coverage;
pub use greedy::Greedy;
pub use mpc::MpcPlanner;
pub use random_walk::RandomWalk;
pub use registry::{build, optimizer, METHODS};
pub use scorer::BatchScorer;

use crate::world::World;

/// What a planner is asked each step.
pub struct PlanRequest<'a> {
    pub world: &'a World,
    /// The UAVs that search (the others track found targets).
    pub searching: &'a [usize],
    /// The step k (0-based).
    pub step: usize,
    /// The mission's seed; a planner derives its random stream from it.
    pub seed: u64,
    /// Decentralised planning: what the one UAV in `searching` knows (its
    /// own maps, the others as it has heard of them); None: plan centrally
    /// on the world's shared maps.
    pub view: Option<&'a coordination::UavView<'a>>,
}

/// What a planner returns.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PlanOutput {
    /// The next control of each searching UAV, in `searching` order.
    pub controls: Vec<usize>,
    /// The whole plan, `plan[s * horizon + q]`, if the planner has one.
    pub plan: Vec<u8>,
    pub horizon: usize,
    /// The best fitness after each iteration (the convergence curve).
    pub convergence: Vec<f64>,
    /// Candidates proposed up to each point of `convergence`.
    pub convergence_evaluations: Vec<usize>,
    /// Candidates the optimizer proposed (the budget).
    pub evaluations: usize,
    /// Objective evaluations actually computed (identical decoded plans are
    /// evaluated once per step).
    pub objective_calls: usize,
    /// Of those evaluations' steps of the horizon, the ones resumed from a
    /// prefix shared with a plan computed before, and the ones computed
    /// (shared mode, on the calling thread: [`crate::objective::Prefixes`]).
    pub steps_shared: usize,
    pub steps_computed: usize,
    pub best: f64,
}

pub trait Planner: Send + Sync {
    fn name(&self) -> &str;
    fn plan(&mut self, req: &PlanRequest<'_>) -> PlanOutput;
    /// Whether the planner reads the maps, so that decentralised planning
    /// gives each UAV its own ([`PlanRequest::view`]). Those that do not
    /// (coverage, random walk) plan centrally in every coordination mode.
    fn reads_beliefs(&self) -> bool {
        false
    }
}
