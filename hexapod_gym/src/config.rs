//! `Config`: a task's shipped configuration with keyword overrides, and what
//! Python needs to know about it (control period, episode length, the
//! observation layout, the valid override keys, every value).
//!
//! Overrides are converted from Python values to TOML values here and then
//! applied, parsed and validated by [`EnvConfig::with_overrides`]: bool, int,
//! float and str map to their TOML types, lists and tuples (and numpy arrays,
//! through `tolist()`) to arrays, dicts with str keys to tables (what
//! `reward_weights` takes). Anything else is a `TypeError` naming the key.

use env_core::env::EnvConfig;
use env_core::CoreError;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use pyo3_stub_gen::derive::{gen_stub_pyclass, gen_stub_pyfunction, gen_stub_pymethods};
use toml::Value;

use crate::error::to_py_err;

/// A task's configuration: the shipped robot and task, with overrides applied.
#[gen_stub_pyclass]
#[pyclass(module = "hexapod_gym._core", name = "Config", frozen)]
#[derive(Clone)]
pub struct PyConfig {
    pub(crate) inner: EnvConfig,
}

#[gen_stub_pymethods]
#[pymethods]
impl PyConfig {
    /// The shipped configuration of `task` with `overrides` applied and validated.
    ///
    /// Args:
    ///     task: a shipped task's name (one of hexapod_gym.TASKS), or the path of a
    ///         task file ending in ".toml", read now (it may `extends` a shipped task;
    ///         see configs/tasks/base.toml).
    ///     overrides: config key -> value; a key is a full dotted path
    ///         ("task.terrain.step_rise_m") or a shorthand ("duration_s",
    ///         "action_mode", "reset_noise_scale", "reward_weights",
    ///         "include_height_scan_in_observation", "include_route_offset_in_observation").
    ///
    /// Raises:
    ///     ConfigError (ValueError): unknown task, a bad key in the task file, wrong value
    ///         type or value out of range.
    ///     OSError: a task file that cannot be read.
    ///     UnknownKeyError (TypeError): a key that is not a config key (the message lists them).
    ///     TypeError: a value that is not a bool, int, float, str, or a list or dict of them.
    #[new]
    #[pyo3(signature = (task = "straight", overrides = None))]
    fn new(
        task: &str,
        #[gen_stub(override_type(type_repr = "dict[str, typing.Any] | None", imports = ("typing")))]
        overrides: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let base = PyConfig {
            inner: EnvConfig::from_task(task).map_err(to_py_err)?,
        };
        match overrides {
            Some(overrides) => base.with_overrides(overrides),
            None => Ok(base),
        }
    }

    /// A copy with `overrides` applied (same rules as the constructor).
    fn with_overrides(
        &self,
        #[gen_stub(override_type(type_repr = "dict[str, typing.Any]", imports = ("typing")))]
        overrides: &Bound<'_, PyDict>,
    ) -> PyResult<Self> {
        let mut pairs = Vec::with_capacity(overrides.len());
        for (key, value) in overrides.iter() {
            let key: String = key.extract().map_err(|_| {
                PyTypeError::new_err(format!("override keys must be str, got {key:?}"))
            })?;
            let value = to_toml(&value)
                .map_err(|e| PyTypeError::new_err(format!("override {key:?}: {e}")))?;
            pairs.push((key, value));
        }
        let inner = self
            .inner
            .with_overrides(&pairs)
            .map_err(|e| to_py_err(name_the_overrides(e, &pairs)))?;
        Ok(PyConfig { inner })
    }

    /// The kind of task, the `task` key of its file: `straight`, `turn`,
    /// `stairs` or `course` (`straight_random` is a `straight`, `course_random`
    /// a `course`).
    #[getter]
    fn task(&self) -> &'static str {
        self.inner.task.task.name()
    }

    /// Control period in s (physics dt times action_repeat).
    #[getter]
    fn dt(&self) -> f64 {
        self.inner.control_dt_s()
    }

    /// Control steps per episode before truncation (duration_s / dt).
    #[getter]
    fn max_episode_steps(&self) -> usize {
        self.inner.max_episode_steps()
    }

    /// The action mode: "joint_residual", "foot_residual" or "joint_absolute".
    #[getter]
    fn action_mode(&self) -> PyResult<String> {
        match Value::try_from(self.inner.task.action.mode) {
            Ok(Value::String(mode)) => Ok(mode),
            _ => Err(PyTypeError::new_err(
                "action mode does not serialise to a string",
            )),
        }
    }

    /// Length of one observation.
    #[getter]
    fn obs_dim(&self) -> usize {
        self.inner.obs_layout().dim()
    }

    /// Length of one action: 18 joints, 22 with gait modulation
    /// (`task.action.modulation.enabled`).
    #[getter]
    fn action_dim(&self) -> usize {
        self.inner.action_dim()
    }

    /// The name of every observation entry, in order.
    #[getter]
    fn obs_names(&self) -> Vec<String> {
        self.inner.obs_layout().names().to_vec()
    }

    /// The observation's groups in order, as (name, start, stop, unit).
    #[getter]
    fn obs_groups(&self) -> Vec<(&'static str, usize, usize, &'static str)> {
        self.inner
            .obs_layout()
            .groups()
            .iter()
            .map(|g| (g.name, g.range.start, g.range.end, g.unit))
            .collect()
    }

    /// Every key an override may name, as full dotted paths, sorted.
    fn override_keys(&self) -> Vec<String> {
        self.inner.override_keys()
    }

    /// Every value as nested dicts: {"robot": {...}, "task": {...}}.
    #[gen_stub(override_return_type(type_repr = "dict[str, typing.Any]", imports = ("typing")))]
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let dict = PyDict::new(py);
        dict.set_item("robot", to_python(py, &serialise(&self.inner.robot)?)?)?;
        dict.set_item("task", to_python(py, &serialise(&self.inner.task)?)?)?;
        Ok(dict)
    }

    // Left to the stub's `object.__eq__`: its signature is this one's as Python sees it.
    #[gen_stub(skip)]
    fn __eq__(&self, other: &Self) -> bool {
        self.inner == other.inner
    }

    /// Pickled as its full TOML text (robot and task), rebuilt by `_config_from_toml`.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, (String,))> {
        let mut table = toml::Table::new();
        table.insert("robot".into(), serialise(&self.inner.robot)?);
        table.insert("task".into(), serialise(&self.inner.task)?);
        let text = toml::to_string(&table).map_err(|e| PyTypeError::new_err(e.to_string()))?;
        let rebuild = py
            .import("hexapod_gym._core")?
            .getattr("_config_from_toml")?;
        Ok((rebuild, (text,)))
    }

    /// Immutable: a copy is the same object.
    fn __copy__(slf: Py<Self>) -> Py<Self> {
        slf
    }

    /// Immutable: a deep copy is the same object.
    fn __deepcopy__(slf: Py<Self>, _memo: &Bound<'_, PyAny>) -> Py<Self> {
        slf
    }

    fn __repr__(&self) -> String {
        format!(
            "Config(task={:?}, dt={}, max_episode_steps={}, obs_dim={})",
            self.task(),
            self.dt(),
            self.max_episode_steps(),
            self.obs_dim()
        )
    }
}

/// A `Config` from the TOML text of its `[robot]` and `[task]` tables (what
/// `Config.__reduce__` pickles), parsed and validated like a config file.
#[gen_stub_pyfunction]
#[pyfunction]
#[pyo3(name = "_config_from_toml")]
pub(crate) fn config_from_toml(text: &str) -> PyResult<PyConfig> {
    let parse = |e: toml::de::Error| {
        to_py_err(CoreError::Parse {
            source_name: "pickled Config".into(),
            message: e.to_string(),
        })
    };
    let mut table: toml::Table = toml::from_str(text).map_err(parse)?;
    let mut part = |name: &str| {
        let value = table
            .remove(name)
            .ok_or_else(|| to_py_err(CoreError::config(name, "missing from the pickled Config")))?;
        toml::to_string(&value).map_err(|e| PyTypeError::new_err(e.to_string()))
    };
    let (robot, task) = (part("robot")?, part("task")?);
    let robot = env_core::RobotConfig::from_toml_str(&robot, "pickled Config [robot]")
        .map_err(to_py_err)?;
    let task = env_core::task::TaskConfig::from_toml_str(&task, "pickled Config [task]")
        .map_err(to_py_err)?;
    let inner = EnvConfig { robot, task };
    inner.validate().map_err(to_py_err)?;
    Ok(PyConfig { inner })
}

pub(crate) fn serialise(value: &impl serde::Serialize) -> PyResult<Value> {
    Value::try_from(value).map_err(|e| PyTypeError::new_err(e.to_string()))
}

/// A type error from the TOML parser does not say which key it is about:
/// the message then lists the overrides that were given.
fn name_the_overrides(err: CoreError, pairs: &[(String, Value)]) -> CoreError {
    match err {
        CoreError::Parse {
            source_name,
            message,
        } => {
            let given: Vec<String> = pairs.iter().map(|(k, v)| format!("{k} = {v}")).collect();
            CoreError::Parse {
                source_name: format!("{source_name} {{{}}}", given.join(", ")),
                message,
            }
        }
        other => other,
    }
}

/// A Python override value as TOML; the error says what is accepted.
pub(crate) fn to_toml(value: &Bound<'_, PyAny>) -> Result<Value, String> {
    if value.is_instance_of::<PyBool>() {
        return Ok(Value::Boolean(
            value.extract().map_err(|e: PyErr| e.to_string())?,
        ));
    }
    if value.is_instance_of::<PyInt>() || is_numpy_integer(value) {
        return value
            .extract::<i64>()
            .map(Value::Integer)
            .map_err(|_| "integer does not fit in 64 bits".to_owned());
    }
    if value.is_instance_of::<PyFloat>() || is_numpy_float(value) {
        return value
            .extract::<f64>()
            .map(Value::Float)
            .map_err(|e| e.to_string());
    }
    if value.is_instance_of::<PyString>() {
        return Ok(Value::String(
            value.extract().map_err(|e: PyErr| e.to_string())?,
        ));
    }
    if value.is_instance_of::<PyList>() || value.is_instance_of::<PyTuple>() {
        let items = value
            .try_iter()
            .map_err(|e| e.to_string())?
            .map(|item| item.map_err(|e| e.to_string()).and_then(|i| to_toml(&i)))
            .collect::<Result<Vec<_>, _>>()?;
        return Ok(Value::Array(items));
    }
    if let Ok(dict) = value.cast::<PyDict>() {
        let mut table = toml::Table::new();
        for (key, item) in dict.iter() {
            let key: String = key
                .extract()
                .map_err(|_| format!("a table's keys must be str, got {key:?}"))?;
            let item = to_toml(&item).map_err(|e| format!("{key:?}: {e}"))?;
            table.insert(key, item);
        }
        return Ok(Value::Table(table));
    }
    if is_numpy(value, "ndarray") {
        let list = value.call_method0("tolist").map_err(|e| e.to_string())?;
        return to_toml(&list);
    }
    Err(format!(
        "expected a bool, int, float, str, or a list or dict of them, got {}",
        value
            .get_type()
            .name()
            .map(|n| n.to_string())
            .unwrap_or_else(|_| "an unknown type".into())
    ))
}

fn is_numpy(value: &Bound<'_, PyAny>, class: &str) -> bool {
    let Ok(np) = value.py().import("numpy") else {
        return false;
    };
    np.getattr(class)
        .and_then(|c| value.is_instance(&c))
        .unwrap_or(false)
}

fn is_numpy_integer(value: &Bound<'_, PyAny>) -> bool {
    is_numpy(value, "integer")
}

fn is_numpy_float(value: &Bound<'_, PyAny>) -> bool {
    is_numpy(value, "floating")
}

/// A TOML value as the plain Python value (tables become dicts).
pub(crate) fn to_python<'py>(py: Python<'py>, value: &Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match value {
        Value::String(s) => s.into_pyobject(py)?.into_any(),
        Value::Integer(i) => i.into_pyobject(py)?.into_any(),
        Value::Float(f) => f.into_pyobject(py)?.into_any(),
        Value::Boolean(b) => b.into_pyobject(py)?.to_owned().into_any(),
        Value::Datetime(d) => d.to_string().into_pyobject(py)?.into_any(),
        Value::Array(items) => {
            let list = PyList::empty(py);
            for item in items {
                list.append(to_python(py, item)?)?;
            }
            list.into_any()
        }
        Value::Table(table) => {
            let dict = PyDict::new(py);
            for (key, item) in table {
                dict.set_item(key, to_python(py, item)?)?;
            }
            dict.into_any()
        }
    })
}
