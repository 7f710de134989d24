//! Criterion benchmarks of `uavsearch-core` (`benches/`), in a crate of their
//! own: as the core's dev-dependency, criterion and its dependencies (clap,
//! regex) were compiled for every `cargo test` of the core, which never ran
//! them. `cargo bench -p uavsearch-bench --bench predict` (or `plan`).
