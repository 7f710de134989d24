//! Binding of a mission (Table 2): stepped from Python so that it can show
//! progress; each step releases the GIL.

use crate::convert::{vec1, vecn};
use crate::error::PyUavSearchErr;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use uavsearch_core::mission::{Mission, MissionOptions, MissionResult, StepRecord};
use uavsearch_core::{planner, Scenario};

#[pyclass(name = "Mission", module = "uavsearch._core")]
pub struct PyMission {
    inner: Mission,
    n_fine: (usize, usize),
    n_cells: (usize, usize),
}

#[pymethods]
impl PyMission {
    #[new]
    #[pyo3(signature = (scenario_json, method, seed, steps=None, record=false))]
    fn new(py: Python<'_>, scenario_json: &str, method: &str, seed: &Bound<'_, PyAny>, steps: Option<&Bound<'_, PyAny>>, record: bool) -> PyResult<Self> {
        use uavsearch_core::scenario::limits;
        let seed = crate::convert::int_ranged(seed, "seed", limits::SEED)? as u64;
        let steps = match steps {
            Some(v) => Some(crate::convert::int_ranged(v, "steps", limits::STEPS)? as usize),
            None => None,
        };
        let s = Scenario::from_json(scenario_json).map_err(PyUavSearchErr::from)?;
        let p = planner::build(method, &s).map_err(PyUavSearchErr::from)?;
        let opts = MissionOptions { record, steps };
        let inner = py.detach(|| Mission::new(&s, p, seed, &opts)).map_err(PyUavSearchErr::from)?;
        let g = &inner.world.grid;
        let (n_fine, n_cells) = ((g.my, g.mx), (g.ny, g.nx));
        Ok(PyMission { inner, n_fine, n_cells })
    }

    /// One step; False once the mission has ended.
    fn step(&mut self, py: Python<'_>) -> PyResult<bool> {
        if !self.inner.has_planner() {
            return Err(crate::error::PlannerError::new_err("this mission has no built-in planner: step it with step_with(controls)"));
        }
        let m = &mut self.inner;
        Ok(py.detach(|| m.step()))
    }

    #[getter]
    fn steps_run(&self) -> usize {
        self.inner.result.steps_run
    }

    #[getter]
    fn limit(&self) -> usize {
        self.inner.limit()
    }

    #[getter]
    fn finished(&self) -> bool {
        self.inner.finished()
    }

    #[getter]
    fn found(&self) -> usize {
        self.inner.result.found_step.iter().filter(|f| f.is_some()).count()
    }

    /// The records made since the last call (steps run with `record=True`),
    /// removed from the mission: a caller that writes them to disk as they
    /// come keeps memory flat.
    fn take_records<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let out = PyList::empty(py);
        for rec in std::mem::take(&mut self.inner.result.records) {
            out.append(record_dict(py, &rec, self.n_fine, self.n_cells)?)?;
        }
        Ok(out)
    }

    /// The current state as a record (before the first step: the start, step 0).
    fn snapshot<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        record_dict(py, &self.inner.snapshot(), self.n_fine, self.n_cells)
    }

    /// The result so far, as a dict of numpy arrays and lists.
    fn result<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let mut r = self.inner.result.clone();
        let last = *r.found_per_step.last().unwrap_or(&0);
        r.found_per_step.resize(self.inner.limit() + 1, last);
        result_dict(py, &r, self.n_fine, self.n_cells)
    }

    /// A mission whose searching UAVs' controls come from outside each step
    /// (`step_with`): Python planners. Everything else is Table 2 as built in.
    #[staticmethod]
    #[pyo3(signature = (scenario_json, seed, steps=None, record=false))]
    fn external(py: Python<'_>, scenario_json: &str, seed: &Bound<'_, PyAny>, steps: Option<&Bound<'_, PyAny>>, record: bool) -> PyResult<Self> {
        use uavsearch_core::scenario::limits;
        let seed = crate::convert::int_ranged(seed, "seed", limits::SEED)? as u64;
        let steps = match steps {
            Some(v) => Some(crate::convert::int_ranged(v, "steps", limits::STEPS)? as usize),
            None => None,
        };
        let s = Scenario::from_json(scenario_json).map_err(PyUavSearchErr::from)?;
        let opts = MissionOptions { record, steps };
        let inner = py.detach(|| Mission::external(&s, seed, &opts)).map_err(PyUavSearchErr::from)?;
        let g = &inner.world.grid;
        let (n_fine, n_cells) = ((g.my, g.mx), (g.ny, g.nx));
        Ok(PyMission { inner, n_fine, n_cells })
    }

    /// One step with one control per searching UAV (in `searching` order),
    /// and what the planner reports: its planning time, candidates evaluated,
    /// convergence and whole plan (`plan[s * horizon + q]`, for records).
    /// False once the mission has ended; PlannerError (naming the step, UAV
    /// and control) if the controls cannot be applied, with nothing changed.
    #[pyo3(signature = (controls, planning_ms=0.0, evaluations=0, convergence=None, convergence_evaluations=None, plan=None))]
    #[allow(clippy::too_many_arguments)]
    fn step_with(
        &mut self,
        py: Python<'_>,
        controls: Vec<i64>,
        planning_ms: f64,
        evaluations: usize,
        convergence: Option<Vec<f64>>,
        convergence_evaluations: Option<Vec<usize>>,
        plan: Option<Vec<i64>>,
    ) -> PyResult<bool> {
        let n_s = self.inner.searching().len();
        let plan = plan.unwrap_or_default();
        if plan.iter().any(|&u| !(0..=8).contains(&u)) || (n_s > 0 && plan.len() % n_s != 0) {
            return Err(crate::error::PlannerError::new_err(format!(
                "step {}: plan: expected controls in [0, 8], {} rows (one per searching UAV) of the horizon, got {} values",
                self.inner.result.steps_run,
                n_s,
                plan.len()
            )));
        }
        let report = uavsearch_core::planner::PlanOutput {
            horizon: if n_s > 0 { plan.len() / n_s } else { 0 },
            plan: plan.into_iter().map(|u| u as u8).collect(),
            evaluations,
            convergence: convergence.unwrap_or_default(),
            convergence_evaluations: convergence_evaluations.unwrap_or_default(),
            ..Default::default()
        };
        let m = &mut self.inner;
        Ok(py.detach(|| m.step_with(&controls, report, planning_ms)).map_err(PyUavSearchErr::from)?)
    }

    /// The UAVs that search at this step (the others track found targets).
    #[getter]
    fn searching(&self) -> Vec<usize> {
        self.inner.searching()
    }

    /// Which target each UAV tracks (None: it searches).
    #[getter]
    fn tracking(&self) -> Vec<Option<usize>> {
        self.inner.tracking_state().to_vec()
    }

    /// The cell each UAV detached on after a false lock (mission.false_lock = "detach"), None if it did not.
    #[getter]
    fn detached(&self) -> Vec<Option<usize>> {
        self.inner.detached_state().to_vec()
    }

    /// A copy of the world as it stands.
    fn world(&self) -> crate::world::PyWorld {
        crate::world::PyWorld { inner: self.inner.world.clone() }
    }

    /// The legal controls of UAV `uav` given where every UAV stands (`cells`,
    /// default: now), by the core's one rule (Grid::legal_controls).
    #[pyo3(signature = (uav, cells=None))]
    fn legal_controls(&self, uav: usize, cells: Option<Vec<usize>>) -> PyResult<Vec<usize>> {
        let w = &self.inner.world;
        let cells = cells.unwrap_or_else(|| w.uav_cells.clone());
        if uav >= w.n_uavs() || cells.len() != w.n_uavs() || cells.iter().any(|&c| c >= w.grid.n_cells()) {
            return Err(crate::error::PlannerError::new_err(format!(
                "legal_controls: uav must be in [0, {}) and cells one mission cell in [0, {}) per UAV",
                w.n_uavs(),
                w.grid.n_cells()
            )));
        }
        let legal = w.grid.legal_controls(&cells, uav);
        Ok((0..legal.len()).filter(|&u| legal[u]).collect())
    }

    /// Which UAVs have left the mission (their endurance spent, `uavs` tables).
    #[getter]
    fn left(&self) -> Vec<bool> {
        let w = &self.inner.world;
        (0..w.n_uavs()).map(|i| w.has_left(i)).collect()
    }

    /// The envs' observation of the mission as it stands (`uavsearch.env.spaces`):
    /// float32 (C, H, W) ("central") or (N_U, C, H, W) ("agents", `window` its half-width;
    /// `maps`: each agent's own maps with [comms], or the shared ones).
    #[pyo3(signature = (layout="central", window=None, maps=None))]
    fn observe<'py>(&self, py: Python<'py>, layout: &str, window: Option<usize>, maps: Option<&str>) -> PyResult<Bound<'py, numpy::PyArrayDyn<f32>>> {
        use uavsearch_core::env::observe;
        let layout: observe::Layout = crate::env_options::named(layout)?;
        let maps = crate::env_options::choice(maps, observe::Maps::default())?;
        let m = &self.inner;
        let (c, h, w) = observe::obs_shape(m, layout, window);
        let mut out = vec![0f32; observe::obs_len(m, layout, window)];
        py.detach(|| observe::observe_maps(m, layout, window, maps, &mut out));
        let shape: Vec<usize> = if layout == observe::Layout::Agents { vec![m.world.n_uavs(), c, h, w] } else { vec![c, h, w] };
        Ok(vecn(py, out, &shape))
    }

    /// The envs' action masks, int8 (N_U, 9).
    fn masks_i8<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArrayDyn<i8>> {
        let n = self.inner.world.n_uavs();
        let mut m = vec![0u8; n * uavsearch_core::grid::N_CONTROLS];
        uavsearch_core::env::masks(&self.inner, &mut m);
        vecn(py, m.into_iter().map(|v| v as i8).collect(), &[n, uavsearch_core::grid::N_CONTROLS])
    }

    /// The searching UAVs' controls (in `searching` order) from one requested
    /// control per UAV, checked and resolved in UAV order as an env step does.
    #[pyo3(signature = (requested, invalid_action=None))]
    fn requested_controls(&self, requested: Vec<i64>, invalid_action: Option<&str>) -> PyResult<Vec<i64>> {
        let invalid = crate::env_options::choice(invalid_action, uavsearch_core::env::InvalidAction::default())?;
        Ok(uavsearch_core::env::requested_controls(&self.inner, invalid, &requested).map_err(PyUavSearchErr::from)?)
    }

    /// The built-in MPC's problem of this step for an outside optimizer
    /// (objective, decoder, shared mode's driving plan from `previous`:
    /// {uav: that UAV's best plan of the last step}).
    #[pyo3(signature = (previous=None))]
    fn bridge(&self, py: Python<'_>, previous: Option<std::collections::HashMap<usize, Vec<u8>>>) -> PyResult<crate::planning::PyBridge> {
        let w = &self.inner.world;
        let searching = self.inner.searching();
        let previous = previous.unwrap_or_default();
        let b = py
            .detach(|| uavsearch_core::api::bridge::BridgeProblem::new(w, &searching, &previous))
            .map_err(PyUavSearchErr::from)?;
        Ok(crate::planning::PyBridge { inner: b })
    }
}

fn as_i64(v: &[usize]) -> Vec<i64> {
    v.iter().map(|&x| x as i64).collect()
}

fn result_dict<'py>(py: Python<'py>, r: &MissionResult, fine: (usize, usize), cells: (usize, usize)) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let n_u = r.trajectories.first().map_or(0, Vec::len);
    let n_t = r.found_step.len();
    let steps = r.trajectories.len();
    d.set_item("found_per_step", vec1(py, as_i64(&r.found_per_step)))?;
    d.set_item("found_step", r.found_step.clone())?;
    d.set_item("false_locks", r.false_locks)?;
    d.set_item("steps_run", r.steps_run)?;
    d.set_item("trajectories", vecn(py, as_i64(&r.trajectories.concat()), &[steps, n_u]))?;
    let targets: Vec<f64> = r.target_trajectories.iter().flatten().flatten().copied().collect();
    d.set_item("target_trajectories", vecn(py, targets, &[steps, n_t, 2]))?;
    d.set_item("planning_ms", vec1(py, r.planning_ms.clone()))?;
    d.set_item("evaluations", vec1(py, as_i64(&r.evaluations)))?;
    let conv = PyList::empty(py);
    for c in &r.convergence {
        conv.append(vec1(py, c.clone()))?;
    }
    d.set_item("convergence", conv)?;
    let conv_e = PyList::empty(py);
    for c in &r.convergence_evaluations {
        conv_e.append(vec1(py, as_i64(c)))?;
    }
    d.set_item("convergence_evaluations", conv_e)?;
    let records = PyList::empty(py);
    for rec in &r.records {
        records.append(record_dict(py, rec, fine, cells)?)?;
    }
    d.set_item("records", records)?;
    Ok(d)
}

fn record_dict<'py>(py: Python<'py>, rec: &StepRecord, fine: (usize, usize), cells: (usize, usize)) -> PyResult<Bound<'py, PyDict>> {
    let e = PyDict::new(py);
    e.set_item("step", rec.step)?;
    e.set_item("prob", vecn(py, rec.prob.clone(), &[fine.0, fine.1]))?;
    e.set_item("certainty", vecn(py, rec.certainty.clone(), &[cells.0, cells.1]))?;
    e.set_item("response", vecn(py, rec.response.clone(), &[cells.0, cells.1]))?;
    e.set_item("uav_cells", vec1(py, as_i64(&rec.uav_cells)))?;
    let t: Vec<f64> = rec.targets.iter().flatten().copied().collect();
    e.set_item("targets", vecn(py, t, &[rec.targets.len(), 2]))?;
    let planned = PyList::empty(py);
    for p in &rec.planned {
        planned.append(vec1(py, as_i64(p)))?;
    }
    e.set_item("planned", planned)?;
    e.set_item("tracking", rec.tracking.clone())?;
    let alarms = PyList::empty(py);
    for a in &rec.alarms {
        alarms.append(vec1(py, as_i64(a)))?;
    }
    e.set_item("alarms", alarms)?;
    e.set_item("false_locks", rec.false_locks.clone())?;
    if !rec.own.is_empty() {
        // Each UAV's own maps ([comms]): (N_U, rows, cols) each.
        let n = rec.own.len();
        for (k, (name, shape)) in [("own_prob", fine), ("own_certainty", cells), ("own_response", cells)].into_iter().enumerate() {
            let v: Vec<f64> = rec.own.iter().flat_map(|m| m[k].iter().copied()).collect();
            e.set_item(name, vecn(py, v, &[n, shape.0, shape.1]))?;
        }
    }
    if !rec.links.is_empty() {
        let n = rec.uav_cells.len();
        let rows: Vec<Vec<bool>> = rec.links.chunks(n).map(<[bool]>::to_vec).collect();
        e.set_item("links", rows)?;
    }
    if !rec.heard.is_empty() {
        // Where each UAV last heard of each other ([comms]): (N_U, N_U) cells and steps, -1 never heard.
        let n = rec.uav_cells.len();
        let cells: Vec<Vec<i64>> = rec.heard.chunks(n).map(|r| r.iter().map(|h| h.0 as i64).collect()).collect();
        let steps: Vec<Vec<i64>> = rec.heard.chunks(n).map(|r| r.iter().map(|h| h.1.map_or(-1, |s| s as i64)).collect()).collect();
        e.set_item("heard_cell", cells)?;
        e.set_item("heard_step", steps)?;
    }
    Ok(e)
}

#[pyfunction]
pub fn methods() -> Vec<&'static str> {
    planner::METHODS.to_vec()
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyMission>()?;
    m.add_function(wrap_pyfunction!(methods, m)?)?;
    Ok(())
}
