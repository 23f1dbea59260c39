//! `VecCore`: the core's vector environment seen from Python.
//!
//! It converts and forwards: actions come in as a C-contiguous float32
//! `[N, 18]` numpy array, results go out as fresh numpy arrays ([`PyBatch`])
//! and infos as the core lays them out ([`crate::info`]), and the GIL is
//! released while the rayon pool steps the environments.
//!
//! Fork safety: the rayon pool's threads do not survive `fork()`, so a
//! `VecCore` used in a forked child would wait forever for them. Every call
//! checks the process id and raises `RuntimeError` instead. The core is
//! already parallel: SB3's `SubprocVecEnv` is neither needed nor safe here.

use env_core::vec_env::{AutoresetMode, VecEnv};
use env_core::{CoreError, RobotConfig};
use numpy::{PyArray2, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::exceptions::{PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::pybacked::PyBackedBytes;
use pyo3::types::{PyAnyMethods, PyBytes, PyDict, PyList};
use pyo3_stub_gen::derive::{gen_stub_pyclass, gen_stub_pymethods};

use std::sync::Arc;

use crate::batch::{column, rows, PyBatch};
use crate::config::PyConfig;
use crate::error::{action_error, to_py_err};
use crate::info::{InfoKind, InfoNames, InfoTables};

/// `num_envs` hexapods of one configuration, stepped in parallel.
#[gen_stub_pyclass]
#[pyclass(module = "hexapod_gym._core", name = "VecCore")]
pub struct PyVecCore {
    inner: VecEnv,
    config: Py<PyConfig>,
    /// The actions of the step in progress, copied out of the caller's array
    /// so that no Python object is touched while the GIL is released.
    actions: Vec<f32>,
    /// The process that made the pool (see the module docs on fork).
    pid: u32,
    names: Arc<InfoNames>,
}

#[gen_stub_pymethods]
#[pymethods]
impl PyVecCore {
    /// Builds `num_envs` environments of `config` on a pool of `num_threads`
    /// threads (0: one per core); environment `i` is seeded with `seed + i`.
    /// `autoreset_mode` is "SameStep" (an ended episode restarts in the step
    /// that ends it) or "NextStep" (in the environment's next step), the values
    /// of Gymnasium's `AutoresetMode`.
    ///
    /// Raises:
    ///     ConfigError (ValueError): num_envs < 1, num_threads < 0, an unknown
    ///         autoreset mode, or a configuration the physics cannot build.
    ///     ValueError: a seed outside [0, 2**64).
    #[new]
    #[pyo3(signature = (config, num_envs = 1, num_threads = 0, seed = 0, autoreset_mode = "SameStep"))]
    fn new(
        config: Bound<'_, PyConfig>,
        num_envs: i64,
        num_threads: i64,
        seed: i128,
        autoreset_mode: &str,
    ) -> PyResult<Self> {
        let num_envs = count("num_envs", num_envs, 1)?;
        let num_threads = count("num_threads", num_threads, 0)?;
        let seed = to_seed(seed)?;
        let mode = parse_autoreset_mode(autoreset_mode)?;
        let env_config = config.get().inner.clone();
        let py = config.py();
        let mut inner = py
            .detach(|| VecEnv::new(env_config, num_envs, num_threads, seed))
            .map_err(to_py_err)?;
        inner.set_autoreset_mode(mode);
        Ok(PyVecCore {
            actions: vec![0.0; num_envs * inner.action_dim()],
            inner,
            config: config.unbind(),
            pid: std::process::id(),
            names: Arc::new(InfoNames::new(py)),
        })
    }

    /// Number of environments.
    #[getter]
    fn num_envs(&self) -> usize {
        self.inner.num_envs()
    }

    /// Threads in the pool.
    #[getter]
    fn num_threads(&self) -> usize {
        self.inner.num_threads()
    }

    /// When ended episodes restart: "SameStep" or "NextStep".
    #[getter]
    fn autoreset_mode(&self) -> &'static str {
        match self.inner.autoreset_mode() {
            AutoresetMode::SameStep => "SameStep",
            AutoresetMode::NextStep => "NextStep",
        }
    }

    /// Length of one observation.
    #[getter]
    fn obs_dim(&self) -> usize {
        self.inner.obs_dim()
    }

    /// Length of one action: 18 joints, 22 with gait modulation
    /// (`task.action.modulation.enabled`).
    #[getter]
    fn action_dim(&self) -> usize {
        self.inner.action_dim()
    }

    /// The configuration the environments were built from.
    #[getter]
    fn config(&self, py: Python<'_>) -> Py<PyConfig> {
        self.config.clone_ref(py)
    }

    /// Resets every environment and returns the first observations, float32
    /// [N, obs_dim]. `seed` is one seed (environment `i` reseeded with
    /// `seed + i`), one seed or None per environment (each reseeded with its
    /// own, None continuing its random stream), or None (no reseeding). The
    /// first reset without a seed, before any step, keeps the episodes that
    /// construction started (seeded with the constructor's `seed + i`).
    ///
    /// Raises:
    ///     ValueError: a seed outside [0, 2**64), or a list of the wrong length.
    #[pyo3(signature = (seed = None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        #[gen_stub(override_type(
            type_repr = "int | collections.abc.Sequence[int | None] | None",
            imports = ("collections.abc")
        ))]
        seed: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Py<PyArray2<f32>>> {
        self.check_process()?;
        let seed = seed.map(Seeds::from_py).transpose()?;
        let inner = &mut self.inner;
        match seed {
            None => py.detach(|| inner.reset(None)),
            Some(Seeds::One(seed)) => {
                let seed = to_seed(seed)?;
                py.detach(|| inner.reset(Some(seed)))
            }
            Some(Seeds::Each(seeds)) => {
                if seeds.len() != inner.num_envs() {
                    return Err(PyValueError::new_err(format!(
                        "seed: expected {} seeds (one per environment), got {}",
                        inner.num_envs(),
                        seeds.len()
                    )));
                }
                let seeds = seeds
                    .into_iter()
                    .map(|s| s.map(to_seed).transpose())
                    .collect::<PyResult<Vec<_>>>()?;
                py.detach(|| inner.reset_each(&seeds))
            }
        }
        .map_err(to_py_err)?;
        self.observations(py)
    }

    /// Resets the environments where `mask` (bool [N]) is true, reseeding
    /// environment `i` with `seed + i` if `seed` is given; returns every
    /// environment's current observation, float32 [N, obs_dim].
    #[pyo3(signature = (mask, seed = None))]
    fn reset_where<'py>(
        &mut self,
        py: Python<'py>,
        mask: Vec<bool>,
        seed: Option<i128>,
    ) -> PyResult<Py<PyArray2<f32>>> {
        self.check_process()?;
        let seed = seed.map(to_seed).transpose()?;
        let inner = &mut self.inner;
        py.detach(|| inner.reset_where(&mask, seed))
            .map_err(to_py_err)?;
        self.observations(py)
    }

    /// One batch step. `actions` must be a C-contiguous float32 array of shape
    /// (num_envs, 18); values outside [-1, 1] are clipped by the core.
    ///
    /// Raises:
    ///     ActionError (ValueError): wrong shape, not C-contiguous, or a non-finite
    ///         entry (nothing is stepped).
    ///     TypeError: not a numpy array, or not float32.
    ///     EnvPanicError (RuntimeError): a Rust panic inside one environment, named by
    ///         its index; it was reset, the others took the step (read them with
    ///         `observations()`).
    fn step(
        &mut self,
        py: Python<'_>,
        #[gen_stub(override_type(
            type_repr = "numpy.typing.NDArray[numpy.float32]",
            imports = ("numpy", "numpy.typing")
        ))]
        actions: &Bound<'_, PyAny>,
    ) -> PyResult<PyBatch> {
        self.check_process()?;
        self.copy_actions(actions)?;
        let (inner, actions) = (&mut self.inner, &self.actions);
        py.detach(|| inner.step(actions)).map_err(to_py_err)?;
        let names = Arc::clone(&self.names);
        PyBatch::copy_from(py, self.inner.buffers(), self.inner.num_envs(), names)
    }

    /// Every environment's current observation, float32 [N, obs_dim].
    fn observations(&self, py: Python<'_>) -> PyResult<Py<PyArray2<f32>>> {
        rows(py, &self.inner.buffers().obs, self.inner.num_envs())
    }

    /// Every environment's current body pose, float32 [N, 6]: x, y, z (m,
    /// world) and roll, pitch, yaw (rad). After an automatic reset this is the
    /// new episode's start (the `Batch` of that step has the ended one's).
    fn current_pose(&self, py: Python<'_>) -> PyResult<Py<PyArray2<f32>>> {
        rows(py, &self.pose_now(), self.inner.num_envs())
    }

    /// Every environment's servo torques over its last physics step, float32
    /// [N, 18] in N m, leg by leg (legs 1-6, joints alpha, beta, gamma as the
    /// joint observations): each servo's drive, and where contacts drove a joint
    /// past the speed cap, the cap's braking (what the energy term charges).
    fn joint_torques(&self, py: Python<'_>) -> PyResult<Py<PyArray2<f32>>> {
        let torques: Vec<f32> = self
            .inner
            .envs()
            .iter()
            .flat_map(|env| env.hexapod().joint_torques_nm())
            .flatten()
            .map(|torque| torque as f32)
            .collect();
        rows(py, &torques, self.inner.num_envs())
    }

    /// Every environment's current metrics, float32 [N, len(METRICS)]. After
    /// an automatic reset these are the new episode's starting values.
    fn current_metrics(&self, py: Python<'_>) -> PyResult<Py<PyArray2<f32>>> {
        rows(py, &self.metrics_now(), self.inner.num_envs())
    }

    /// Each environment's info of its current state as an episode's start
    /// (pose and metrics, keys `START_INFO_KEYS`), as columns `{key: float32 [N]}`.
    #[gen_stub(override_return_type(
        type_repr = "dict[str, numpy.typing.NDArray[numpy.float32]]",
        imports = ("numpy", "numpy.typing")
    ))]
    fn start_info<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let (pose, metrics) = (self.pose_now(), self.metrics_now());
        self.start_tables(&pose, &metrics)
            .columns(py, &self.names, InfoKind::Start)
    }

    /// Each environment's info of its current state as an episode's start,
    /// one dict per environment (keys `START_INFO_KEYS`, float values).
    #[gen_stub(override_return_type(type_repr = "list[dict[str, float]]"))]
    fn start_info_rows<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let (pose, metrics) = (self.pose_now(), self.metrics_now());
        self.start_tables(&pose, &metrics)
            .rows(py, &self.names, InfoKind::Start)
    }

    /// Physics faults of each environment since the core was built, uint64 [N].
    fn physics_error_counts(&self, py: Python<'_>) -> Py<numpy::PyArray1<u64>> {
        column(py, self.inner.physics_error_counts())
    }

    /// Panics caught in each environment since the core was built, uint64 [N].
    fn panic_counts(&self, py: Python<'_>) -> Py<numpy::PyArray1<u64>> {
        column(py, self.inner.panic_counts())
    }

    /// Sets each environment's curriculum level, in [0, 1], for its episodes
    /// from its next reset (autoresets included): 0 draws each of the task's
    /// ranges at its easy end, 1 (the default) from the whole range. One level
    /// per environment; a wrong length or a level outside [0, 1] raises
    /// ValueError and changes none.
    fn set_difficulty(&mut self, levels: Vec<f64>) -> PyResult<()> {
        self.check_process()?;
        self.inner.set_difficulty(&levels).map_err(to_py_err)
    }

    /// Each environment's curriculum level for its coming episodes, float64 [N].
    fn difficulty(&self, py: Python<'_>) -> Py<numpy::PyArray1<f64>> {
        let levels: Vec<f64> = self
            .inner
            .envs()
            .iter()
            .map(|e| e.next_difficulty())
            .collect();
        column(py, &levels)
    }

    /// Test hook: corrupts environment `index`'s physics state (NaN velocity).
    fn _corrupt_state(&mut self, index: usize) -> PyResult<()> {
        self.check_index(index)?;
        self.inner.corrupt_state_for_testing(index);
        Ok(())
    }

    /// Test hook: environment `index` panics at its next step.
    fn _panic_at_next_step(&mut self, index: usize) -> PyResult<()> {
        self.check_index(index)?;
        self.inner.panic_at_next_step_for_testing(index);
        Ok(())
    }

    /// A VecCore owns rapier worlds and a thread pool: it is not copied or pickled.
    #[gen_stub(skip)]
    fn __reduce__(&self) -> PyResult<()> {
        Err(PyTypeError::new_err(
            "VecCore cannot be pickled or copied: it owns its environments' rapier worlds \
             and a thread pool; pickle the environment instead (HexapodEnv, HexapodVectorEnv \
             and HexapodVecEnv pickle their constructor arguments) or build a new VecCore",
        ))
    }

    /// The whole state of each environment of `indices`, one `bytes` each, in
    /// that order: its physics, servos, gait clock and modulation, random
    /// generator, task tracker and time, with this core's bookkeeping of it (a
    /// pending NextStep restart, the running return). `set_state` on any core of
    /// the same configuration (another process included) continues from it bit
    /// for bit. Not in it: the renderer's camera, the fault counters.
    ///
    /// Raises:
    ///     StateError (ValueError): an index out of range.
    fn get_state<'py>(
        &self,
        py: Python<'py>,
        indices: Vec<usize>,
    ) -> PyResult<Vec<Bound<'py, PyBytes>>> {
        self.check_process()?;
        let inner = &self.inner;
        let states = py.detach(|| inner.snapshot(&indices)).map_err(to_py_err)?;
        Ok(states.iter().map(|s| PyBytes::new(py, s)).collect())
    }

    /// Restores `states[k]` (from `get_state`) into environment `indices[k]`;
    /// the other environments are untouched. Their rows of `observations()`,
    /// `current_pose()` and `current_metrics()` then hold the restored state's.
    ///
    /// Raises:
    ///     StateError (ValueError): a state truncated or corrupted, of another
    ///         format or package version or of another configuration (the message
    ///         says which, and of which state), an index out of range or named
    ///         twice, or as many states as indices; nothing is restored then.
    fn set_state(
        &mut self,
        py: Python<'_>,
        indices: Vec<usize>,
        #[gen_stub(override_type(
            type_repr = "collections.abc.Sequence[bytes]",
            imports = ("collections.abc")
        ))]
        states: Vec<PyBackedBytes>,
    ) -> PyResult<()> {
        self.check_process()?;
        let inner = &mut self.inner;
        py.detach(|| {
            let states: Vec<&[u8]> = states.iter().map(|s| s.as_ref()).collect();
            inner.restore(&indices, &states)
        })
        .map_err(to_py_err)
    }

    /// Control steps taken in each environment's current episode, uint32 [N].
    fn episode_steps(&self, py: Python<'_>) -> Py<numpy::PyArray1<u32>> {
        let steps: Vec<u32> = self
            .inner
            .envs()
            .iter()
            .map(|e| e.episode_steps() as u32)
            .collect();
        column(py, &steps)
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        format!(
            "VecCore(task={:?}, num_envs={}, num_threads={})",
            self.config.bind(py).get().inner.task.task.name(),
            self.inner.num_envs(),
            self.inner.num_threads()
        )
    }
}

impl PyVecCore {
    fn pose_now(&self) -> Vec<f32> {
        let envs = self.inner.envs();
        let mut pose = vec![0.0; envs.len() * env_core::env::POSE_DIM];
        for (env, row) in envs.iter().zip(pose.chunks_mut(env_core::env::POSE_DIM)) {
            env.write_pose(row);
        }
        pose
    }

    fn metrics_now(&self) -> Vec<f32> {
        let envs = self.inner.envs();
        envs.iter()
            .flat_map(|e| e.metrics().iter().copied())
            .collect()
    }

    fn start_tables<'a>(&self, pose: &'a [f32], metrics: &'a [f32]) -> InfoTables<'a> {
        InfoTables {
            num_envs: self.inner.num_envs(),
            pose,
            metrics,
            terms: &[],
            physics_error: &[],
            action_clipped: &[],
            foot_forces: &[],
        }
    }

    /// The environments (read-only: for the renderer).
    pub(crate) fn vec_env(&self) -> &VecEnv {
        &self.inner
    }

    /// The robot the environments were built from.
    pub(crate) fn robot_config(&self) -> RobotConfig {
        self.config.get().inner.robot.clone()
    }

    /// Checks `actions` (shape, dtype, layout) and copies it into `self.actions`.
    fn copy_actions(&mut self, actions: &Bound<'_, PyAny>) -> PyResult<()> {
        let expected = [self.inner.num_envs(), self.inner.action_dim()];
        let untyped = actions.cast::<PyUntypedArray>().map_err(|_| {
            PyTypeError::new_err(format!(
                "actions: expected a numpy float32 array of shape {}, got {}",
                shape_str(&expected),
                type_name(actions)
            ))
        })?;
        if untyped.shape() != expected {
            return Err(action_error(
                actions.py(),
                format!(
                    "actions: expected shape {}, got {}",
                    shape_str(&expected),
                    shape_str(untyped.shape())
                ),
            ));
        }
        let array = actions.cast::<PyArray2<f32>>().map_err(|_| {
            PyTypeError::new_err(format!(
                "actions: expected dtype float32, got {}",
                untyped.dtype()
            ))
        })?;
        const NOT_CONTIGUOUS: &str =
            "actions: expected a C-contiguous array (use np.ascontiguousarray)";
        if !untyped.is_c_contiguous() {
            return Err(action_error(actions.py(), NOT_CONTIGUOUS.into()));
        }
        let readonly = array
            .try_readonly()
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        let slice = readonly
            .as_slice()
            .map_err(|_| action_error(actions.py(), NOT_CONTIGUOUS.into()))?;
        self.actions.copy_from_slice(slice);
        Ok(())
    }

    fn check_index(&self, index: usize) -> PyResult<()> {
        if index < self.inner.num_envs() {
            Ok(())
        } else {
            Err(pyo3::exceptions::PyIndexError::new_err(format!(
                "environment {index} does not exist (num_envs = {})",
                self.inner.num_envs()
            )))
        }
    }

    pub(crate) fn check_process(&self) -> PyResult<()> {
        if std::process::id() == self.pid {
            Ok(())
        } else {
            Err(PyRuntimeError::new_err(
                "this VecCore was created in another process and its thread pool did not survive \
                 fork(); create the environment in the process that uses it (it is already \
                 parallel: SubprocVecEnv is not needed)",
            ))
        }
    }
}

/// A count from Python: a `ConfigError` naming it when below `min`, worded as the
/// core's own check (`num_envs: must be >= 1 (got 0)`).
fn count(name: &str, value: i64, min: usize) -> PyResult<usize> {
    usize::try_from(value)
        .ok()
        .filter(|&n| n >= min)
        .ok_or_else(|| {
            to_py_err(CoreError::config(
                name,
                format!("must be >= {min} (got {value})"),
            ))
        })
}

fn parse_autoreset_mode(name: &str) -> PyResult<AutoresetMode> {
    match name {
        "SameStep" => Ok(AutoresetMode::SameStep),
        "NextStep" => Ok(AutoresetMode::NextStep),
        _ => Err(to_py_err(CoreError::config(
            "autoreset_mode",
            format!("expected \"SameStep\" or \"NextStep\", got {name:?}"),
        ))),
    }
}

/// `reset`'s seed argument: one seed for all (`seed + i`), or one (or None) each.
enum Seeds {
    One(i128),
    Each(Vec<Option<i128>>),
}

impl Seeds {
    fn from_py(value: &Bound<'_, PyAny>) -> PyResult<Self> {
        if let Ok(one) = value.extract::<i128>() {
            return Ok(Seeds::One(one));
        }
        value
            .extract::<Vec<Option<i128>>>()
            .map(Seeds::Each)
            .map_err(|_| {
                PyTypeError::new_err(format!(
                    "seed: expected None, an int, or a list of one int or None per environment, \
                 got {}",
                    type_name(value)
                ))
            })
    }
}

fn to_seed(value: i128) -> PyResult<u64> {
    u64::try_from(value)
        .map_err(|_| PyValueError::new_err(format!("seed must be in [0, 2**64) (got {value})")))
}

fn shape_str(shape: &[usize]) -> String {
    match shape {
        [one] => format!("({one},)"),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(|d| d.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

fn type_name(value: &Bound<'_, PyAny>) -> String {
    value
        .get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "an object of unknown type".into())
}
