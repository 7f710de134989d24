//! Optimizers of the MPC problem behind one ask/tell interface (Section 5).
//!
//! An optimizer proposes a batch of genomes (`ask`), is told their fitness
//! (`tell`), and says when it is done. The driver ([`crate::planner`])
//! evaluates batches in parallel and keeps the best-so-far and the
//! convergence curve, so a new optimizer only has to implement these methods;
//! the split follows pymoo's `Algorithm.ask` / `Algorithm.tell`.

pub mod abc;
pub mod de;
pub mod ga;
pub mod gene_location;
pub mod igafa;
mod igafa_ops;
pub mod pso;
pub mod random;
pub mod real;
pub mod space;

pub use gene_location::gene_location;
pub use abc::Abc;
pub use de::De;
pub use ga::{Ga, GaEncoding};
pub use igafa::Igafa;
pub use pso::Pso;
pub use real::RealEncoding;
pub use random::RandomSearch;
pub use space::{Genome, SearchSpace};

use rand_pcg::Pcg64;

/// The budget of evaluations every optimizer gets on a scenario: IGAFA's,
/// N_P + N_IT (2 ceil(N_P P_c1 / 2) + ceil(N_P P_c2) + ceil(N_P P_m)) (Table 1).
/// With the defaults it is N_P (N_IT + 1) = 1240.
pub fn evaluation_budget(s: &crate::Scenario) -> usize {
    let g = &s.igafa;
    let np = g.n_p as f64;
    let children = 2 * (np * g.p_c1 / 2.0).ceil() as usize + (np * g.p_c2).ceil() as usize + (np * g.p_m).ceil() as usize;
    g.n_p as usize + g.n_it as usize * children
}

/// One optimizer of the MPC problem (minimisation).
pub trait Optimizer: Send {
    /// A short name for reports ("igafa", "pe-ga", ...).
    fn name(&self) -> &'static str;
    /// The next batch to evaluate. One batch is one iteration of the
    /// convergence curve; the first batch is the initial population.
    fn ask(&mut self, space: &SearchSpace, rng: &mut Pcg64) -> Vec<Genome>;
    /// The fitness of the batch just asked, in order.
    fn tell(&mut self, space: &SearchSpace, genomes: Vec<Genome>, fitness: Vec<f64>, rng: &mut Pcg64);
    /// Whether the optimizer has finished.
    fn done(&self) -> bool;
    /// The initial-population hook (warm start, `planner.warm_start`):
    /// genomes to put in the first batch in place of as many random ones, so
    /// the budget is unchanged. Called before the first `ask`; an optimizer
    /// that takes no seeds ignores them (the default).
    fn seed(&mut self, _genomes: Vec<Genome>) {}
}
