//! Binding of the optimizer bridge (`uavsearch.optimize`): the built-in MPC
//! problem of one step, evaluated in batches in the core with the GIL released.

use crate::convert::{to_vec, vec1, vecn};
use crate::error::PyUavSearchErr;
use numpy::{PyArray1, PyArrayDyn, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;
use uavsearch_core::api::bridge::BridgeProblem;

#[pyclass(name = "BridgeProblem", module = "uavsearch._core")]
pub struct PyBridge {
    pub inner: BridgeProblem,
}

fn rows_of(shape: &[usize], width: usize, field: &str) -> PyResult<()> {
    let ok = match shape.len() {
        1 => shape[0] == width,
        2 => shape[1] == width,
        _ => false,
    };
    if ok {
        Ok(())
    } else {
        Err(crate::error::PlannerError::new_err(format!("{field}: expected shape (n, {width}) or ({width},), got {shape:?}")))
    }
}

#[pymethods]
impl PyBridge {
    /// J (Eq 25) of each priority list, int array (n, N_L) of mission cells.
    fn evaluate_priority<'py>(&mut self, py: Python<'py>, genes: PyReadonlyArrayDyn<'py, i64>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        rows_of(genes.shape(), self.inner.n_genes(), "genes")?;
        let n = self.inner.problem.grid.n_cells() as i64;
        let g = to_vec(&genes);
        if let Some(&bad) = g.iter().find(|&&v| v < 0 || v >= n) {
            return Err(crate::error::PlannerError::new_err(format!("genes: {bad} is out of range: must be mission cells in [0, {n})")));
        }
        let g: Vec<u32> = g.into_iter().map(|v| v as u32).collect();
        let b = &mut self.inner;
        let f = py.detach(|| b.evaluate_priority(&g)).map_err(PyUavSearchErr::from)?;
        Ok(vec1(py, f))
    }

    /// J of each real genome, float array (n, 2 N_L): per gene a (column, row)
    /// position in cell units, rounded to its cell (see `bounds`).
    fn evaluate_real<'py>(&mut self, py: Python<'py>, x: PyReadonlyArrayDyn<'py, f64>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        rows_of(x.shape(), 2 * self.inner.n_genes(), "x")?;
        let v = to_vec(&x);
        let b = &mut self.inner;
        let f = py.detach(|| b.evaluate_real(&v)).map_err(PyUavSearchErr::from)?;
        Ok(vec1(py, f))
    }

    /// The controls (N_S, N_K) a priority list decodes to.
    fn decode<'py>(&self, py: Python<'py>, genes: Vec<u32>) -> PyResult<Bound<'py, PyArrayDyn<i64>>> {
        let n = self.inner.problem.grid.n_cells() as u32;
        if genes.iter().any(|&g| g >= n) {
            return Err(crate::error::PlannerError::new_err(format!("genes: must be mission cells in [0, {n})")));
        }
        let plan = self.inner.decode(&genes);
        let (ns, nk) = (self.inner.problem.n_searching(), self.inner.problem.horizon);
        Ok(vecn(py, plan.into_iter().map(|u| u as i64).collect(), &[ns, nk]))
    }

    /// N_L, the genes of a priority list.
    #[getter]
    fn n_genes(&self) -> usize {
        self.inner.n_genes()
    }

    #[getter]
    fn horizon(&self) -> usize {
        self.inner.problem.horizon
    }

    #[getter]
    fn searching(&self) -> Vec<usize> {
        self.inner.problem.searching.clone()
    }

    /// Cells a searching UAV can reach within the horizon (the genes worth proposing).
    #[getter]
    fn reachable<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        vec1(py, self.inner.space.reachable.iter().map(|&c| c as i64).collect())
    }

    /// Lower and upper bounds of a real genome, each of length 2 N_L: the
    /// box (column, row) of the reachable cells, in cell units.
    #[getter]
    fn bounds<'py>(&self, py: Python<'py>) -> (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>) {
        let [c0, c1, r0, r1] = self.inner.space.bounds;
        let n = self.inner.n_genes();
        let lo: Vec<f64> = (0..n).flat_map(|_| [c0, r0]).collect();
        let hi: Vec<f64> = (0..n).flat_map(|_| [c1, r1]).collect();
        (vec1(py, lo), vec1(py, hi))
    }

    /// Candidates evaluated so far (the budget used).
    #[getter]
    fn evaluations(&self) -> usize {
        self.inner.scorer.evaluations
    }

    /// Distinct plans whose objective was computed.
    #[getter]
    fn objective_calls(&self) -> usize {
        self.inner.scorer.objective_calls
    }

    /// The best J so far (inf before any evaluation).
    #[getter]
    fn best(&self) -> f64 {
        self.inner.scorer.best
    }

    /// The best plan so far, (N_S, N_K); every UAV stays if nothing was evaluated.
    #[getter]
    fn best_plan<'py>(&self, py: Python<'py>) -> Bound<'py, PyArrayDyn<i64>> {
        let (ns, nk) = (self.inner.problem.n_searching(), self.inner.problem.horizon);
        let plan: Vec<i64> = if self.inner.scorer.best_plan.is_empty() {
            vec![uavsearch_core::grid::STAY as i64; ns * nk]
        } else {
            self.inner.scorer.best_plan.iter().map(|&u| u as i64).collect()
        };
        vecn(py, plan, &[ns, nk])
    }

    /// The best J after each batch evaluated, and the candidates up to it.
    #[getter]
    fn convergence(&self) -> (Vec<f64>, Vec<usize>) {
        (self.inner.scorer.convergence.clone(), self.inner.scorer.convergence_evaluations.clone())
    }
}

/// The budget of candidates every built-in optimizer gets per planning step
/// on a scenario (IGAFA's, Table 1): what an outside optimizer gets to compare on equal terms.
#[pyfunction]
pub fn evaluation_budget(scenario_json: &str) -> PyResult<usize> {
    let s = uavsearch_core::Scenario::from_json(scenario_json).map_err(PyUavSearchErr::from)?;
    Ok(uavsearch_core::optim::evaluation_budget(&s))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyBridge>()?;
    m.add_function(wrap_pyfunction!(evaluation_budget, m)?)?;
    Ok(())
}
