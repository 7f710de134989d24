//! Bindings of the env options (`uavsearch._core.EnvOptions`), their defaults
//! and their named choices: the envs' keywords are listed here once, and both
//! env constructors take one `EnvOptions`. Every default is the core's
//! ([`EnvOptions::default`]) and every name the core's ([`Named`]).

use pyo3::prelude::*;
use pyo3::types::PyDict;
use uavsearch_core::env::{Autoreset, EnvOptions, InvalidAction, Layout, Maps, Named, Reward};

/// A named choice ([`Named`]) from its name; the core's one-line message when unknown.
pub(crate) fn named<T: Named>(value: &str) -> PyResult<T> {
    T::parse(value).ok_or_else(|| crate::error::PlannerError::new_err(T::unknown(value)))
}

/// A named choice, or its default when None.
pub(crate) fn choice<T: Named>(value: Option<&str>, default: T) -> PyResult<T> {
    value.map_or(Ok(default), named)
}

/// A finite reward option, or its default when None.
fn finite(field: &str, value: Option<f64>, default: f64) -> PyResult<f64> {
    match value {
        Some(v) if !v.is_finite() => Err(crate::error::PlannerError::new_err(format!("{field} = {v} is out of range: must be a finite number"))),
        v => Ok(v.unwrap_or(default)),
    }
}

/// The options of an env or a batch (rewards, episode length, local window,
/// masked requests, whose maps); None is the core's default.
#[pyclass(name = "EnvOptions", module = "uavsearch._core", frozen)]
pub struct PyEnvOptions {
    pub(crate) inner: EnvOptions,
}

#[pymethods]
impl PyEnvOptions {
    #[new]
    #[pyo3(signature = (*, steps=None, window=None, reward=None, reward_found=None, false_lock_penalty=None, step_penalty=None, invalid_action=None, maps=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        steps: Option<usize>,
        window: Option<usize>,
        reward: Option<&str>,
        reward_found: Option<f64>,
        false_lock_penalty: Option<f64>,
        step_penalty: Option<f64>,
        invalid_action: Option<&str>,
        maps: Option<&str>,
    ) -> PyResult<Self> {
        let d = EnvOptions::default();
        let inner = EnvOptions {
            steps,
            window,
            reward: choice(reward, d.reward)?,
            reward_found: finite("reward_found", reward_found, d.reward_found)?,
            false_lock_penalty: finite("false_lock_penalty", false_lock_penalty, d.false_lock_penalty)?,
            step_penalty: finite("step_penalty", step_penalty, d.step_penalty)?,
            invalid: choice(invalid_action, d.invalid)?,
            maps: choice(maps, d.maps)?,
        };
        Ok(PyEnvOptions { inner })
    }

    fn __repr__(&self) -> String {
        let o = &self.inner;
        format!(
            "EnvOptions(steps={:?}, window={:?}, reward={:?}, reward_found={}, false_lock_penalty={}, step_penalty={}, invalid_action={:?}, maps={:?})",
            o.steps,
            o.window,
            o.reward.name(),
            o.reward_found,
            o.false_lock_penalty,
            o.step_penalty,
            o.invalid.name(),
            o.maps.name()
        )
    }
}

/// The env options' defaults, as the Python envs' keywords take them (`uavsearch.env.spaces.DEFAULTS`).
#[pyfunction]
fn env_defaults(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let d = EnvOptions::default();
    let out = PyDict::new(py);
    out.set_item("reward", d.reward.name())?;
    out.set_item("reward_found", d.reward_found)?;
    out.set_item("false_lock_penalty", d.false_lock_penalty)?;
    out.set_item("step_penalty", d.step_penalty)?;
    out.set_item("invalid_action", d.invalid.name())?;
    out.set_item("maps", d.maps.name())?;
    out.set_item("autoreset", Autoreset::default().name())?;
    Ok(out)
}

/// Every named choice of the env options: {keyword: [names, in order]}.
#[pyfunction]
fn env_choices(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let out = PyDict::new(py);
    out.set_item(Reward::FIELD, Reward::names())?;
    out.set_item(InvalidAction::FIELD, InvalidAction::names())?;
    out.set_item(Maps::FIELD, Maps::names())?;
    out.set_item(Layout::FIELD, Layout::names())?;
    out.set_item(Autoreset::FIELD, Autoreset::names())?;
    Ok(out)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyEnvOptions>()?;
    m.add_function(wrap_pyfunction!(env_defaults, m)?)?;
    m.add_function(wrap_pyfunction!(env_choices, m)?)?;
    Ok(())
}
