//! Bindings of the env core and of batched envs (`uavsearch.env`): one call
//! per step, the GIL released around the core's work.

use crate::convert::vecn;
use crate::env_options::{choice, named, PyEnvOptions};
use crate::error::PyUavSearchErr;
use numpy::{PyArray1, PyArrayDyn, PyReadonlyArrayDyn};
use pyo3::prelude::*;
use pyo3::intern;
use pyo3::types::{PyDict, PyInt, PyString};
use uavsearch_core::env::observe::channel_names;
use uavsearch_core::env::{Autoreset, EnvBatch, Layout, Named, SearchEnv, StepOutcome};
use uavsearch_core::grid::N_CONTROLS;
use uavsearch_core::Scenario;

fn outcome(o: &StepOutcome) -> (f64, usize, usize, usize, usize, bool, bool) {
    (o.reward, o.new_found, o.found, o.new_false_locks, o.false_locks, o.terminated, o.truncated)
}

/// {"uav_i": plain int in [0, 8]} for every one of `n` agents, as controls; None otherwise.
fn agent_actions(actions: &Bound<'_, PyDict>, n: usize) -> Option<Vec<i64>> {
    if actions.len() != n {
        return None;
    }
    let mut out = vec![-1i64; n];
    for (k, v) in actions.iter() {
        let key = k.cast::<PyString>().ok()?;
        let i: usize = key.to_str().ok()?.strip_prefix("uav_")?.parse().ok()?;
        if i >= n || out[i] >= 0 || !v.is_exact_instance_of::<PyInt>() {
            return None;
        }
        let u: i64 = v.extract().ok()?;
        if !(0..N_CONTROLS as i64).contains(&u) {
            return None;
        }
        out[i] = u;
    }
    out.iter().all(|&u| u >= 0).then_some(out)
}

fn actions_vec(a: &PyReadonlyArrayDyn<'_, i64>) -> Vec<i64> {
    a.as_array().iter().copied().collect()
}

#[pyclass(name = "SearchEnvCore", module = "uavsearch._core")]
pub struct PyEnvCore {
    inner: SearchEnv,
    layout: Layout,
}

impl PyEnvCore {
    /// One step, then the observation (the env's layout) and the masks, with
    /// the GIL released: the hot path that `step_observe` and `step_agents` share.
    fn advance(&mut self, py: Python<'_>, a: &[i64]) -> PyResult<(Vec<f32>, Vec<u8>, StepOutcome)> {
        let layout = self.layout;
        let e = &mut self.inner;
        let mut obs = vec![0f32; e.obs_len(layout)];
        let mut masks = vec![0u8; e.n_uavs() * N_CONTROLS];
        let o = py
            .detach(|| {
                let o = e.step(a)?;
                e.observe(layout, &mut obs);
                e.masks(&mut masks);
                Ok::<_, uavsearch_core::PlannerError>(o)
            })
            .map_err(PyUavSearchErr::from)?;
        Ok((obs, masks, o))
    }
}

#[pymethods]
impl PyEnvCore {
    #[new]
    #[pyo3(signature = (scenario_json, seed, layout="agents", options=None))]
    fn new(py: Python<'_>, scenario_json: &str, seed: u64, layout: &str, options: Option<PyRef<'_, PyEnvOptions>>) -> PyResult<Self> {
        let s = Scenario::from_json(scenario_json).map_err(PyUavSearchErr::from)?;
        let layout: Layout = named(layout)?;
        let o = options.map(|o| o.inner.clone()).unwrap_or_default();
        let inner = py.detach(|| SearchEnv::new(&s, o, seed)).map_err(PyUavSearchErr::from)?;
        Ok(PyEnvCore { inner, layout })
    }

    /// The whole state as text (options, episode seed, maps, random streams);
    /// `SearchEnvCore.from_state` restores an env that steps exactly as this one.
    fn to_state(&self, py: Python<'_>) -> String {
        let e = &self.inner;
        py.detach(|| e.to_state())
    }

    #[classmethod]
    #[pyo3(signature = (state, layout="agents"))]
    fn from_state(_cls: &Bound<'_, pyo3::types::PyType>, py: Python<'_>, state: &str, layout: &str) -> PyResult<Self> {
        let layout: Layout = named(layout)?;
        let inner = py.detach(|| SearchEnv::from_state(state)).map_err(PyUavSearchErr::from)?;
        Ok(PyEnvCore { inner, layout })
    }

    /// Pickling and deep copies go through the state.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (String, &'static str))> {
        let this = slf.borrow();
        let state = this.to_state(slf.py());
        Ok((slf.get_type().getattr(intern!(slf.py(), "from_state"))?, (state, this.layout.name())))
    }

    fn reset(&mut self, py: Python<'_>, seed: u64) -> PyResult<()> {
        let e = &mut self.inner;
        py.detach(|| e.reset(seed)).map_err(PyUavSearchErr::from)?;
        Ok(())
    }

    /// One step: (reward, new_found, found, new_false_locks, false_locks, terminated, truncated).
    fn step(&mut self, py: Python<'_>, actions: PyReadonlyArrayDyn<'_, i64>) -> PyResult<(f64, usize, usize, usize, usize, bool, bool)> {
        let a = actions_vec(&actions);
        let e = &mut self.inner;
        let o = py.detach(|| e.step(&a)).map_err(PyUavSearchErr::from)?;
        Ok(outcome(&o))
    }

    /// The observation, float32 of shape (N_U, C, H, W) ("agents") or (C, H,
    /// W) ("central"); `layout` defaults to the env's.
    #[pyo3(signature = (layout=None))]
    fn observe<'py>(&self, py: Python<'py>, layout: Option<&str>) -> PyResult<Bound<'py, PyArrayDyn<f32>>> {
        let layout = match layout {
            Some(l) => named(l)?,
            None => self.layout,
        };
        let e = &self.inner;
        let (c, h, w) = e.obs_shape(layout);
        let mut out = vec![0f32; e.obs_len(layout)];
        py.detach(|| e.observe(layout, &mut out));
        let shape: Vec<usize> = if layout == Layout::Agents { vec![e.n_uavs(), c, h, w] } else { vec![c, h, w] };
        Ok(vecn(py, out, &shape))
    }

    /// One step, then the observation and masks, in one call (the envs' hot
    /// path): (observation, int8 masks (N_U, 9), reward, found, false_locks,
    /// terminated, truncated).
    #[allow(clippy::type_complexity)]
    fn step_observe<'py>(
        &mut self,
        py: Python<'py>,
        actions: Vec<i64>,
    ) -> PyResult<(Bound<'py, PyArrayDyn<f32>>, Bound<'py, PyArrayDyn<i8>>, f64, usize, usize, bool, bool)> {
        let layout = self.layout;
        let (obs, masks, o) = self.advance(py, &actions)?;
        let e = &self.inner;
        let (c, h, w) = e.obs_shape(layout);
        let shape: Vec<usize> = if layout == Layout::Agents { vec![e.n_uavs(), c, h, w] } else { vec![c, h, w] };
        let masks = vecn(py, masks.into_iter().map(|v| v as i8).collect(), &[e.n_uavs(), N_CONTROLS]);
        Ok((vecn(py, obs, &shape), masks, o.reward, o.found, o.false_locks, o.terminated, o.truncated))
    }

    /// The PettingZoo step in one call, for the common case: `actions` maps
    /// each agent ("uav_i") to a plain int in [0, 8]. Returns (observations,
    /// int8 masks, reward, terminated, truncated, infos) as the ParallelEnv
    /// hands them out, or None, with nothing changed, when an agent is unknown
    /// or missing, a value is not a plain int in [0, 8], or (with
    /// invalid_action="raise") a request is masked: the Python side then names
    /// the problem (one source of messages). With `masks_in_info` each agent's
    /// observation is its array and its mask is in its info ("action_mask").
    #[allow(clippy::type_complexity)]
    #[pyo3(signature = (actions, masks_in_info=false))]
    fn step_agents<'py>(
        &mut self,
        py: Python<'py>,
        actions: &Bound<'py, PyDict>,
        masks_in_info: bool,
    ) -> PyResult<Option<(Bound<'py, PyDict>, Bound<'py, PyArrayDyn<i8>>, f64, bool, bool, Bound<'py, PyDict>)>> {
        let n = self.inner.n_uavs();
        let Some(a) = agent_actions(actions, n) else { return Ok(None) };
        if self.inner.check(&a).is_err() {
            return Ok(None);
        }
        let layout = self.layout;
        let (obs, masks, o) = self.advance(py, &a)?;
        let e = &self.inner;
        let (c, h, w) = e.obs_shape(layout);
        let obs = vecn(py, obs, &[n, c, h, w]);
        let masks = vecn(py, masks.into_iter().map(|v| v as i8).collect(), &[n, N_CONTROLS]);
        let (observations, infos) = (PyDict::new(py), PyDict::new(py));
        let tracking = e.mission().tracking_state();
        let detached = e.mission().detached_state();
        let step = e.mission().result.steps_run;
        for (i, t) in tracking.iter().enumerate() {
            let name = format!("uav_{i}");
            let info = PyDict::new(py);
            if masks_in_info {
                observations.set_item(&name, obs.get_item(i)?)?;
                info.set_item(intern!(py, "action_mask"), masks.get_item(i)?)?;
            } else {
                let entry = PyDict::new(py);
                entry.set_item(intern!(py, "observation"), obs.get_item(i)?)?;
                entry.set_item(intern!(py, "action_mask"), masks.get_item(i)?)?;
                observations.set_item(&name, entry)?;
            }
            info.set_item(intern!(py, "found"), o.found)?;
            info.set_item(intern!(py, "false_locks"), o.false_locks)?;
            info.set_item(intern!(py, "tracking"), t.map_or(-1, |t| t as i64))?;
            let world = &e.mission().world;
            let state = match (t, detached[i]) {
                _ if world.has_left(i) => intern!(py, "left"),
                _ if !world.is_active(i) => intern!(py, "waiting"),
                (Some(_), _) => intern!(py, "tracking"),
                (None, Some(_)) => intern!(py, "detached"),
                (None, None) => intern!(py, "searching"),
            };
            info.set_item(intern!(py, "state"), state)?;
            info.set_item(intern!(py, "step"), step)?;
            infos.set_item(name, info)?;
        }
        Ok(Some((observations, masks, o.reward, o.terminated, o.truncated, infos)))
    }

    /// The action masks as int8 (N_U, 9), as the spaces' `sample(mask=...)` wants them.
    fn masks_i8<'py>(&self, py: Python<'py>) -> Bound<'py, PyArrayDyn<i8>> {
        let n = self.inner.n_uavs();
        let mut m = vec![0u8; n * N_CONTROLS];
        self.inner.masks(&mut m);
        vecn(py, m.into_iter().map(|v| v as i8).collect(), &[n, N_CONTROLS])
    }

    /// The action masks, bool of shape (N_U, 9).
    fn masks<'py>(&self, py: Python<'py>) -> Bound<'py, PyArrayDyn<bool>> {
        let n = self.inner.n_uavs();
        let mut m = vec![0u8; n * N_CONTROLS];
        self.inner.masks(&mut m);
        vecn(py, m.into_iter().map(|v| v != 0).collect(), &[n, N_CONTROLS])
    }

    #[getter]
    fn obs_shape(&self) -> (usize, usize, usize) {
        self.inner.obs_shape(self.layout)
    }

    #[getter]
    fn channels(&self) -> Vec<String> {
        channel_names(self.layout, self.inner.n_uavs(), self.inner.options.window)
    }

    #[getter]
    fn n_uavs(&self) -> usize {
        self.inner.n_uavs()
    }

    #[getter]
    fn n_targets(&self) -> usize {
        self.inner.mission().world.targets.len()
    }

    #[getter]
    fn steps_run(&self) -> usize {
        self.inner.mission().result.steps_run
    }

    #[getter]
    fn limit(&self) -> usize {
        self.inner.mission().limit()
    }

    #[getter]
    fn seed(&self) -> u64 {
        self.inner.seed
    }

    #[getter]
    fn found(&self) -> usize {
        self.inner.found()
    }

    #[getter]
    fn false_locks(&self) -> usize {
        self.inner.mission().result.false_locks
    }

    #[getter]
    fn done(&self) -> bool {
        self.inner.done()
    }

    /// Which UAVs have left the mission (their endurance spent, `uavs` tables).
    #[getter]
    fn left(&self) -> Vec<bool> {
        let w = &self.inner.mission().world;
        (0..w.n_uavs()).map(|i| w.has_left(i)).collect()
    }

    /// Which UAVs fly in the coming step (from `start_step` for `endurance` steps).
    #[getter]
    fn active(&self) -> Vec<bool> {
        self.inner.mission().world.active()
    }

    /// Which target each UAV tracks (None: it searches), Table 2's state.
    #[getter]
    fn tracking(&self) -> Vec<Option<usize>> {
        self.inner.mission().tracking_state().to_vec()
    }

    #[getter]
    fn found_step(&self) -> Vec<Option<usize>> {
        self.inner.mission().result.found_step.clone()
    }

    /// Targets found after each step run, index 0 the start.
    #[getter]
    fn found_per_step<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        crate::convert::vec1(py, self.inner.mission().result.found_per_step.iter().map(|&v| v as i64).collect())
    }

    /// The world as it stands (a copy).
    fn world(&self) -> crate::world::PyWorld {
        crate::world::PyWorld { inner: self.inner.mission().world.clone() }
    }
}

#[pyclass(name = "EnvBatch", module = "uavsearch._core")]
pub struct PyEnvBatch {
    inner: EnvBatch,
    layout: Layout,
}

#[pymethods]
impl PyEnvBatch {
    #[new]
    #[pyo3(signature = (scenario_json, seeds, layout="central", options=None, autoreset=None))]
    fn new(
        py: Python<'_>,
        scenario_json: &str,
        seeds: Vec<u64>,
        layout: &str,
        options: Option<PyRef<'_, PyEnvOptions>>,
        autoreset: Option<&str>,
    ) -> PyResult<Self> {
        if seeds.is_empty() {
            return Err(crate::error::PlannerError::new_err("seeds: expected at least one env (one seed per env), got none"));
        }
        let s = Scenario::from_json(scenario_json).map_err(PyUavSearchErr::from)?;
        let layout: Layout = named(layout)?;
        let o = options.map(|o| o.inner.clone()).unwrap_or_default();
        let mode = choice(autoreset, Autoreset::default())?;
        let inner = py.detach(|| EnvBatch::new(&s, o, &seeds)).map_err(PyUavSearchErr::from)?.with_autoreset(mode);
        Ok(PyEnvBatch { inner, layout })
    }

    /// The whole state as text (every env's, and which reset at the next step).
    fn to_state(&self, py: Python<'_>) -> String {
        let b = &self.inner;
        py.detach(|| b.to_state())
    }

    #[classmethod]
    #[pyo3(signature = (state, layout="central"))]
    fn from_state(_cls: &Bound<'_, pyo3::types::PyType>, py: Python<'_>, state: &str, layout: &str) -> PyResult<Self> {
        let layout: Layout = named(layout)?;
        let inner = py.detach(|| EnvBatch::from_state(state)).map_err(PyUavSearchErr::from)?;
        Ok(PyEnvBatch { inner, layout })
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (String, &'static str))> {
        let this = slf.borrow();
        let state = this.to_state(slf.py());
        Ok((slf.get_type().getattr(intern!(slf.py(), "from_state"))?, (state, this.layout.name())))
    }

    /// "next_step" or "same_step".
    #[getter]
    fn autoreset(&self) -> &'static str {
        match self.inner.autoreset() {
            Autoreset::NextStep => "next_step",
            Autoreset::SameStep => "same_step",
        }
    }

    fn reset(&mut self, py: Python<'_>, seeds: Vec<u64>) -> PyResult<()> {
        if seeds.len() != self.inner.len() {
            return Err(crate::error::PlannerError::new_err(format!("seeds: expected one per env ({}), got {}", self.inner.len(), seeds.len())));
        }
        let b = &mut self.inner;
        py.detach(|| b.reset(&seeds)).map_err(PyUavSearchErr::from)?;
        Ok(())
    }

    /// Step every env (actions of shape (N, N_U)); returns float64 rewards
    /// and bool terminated, truncated and reset (next-step autoreset) of shape (N,),
    /// and int64 found and false locks.
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: PyReadonlyArrayDyn<'py, i64>,
    ) -> PyResult<(Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<bool>>, Bound<'py, PyArray1<bool>>, Bound<'py, PyArray1<bool>>, Bound<'py, PyArray1<i64>>, Bound<'py, PyArray1<i64>>)> {
        let a = actions_vec(&actions);
        let b = &mut self.inner;
        let out = py.detach(|| b.step(&a)).map_err(|(i, e)| crate::error::PlannerError::new_err(format!("env {i}: {e}")))?;
        Ok(batch_outcomes(py, &out))
    }

    /// `step`, and every env's observation (as `observe`) made by the thread
    /// that stepped it: (observations, (rewards, terminated, truncated, reset,
    /// found, false_locks), final observations). With autoreset "same_step"
    /// the last are the last observations of the episodes that ended (zeros
    /// for the other envs; `reset` marks them), else None.
    #[allow(clippy::type_complexity)]
    fn step_observe<'py>(
        &mut self,
        py: Python<'py>,
        actions: PyReadonlyArrayDyn<'py, i64>,
    ) -> PyResult<(Bound<'py, PyArrayDyn<f32>>, (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<bool>>, Bound<'py, PyArray1<bool>>, Bound<'py, PyArray1<bool>>, Bound<'py, PyArray1<i64>>, Bound<'py, PyArray1<i64>>), Option<Bound<'py, PyArrayDyn<f32>>>)> {
        let a = actions_vec(&actions);
        let layout = self.layout;
        let b = &mut self.inner;
        let e = &b.envs[0];
        let (c, h, w) = e.obs_shape(layout);
        let shape: Vec<usize> = if layout == Layout::Agents { vec![b.len(), e.n_uavs(), c, h, w] } else { vec![b.len(), c, h, w] };
        let mut obs = vec![0f32; e.obs_len(layout) * b.len()];
        let out = py
            .detach(|| b.step_observe(&a, Some((layout, &mut obs))))
            .map_err(|(i, e)| crate::error::PlannerError::new_err(format!("env {i}: {e}")))?;
        let finals = (b.autoreset() == Autoreset::SameStep).then(|| {
            let per = obs.len() / b.len();
            let mut all = vec![0f32; obs.len()];
            for (o, f) in all.chunks_exact_mut(per).zip(b.final_observations()) {
                if let Some(f) = f {
                    o.copy_from_slice(f);
                }
            }
            vecn(py, all, &shape)
        });
        Ok((vecn(py, obs, &shape), batch_outcomes(py, &out), finals))
    }

    /// Every env's observation, float32 of shape (N, ...).
    fn observe<'py>(&self, py: Python<'py>) -> Bound<'py, PyArrayDyn<f32>> {
        let b = &self.inner;
        let e = &b.envs[0];
        let (c, h, w) = e.obs_shape(self.layout);
        let mut out = vec![0f32; e.obs_len(self.layout) * b.len()];
        py.detach(|| b.observe(self.layout, &mut out));
        let shape: Vec<usize> =
            if self.layout == Layout::Agents { vec![b.len(), e.n_uavs(), c, h, w] } else { vec![b.len(), c, h, w] };
        vecn(py, out, &shape)
    }

    /// Every env's action masks, bool of shape (N, N_U, 9).
    fn masks<'py>(&self, py: Python<'py>) -> Bound<'py, PyArrayDyn<bool>> {
        let n_u = self.inner.envs[0].n_uavs();
        let mut m = vec![0u8; self.inner.len() * n_u * N_CONTROLS];
        self.inner.masks(&mut m);
        vecn(py, m.into_iter().map(|v| v != 0).collect(), &[self.inner.len(), n_u, N_CONTROLS])
    }

    #[getter]
    fn seeds(&self) -> Vec<u64> {
        self.inner.envs.iter().map(|e| e.seed).collect()
    }

    #[getter]
    fn obs_shape(&self) -> (usize, usize, usize) {
        self.inner.envs[0].obs_shape(self.layout)
    }

    #[getter]
    fn n_uavs(&self) -> usize {
        self.inner.envs[0].n_uavs()
    }

    fn __len__(&self) -> usize {
        self.inner.len()
    }

    /// Env i's tracking state (which target each UAV tracks).
    fn tracking(&self, i: usize) -> PyResult<Vec<Option<usize>>> {
        let e = self.inner.envs.get(i).ok_or_else(|| pyo3::exceptions::PyIndexError::new_err(format!("env {i}: only {} envs", self.inner.len())))?;
        Ok(e.mission().tracking_state().to_vec())
    }
}

#[allow(clippy::type_complexity)]
fn batch_outcomes<'py>(
    py: Python<'py>,
    out: &[(StepOutcome, bool)],
) -> (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<bool>>, Bound<'py, PyArray1<bool>>, Bound<'py, PyArray1<bool>>, Bound<'py, PyArray1<i64>>, Bound<'py, PyArray1<i64>>) {
    use crate::convert::vec1;
    let flags = |f: fn(&(StepOutcome, bool)) -> bool| vec1(py, out.iter().map(f).collect::<Vec<bool>>());
    (
        vec1(py, out.iter().map(|o| o.0.reward).collect::<Vec<f64>>()),
        flags(|o| o.0.terminated),
        flags(|o| o.0.truncated),
        flags(|o| o.1),
        vec1(py, out.iter().map(|o| o.0.found as i64).collect::<Vec<i64>>()),
        vec1(py, out.iter().map(|o| o.0.false_locks as i64).collect::<Vec<i64>>()),
    )
}

/// Pin the core's worker threads, worker i to the i-th CPU of the calling
/// thread's affinity (`on = False`: free again); whether they are pinned now
/// (always False where threads have no affinity). OSError if the OS refuses.
#[pyfunction]
pub fn pin_threads(on: bool) -> PyResult<bool> {
    Ok(uavsearch_core::threads::pin(on)?)
}

/// Whether the core's worker threads are pinned (`pin_threads`, `UAVSEARCH_PIN_THREADS`).
#[pyfunction]
pub fn threads_pinned() -> bool {
    uavsearch_core::threads::is_pinned()
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(pin_threads, m)?)?;
    m.add_function(wrap_pyfunction!(threads_pinned, m)?)?;
    m.add_class::<PyEnvCore>()?;
    m.add_class::<PyEnvBatch>()?;
    Ok(())
}
