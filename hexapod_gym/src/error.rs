//! Errors crossing into Python: one function, [`to_py_err`], maps every
//! [`CoreError`] onto an exception that is both a `HexapodError` and the
//! standard type a Python user would catch.
//!
//! | `CoreError`                  | Python exception  | also an instance of |
//! |------------------------------|-------------------|---------------------|
//! | `Config`, `Parse`, `File`    | `ConfigError`     | `ValueError`        |
//! | `Action`                     | `ActionError`     | `ValueError`        |
//! | `UnknownKey`                 | `UnknownKeyError` | `TypeError`         |
//! | `Io`                         | `ConfigReadError` | `OSError`           |
//! | `Panic`                      | `EnvPanicError`   | `RuntimeError`      |
//!
//! `UnknownKey` is a `TypeError` because the key arrives as a keyword
//! argument: Python raises `TypeError` for an unexpected keyword too. Its
//! message names the key and lists every valid key.
//!
//! `Panic` is not about the input: a Rust panic inside one environment's step
//! was caught by the core, which reset that environment; the message names
//! its index. Without this a panic would reach pyo3 as a `PanicException`, a
//! `BaseException` that `except Exception` does not catch.
//!
//! The subclasses have two bases, which `create_exception!` cannot express,
//! so they are made once with `type(name, bases, namespace)` and cached.

use env_core::CoreError;
use pyo3::exceptions::{PyException, PyOSError, PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyTuple, PyType};

pyo3::create_exception!(
    hexapod_gym._core,
    HexapodError,
    PyException,
    "Base class of every error hexapod_gym raises about its input (config, actions, files), \
     and of EnvPanicError."
);

/// The exception classes below `HexapodError`, made once per interpreter.
pub struct ErrorTypes {
    /// A configuration value is out of range, of the wrong type, or inconsistent.
    pub config: Py<PyType>,
    /// An action batch was rejected before anything moved.
    pub action: Py<PyType>,
    /// An override named a key that is not in the configuration.
    pub unknown_key: Py<PyType>,
    /// A configuration file could not be read.
    pub read: Py<PyType>,
    /// A panic inside one environment, caught and that environment reset.
    pub panic: Py<PyType>,
}

static ERROR_TYPES: PyOnceLock<ErrorTypes> = PyOnceLock::new();

/// The cached exception classes (created on first use).
pub fn error_types(py: Python<'_>) -> PyResult<&ErrorTypes> {
    ERROR_TYPES.get_or_try_init(py, || {
        let base = py.get_type::<HexapodError>();
        let make = |name: &str, standard: Bound<'_, PyType>, doc: &str| -> PyResult<Py<PyType>> {
            let bases = PyTuple::new(py, [base.clone(), standard])?;
            let namespace = PyDict::new(py);
            namespace.set_item("__module__", "hexapod_gym._core")?;
            namespace.set_item("__doc__", doc)?;
            let class = py.get_type::<PyType>().call1((name, bases, namespace))?;
            Ok(class.cast_into::<PyType>()?.unbind())
        };
        Ok(ErrorTypes {
            config: make(
                "ConfigError",
                py.get_type::<PyValueError>(),
                "A configuration value is out of range, of the wrong type, or inconsistent \
                 (also a ValueError).",
            )?,
            action: make(
                "ActionError",
                py.get_type::<PyValueError>(),
                "An action batch was rejected (wrong size, a non-finite entry) before any \
                 environment moved (also a ValueError).",
            )?,
            unknown_key: make(
                "UnknownKeyError",
                py.get_type::<PyTypeError>(),
                "An override named a key that is not in the configuration, or is ambiguous; \
                 the message lists the valid keys (also a TypeError).",
            )?,
            read: make(
                "ConfigReadError",
                py.get_type::<PyOSError>(),
                "A configuration file could not be read (also an OSError).",
            )?,
            panic: make(
                "EnvPanicError",
                py.get_type::<PyRuntimeError>(),
                "A Rust panic inside one environment's step, caught: the message names the \
                 environment's index; that environment was reset to a new episode and the \
                 others took the step (also a RuntimeError).",
            )?,
        })
    })
}

/// An `ActionError` with `message` as it stands: for an action batch the binding
/// rejects itself (shape, memory layout) before the core sees it.
pub fn action_error(py: Python<'_>, message: String) -> PyErr {
    match error_types(py) {
        Ok(types) => PyErr::from_type(types.action.bind(py).clone(), message),
        Err(e) => e,
    }
}

/// The Python exception for a core error (see the module table).
pub fn to_py_err(err: CoreError) -> PyErr {
    Python::attach(|py| {
        let types = match error_types(py) {
            Ok(types) => types,
            Err(e) => return e,
        };
        let class = match &err {
            CoreError::Config { .. } | CoreError::Parse { .. } | CoreError::File { .. } => {
                &types.config
            }
            CoreError::Action(_) => &types.action,
            CoreError::UnknownKey { .. } => &types.unknown_key,
            CoreError::Io { .. } => &types.read,
            CoreError::Panic { .. } => &types.panic,
        };
        PyErr::from_type(class.bind(py).clone(), err.to_string())
    })
}
