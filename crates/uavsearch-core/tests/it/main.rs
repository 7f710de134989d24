//! The core's integration tests, one module per file, in one test binary:
//! one link instead of one per file, and their tests share one harness's
//! threads (cargo runs test binaries one after another). `cargo test -p
//! uavsearch-core --test it planner::` runs one module.

mod baselines;
mod beliefs;
mod comms;
mod decentralised;
mod determinism;
mod external;
mod horizon_default;
mod invariants;
mod mask_equivalence;
mod mask_invariants;
mod planner;
mod records;
mod uavs_differ;
mod warm_start;
