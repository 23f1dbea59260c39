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
//! | `State`                      | `StateError`      | `ValueError`        |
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
//! so they are made once with `type(name, bases, namespace)` and cached; each
//! is declared once (`error_class!`), for the module and for its stub.

use env_core::CoreError;
use pyo3::exceptions::{PyException, PyOSError, PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyTuple, PyType};

pyo3_stub_gen::create_exception!(
    hexapod_gym._core,
    HexapodError,
    PyException,
    "Base class of every error hexapod_gym raises about its input (config, actions, files), \
     and of EnvPanicError."
);

/// A class below `HexapodError` and a standard exception, made at run time.
pub trait ErrorClass {
    /// The class's name in `hexapod_gym._core`.
    const NAME: &'static str;
    /// Its docstring.
    const DOC: &'static str;
    /// The standard exception it also is.
    fn standard(py: Python<'_>) -> Bound<'_, PyType>;
}

/// `HexapodError` as a base in the stub: a class of the same module
/// (`create_exception!` names it as a builtin).
fn hexapod_error_in_stub() -> pyo3_stub_gen::TypeInfo {
    pyo3_stub_gen::TypeInfo::unqualified("HexapodError")
}

/// Declares an [`ErrorClass`], and its class to the stub generator (which
/// cannot see a class made by `type()`), both from the one name and doc.
macro_rules! error_class {
    ($name:ident, $standard:ty, $doc:literal) => {
        #[doc = $doc]
        pub struct $name;

        impl ErrorClass for $name {
            const NAME: &'static str = stringify!($name);
            const DOC: &'static str = $doc;
            fn standard(py: Python<'_>) -> Bound<'_, PyType> {
                py.get_type::<$standard>()
            }
        }

        pyo3_stub_gen::inventory::submit! {
            pyo3_stub_gen::type_info::PyClassInfo {
                struct_id: std::any::TypeId::of::<$name>,
                pyclass_name: stringify!($name),
                module: Some("hexapod_gym._core"),
                doc: $doc,
                getters: &[],
                setters: &[],
                bases: &[
                    hexapod_error_in_stub,
                    <$standard as pyo3_stub_gen::PyStubType>::type_output,
                ],
                has_eq: false,
                has_ord: false,
                has_hash: false,
                has_str: false,
                subclass: true,
            }
        }
    };
}

error_class!(
    ConfigError,
    PyValueError,
    "A configuration value is out of range, of the wrong type, or inconsistent (also a \
     ValueError)."
);
error_class!(
    ActionError,
    PyValueError,
    "An action batch was rejected (wrong size, a non-finite entry) before any environment \
     moved (also a ValueError)."
);
error_class!(
    UnknownKeyError,
    PyTypeError,
    "An override named a key that is not in the configuration (a bare field name included: \
     the message names its full path); it lists the valid keys (also a TypeError)."
);
error_class!(
    ConfigReadError,
    PyOSError,
    "A configuration file could not be read (also an OSError)."
);
error_class!(
    StateError,
    PyValueError,
    "A saved state was refused: truncated or corrupted bytes, another format or package \
     version, another configuration, or a bad list of indices; the message says which, and \
     the environment is as it was (also a ValueError)."
);
error_class!(
    EnvPanicError,
    PyRuntimeError,
    "A Rust panic inside one environment's step, caught: the message names the environment's \
     index; that environment was reset to a new episode and the others took the step (also a \
     RuntimeError)."
);

/// The exception classes below `HexapodError`, made once per interpreter.
pub struct ErrorTypes {
    /// [`ConfigError`].
    pub config: Py<PyType>,
    /// [`ActionError`].
    pub action: Py<PyType>,
    /// [`UnknownKeyError`].
    pub unknown_key: Py<PyType>,
    /// [`ConfigReadError`].
    pub read: Py<PyType>,
    /// [`EnvPanicError`].
    pub panic: Py<PyType>,
    /// [`StateError`].
    pub state: Py<PyType>,
}

static ERROR_TYPES: PyOnceLock<ErrorTypes> = PyOnceLock::new();

/// The cached exception classes (created on first use).
pub fn error_types(py: Python<'_>) -> PyResult<&ErrorTypes> {
    ERROR_TYPES.get_or_try_init(py, || {
        Ok(ErrorTypes {
            config: make_class::<ConfigError>(py)?,
            action: make_class::<ActionError>(py)?,
            unknown_key: make_class::<UnknownKeyError>(py)?,
            read: make_class::<ConfigReadError>(py)?,
            panic: make_class::<EnvPanicError>(py)?,
            state: make_class::<StateError>(py)?,
        })
    })
}

/// `type(name, (HexapodError, standard), {...})`: two bases, which
/// `create_exception!` cannot express.
fn make_class<E: ErrorClass>(py: Python<'_>) -> PyResult<Py<PyType>> {
    let bases = PyTuple::new(py, [py.get_type::<HexapodError>(), E::standard(py)])?;
    let namespace = PyDict::new(py);
    namespace.set_item("__module__", "hexapod_gym._core")?;
    namespace.set_item("__doc__", E::DOC)?;
    let class = py.get_type::<PyType>().call1((E::NAME, bases, namespace))?;
    Ok(class.cast_into::<PyType>()?.unbind())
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
            CoreError::State { .. } => &types.state,
        };
        PyErr::from_type(class.bind(py).clone(), err.to_string())
    })
}
