//! Mapping of the core's error enums to Python exceptions.
//!
//! Every exception derives from one base class, `uavsearch.UavSearchError`
//! (the layout follows polars' `polars-python/src/error.rs`).

use pyo3::create_exception;
use pyo3::exceptions::{PyException, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyTuple, PyType};
use uavsearch_core::world::CreateError;
use uavsearch_core::{
    ModelError as CoreModelError, PlannerError as CorePlannerError, ScenarioError as CoreScenarioError, WorldError as CoreWorldError,
};

create_exception!(uavsearch, UavSearchError, PyException, "Base class of every uavsearch error.");
create_exception!(uavsearch, ScenarioError, UavSearchError, "A scenario value is out of range or inconsistent.");
create_exception!(uavsearch, WorldError, UavSearchError, "A world cannot carry out a request (bad controls, placement).");

/// `ModelError` derives from both `UavSearchError` and `ValueError`: an
/// argument outside a function's domain is a bad value, as Python users expect.
static MODEL_ERROR: PyOnceLock<Py<PyType>> = PyOnceLock::new();

pub fn model_error_type(py: Python<'_>) -> &Bound<'_, PyType> {
    MODEL_ERROR
        .get_or_init(py, || {
            let bases = PyTuple::new(py, [py.get_type::<UavSearchError>(), py.get_type::<PyValueError>()]).expect("a tuple of two types");
            // SAFETY: a valid name, doc and tuple of base classes; the result is a new type or an error.
            unsafe {
                let t = pyo3::ffi::PyErr_NewExceptionWithDoc(
                    c"uavsearch.ModelError".as_ptr(),
                    c"Bad arguments to an equation-level function (also a ValueError).".as_ptr(),
                    bases.as_ptr(),
                    std::ptr::null_mut(),
                );
                Bound::from_owned_ptr(py, t).cast_into_unchecked::<PyType>().unbind()
            }
        })
        .bind(py)
}

/// A ModelError with a message.
pub fn model_error(py: Python<'_>, msg: String) -> PyErr {
    PyErr::from_type(model_error_type(py).clone(), msg)
}
create_exception!(uavsearch, PlannerError, UavSearchError, "A planner cannot be built (unknown method, bad option).");

/// One wrapper over every core error, converted into the matching exception.
pub enum PyUavSearchErr {
    Scenario(CoreScenarioError),
    World(CoreWorldError),
    Model(CoreModelError),
    Planner(CorePlannerError),
}

impl From<CorePlannerError> for PyUavSearchErr {
    fn from(e: CorePlannerError) -> Self {
        PyUavSearchErr::Planner(e)
    }
}

impl From<CoreScenarioError> for PyUavSearchErr {
    fn from(e: CoreScenarioError) -> Self {
        PyUavSearchErr::Scenario(e)
    }
}

impl From<CoreWorldError> for PyUavSearchErr {
    fn from(e: CoreWorldError) -> Self {
        PyUavSearchErr::World(e)
    }
}

impl From<CoreModelError> for PyUavSearchErr {
    fn from(e: CoreModelError) -> Self {
        PyUavSearchErr::Model(e)
    }
}

impl From<CreateError> for PyUavSearchErr {
    fn from(e: CreateError) -> Self {
        match e {
            CreateError::Scenario(s) => PyUavSearchErr::Scenario(s),
            CreateError::World(w) => PyUavSearchErr::World(w),
        }
    }
}

impl From<PyUavSearchErr> for PyErr {
    fn from(e: PyUavSearchErr) -> PyErr {
        match e {
            PyUavSearchErr::Scenario(e) => ScenarioError::new_err(e.to_string()),
            PyUavSearchErr::World(e) => WorldError::new_err(e.to_string()),
            PyUavSearchErr::Model(e) => Python::attach(|py| model_error(py, e.to_string())),
            PyUavSearchErr::Planner(e) => PlannerError::new_err(e.to_string()),
        }
    }
}

/// Register the exception classes on the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("UavSearchError", py.get_type::<UavSearchError>())?;
    m.add("ScenarioError", py.get_type::<ScenarioError>())?;
    m.add("WorldError", py.get_type::<WorldError>())?;
    m.add("ModelError", model_error_type(py))?;
    m.add("PlannerError", py.get_type::<PlannerError>())?;
    Ok(())
}
