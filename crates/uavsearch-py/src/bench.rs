//! Binding of the core's timing helpers (`uavsearch bench`).

use crate::error::PyUavSearchErr;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use uavsearch_core::api::bench::{time_plan, time_predict, PredictPath};
use uavsearch_core::Scenario;

/// Seconds per Eq 10 step, one per repeat; `path` is "field" or "generic".
#[pyfunction]
pub fn bench_predict(py: Python<'_>, scenario_json: &str, controls: Vec<usize>, repeats: &Bound<'_, PyAny>, path: &str) -> PyResult<Vec<f64>> {
    let repeats = crate::convert::int_ranged(repeats, "repeats", uavsearch_core::scenario::limits::REPEATS)? as usize;
    let which = match path {
        "field" => PredictPath::Field,
        "generic" => PredictPath::Generic,
        other => return Err(pyo3::exceptions::PyValueError::new_err(format!("path = {other:?}: must be \"field\" or \"generic\""))),
    };
    let s = Scenario::from_json(scenario_json).map_err(PyUavSearchErr::from)?;
    Ok(py.detach(|| time_predict(&s, &controls, repeats, which)).map_err(PyUavSearchErr::from)?)
}

/// Planning-step timing of a method on a scenario's start (Table 5).
#[pyfunction]
pub fn bench_plan<'py>(py: Python<'py>, scenario_json: &str, method: &str, repeats: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyDict>> {
    let repeats = crate::convert::int_ranged(repeats, "plan_repeats", uavsearch_core::scenario::limits::PLAN_REPEATS)? as usize;
    let s = Scenario::from_json(scenario_json).map_err(PyUavSearchErr::from)?;
    let m = method.to_string();
    let t = py.detach(|| time_plan(&s, &m, repeats)).map_err(crate::error::UavSearchError::new_err)?;
    let d = PyDict::new(py);
    d.set_item("seconds", t.seconds)?;
    d.set_item("evaluations", t.evaluations)?;
    d.set_item("objective_calls", t.objective_calls)?;
    d.set_item("steps_shared", t.steps_shared)?;
    d.set_item("seconds_per_objective", t.seconds_per_objective)?;
    Ok(d)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(bench_predict, m)?)?;
    m.add_function(wrap_pyfunction!(bench_plan, m)?)?;
    Ok(())
}
