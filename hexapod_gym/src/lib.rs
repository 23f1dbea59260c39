//! `hexapod_gym._core`: the Python binding of `env-core`, with no logic of its
//! own: it converts Python values and numpy arrays to the core's types and back.
//!
//! - [`config`]: `Config`, a task's configuration with keyword overrides;
//! - [`vec_core`]: `VecCore`, N environments stepped in parallel, GIL released;
//! - [`batch`]: `Batch`, one step's results as fresh numpy arrays;
//! - [`info`]: the core's info layout as dicts or numpy columns;
//! - [`render`]: `Renderer`, RGB frames of one environment, GIL released;
//! - [`error`]: `to_py_err`, core errors as `HexapodError` subclasses that are
//!   also `ValueError`, `TypeError`, `OSError` or `RuntimeError`.
//!
//! The Python faces (`HexapodEnv`, `HexapodVectorEnv`, `HexapodVecEnv`) live
//! in `hexapod_gym/python/hexapod_gym/` and are all built on `VecCore`.
//!
//! The stub, `_core.pyi`, is generated from this crate by pyo3-stub-gen:
//! the `#[gen_stub_*]` attributes and the module variables below register
//! each item, [`stub_info`] gathers them, and `src/bin/stub_gen.rs` writes
//! the file (`make stub`; `make lint` fails when it is not current).

mod batch;
mod config;
mod error;
mod info;
mod render;
mod vec_core;

use env_core::env::{ACTION_DIM, POSE_DIM, STATE_FORMAT_VERSION};
use env_core::task::{task_names, METRICS, REWARD_TERMS};
use env_core::vec_env::info::{start_info_keys, step_info_keys, InfoKey};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

/// The module's variables, for the stub (`m.add` below sets their values).
mod variables {
    use pyo3_stub_gen::{module_variable, PyStubType, TypeInfo};

    /// A tuple of str of any length, as the stub says it.
    pub struct StrTuple;

    impl PyStubType for StrTuple {
        fn type_output() -> TypeInfo {
            TypeInfo::unqualified("tuple[str, ...]")
        }
    }

    /// The shorthands: a dict of str to [`StrTuple`].
    pub struct Shorthands;

    impl PyStubType for Shorthands {
        fn type_output() -> TypeInfo {
            TypeInfo::unqualified("dict[str, tuple[str, ...]]")
        }
    }

    const MODULE: &str = "hexapod_gym._core";
    module_variable!(MODULE, "__version__", String);
    module_variable!(MODULE, "ACTION_DIM", usize);
    module_variable!(MODULE, "POSE_DIM", usize);
    module_variable!(MODULE, "REWARD_TERMS", Vec<String>);
    module_variable!(MODULE, "METRICS", Vec<String>);
    module_variable!(MODULE, "INFO_KEYS", StrTuple);
    module_variable!(MODULE, "START_INFO_KEYS", StrTuple);
    module_variable!(MODULE, "SHORTHANDS", Shorthands);
    module_variable!(MODULE, "TASKS", Vec<String>);
    module_variable!(MODULE, "STATE_FORMAT_VERSION", u16);
    // What the module exports beyond its public names.
    pyo3_stub_gen::export_verbatim!(MODULE, "__version__");
    pyo3_stub_gen::export_verbatim!(MODULE, "_config_from_toml");
}

/// Every item of the stub, gathered from the `#[gen_stub_*]` registrations
/// (the project's pyproject.toml says where the module lives).
pub fn stub_info() -> pyo3_stub_gen::Result<pyo3_stub_gen::StubInfo> {
    let crate_dir: &std::path::Path = env!("CARGO_MANIFEST_DIR").as_ref();
    pyo3_stub_gen::StubInfo::from_pyproject_toml(crate_dir.join("../pyproject.toml"))
}

/// The extension module.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<config::PyConfig>()?;
    m.add_class::<vec_core::PyVecCore>()?;
    m.add_class::<batch::PyBatch>()?;
    m.add_class::<render::PyRenderer>()?;
    m.add("HexapodError", py.get_type::<error::HexapodError>())?;
    let errors = error::error_types(py)?;
    m.add("ConfigError", errors.config.clone_ref(py))?;
    m.add("ActionError", errors.action.clone_ref(py))?;
    m.add("UnknownKeyError", errors.unknown_key.clone_ref(py))?;
    m.add("ConfigReadError", errors.read.clone_ref(py))?;
    m.add("EnvPanicError", errors.panic.clone_ref(py))?;
    m.add("StateError", errors.state.clone_ref(py))?;
    m.add_function(wrap_pyfunction!(config::config_from_toml, m)?)?;
    m.add("ACTION_DIM", ACTION_DIM)?;
    m.add("POSE_DIM", POSE_DIM)?;
    m.add("REWARD_TERMS", REWARD_TERMS.to_vec())?;
    m.add("METRICS", METRICS.to_vec())?;
    let names = |keys: Vec<InfoKey>| PyTuple::new(py, keys.into_iter().map(|k| k.name));
    m.add("INFO_KEYS", names(step_info_keys())?)?;
    m.add("START_INFO_KEYS", names(start_info_keys())?)?;
    m.add("TASKS", task_names())?;
    m.add("STATE_FORMAT_VERSION", STATE_FORMAT_VERSION)?;
    let shorthands = PyDict::new(py);
    for (name, paths) in env_core::SHORTHANDS {
        shorthands.set_item(name, PyTuple::new(py, paths)?)?;
    }
    m.add("SHORTHANDS", shorthands)?;
    Ok(())
}
