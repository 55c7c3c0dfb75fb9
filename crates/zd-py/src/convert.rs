//! Arrays and errors across the boundary: numpy in (checked, named), numpy
//! out, dicts and lists read through JSON into the Rust types, Rust errors
//! as Python exceptions.

use std::fmt::Display;

use nalgebra::{Matrix3, Vector3};
use numpy::ndarray::Array2;
use numpy::{
    IntoPyArray, PyArray1, PyArray2, PyArrayDescrMethods, PyArrayMethods, PyUntypedArray,
    PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use zd_control::ControlError;
use zd_kinematics::KinematicsError;

use crate::TrackingError;

/// `ValueError` with the Rust message.
pub fn value_error(e: impl Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// A `TypeError` for a bool where a number is meant (`True` would read as
/// 1): `name: expected a number, got a bool (True)`.
pub fn refuse_bool(o: &Bound<'_, PyAny>, name: &str, expected: &str) -> PyResult<()> {
    if o.is_instance_of::<pyo3::types::PyBool>() {
        return Err(PyTypeError::new_err(format!(
            "{name}: expected {expected}, got a bool ({})",
            if o.is_truthy()? { "True" } else { "False" }
        )));
    }
    Ok(())
}

/// A keyword argument's True or False (`None`: `default`); a `TypeError`
/// naming the argument for anything else (`"yes"`, 1).
pub fn flag(obj: Option<&Bound<'_, PyAny>>, name: &str, default: bool) -> PyResult<bool> {
    match obj {
        None => Ok(default),
        Some(o) if o.is_none() => Ok(default),
        Some(o) => o
            .cast::<pyo3::types::PyBool>()
            .map(|b| b.is_true())
            .map_err(|_| {
                PyTypeError::new_err(format!(
                    "{name}: expected True or False, got {} ({})",
                    type_name(o),
                    o.repr().map_or_else(|_| "?".into(), |r| r.to_string())
                ))
            }),
    }
}

/// A keyword argument's dict (`None`: none); a `TypeError` naming the
/// argument and what the dict holds for anything else.
pub fn dict<'a, 'py>(
    obj: Option<&'a Bound<'py, PyAny>>,
    name: &str,
    holds: &str,
) -> PyResult<Option<&'a Bound<'py, pyo3::types::PyDict>>> {
    match obj.filter(|o| !o.is_none()) {
        None => Ok(None),
        Some(o) => o.cast::<pyo3::types::PyDict>().map(Some).map_err(|_| {
            PyTypeError::new_err(format!(
                "{name}: expected None or a dict of {holds}, got {}",
                type_name(o)
            ))
        }),
    }
}

/// A keyword argument's number (`None`: `default`); a `TypeError` naming
/// the argument for anything else, a bool included.
pub fn number(obj: Option<&Bound<'_, PyAny>>, name: &str, default: f64) -> PyResult<f64> {
    match obj {
        None => Ok(default),
        Some(o) if o.is_none() => Ok(default),
        Some(o) => {
            refuse_bool(o, name, "a number")?;
            o.extract::<f64>().map_err(|_| {
                pyo3::exceptions::PyTypeError::new_err(format!(
                    "{name}: expected a number, got {}",
                    type_name(o)
                ))
            })
        }
    }
}

/// A keyword argument's whole number of at least 0 (`None`: `default`): a
/// `ValueError` naming the argument for a negative one, a `TypeError` for
/// anything but an integer.
pub fn count(obj: Option<&Bound<'_, PyAny>>, name: &str, default: usize) -> PyResult<usize> {
    let Some(o) = obj.filter(|o| !o.is_none()) else {
        return Ok(default);
    };
    refuse_bool(o, name, "a whole number")?;
    let v: i128 = o.extract().map_err(|_| {
        pyo3::exceptions::PyTypeError::new_err(format!(
            "{name}: expected a whole number, got {}",
            type_name(o)
        ))
    })?;
    usize::try_from(v).map_err(|_| {
        value_error(format!(
            "{name}: expected a whole number of at least 0, got {v}"
        ))
    })
}

/// A keyword argument's word (`None`: `default`): a `TypeError` naming the
/// argument and the words it takes for anything but a string.
pub fn word(
    obj: Option<&Bound<'_, PyAny>>,
    name: &str,
    default: &str,
    words: &str,
) -> PyResult<String> {
    match obj {
        None => Ok(default.to_string()),
        Some(o) => o.extract::<String>().map_err(|_| {
            pyo3::exceptions::PyTypeError::new_err(format!(
                "{name}: expected one of {words}, got {}",
                type_name(o)
            ))
        }),
    }
}

/// A step's error: bad input is a `ValueError`, everything else (a limit
/// under the `error` policy, a forward kinematics that did not converge, a
/// singular solve) a [`TrackingError`].
pub fn step_error(e: ControlError) -> PyErr {
    let input = match &e {
        ControlError::Input(_)
        | ControlError::InvalidConfig { .. }
        | ControlError::NotARotation { .. }
        | ControlError::Underactuated { .. }
        | ControlError::Path { .. } => true,
        ControlError::Kinematics(k) => matches!(k, KinematicsError::Input(_)),
        _ => false,
    };
    if input {
        value_error(e)
    } else {
        TrackingError::new_err(e.to_string())
    }
}

/// The shape of a numpy array as Python prints it: `(3,)`, `(3, 3)`.
fn shape_text(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(usize::to_string)
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// Refuses an ndarray that is not float64 or not of `shape`, naming `name`.
fn check_array(arg: &Bound<'_, PyAny>, name: &str, shape: &[usize]) -> PyResult<()> {
    let Ok(a) = arg.cast::<PyUntypedArray>() else {
        return Ok(());
    };
    let dtype = a.dtype();
    if !dtype.is_equiv_to(&numpy::dtype::<f64>(arg.py())) {
        return Err(PyTypeError::new_err(format!(
            "{name}: expected a float64 array of shape {}, got dtype {}",
            shape_text(shape),
            arg.getattr("dtype")?.str()?
        )));
    }
    if a.shape() != shape {
        return Err(PyValueError::new_err(format!(
            "{name}: expected shape {}, got {}",
            shape_text(shape),
            shape_text(a.shape())
        )));
    }
    Ok(())
}

/// Reads a vector of `out.len()` floats (a float64 array of any strides,
/// or a sequence of numbers) into `out`; an error names `name`, the shape
/// and the type. An array is read element by element, without allocating
/// and without numpy's borrow registry.
pub fn read_vector(arg: &Bound<'_, PyAny>, name: &str, out: &mut [f64]) -> PyResult<()> {
    let n = out.len();
    if let Ok(a) = arg.cast::<PyArray1<f64>>() {
        if a.len() == n {
            for (i, o) in out.iter_mut().enumerate() {
                *o = a.get_owned([i]).unwrap_or(f64::NAN);
            }
            return Ok(());
        }
    }
    check_array(arg, name, &[n])?;
    let v: Vec<f64> = arg.extract().map_err(|_| {
        PyTypeError::new_err(format!(
            "{name}: expected {n} floats (a float64 array of shape ({n},) or a sequence), got {}",
            type_name(arg)
        ))
    })?;
    if v.len() != n {
        return Err(PyValueError::new_err(format!(
            "{name}: expected {n} values, got {}",
            v.len()
        )));
    }
    out.copy_from_slice(&v);
    Ok(())
}

/// A 3-vector, as [`read_vector`].
pub fn vector3(arg: &Bound<'_, PyAny>, name: &str) -> PyResult<Vector3<f64>> {
    let mut v = [0.0; 3];
    read_vector(arg, name, &mut v)?;
    Ok(Vector3::from(v))
}

/// A 3×3 matrix (a float64 array of shape (3, 3), any strides, or nested
/// sequences), read as [`read_vector`] reads a vector.
pub fn matrix3(arg: &Bound<'_, PyAny>, name: &str) -> PyResult<Matrix3<f64>> {
    if let Ok(a) = arg.cast::<PyArray2<f64>>() {
        if a.shape() == [3, 3] {
            return Ok(Matrix3::from_fn(|i, j| {
                a.get_owned([i, j]).unwrap_or(f64::NAN)
            }));
        }
    }
    check_array(arg, name, &[3, 3])?;
    let rows: Vec<Vec<f64>> = arg.extract().map_err(|_| {
        PyTypeError::new_err(format!(
            "{name}: expected a float64 array of shape (3, 3) or three rows of three numbers, got {}",
            type_name(arg)
        ))
    })?;
    if rows.len() != 3 || rows.iter().any(|r| r.len() != 3) {
        return Err(PyValueError::new_err(format!(
            "{name}: expected three rows of three numbers"
        )));
    }
    Ok(Matrix3::from_fn(|i, j| rows[i][j]))
}

fn type_name(arg: &Bound<'_, PyAny>) -> String {
    arg.get_type()
        .name()
        .map_or_else(|_| "an object".into(), |n| n.to_string())
}

/// A position (3,) and a rotation (3, 3), as numpy arrays.
pub type PoseArrays<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray2<f64>>);

/// A float64 array of shape (n,).
pub fn array1<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v)
}

/// A float64 array of shape (3, 3).
pub fn array33<'py>(py: Python<'py>, m: &Matrix3<f64>) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((3, 3), |(i, j)| m[(i, j)]).into_pyarray(py)
}

/// A JSON document as Python objects (through the `json` module, so the
/// dict is the one `--json` prints, to the last bit of every float).
pub fn json_to_python<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(v).map_err(value_error)?;
    py.import("json")?.call_method1("loads", (text,))
}

/// `obj` (dicts, lists, numbers, strings; numpy arrays as lists) read as
/// `T` through JSON: `ValueError` naming `name` and the key at fault (a
/// number that is not finite by its key, as JSON has no NaN).
pub(crate) fn read<T: serde::de::DeserializeOwned>(
    obj: &Bound<'_, PyAny>,
    name: &str,
) -> PyResult<T> {
    let text = json(obj).map_err(|e| {
        let at = not_finite(obj, name).unwrap_or_else(|| name.to_string());
        value_error(format!("{at}: {e}"))
    })?;
    serde_json::from_str(&text).map_err(|e| value_error(format!("{name}: {e}")))
}

/// `obj` as JSON text, numpy arrays as lists, NaN and infinities refused.
fn json(obj: &Bound<'_, PyAny>) -> PyResult<String> {
    let py = obj.py();
    let tolist = py
        .import("operator")?
        .getattr("methodcaller")?
        .call1(("tolist",))?;
    let kwargs = pyo3::types::PyDict::new(py);
    kwargs.set_item("default", tolist)?;
    kwargs.set_item("allow_nan", false)?;
    py.import("json")?
        .call_method("dumps", (obj,), Some(&kwargs))?
        .extract()
}

/// Where in `obj` (named `at`) the first value JSON cannot hold is: a key
/// of a dict or an index of a list, down to the value.
fn not_finite(obj: &Bound<'_, PyAny>, at: &str) -> Option<String> {
    if json(obj).is_ok() {
        return None;
    }
    if let Ok(d) = obj.cast::<pyo3::types::PyDict>() {
        for (k, v) in d.iter() {
            if let Some(inner) = not_finite(&v, &format!("{at}.{k}")) {
                return Some(inner);
            }
        }
    } else if let Ok(list) = obj.cast::<pyo3::types::PyList>() {
        for (i, v) in list.iter().enumerate() {
            if let Some(inner) = not_finite(&v, &format!("{at}[{i}]")) {
                return Some(inner);
            }
        }
    }
    Some(at.to_string())
}
