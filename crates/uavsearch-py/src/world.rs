//! Binding of the stepping world (`uavsearch.World`).

use crate::convert::{int_list, int_ranged, points, to_vec, vec1, vec2, vecn, IntKind};
use numpy::PyUntypedArrayMethods;
use uavsearch_core::scenario::limits;
use crate::error::PyUavSearchErr;
use numpy::{PyArray1, PyArray2, PyArrayDyn, PyReadonlyArrayDyn};
use pyo3::prelude::*;
use uavsearch_core::api::plan as api;
use uavsearch_core::scenario::EvalMode;
use uavsearch_core::{Scenario, World};

#[pyclass(name = "World", module = "uavsearch._core")]
pub struct PyWorld {
    pub inner: World,
}

#[pymethods]
impl PyWorld {
    #[new]
    fn new(py: Python<'_>, scenario_json: &str, seed: &Bound<'_, PyAny>) -> PyResult<Self> {
        let seed = int_ranged(seed, "seed", limits::SEED)? as u64;
        let scenario = Scenario::from_json(scenario_json).map_err(PyUavSearchErr::from)?;
        let inner = py.detach(|| World::new(scenario, seed)).map_err(PyUavSearchErr::from)?;
        Ok(PyWorld { inner })
    }

    /// One step with one control (0..=8) per UAV.
    fn step(&mut self, py: Python<'_>, controls: &Bound<'_, PyAny>) -> PyResult<()> {
        let controls: Vec<i64> = int_list(controls, "controls", 0, 8, IntKind::World)?.into_iter().map(|v| v as i64).collect();
        let w = &mut self.inner;
        py.detach(|| w.step(&controls)).map_err(PyUavSearchErr::from)?;
        Ok(())
    }

    fn set_targets(&mut self, positions: PyReadonlyArrayDyn<'_, f64>) -> PyResult<()> {
        let shape = positions.shape().to_vec();
        let n_t = self.inner.targets.len();
        if shape.len() != 2 || shape[1] != 2 || shape[0] != n_t {
            return Err(crate::error::WorldError::new_err(format!(
                "positions: expected shape (N_T, 2) = ({n_t}, 2), one [x, y] per target, got {shape:?}"
            )));
        }
        let v = to_vec(&positions);
        let pts = v.chunks_exact(2).map(|c| [c[0], c[1]]).collect();
        self.inner.set_targets(pts).map_err(PyUavSearchErr::from)?;
        Ok(())
    }

    #[getter]
    fn step_count(&self) -> usize {
        self.inner.step
    }

    #[getter]
    fn probability<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let g = &self.inner.grid;
        vec2(py, self.inner.maps.prob.clone(), g.my, g.mx)
    }

    #[getter]
    fn certainty<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let g = &self.inner.grid;
        vec2(py, self.inner.maps.certainty.clone(), g.ny, g.nx)
    }

    #[getter]
    fn response<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let g = &self.inner.grid;
        vec2(py, self.inner.maps.response.clone(), g.ny, g.nx)
    }

    #[getter]
    fn existence<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let g = &self.inner.grid;
        vec2(py, self.inner.maps.existence(), g.ny, g.nx)
    }

    #[getter]
    fn uav_cells<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        vec1(py, self.inner.uav_cells.iter().map(|&c| c as i64).collect())
    }

    #[getter]
    fn uav_positions<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        vec2(py, points(&self.inner.uav_positions()), self.inner.n_uavs(), 2)
    }

    #[getter]
    fn headings<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        vec2(py, points(&self.inner.headings), self.inner.n_uavs(), 2)
    }

    #[getter]
    fn target_positions<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        vec2(py, points(&self.inner.targets), self.inner.targets.len(), 2)
    }

    #[getter]
    fn target_cells<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        vec1(py, self.inner.target_cells().iter().map(|&c| c as i64).collect())
    }

    #[getter]
    fn alarms<'py>(&self, py: Python<'py>) -> Bound<'py, PyArrayDyn<i8>> {
        let s = self.inner.window_side();
        vecn(py, self.inner.alarm_windows(), &[self.inner.n_uavs(), s, s])
    }

    /// With `[comms]`, the last step's direct links: `links[i][j]`, a message
    /// from UAV i reached UAV j; None without `[comms]` or before the first step.
    #[getter]
    fn links(&self) -> Option<Vec<Vec<bool>>> {
        self.inner.links.as_ref().map(|l| l.up.chunks(l.n.max(1)).map(|r| r.to_vec()).collect())
    }

    /// Which UAVs fly in the coming step (`uavs` tables: from `start_step` for `endurance` steps).
    #[getter]
    fn active(&self) -> Vec<bool> {
        self.inner.active()
    }

    /// UAV `uav`'s own maps (`[comms]`; without it, the shared ones):
    /// (probability (M_y, M_x), certainty and response (N_y, N_x)).
    #[allow(clippy::type_complexity)]
    fn own_maps<'py>(&self, py: Python<'py>, uav: usize) -> PyResult<(Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>)> {
        if uav >= self.inner.n_uavs() {
            return Err(crate::error::WorldError::new_err(format!("uav = {uav} is out of range: must be an integer in [0, {})", self.inner.n_uavs())));
        }
        let (g, m) = (&self.inner.grid, self.inner.belief(uav));
        Ok((vec2(py, m.prob.clone(), g.my, g.mx), vec2(py, m.certainty.clone(), g.ny, g.nx), vec2(py, m.response.clone(), g.ny, g.nx)))
    }

    /// UAV `uav`'s own window of p^D (Eq 6 with its sensor), (gamma_D, gamma_D).
    fn uav_window_pd<'py>(&self, py: Python<'py>, uav: usize) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let Some(w) = self.inner.windows.get(uav) else {
            return Err(crate::error::WorldError::new_err(format!("uav = {uav} is out of range: must be an integer in [0, {})", self.inner.n_uavs())));
        };
        let s = w.side();
        Ok(vec2(py, w.cells.iter().map(|c| c.p_d).collect(), s, s))
    }

    #[getter]
    fn window_pd<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        // The scenario's window (a UAV with its own sensor: `uav_window_pd`).
        let w = uavsearch_core::model::DetectionWindow::new(&self.inner.scenario.sensing, self.inner.grid.l_u);
        let s = w.side();
        vec2(py, w.cells.iter().map(|c| c.p_d).collect(), s, s)
    }

    /// J (Eq 25) of a plan from the current state: `controls[s * horizon + q]`.
    #[pyo3(signature = (controls, searching, mode, driving=None))]
    fn objective(&self, py: Python<'_>, controls: &Bound<'_, PyAny>, searching: &Bound<'_, PyAny>, mode: &str, driving: Option<&Bound<'_, PyAny>>) -> PyResult<f64> {
        let m = parse_mode(mode)?;
        let as_u8 = |v: Vec<i128>| v.into_iter().map(|x| x as u8).collect::<Vec<u8>>();
        let controls = as_u8(int_list(controls, "controls", 0, 8, IntKind::Planner)?);
        let searching = uavs_list(searching, self.inner.n_uavs())?;
        let driving = match driving {
            Some(d) => Some(as_u8(int_list(d, "driving", 0, 8, IntKind::Planner)?)),
            None => None,
        };
        let w = &self.inner;
        let v = py.detach(|| api::objective(w, &searching, &controls, m, driving.as_deref())).map_err(PyUavSearchErr::from)?;
        Ok(v)
    }

    /// One planning step of `method` from the current state by a fresh planner
    /// (api::plan_once), with the planner/optimizer sections of `params_json`.
    #[pyo3(signature = (method, searching, step, seed, params_json=None))]
    fn plan_once<'py>(
        &self,
        py: Python<'py>,
        method: &str,
        searching: &Bound<'_, PyAny>,
        step: usize,
        seed: u64,
        params_json: Option<&str>,
    ) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
        let searching = uavs_list(searching, self.inner.n_uavs())?;
        let params = match params_json {
            Some(j) => Some(Scenario::from_json(j).map_err(PyUavSearchErr::from)?),
            None => None,
        };
        let w = &self.inner;
        let once = py
            .detach(|| api::plan_once(w, method, &searching, step, seed, params.as_ref()))
            .map_err(PyUavSearchErr::from)?;
        let out = once.output;
        let d = pyo3::types::PyDict::new(py);
        d.set_item("j_stay", once.j_stay)?;
        d.set_item("best", out.best)?;
        d.set_item("plan", out.plan)?;
        d.set_item("horizon", out.horizon)?;
        d.set_item("evaluations", out.evaluations)?;
        d.set_item("objective_calls", out.objective_calls)?;
        d.set_item("convergence", out.convergence)?;
        d.set_item("convergence_evaluations", out.convergence_evaluations)?;
        Ok(d)
    }

    /// The controls a priority list decodes to from the current state (Section 5.1.1).
    fn decode_priority(&self, genes: &Bound<'_, PyAny>, searching: &Bound<'_, PyAny>) -> PyResult<Vec<u8>> {
        let n = self.inner.grid.n_cells() as i128;
        let genes: Vec<u32> = int_list(genes, "genes", 0, n - 1, IntKind::Planner)?.into_iter().map(|g| g as u32).collect();
        let searching = uavs_list(searching, self.inner.n_uavs())?;
        Ok(api::decode(&self.inner, &searching, &genes).map_err(PyUavSearchErr::from)?)
    }

    #[getter]
    fn last_controls(&self) -> Vec<usize> {
        self.inner.last_controls.clone()
    }

    #[getter]
    fn scenario_json(&self) -> String {
        self.inner.scenario.to_json()
    }

    /// An independent copy (maps, positions, random streams): it steps as this one would.
    fn clone(&self) -> PyWorld {
        PyWorld { inner: self.inner.clone() }
    }

    /// The whole state as text (for pickling); `World.from_state` restores it.
    fn to_state(&self, py: Python<'_>) -> String {
        let w = &self.inner;
        py.detach(|| w.to_state())
    }

    #[staticmethod]
    fn from_state(py: Python<'_>, state: &str) -> PyResult<PyWorld> {
        let inner = py.detach(|| World::from_state(state)).map_err(PyUavSearchErr::from)?;
        Ok(PyWorld { inner })
    }
}

fn uavs_list(obj: &Bound<'_, PyAny>, n: usize) -> PyResult<Vec<usize>> {
    Ok(int_list(obj, "searching", 0, n as i128 - 1, IntKind::Planner)?.into_iter().map(|v| v as usize).collect())
}

pub fn parse_mode(mode: &str) -> PyResult<EvalMode> {
    match mode {
        "shared" => Ok(EvalMode::Shared),
        "rollout" => Ok(EvalMode::Rollout),
        other => Err(crate::error::PlannerError::new_err(format!("mode = {other:?} is not known: must be \"shared\" or \"rollout\""))),
    }
}

/// The integer ranges of `limits.rs`: name -> (lo, hi, what).
#[pyfunction]
pub fn int_ranges() -> Vec<(&'static str, i128, i128, &'static str)> {
    limits::ALL.iter().map(|r| (r.name, r.lo, r.hi, r.what)).collect()
}

/// Check one integer against a named range of `limits.rs` (ScenarioError naming `field`).
#[pyfunction]
#[pyo3(signature = (name, value, field=None))]
pub fn check_int(name: &str, value: &Bound<'_, PyAny>, field: Option<&str>) -> PyResult<i128> {
    let range = limits::by_name(name).ok_or_else(|| pyo3::exceptions::PyKeyError::new_err(name.to_string()))?;
    int_ranged(value, field.unwrap_or(name), range)
}

/// Refuse a scenario whose world would exceed the memory budget (before any run).
#[pyfunction]
#[pyo3(signature = (scenario_json, record_steps=None))]
pub fn check_resources(scenario_json: &str, record_steps: Option<usize>) -> PyResult<()> {
    let s = Scenario::from_json(scenario_json).map_err(PyUavSearchErr::from)?;
    uavsearch_core::world::preflight(&s, record_steps).map_err(PyUavSearchErr::from)?;
    Ok(())
}

/// The memory budget in force, bytes (`UAVSEARCH_MEMORY_BUDGET`, default 2 GiB).
#[pyfunction]
pub fn memory_budget() -> PyResult<u64> {
    Ok(limits::memory_budget().map_err(PyUavSearchErr::from)?)
}

/// The default scenario as JSON: the one source of every default (the
/// paper's, with the extensions beyond it at their recommended values).
#[pyfunction]
pub fn default_scenario_json() -> String {
    Scenario::default().to_json()
}

/// The paper's scenario and method (lambda_G = 0) as JSON.
#[pyfunction]
pub fn paper_scenario_json() -> String {
    Scenario::paper().to_json()
}

/// The free mission cells of a scenario (rows = y, from the south), shape
/// (N_y, N_x): false where the boundary or a no-fly zone masks the cell.
#[pyfunction]
pub fn free_mask<'py>(py: Python<'py>, scenario_json: &str) -> PyResult<Bound<'py, PyArray2<bool>>> {
    let s = Scenario::from_json(scenario_json).map_err(PyUavSearchErr::from)?;
    let g = uavsearch_core::grid::Grid::of(&s);
    let rows: Vec<Vec<bool>> = (0..g.ny).map(|r| (0..g.nx).map(|c| g.is_free(g.index(r, c))).collect()).collect();
    Ok(PyArray2::from_vec2(py, &rows).expect("rows of equal length"))
}

/// Parse and validate a scenario, filling defaults; returns the full JSON.
#[pyfunction]
pub fn normalize_scenario(json: &str) -> PyResult<String> {
    Ok(Scenario::from_json(json).map_err(PyUavSearchErr::from)?.to_json())
}

/// N_K a scenario's planners plan over (the core's `Scenario::horizon`):
/// `planner.horizon` if set, else `planner.horizon_flat` on a flat initial
/// map, else the default.
#[pyfunction]
pub fn scenario_horizon(json: &str) -> PyResult<i64> {
    Ok(Scenario::from_json(json).map_err(PyUavSearchErr::from)?.horizon())
}

/// The warm start a scenario's planner uses (the core's `Scenario::warm_start`):
/// `planner.warm_start`, with `auto` resolved (hold with a prior, off on a flat map).
#[pyfunction]
pub fn scenario_warm_start(json: &str) -> PyResult<String> {
    let w = Scenario::from_json(json).map_err(PyUavSearchErr::from)?.warm_start();
    Ok(serde_json::to_value(w).ok().and_then(|v| v.as_str().map(str::to_string)).unwrap_or_default())
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyWorld>()?;
    m.add_function(wrap_pyfunction!(default_scenario_json, m)?)?;
    m.add_function(wrap_pyfunction!(paper_scenario_json, m)?)?;
    m.add_function(wrap_pyfunction!(free_mask, m)?)?;
    m.add_function(wrap_pyfunction!(normalize_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(scenario_horizon, m)?)?;
    m.add_function(wrap_pyfunction!(scenario_warm_start, m)?)?;
    m.add_function(wrap_pyfunction!(int_ranges, m)?)?;
    m.add_function(wrap_pyfunction!(check_int, m)?)?;
    m.add_function(wrap_pyfunction!(check_resources, m)?)?;
    m.add_function(wrap_pyfunction!(memory_budget, m)?)?;
    Ok(())
}
