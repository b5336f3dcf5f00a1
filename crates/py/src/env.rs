//! `modnav._modnav.Env`: habitat-lab's `Env` over `modnav_eval::env::Env`.

use modnav_eval::env::Env as Core;
use numpy::{IntoPyArray, PyArrayMethods};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

fn err(e: impl std::fmt::Display) -> PyErr {
    PyRuntimeError::new_err(e.to_string())
}

/// habitat-lab's `Env` over modnav: `reset()`, `step(action)`, `episode_over`, `get_metrics()`,
/// `current_episode`.
#[pyclass(unsendable, module = "modnav._modnav")]
pub struct Env {
    core: Core,
}

impl Env {
    fn observations<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let o = self.core.observations().ok_or_else(|| err("no observation: call reset() first"))?;
        let d = PyDict::new(py);
        if let Some(rgb) = o.rgb {
            let (h, w) = (rgb.height as usize, rgb.width as usize);
            let flat: Vec<u8> = rgb.data.iter().flatten().copied().collect();
            d.set_item("rgb", flat.into_pyarray(py).reshape([h, w, 3])?)?;
        }
        if let Some(depth) = o.depth {
            let (h, w) = (depth.height as usize, depth.width as usize);
            d.set_item("depth", depth.data.into_pyarray(py).reshape([h, w, 1])?)?;
        }
        if let Some(s) = o.semantic {
            let (h, w) = (s.height as usize, s.width as usize);
            d.set_item("semantic", s.data.clone().into_pyarray(py).reshape([h, w, 1])?)?;
        }
        d.set_item("objectgoal", vec![o.objectgoal].into_pyarray(py))?;
        d.set_item("gps", o.gps.to_vec().into_pyarray(py))?;
        d.set_item("compass", vec![o.compass].into_pyarray(py))?;
        Ok(d)
    }
}

#[pymethods]
impl Env {
    /// `Env(toml_path_or_none, sets)`: a run config file (or none) and `key=value` overrides, as
    /// `modnav eval --config FILE --set …`.
    #[new]
    #[pyo3(signature = (config=None, sets=Vec::new()))]
    fn new(config: Option<std::path::PathBuf>, sets: Vec<String>) -> PyResult<Self> {
        let opts = modnav_eval::config::load(config.as_deref(), &sets).map_err(err)?;
        if opts.dataset.as_os_str().is_empty() || opts.scenes.as_os_str().is_empty() || opts.out.as_os_str().is_empty()
        {
            return Err(PyValueError::new_err("the config must give dataset, scenes and out"));
        }
        Ok(Self { core: Core::new(opts).map_err(err)? })
    }

    /// Starts the next episode; its first observations.
    fn reset<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.core.reset().map_err(err)?;
        self.observations(py)
    }

    /// Takes an action (id, name or `{"action": …}`); the observations after it.
    fn step<'py>(&mut self, py: Python<'py>, action: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyDict>> {
        let a = crate::action::action(action)?;
        self.core.step(a).map_err(err)?;
        self.observations(py)
    }

    /// Whether the current episode is over.
    #[getter]
    fn episode_over(&self) -> bool {
        self.core.episode_over()
    }

    /// Episodes in the run.
    #[getter]
    fn number_of_episodes(&self) -> usize {
        self.core.number_of_episodes()
    }

    /// Episodes not yet started (those that cannot start are skipped by `reset`).
    #[getter]
    fn episodes_left(&self) -> usize {
        self.core.episodes_left()
    }

    /// habitat-lab's metrics of the current episode: success, spl, soft_spl, distance_to_goal.
    fn get_metrics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (k, v) in self.core.metrics().ok_or_else(|| err("no episode: call reset() first"))? {
            d.set_item(k, v)?;
        }
        Ok(d)
    }

    /// The current episode: episode_id, scene_id, object_category, start_position,
    /// start_rotation ([x, y, z, w]), objectgoal.
    #[getter]
    fn current_episode<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let e = self.core.current_episode().ok_or_else(|| err("no episode: call reset() first"))?;
        let d = PyDict::new(py);
        d.set_item("episode_id", &e.episode_id)?;
        d.set_item("scene_id", &e.scene_id)?;
        d.set_item("object_category", &e.category)?;
        d.set_item("key", &e.key)?;
        d.set_item("start_position", e.start_position.to_array().to_vec())?;
        d.set_item("start_rotation", e.start_rotation.to_array().to_vec())?;
        d.set_item("objectgoal", modnav_eval::agents::objectgoal_id(e))?;
        Ok(d)
    }

    /// Writes results.jsonl, run.json and the summaries to the run's `out`; returns summary.md.
    fn close(&mut self) -> PyResult<String> {
        let s = self.core.close().map_err(err)?;
        Ok(modnav_eval::report::markdown(&s))
    }

    /// The run's output folder.
    #[getter]
    fn out(&self) -> std::path::PathBuf {
        self.core.options().out.clone()
    }
}
