//! Conversions: Python objects ⇄ JSON values, vectors in q order ⇄ numpy arrays.

use crate::errors::invalid;
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use serde_json::Value;

/// A JSON value as a Python object (objects → dict, arrays → list).
pub fn json_to_py<'py>(py: Python<'py>, v: &Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => PyBool::new(py, *b).to_owned().into_any(),
        Value::Number(n) => match (n.as_i64(), n.as_u64()) {
            (Some(i), _) => PyInt::new(py, i).into_any(),
            (_, Some(u)) => PyInt::new(py, u).into_any(),
            _ => PyFloat::new(py, n.as_f64().unwrap_or(f64::NAN)).into_any(),
        },
        Value::String(s) => PyString::new(py, s).into_any(),
        Value::Array(a) => {
            let items: Vec<Bound<'py, PyAny>> = a.iter().map(|x| json_to_py(py, x)).collect::<PyResult<_>>()?;
            PyList::new(py, items)?.into_any()
        }
        Value::Object(o) => {
            let d = PyDict::new(py);
            for (k, x) in o {
                d.set_item(k, json_to_py(py, x)?)?;
            }
            d.into_any()
        }
    })
}

/// Deepest nesting of lists and dicts converted to JSON (serde_json's own recursion limit); a deeper object, or one
/// that contains itself, is a ValueError instead of a stack overflow.
pub const MAX_DEPTH: usize = 128;

/// A Python object as JSON: None, bool, int, float (finite), str, list/tuple/numpy array, dict with str keys.
/// `path` names the offending element in errors (`overrides["terrain.rise"]`, `d["posture"]["joints"]`).
pub fn py_to_json(v: &Bound<'_, PyAny>, path: &str) -> PyResult<Value> {
    to_json(v, path, 0)
}

fn to_json(v: &Bound<'_, PyAny>, path: &str, depth: usize) -> PyResult<Value> {
    if depth > MAX_DEPTH {
        return Err(invalid(
            path,
            format!("nested more than {MAX_DEPTH} levels deep (or contains itself)"),
        ));
    }
    if v.is_none() {
        return Ok(Value::Null);
    }
    if let Ok(b) = v.cast::<PyBool>() {
        return Ok(Value::Bool(b.is_true()));
    }
    if v.is_instance_of::<PyInt>() {
        if let Ok(i) = v.extract::<i64>() {
            return Ok(Value::from(i));
        }
    }
    if v.is_instance_of::<PyString>() {
        return Ok(Value::String(v.extract::<String>()?));
    }
    if let Ok(d) = v.cast::<PyDict>() {
        let mut o = serde_json::Map::new();
        for (k, x) in d.iter() {
            let Ok(key) = k.extract::<String>() else {
                return Err(invalid(
                    path,
                    format!("dictionary keys must be strings (got {})", k.repr()?),
                ));
            };
            let sub = format!("{path}[{key:?}]");
            o.insert(key, to_json(&x, &sub, depth + 1)?);
        }
        return Ok(Value::Object(o));
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() || v.hasattr("tolist")? {
        let seq = if v.hasattr("tolist")? {
            v.call_method0("tolist")?
        } else {
            v.clone()
        };
        if !(seq.is_instance_of::<PyList>() || seq.is_instance_of::<PyTuple>()) {
            return to_json(&seq, path, depth + 1);
        }
        let mut a = Vec::new();
        for (k, x) in seq.try_iter()?.enumerate() {
            a.push(to_json(&x?, &format!("{path}[{k}]"), depth + 1)?);
        }
        return Ok(Value::Array(a));
    }
    if let Ok(f) = v.extract::<f64>() {
        return serde_json::Number::from_f64(f).map(Value::Number).ok_or_else(|| {
            invalid(
                path,
                format!("NaN and infinity are not allowed, a finite number is required (got {f})"),
            )
        });
    }
    Err(PyTypeError::new_err(format!(
        "{path}: cannot be written as JSON (type {}); use None, bool, int, float, str, list or dict",
        v.get_type().name()?
    )))
}

/// Largest magnitude of an element of a state vector (m, rad, m/s, rad/s): beyond it the kinematics overflow to
/// NaN (q = 1e308 gave an all-NaN mass matrix) long before any robot could be there.
pub const MAX_STATE: f64 = 1e6;

/// A vector of `n` real floats of magnitude ≤ [`MAX_STATE`] (numpy array, list or tuple); `what` names it and its
/// units in errors. A complex array is refused (numpy would cast it to real, dropping the imaginary part).
pub fn vector(v: &Bound<'_, PyAny>, n: usize, what: &str) -> PyResult<Vec<f64>> {
    if let Ok(kind) = v.getattr("dtype").and_then(|d| d.getattr("kind")) {
        let kind: String = kind.extract().unwrap_or_default();
        if !matches!(kind.as_str(), "f" | "i" | "u") {
            return Err(invalid(
                what,
                format!("expected real numbers (got an array of dtype kind {kind:?})"),
            ));
        }
    }
    let x: Vec<f64> = if let Ok(a) = v.extract::<PyReadonlyArray1<'_, f64>>() {
        match a.as_slice() {
            Ok(s) => s.to_vec(),
            Err(_) => a.as_array().to_vec(),
        }
    } else {
        v.extract::<Vec<f64>>().map_err(|_| {
            invalid(
                what,
                format!("expected a sequence of {n} floats (got {})", type_name(v)),
            )
        })?
    };
    if x.len() != n {
        return Err(invalid(
            what,
            format!("expected {n} values in q order, got {}", x.len()),
        ));
    }
    if let Some(i) = x.iter().position(|x| !x.is_finite()) {
        return Err(invalid(
            what,
            format!("element {i} is {}, a finite number is required", x[i]),
        ));
    }
    if let Some(i) = x.iter().position(|x| x.abs() > MAX_STATE) {
        return Err(invalid(
            what,
            format!(
                "element {i} is {:e}; at most {MAX_STATE:e} in magnitude is allowed",
                x[i]
            ),
        ));
    }
    Ok(x)
}

fn type_name(v: &Bound<'_, PyAny>) -> String {
    v.get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "?".into())
}

pub fn array1<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v)
}

/// A row-major `rows × cols` matrix as a 2-D array.
pub fn array2<'py>(py: Python<'py>, data: &[f64], rows: usize, cols: usize) -> PyResult<Bound<'py, PyArray2<f64>>> {
    PyArray1::from_slice(py, data).reshape([rows, cols])
}

/// A nalgebra matrix as a 2-D array.
pub fn matrix<'py>(py: Python<'py>, m: &nalgebra::DMatrix<f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let (r, c) = m.shape();
    let mut data = Vec::with_capacity(r * c);
    for i in 0..r {
        for j in 0..c {
            data.push(m[(i, j)]);
        }
    }
    array2(py, &data, r, c)
}
