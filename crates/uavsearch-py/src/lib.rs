//! PyO3 bindings of uavsearch-core: type conversion only. The module is
//! private (`uavsearch._core`); the Python package re-exports what users need.

mod bench;
mod convert;
mod env;
mod env_options;
mod error;
mod mission;
mod planning;
mod model;
mod world;

use pyo3::prelude::*;

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    // SHA-256 of the core's source (build.rs): part of every stored run's code version.
    m.add("source_hash", env!("UAVSEARCH_SOURCE_HASH"))?;
    error::register(m)?;
    model::register(m)?;
    world::register(m)?;
    bench::register(m)?;
    mission::register(m)?;
    env::register(m)?;
    env_options::register(m)?;
    planning::register(m)?;
    Ok(())
}
