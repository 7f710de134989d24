//! NumPy <-> Rust conversions shared by the bindings.

use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayDyn, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;

/// Copy any numpy array (contiguous or not) into a Vec, row-major.
pub fn to_vec<T: numpy::Element + Copy>(a: &PyReadonlyArrayDyn<'_, T>) -> Vec<T> {
    a.as_array().iter().copied().collect()
}

/// The shape of a numpy array.
pub fn shape_of<T: numpy::Element>(a: &PyReadonlyArrayDyn<'_, T>) -> Vec<usize> {
    a.shape().to_vec()
}

pub fn vec1<'py, T: numpy::Element>(py: Python<'py>, v: Vec<T>) -> Bound<'py, PyArray1<T>> {
    v.into_pyarray(py)
}

pub fn vec2<'py, T: numpy::Element>(py: Python<'py>, v: Vec<T>, rows: usize, cols: usize) -> Bound<'py, PyArray2<T>> {
    ndarray::Array2::from_shape_vec((rows, cols), v)
        .expect("the core returns rows * cols values")
        .into_pyarray(py)
}

pub fn vecn<'py, T: numpy::Element>(py: Python<'py>, v: Vec<T>, shape: &[usize]) -> Bound<'py, PyArrayDyn<T>> {
    ndarray::ArrayD::from_shape_vec(ndarray::IxDyn(shape), v)
        .expect("the core returns one value per element")
        .into_pyarray(py)
}

pub fn points(v: &[[f64; 2]]) -> Vec<f64> {
    v.iter().flatten().copied().collect()
}

/// Which exception an integer argument's error becomes.
#[derive(Clone, Copy)]
pub enum IntKind {
    Scenario,
    World,
    Model,
    Planner,
}

fn int_error(py: Python<'_>, kind: IntKind, msg: String) -> PyErr {
    match kind {
        IntKind::Scenario => crate::error::ScenarioError::new_err(msg),
        IntKind::World => crate::error::WorldError::new_err(msg),
        IntKind::Model => crate::error::model_error(py, msg),
        IntKind::Planner => crate::error::PlannerError::new_err(msg),
    }
}

fn shown(obj: &Bound<'_, PyAny>) -> String {
    obj.repr().map(|r| r.to_string()).unwrap_or_else(|_| "?".into())
}

/// One integer argument in [lo, hi]: a Python or numpy integer, not a bool, a
/// float, a string or anything else. The message names the field and the range.
pub fn int_in(obj: &Bound<'_, PyAny>, field: &str, lo: i128, hi: i128, kind: IntKind) -> PyResult<i128> {
    let py = obj.py();
    let range = format!("an integer in [{lo}, {hi}]");
    let is_bool = obj.get_type().name().map(|n| n.to_string() == "bool").unwrap_or(false);
    if is_bool {
        return Err(int_error(py, kind, format!("{field} = {} is out of range: must be {range}, not a boolean", shown(obj))));
    }
    let v: i128 = match obj.extract::<i128>() {
        Ok(v) => v,
        Err(_) => {
            // Too large for 128 bits, or not an integer at all.
            let is_int = obj.call_method0("__index__").is_ok();
            let what = if is_int { "" } else { &format!(" (got {})", obj.get_type().name().map(|n| n.to_string()).unwrap_or_default()) };
            return Err(int_error(py, kind, format!("{field} = {} is out of range: must be {range}{what}", shown(obj))));
        }
    };
    if v < lo || v > hi {
        return Err(int_error(py, kind, format!("{field} = {v} is out of range: must be {range}")));
    }
    Ok(v)
}

/// An integer argument against one of the core's named ranges (`limits.rs`).
pub fn int_ranged(obj: &Bound<'_, PyAny>, field: &str, range: uavsearch_core::scenario::limits::IntRange) -> PyResult<i128> {
    let v = int_in(obj, field, i128::MIN, i128::MAX, IntKind::Scenario)
        .map_err(|_| crate::error::ScenarioError::new_err(format!("{field} = {} is out of range: must be {}", shown(obj), range.allowed())))?;
    range.check_as(field, v).map_err(|e| crate::error::ScenarioError::new_err(e.to_string()))
}

/// A sequence of integers in [lo, hi]; element i is named `field[i]`.
pub fn int_list(obj: &Bound<'_, PyAny>, field: &str, lo: i128, hi: i128, kind: IntKind) -> PyResult<Vec<i128>> {
    let py = obj.py();
    if obj.is_instance_of::<pyo3::types::PyString>() || obj.is_instance_of::<pyo3::types::PyBytes>() {
        return Err(int_error(py, kind, format!("{field}: expected a sequence of integers, got a string")));
    }
    let items: Vec<Bound<'_, PyAny>> = obj
        .try_iter()
        .map_err(|_| int_error(py, kind, format!("{field}: expected a sequence of integers, got {}", shown(obj))))?
        .collect::<PyResult<_>>()?;
    items.iter().enumerate().map(|(i, x)| int_in(x, &format!("{field}[{i}]"), lo, hi, kind)).collect()
}
