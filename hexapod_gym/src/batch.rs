//! `Batch`: the results of one batch step as fresh numpy arrays.
//!
//! Every array is a new copy of the core's buffers, so a caller may keep it
//! across steps (Gymnasium requires that returned data is never reused).
//! One step makes fifteen small arrays and no per-environment Python objects;
//! the infos are built when a face asks for them ([`PyBatch::info`],
//! [`PyBatch::info_rows`]).

use std::sync::Arc;

use env_core::task::{METRICS, SUCCESS_METRIC};
use env_core::vec_env::VecBuffers;
use numpy::{Element, PyArray1, PyArray2, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use pyo3_stub_gen::derive::{gen_stub_pyclass, gen_stub_pymethods};

use crate::info::{InfoKind, InfoNames, InfoTables};

/// The results of one `VecCore.step`, row `i` for environment `i`.
///
/// Where an episode ended (`terminated | truncated`), the core has already
/// reset that environment: `obs` is the new episode's first observation,
/// `terminal_obs` the ended episode's last, and `terms`, `metrics`, `pose`
/// describe the step that ended it.
#[gen_stub_pyclass]
#[pyclass(module = "hexapod_gym._core", name = "Batch", frozen)]
pub struct PyBatch {
    /// Observations, float32 [N, obs_dim].
    #[pyo3(get)]
    obs: Py<PyArray2<f32>>,
    /// Rewards (sum of the terms), float32 [N].
    #[pyo3(get)]
    rewards: Py<PyArray1<f32>>,
    /// The episode reached a terminal state: a fall or body contact, or a held
    /// success, bool [N].
    terminated: Py<PyArray1<bool>>,
    /// The episode was cut short: the task's duration, or a physics fault, bool [N].
    truncated: Py<PyArray1<bool>>,
    /// A physics fault ended the episode (implies truncated), bool [N]: a
    /// non-finite or unphysical state, or a non-finite observation or reward.
    physics_error: Py<PyArray1<bool>>,
    /// Entries of this step's action outside [-1, 1], clipped, uint32 [N].
    #[pyo3(get)]
    action_clipped: Py<PyArray1<u32>>,
    /// Weighted reward terms, float32 [N, len(REWARD_TERMS)].
    #[pyo3(get)]
    terms: Py<PyArray2<f32>>,
    /// Task metrics, float32 [N, len(METRICS)].
    #[pyo3(get)]
    metrics: Py<PyArray2<f32>>,
    /// Body pose x, y, z (m, world) and roll, pitch, yaw (rad), float32 [N, 6].
    #[pyo3(get)]
    pose: Py<PyArray2<f32>>,
    /// Normal force on each foot, legs 1-6, N, float32 [N, 6].
    #[pyo3(get)]
    foot_forces: Py<PyArray2<f32>>,
    /// Last observation of the episode that ended, float32 [N, obs_dim] (valid where ended).
    #[pyo3(get)]
    terminal_obs: Py<PyArray2<f32>>,
    /// Return of the episode that ended, float32 [N] (valid where ended).
    #[pyo3(get)]
    episode_return: Py<PyArray1<f32>>,
    /// Length in steps of the episode that ended, uint32 [N] (valid where ended).
    #[pyo3(get)]
    episode_length: Py<PyArray1<u32>>,
    /// NextStep autoreset: this step started the environment's next episode
    /// instead of stepping it (the action was ignored; reward 0, the rows are
    /// the new start), bool [N]. Always false with SameStep.
    started: Py<PyArray1<bool>>,
    /// The `success` metric is set: where an episode ended, the episode
    /// succeeded (`info["is_success"]`), bool [N].
    is_success: Py<PyArray1<bool>>,
    /// The info keys, the core's (the infos are made from the arrays above when asked for).
    names: Arc<InfoNames>,
}

impl PyBatch {
    /// Copies the core's buffers for `num_envs` environments.
    pub fn copy_from(
        py: Python<'_>,
        b: &VecBuffers,
        num_envs: usize,
        names: Arc<InfoNames>,
    ) -> PyResult<Self> {
        let is_success: Vec<bool> = b
            .metrics
            .chunks(METRICS.len())
            .map(|row| row[SUCCESS_METRIC] == 1.0)
            .collect();
        Ok(PyBatch {
            obs: rows(py, &b.obs, num_envs)?,
            rewards: column(py, &b.rewards),
            terminated: column(py, &b.terminated),
            truncated: column(py, &b.truncated),
            physics_error: column(py, &b.physics_error),
            action_clipped: column(py, &b.action_clipped),
            terms: rows(py, &b.terms, num_envs)?,
            metrics: rows(py, &b.metrics, num_envs)?,
            pose: rows(py, &b.pose, num_envs)?,
            foot_forces: rows(py, &b.foot_forces, num_envs)?,
            terminal_obs: rows(py, &b.terminal_obs, num_envs)?,
            episode_return: column(py, &b.episode_return),
            episode_length: column(py, &b.episode_length),
            started: column(py, &b.started),
            is_success: PyArray1::from_vec(py, is_success).unbind(),
            names,
        })
    }

    /// `make` applied to this batch's arrays, read in place.
    fn with_tables<'py, R>(
        &self,
        py: Python<'py>,
        make: impl FnOnce(&InfoTables<'_>) -> PyResult<R>,
    ) -> PyResult<R> {
        let pose = self.pose.bind(py).try_readonly()?;
        let metrics = self.metrics.bind(py).try_readonly()?;
        let terms = self.terms.bind(py).try_readonly()?;
        let physics_error = self.physics_error.bind(py).try_readonly()?;
        let action_clipped = self.action_clipped.bind(py).try_readonly()?;
        let foot_forces = self.foot_forces.bind(py).try_readonly()?;
        make(&InfoTables {
            num_envs: physics_error.len(),
            pose: pose.as_slice()?,
            metrics: metrics.as_slice()?,
            terms: terms.as_slice()?,
            physics_error: physics_error.as_slice()?,
            action_clipped: action_clipped.as_slice()?,
            foot_forces: foot_forces.as_slice()?,
        })
    }
}

#[gen_stub_pymethods]
#[pymethods]
impl PyBatch {
    // The bool arrays' getters are written out: the stub generator has no numpy
    // name for `bool`, so each says its Python type.
    /// The episode reached a terminal state: a fall or body contact, or a held
    /// success, bool [N].
    #[getter]
    #[gen_stub(override_return_type(type_repr = "numpy.typing.NDArray[numpy.bool_]", imports = ("numpy.typing")))]
    fn terminated(&self, py: Python<'_>) -> Py<PyArray1<bool>> {
        self.terminated.clone_ref(py)
    }

    /// The episode was cut short: the task's duration, or a physics fault, bool [N].
    #[getter]
    #[gen_stub(override_return_type(type_repr = "numpy.typing.NDArray[numpy.bool_]", imports = ("numpy.typing")))]
    fn truncated(&self, py: Python<'_>) -> Py<PyArray1<bool>> {
        self.truncated.clone_ref(py)
    }

    /// A physics fault ended the episode (implies truncated), bool [N]: a
    /// non-finite or unphysical state, or a non-finite observation or reward.
    #[getter]
    #[gen_stub(override_return_type(type_repr = "numpy.typing.NDArray[numpy.bool_]", imports = ("numpy.typing")))]
    fn physics_error(&self, py: Python<'_>) -> Py<PyArray1<bool>> {
        self.physics_error.clone_ref(py)
    }

    /// NextStep autoreset: this step started the environment's next episode
    /// instead of stepping it (the action was ignored; reward 0, the rows are
    /// the new start), bool [N]. Always false with SameStep.
    #[getter]
    #[gen_stub(override_return_type(type_repr = "numpy.typing.NDArray[numpy.bool_]", imports = ("numpy.typing")))]
    fn started(&self, py: Python<'_>) -> Py<PyArray1<bool>> {
        self.started.clone_ref(py)
    }

    /// The `success` metric is set: where an episode ended, the episode
    /// succeeded (`info["is_success"]`), bool [N].
    #[getter]
    #[gen_stub(override_return_type(type_repr = "numpy.typing.NDArray[numpy.bool_]", imports = ("numpy.typing")))]
    fn is_success(&self, py: Python<'_>) -> Py<PyArray1<bool>> {
        self.is_success.clone_ref(py)
    }

    /// The step's info as columns: `{key: array [N]}` (`foot_forces`: [N, 6]),
    /// keys `INFO_KEYS` in order. Fresh arrays on every call.
    #[gen_stub(override_return_type(
        type_repr = "dict[str, numpy.typing.NDArray[typing.Any]]",
        imports = ("numpy.typing", "typing")
    ))]
    fn info<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.with_tables(py, |t| t.columns(py, &self.names, InfoKind::Step))
    }

    /// The step's info as one dict per environment, keys `INFO_KEYS` in order:
    /// floats, `physics_error` a bool, `action_clipped` an int, `foot_forces` a
    /// float32 array of 6.
    #[gen_stub(override_return_type(type_repr = "list[dict[str, typing.Any]]", imports = ("typing")))]
    fn info_rows<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        self.with_tables(py, |t| t.rows(py, &self.names, InfoKind::Step))
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        format!("Batch(num_envs={})", self.rewards.bind(py).shape()[0])
    }
}

/// A fresh 1-D array holding `data`.
pub fn column<T: Element + Copy>(py: Python<'_>, data: &[T]) -> Py<PyArray1<T>> {
    PyArray1::from_slice(py, data).unbind()
}

/// A fresh C-contiguous `[num_rows, data.len() / num_rows]` array holding `data`.
pub fn rows<T: Element + Copy>(
    py: Python<'_>,
    data: &[T],
    num_rows: usize,
) -> PyResult<Py<PyArray2<T>>> {
    let cols = data.len().checked_div(num_rows).unwrap_or(0);
    // SAFETY: the array is fully written by `copy_from_slice` before Python sees it.
    let array = unsafe { PyArray2::<T>::new(py, [num_rows, cols], false) };
    // SAFETY: the array is new, so no other reference to its data exists.
    unsafe { array.as_slice_mut()? }.copy_from_slice(data);
    Ok(array.unbind())
}
