//! Infos as Python objects: the core's layout ([`env_core::vec_env::info`])
//! turned into one dict per environment or one numpy column per key.

use env_core::env::{NUM_METRICS, NUM_TERMS, POSE_DIM};
use env_core::robot::mount::NUM_LEGS;
use env_core::vec_env::info::{InfoKey, InfoSource};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString};

use crate::batch::rows;

/// The info keys as Python strings, made once per core and shared by its batches.
pub struct InfoNames {
    step: Vec<(Py<PyString>, InfoSource)>,
    start: Vec<(Py<PyString>, InfoSource)>,
}

impl InfoNames {
    pub fn new(py: Python<'_>) -> Self {
        let interned = |keys: Vec<InfoKey>| {
            keys.into_iter()
                .map(|k| (PyString::intern(py, &k.name).unbind(), k.source))
                .collect()
        };
        InfoNames {
            step: interned(env_core::vec_env::info::step_info_keys()),
            start: interned(env_core::vec_env::info::start_info_keys()),
        }
    }

    fn of(&self, kind: InfoKind) -> &[(Py<PyString>, InfoSource)] {
        match kind {
            InfoKind::Step => &self.step,
            InfoKind::Start => &self.start,
        }
    }
}

/// Which keys an info holds: a step's, or an episode start's (pose and metrics).
#[derive(Clone, Copy)]
pub enum InfoKind {
    Step,
    Start,
}

/// The values of `num_envs` infos, row-major as in the core's buffers. A start's
/// info reads only `pose` and `metrics`; the other slices may then be empty.
pub struct InfoTables<'a> {
    pub num_envs: usize,
    pub pose: &'a [f32],
    pub metrics: &'a [f32],
    pub terms: &'a [f32],
    pub physics_error: &'a [bool],
    pub action_clipped: &'a [u32],
    pub foot_forces: &'a [f32],
}

impl InfoTables<'_> {
    /// Environment `i`'s value of `source` as a Python object: a float, a bool,
    /// an int, or (foot forces) a fresh float32 array of 6.
    fn value<'py>(
        &self,
        py: Python<'py>,
        source: InfoSource,
        i: usize,
    ) -> PyResult<Bound<'py, PyAny>> {
        Ok(match source {
            InfoSource::Pose(j) => f64::from(self.pose[i * POSE_DIM + j])
                .into_pyobject(py)?
                .into_any(),
            InfoSource::Term(j) => f64::from(self.terms[i * NUM_TERMS + j])
                .into_pyobject(py)?
                .into_any(),
            InfoSource::Metric(j) => f64::from(self.metrics[i * NUM_METRICS + j])
                .into_pyobject(py)?
                .into_any(),
            InfoSource::PhysicsError => self.physics_error[i]
                .into_pyobject(py)?
                .to_owned()
                .into_any(),
            InfoSource::ActionClipped => self.action_clipped[i].into_pyobject(py)?.into_any(),
            InfoSource::FootForces => {
                PyArray1::from_slice(py, &self.foot_forces[i * NUM_LEGS..][..NUM_LEGS]).into_any()
            }
        })
    }

    /// Every environment's value of `source` as one fresh numpy array: `[N]`
    /// (float32, bool or uint32), or `[N, 6]` for the foot forces.
    fn column<'py>(&self, py: Python<'py>, source: InfoSource) -> PyResult<Bound<'py, PyAny>> {
        let strided = |table: &[f32], width: usize, j: usize| -> Vec<f32> {
            table.iter().skip(j).step_by(width).copied().collect()
        };
        Ok(match source {
            InfoSource::Pose(j) => {
                PyArray1::from_vec(py, strided(self.pose, POSE_DIM, j)).into_any()
            }
            InfoSource::Term(j) => {
                PyArray1::from_vec(py, strided(self.terms, NUM_TERMS, j)).into_any()
            }
            InfoSource::Metric(j) => {
                PyArray1::from_vec(py, strided(self.metrics, NUM_METRICS, j)).into_any()
            }
            InfoSource::PhysicsError => PyArray1::from_slice(py, self.physics_error).into_any(),
            InfoSource::ActionClipped => PyArray1::from_slice(py, self.action_clipped).into_any(),
            InfoSource::FootForces => rows(py, self.foot_forces, self.num_envs)?
                .into_bound(py)
                .into_any(),
        })
    }

    /// One info dict per environment, keys in the core's order.
    pub fn rows<'py>(
        &self,
        py: Python<'py>,
        names: &InfoNames,
        kind: InfoKind,
    ) -> PyResult<Bound<'py, PyList>> {
        let keys = names.of(kind);
        let infos = PyList::empty(py);
        for i in 0..self.num_envs {
            let info = PyDict::new(py);
            for (name, source) in keys {
                info.set_item(name.bind(py), self.value(py, *source, i)?)?;
            }
            infos.append(info)?;
        }
        Ok(infos)
    }

    /// One dict of columns, `{key: array with one row per environment}`.
    pub fn columns<'py>(
        &self,
        py: Python<'py>,
        names: &InfoNames,
        kind: InfoKind,
    ) -> PyResult<Bound<'py, PyDict>> {
        let columns = PyDict::new(py);
        for (name, source) in names.of(kind) {
            columns.set_item(name.bind(py), self.column(py, *source)?)?;
        }
        Ok(columns)
    }
}
