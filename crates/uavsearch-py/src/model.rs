//! Bindings of the equation-level functions (`uavsearch.model`). Each one
//! converts its arguments, releases the GIL and calls `uavsearch_core::api::model`.

use crate::convert::{shape_of, to_vec, vecn};
use crate::error::PyUavSearchErr;
use numpy::{PyArrayDyn, PyReadonlyArrayDyn};
use pyo3::prelude::*;
use uavsearch_core::api::model as api;

type Out<'py> = PyResult<Bound<'py, PyArrayDyn<f64>>>;

#[pyfunction]
pub fn detection_probability<'py>(py: Python<'py>, d: PyReadonlyArrayDyn<'py, f64>, p_max: f64, p_min: f64, d_min: f64, d_max: f64) -> Out<'py> {
    let (v, shape) = (to_vec(&d), shape_of(&d));
    let out = py.detach(|| api::detection_probability(&v, p_max, p_min, d_min, d_max)).map_err(PyUavSearchErr::from)?;
    Ok(vecn(py, out, &shape))
}

#[pyfunction]
#[allow(clippy::too_many_arguments)]
pub fn evasive_force<'py>(
    py: Python<'py>,
    targets: PyReadonlyArrayDyn<'py, f64>,
    uavs: PyReadonlyArrayDyn<'py, f64>,
    headings: PyReadonlyArrayDyn<'py, f64>,
    a_a: f64,
    delta_a: f64,
    a_b: f64,
    delta_b1: f64,
    delta_b2: f64,
) -> Out<'py> {
    let m = api::motion_params(0.0, a_a, delta_a, a_b, delta_b1, delta_b2).map_err(PyUavSearchErr::from)?;
    let (t, u, h, shape) = (to_vec(&targets), to_vec(&uavs), to_vec(&headings), shape_of(&targets));
    let out = py.detach(|| api::evasive_force(&t, &u, &h, &m)).map_err(PyUavSearchErr::from)?;
    Ok(vecn(py, out, &shape))
}

#[pyfunction]
pub fn step_distribution<'py>(py: Python<'py>, force: PyReadonlyArrayDyn<'py, f64>, l_tmax: f64) -> PyResult<(Bound<'py, PyArrayDyn<f64>>, Bound<'py, PyArrayDyn<f64>>)> {
    let (f, shape) = (to_vec(&force), shape_of(&force));
    let (s, sigma) = py.detach(|| api::step_distribution(&f, l_tmax)).map_err(PyUavSearchErr::from)?;
    let sig_shape = &shape[..shape.len().saturating_sub(1)];
    Ok((vecn(py, s, &shape), vecn(py, sigma, sig_shape)))
}

#[pyfunction]
pub fn diffusion_stencil<'py>(py: Python<'py>, shift: PyReadonlyArrayDyn<'py, f64>, sigma: PyReadonlyArrayDyn<'py, f64>, cell: f64) -> Out<'py> {
    let (s, sg, mut shape) = (to_vec(&shift), to_vec(&sigma), shape_of(&sigma));
    let out = py.detach(|| api::diffusion_stencil(&s, &sg, cell)).map_err(PyUavSearchErr::from)?;
    shape.extend([3, 3]);
    Ok(vecn(py, out, &shape))
}

#[pyfunction]
#[allow(clippy::too_many_arguments)]
pub fn predict<'py>(
    py: Python<'py>,
    p: PyReadonlyArrayDyn<'py, f64>,
    uavs: PyReadonlyArrayDyn<'py, f64>,
    headings: PyReadonlyArrayDyn<'py, f64>,
    cell: f64,
    l_tmax: f64,
    a_a: f64,
    delta_a: f64,
    a_b: f64,
    delta_b1: f64,
    delta_b2: f64,
) -> Out<'py> {
    let shape = shape_of(&p);
    if shape.len() != 2 {
        return Err(PyUavSearchErr::from(uavsearch_core::ModelError::Shape {
            field: "p".into(),
            expected: "a 2-D map".into(),
            got: format!("{} dimensions", shape.len()),
        })
        .into());
    }
    let m = api::motion_params(l_tmax, a_a, delta_a, a_b, delta_b1, delta_b2).map_err(PyUavSearchErr::from)?;
    let (pv, u, h) = (to_vec(&p), to_vec(&uavs), to_vec(&headings));
    let out = py.detach(|| api::predict(&pv, shape[0], shape[1], cell, &u, &h, &m)).map_err(PyUavSearchErr::from)?;
    Ok(vecn(py, out, &shape))
}

#[pyfunction]
pub fn bayes_update<'py>(
    py: Python<'py>,
    prior: PyReadonlyArrayDyn<'py, f64>,
    p_d: PyReadonlyArrayDyn<'py, f64>,
    p_f: PyReadonlyArrayDyn<'py, f64>,
    alarm: PyReadonlyArrayDyn<'py, bool>,
) -> Out<'py> {
    let shape = shape_of(&prior);
    let (a, b, c, d) = (to_vec(&prior), to_vec(&p_d), to_vec(&p_f), to_vec(&alarm));
    let out = py.detach(|| api::bayes_update(&a, &b, &c, &d)).map_err(PyUavSearchErr::from)?;
    Ok(vecn(py, out, &shape))
}

#[pyfunction]
#[pyo3(signature = (p_d, p_f, likelihood, false_alarm, edge, n_inside, n_window))]
pub fn alarm_likelihood(p_d: f64, p_f: f64, likelihood: &str, false_alarm: &str, edge: &str, n_inside: usize, n_window: usize) -> PyResult<(f64, f64)> {
    Ok(api::alarm_likelihood(p_d, p_f, likelihood, false_alarm, edge, n_inside, n_window).map_err(PyUavSearchErr::from)?)
}

#[pyfunction]
pub fn certainty_visit<'py>(py: Python<'py>, chi: PyReadonlyArrayDyn<'py, f64>, p_d: PyReadonlyArrayDyn<'py, f64>) -> Out<'py> {
    let shape = shape_of(&chi);
    let (a, b) = (to_vec(&chi), to_vec(&p_d));
    let out = py.detach(|| api::certainty_visit(&a, &b)).map_err(PyUavSearchErr::from)?;
    Ok(vecn(py, out, &shape))
}

#[pyfunction]
pub fn response_visit<'py>(
    py: Python<'py>,
    psi: PyReadonlyArrayDyn<'py, f64>,
    p_d: PyReadonlyArrayDyn<'py, f64>,
    alarm: PyReadonlyArrayDyn<'py, bool>,
    eta_r1: f64,
) -> Out<'py> {
    let shape = shape_of(&psi);
    let (a, b, c) = (to_vec(&psi), to_vec(&p_d), to_vec(&alarm));
    let out = py.detach(|| api::response_visit(&a, &b, &c, eta_r1)).map_err(PyUavSearchErr::from)?;
    Ok(vecn(py, out, &shape))
}

#[pyfunction]
pub fn certainty_decay<'py>(py: Python<'py>, chi: PyReadonlyArrayDyn<'py, f64>, eta_h: f64) -> Out<'py> {
    let (v, shape) = (to_vec(&chi), shape_of(&chi));
    let out = api::certainty_decay(&v, eta_h).map_err(PyUavSearchErr::from)?;
    Ok(vecn(py, out, &shape))
}

#[pyfunction]
pub fn response_decay<'py>(py: Python<'py>, psi: PyReadonlyArrayDyn<'py, f64>, eta_r2: f64) -> Out<'py> {
    let (v, shape) = (to_vec(&psi), shape_of(&psi));
    let out = api::response_decay(&v, eta_r2).map_err(PyUavSearchErr::from)?;
    Ok(vecn(py, out, &shape))
}

#[pyfunction]
pub fn cell_existence<'py>(py: Python<'py>, p: PyReadonlyArrayDyn<'py, f64>, gamma_t: &Bound<'py, PyAny>) -> Out<'py> {
    let gamma_t = crate::convert::int_in(gamma_t, "gamma_t", 1, 1 << 20, crate::convert::IntKind::Model)? as usize;
    let shape = shape_of(&p);
    if shape.len() != 2 {
        return Err(PyUavSearchErr::from(uavsearch_core::ModelError::Shape {
            field: "p".into(),
            expected: "a 2-D map".into(),
            got: format!("{} dimensions", shape.len()),
        })
        .into());
    }
    let v = to_vec(&p);
    let out = py.detach(|| api::cell_existence(&v, shape[0], shape[1], gamma_t)).map_err(PyUavSearchErr::from)?;
    let g = gamma_t.max(1);
    Ok(vecn(py, out, &[shape[0] / g, shape[1] / g]))
}

#[pyfunction]
pub fn influence<'py>(py: Python<'py>, q: PyReadonlyArrayDyn<'py, f64>, n_k: f64) -> Out<'py> {
    let (v, shape) = (to_vec(&q), shape_of(&q));
    let out = api::influence(&v, n_k).map_err(PyUavSearchErr::from)?;
    Ok(vecn(py, out, &shape))
}

#[pyfunction]
pub fn gene_location<'py>(py: Python<'py>, xi: PyReadonlyArrayDyn<'py, f64>, t: f64, n_it: f64, n_l: &Bound<'py, PyAny>, a_it: f64, b_it: f64) -> PyResult<Bound<'py, PyArrayDyn<i64>>> {
    let r = uavsearch_core::scenario::limits::N_L;
    let n_l = crate::convert::int_in(n_l, "n_l", r.lo, r.hi, crate::convert::IntKind::Model)? as usize;
    let (v, shape) = (to_vec(&xi), shape_of(&xi));
    let out = api::gene_location(&v, t, n_it, n_l, a_it, b_it).map_err(PyUavSearchErr::from)?;
    Ok(vecn(py, out.into_iter().map(|r| r as i64).collect(), &shape))
}

#[pyfunction]
pub fn shift_cell<'py>(py: Python<'py>, a: PyReadonlyArrayDyn<'py, i64>, b: PyReadonlyArrayDyn<'py, i64>, n_x: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArrayDyn<i64>>> {
    let n_x = crate::convert::int_in(n_x, "n_x", 1, 1_000_000_000, crate::convert::IntKind::Model)? as i64;
    let (av, bv, shape) = (to_vec(&a), to_vec(&b), shape_of(&a));
    let out = api::shift_cell(&av, &bv, n_x).map_err(PyUavSearchErr::from)?;
    Ok(vecn(py, out, &shape))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(detection_probability, m)?)?;
    m.add_function(wrap_pyfunction!(evasive_force, m)?)?;
    m.add_function(wrap_pyfunction!(step_distribution, m)?)?;
    m.add_function(wrap_pyfunction!(diffusion_stencil, m)?)?;
    m.add_function(wrap_pyfunction!(predict, m)?)?;
    m.add_function(wrap_pyfunction!(bayes_update, m)?)?;
    m.add_function(wrap_pyfunction!(alarm_likelihood, m)?)?;
    m.add_function(wrap_pyfunction!(certainty_visit, m)?)?;
    m.add_function(wrap_pyfunction!(response_visit, m)?)?;
    m.add_function(wrap_pyfunction!(cell_existence, m)?)?;
    m.add_function(wrap_pyfunction!(certainty_decay, m)?)?;
    m.add_function(wrap_pyfunction!(response_decay, m)?)?;
    m.add_function(wrap_pyfunction!(influence, m)?)?;
    m.add_function(wrap_pyfunction!(gene_location, m)?)?;
    m.add_function(wrap_pyfunction!(shift_cell, m)?)?;
    Ok(())
}
