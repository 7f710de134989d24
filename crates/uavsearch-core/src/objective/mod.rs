//! The MPC objective of Section 4.2 (Eq 20-25), in two evaluation modes, and
//! the guidance term J_G beyond the paper ([`guidance`]).

pub mod guidance;
pub mod influence;
pub mod motion_cost;
pub mod prefix;
pub mod problem;
mod rollout;
pub mod sensor;
pub(crate) mod shared;

pub use influence::influence;
pub use motion_cost::{motion_cost_matrix, turn_cost_matrix};
pub use prefix::Prefixes;
pub use problem::{EvalScratch, PlanProblem};
pub use sensor::Sensor;
