//! `Renderer`: RGB frames of one environment of a `VecCore`, as uint8 numpy
//! arrays `[height, width, 3]`, drawn by the core's software rasteriser
//! ([`env_core::render`]) with the GIL released.
//!
//! It converts and forwards, nothing more: the camera comes in as a dict of
//! [`CameraConfig`] fields (converted like config overrides, then validated
//! by the core), frames go out as numpy arrays, fresh or the caller's.
//! Nothing here runs unless `render` is called: the step path never sees it.

use env_core::render::{CameraConfig, Renderer};
use env_core::CoreError;
use numpy::{PyArray3, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::exceptions::{PyIndexError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use pyo3_stub_gen::derive::{gen_stub_pyclass, gen_stub_pymethods};
use serde::Deserialize;
use toml::{Table, Value};

use crate::config::{serialise, to_python, to_toml};
use crate::error::to_py_err;
use crate::vec_core::PyVecCore;

/// Draws the environments of one `VecCore` from a camera that follows the body.
#[gen_stub_pyclass]
#[pyclass(module = "hexapod_gym._core", name = "Renderer")]
pub struct PyRenderer {
    inner: Renderer,
    core: Py<PyVecCore>,
}

#[gen_stub_pymethods]
#[pymethods]
impl PyRenderer {
    /// A renderer of `core`'s robot seen by `camera`.
    ///
    /// Args:
    ///     core: the environments to draw.
    ///     camera: CameraConfig fields -> values (distance_m, azimuth_rad,
    ///         elevation_rad, vertical_fov_rad, width_px, height_px); missing
    ///         ones keep their defaults.
    ///
    /// Raises:
    ///     UnknownKeyError (TypeError): a key that is not a camera field (lists them).
    ///     ConfigError (ValueError): a value of the wrong type or out of range,
    ///         naming the field (`camera.distance_m: ...`).
    ///     TypeError: a value that is not a bool, int, float or str.
    #[new]
    #[pyo3(signature = (core, camera = None))]
    fn new(
        core: Bound<'_, PyVecCore>,
        #[gen_stub(override_type(type_repr = "dict[str, typing.Any] | None", imports = ("typing")))]
        camera: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let camera = camera_config(camera)?;
        let robot = core.borrow().robot_config();
        let inner = Renderer::new(camera, &robot).map_err(to_py_err)?;
        Ok(PyRenderer {
            inner,
            core: core.unbind(),
        })
    }

    /// Checks camera settings as `Renderer(core, camera)` would, without making
    /// a renderer: an env made without a render mode still rejects bad ones.
    ///
    /// Raises: as the constructor.
    #[staticmethod]
    #[pyo3(signature = (camera = None))]
    fn check_camera(
        #[gen_stub(override_type(type_repr = "dict[str, typing.Any] | None", imports = ("typing")))]
        camera: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<()> {
        camera_config(camera)?.validate("camera").map_err(to_py_err)
    }

    /// Image width in pixels.
    #[getter]
    fn width(&self) -> usize {
        self.inner.camera_config().width_px
    }

    /// Image height in pixels.
    #[getter]
    fn height(&self) -> usize {
        self.inner.camera_config().height_px
    }

    /// The camera settings as a dict of CameraConfig fields.
    #[getter]
    #[gen_stub(override_return_type(type_repr = "dict[str, typing.Any]", imports = ("typing")))]
    fn camera<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &serialise(self.inner.camera_config())?)
    }

    /// The environments this renderer draws.
    #[getter]
    fn core(&self, py: Python<'_>) -> Py<PyVecCore> {
        self.core.clone_ref(py)
    }

    /// Draws environment `index` in its current state; returns uint8
    /// [height, width, 3]: `out` if given (a C-contiguous uint8 array of that
    /// shape, overwritten), else a new array. The GIL is released while drawing.
    ///
    /// Raises:
    ///     IndexError: `index` is not an environment of the core.
    ///     TypeError: `out` is not a uint8 numpy array.
    ///     ValueError: `out` has the wrong shape, or is not C-contiguous and writeable.
    #[pyo3(signature = (index = 0, out = None))]
    fn render<'py>(
        &mut self,
        py: Python<'py>,
        index: usize,
        #[gen_stub(override_type(
            type_repr = "numpy.typing.NDArray[numpy.uint8] | None",
            imports = ("numpy", "numpy.typing")
        ))]
        out: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray3<u8>>> {
        let shape = [self.height(), self.width(), 3];
        let array = match out {
            Some(out) => checked_out(&out, shape)?,
            // SAFETY: `render_into` below writes every byte before Python sees the array.
            None => unsafe { PyArray3::<u8>::new(py, shape, false) },
        };
        let core = self.core.bind(py).borrow();
        core.check_process()?;
        let envs = core.vec_env().envs();
        let env = envs.get(index).ok_or_else(|| {
            PyIndexError::new_err(format!(
                "index {index} is out of range for {} environments",
                envs.len()
            ))
        })?;
        let mut pixels = array
            .try_readwrite()
            .map_err(|e| PyValueError::new_err(format!("out: {e}")))?;
        let bytes = pixels.as_slice_mut().map_err(|_| {
            PyValueError::new_err("out: expected a C-contiguous array (use np.ascontiguousarray)")
        })?;
        let renderer = &mut self.inner;
        py.detach(|| renderer.render_into(env.hexapod(), env.terrain(), bytes))
            .map_err(to_py_err)?;
        drop(pixels);
        Ok(array)
    }

    /// Pixel coordinates (x right, y down, from the top-left corner) where the
    /// world point `point_m` (m) landed in the last frame, or None if it was
    /// behind the camera. Before any frame the camera aims at the origin.
    fn project(&self, point_m: [f64; 3]) -> Option<(f32, f32)> {
        self.inner.project(point_m)
    }

    /// A Renderer belongs to one live VecCore: it is not copied or pickled.
    #[gen_stub(skip)]
    fn __reduce__(&self) -> PyResult<()> {
        Err(pyo3::exceptions::PyTypeError::new_err(
            "Renderer cannot be pickled or copied: it draws one live VecCore; make a new \
             Renderer(core, camera) for the copy's core",
        ))
    }

    fn __repr__(&self) -> String {
        let c = self.inner.camera_config();
        format!(
            "Renderer(width={}, height={}, distance_m={}, azimuth_rad={}, elevation_rad={}, \
             vertical_fov_rad={})",
            c.width_px,
            c.height_px,
            c.distance_m,
            c.azimuth_rad,
            c.elevation_rad,
            c.vertical_fov_rad
        )
    }
}

/// The camera of a dict of CameraConfig fields. Each value is converted on
/// its own first, so that a type error names its field.
fn camera_config(camera: Option<&Bound<'_, PyDict>>) -> PyResult<CameraConfig> {
    let Some(camera) = camera else {
        return Ok(CameraConfig::default());
    };
    let valid: Vec<String> = match serialise(&CameraConfig::default())? {
        Value::Table(table) => table.keys().cloned().collect(),
        _ => Vec::new(),
    };
    let mut fields = Table::new();
    for (key, value) in camera.iter() {
        let key: String = key
            .extract()
            .map_err(|_| PyTypeError::new_err(format!("camera keys must be str, got {key:?}")))?;
        if !valid.contains(&key) {
            return Err(to_py_err(CoreError::UnknownKey {
                key,
                reason: "is not a camera setting".into(),
                valid: valid.clone(),
            }));
        }
        let value =
            to_toml(&value).map_err(|e| PyTypeError::new_err(format!("camera {key:?}: {e}")))?;
        let single = Table::from_iter([(key.clone(), value.clone())]);
        CameraConfig::deserialize(Value::Table(single))
            .map_err(|e| to_py_err(CoreError::config(format!("camera.{key}"), first_line(&e))))?;
        fields.insert(key, value);
    }
    CameraConfig::deserialize(Value::Table(fields))
        .map_err(|e| to_py_err(CoreError::config("camera", first_line(&e))))
}

/// The parser's message without the "in `field`" line that follows it.
fn first_line(err: &impl std::fmt::Display) -> String {
    let message = err.to_string();
    message.lines().next().unwrap_or_default().to_owned()
}

/// `out` as a uint8 array of `shape`.
fn checked_out<'py>(
    out: &Bound<'py, PyAny>,
    shape: [usize; 3],
) -> PyResult<Bound<'py, PyArray3<u8>>> {
    let untyped = out.cast::<PyUntypedArray>().map_err(|_| {
        PyTypeError::new_err("out: expected a numpy uint8 array of shape (height, width, 3)")
    })?;
    if untyped.shape() != shape {
        return Err(PyValueError::new_err(format!(
            "out: expected shape ({}, {}, 3), got ({})",
            shape[0],
            shape[1],
            untyped
                .shape()
                .iter()
                .map(|d| d.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        )));
    }
    let array = out.cast::<PyArray3<u8>>().map_err(|_| {
        PyTypeError::new_err(format!(
            "out: expected dtype uint8, got {}",
            untyped.dtype()
        ))
    })?;
    if !untyped.is_c_contiguous() {
        return Err(PyValueError::new_err(
            "out: expected a C-contiguous array (use np.ascontiguousarray)",
        ));
    }
    Ok(array.clone())
}
