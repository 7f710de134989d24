//! uavsearch-core: the pure-Rust core of uavsearch, an implementation of
//! Wang, Guo, Zou, Li (2023), "Cooperative search for moving targets with the
//! ability to perceive and evade using multiple UAVs", Intell Robot 3(4).
//!
//! Indices are 0-based throughout; where the paper counts from 1 the code says so.

pub mod api;
pub mod encoding;
pub mod env;
pub mod error;
pub(crate) mod fasthash;
pub mod grid;
pub mod helper;
pub mod isa;
pub mod maps;
pub mod mission;
pub mod model;
pub mod objective;
pub mod optim;
pub mod planner;
pub mod rng;
pub mod scenario;
pub mod threads;
pub mod world;

pub use error::{ModelError, PlannerError, ScenarioError, WorldError};
pub use grid::Grid;
pub use scenario::{Prior, Scenario};
pub use world::World;
