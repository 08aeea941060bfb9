//! Conversions at the Python boundary: crate errors as exceptions, JSON values as Python
//! objects, dict overrides of params structs, arena loading.

use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use serde_json::Value;

use crate::control::SparkController;
use crate::sim::{Arena, ArenaError, Observation};

/// A crate error as a Python exception: bad input (exit code 2) is a `ValueError`, anything
/// else a `RuntimeError`.
pub(super) fn py_err(e: crate::Error) -> PyErr {
    if e.exit_code() == 2 {
        PyValueError::new_err(e.to_string())
    } else {
        PyRuntimeError::new_err(e.to_string())
    }
}

pub(super) fn arena_err(e: ArenaError) -> PyErr {
    py_err(crate::Error::Arena(e))
}

/// A JSON value as the Python object `json.loads` would give.
pub(super) fn to_py<'py>(py: Python<'py>, v: &Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => b.into_pyobject(py)?.to_owned().into_any(),
        Value::Number(n) => match (n.as_u64(), n.as_i64(), n.as_f64()) {
            (Some(u), _, _) => u.into_pyobject(py)?.into_any(),
            (_, Some(i), _) => i.into_pyobject(py)?.into_any(),
            (_, _, Some(f)) => f.into_pyobject(py)?.into_any(),
            _ => py.None().into_bound(py),
        },
        Value::String(s) => s.into_pyobject(py)?.into_any(),
        Value::Array(a) => {
            let list = PyList::empty(py);
            for x in a {
                list.append(to_py(py, x)?)?;
            }
            list.into_any()
        }
        Value::Object(m) => {
            let d = PyDict::new(py);
            for (k, x) in m {
                d.set_item(k, to_py(py, x)?)?;
            }
            d.into_any()
        }
    })
}

pub(super) fn serialize<T: serde::Serialize + ?Sized>(v: &T) -> PyResult<Value> {
    serde_json::to_value(v).map_err(|e| PyRuntimeError::new_err(e.to_string()))
}

/// `T`'s defaults with the keys of the dict `overrides` replaced (through Python's
/// `json.dumps`); an unknown key or a wrong type is a `ValueError`.
pub(super) fn with_overrides<T>(what: &str, overrides: Option<&Bound<'_, PyAny>>) -> PyResult<T>
where
    T: Default + serde::Serialize + serde::de::DeserializeOwned,
{
    let mut value = serialize(&T::default())?;
    if let Some(obj) = overrides {
        let text: String = obj
            .py()
            .import("json")?
            .call_method1("dumps", (obj,))
            .map_err(|e| PyValueError::new_err(format!("{what}: {e}")))?
            .extract()?;
        let given: Value = serde_json::from_str(&text)
            .map_err(|e| PyValueError::new_err(format!("{what}: {e}")))?;
        let Value::Object(given) = given else {
            return Err(PyValueError::new_err(format!("{what} must be a dict")));
        };
        let Value::Object(map) = &mut value else {
            return Err(PyRuntimeError::new_err(format!("{what}: not an object")));
        };
        for (k, v) in given {
            if !map.contains_key(&k) {
                let known: Vec<&String> = map.keys().collect();
                return Err(PyValueError::new_err(format!(
                    "{what}: unknown key {k:?} (known: {known:?})"
                )));
            }
            map.insert(k, v);
        }
    }
    serde_json::from_value(value).map_err(|e| PyValueError::new_err(format!("{what}: {e}")))
}

pub(super) fn load_arena(path: &str) -> PyResult<Arena> {
    Arena::load(path).map_err(arena_err)
}

/// The SPARK inputs (front, left, right, phase), each scaled to [−1, 1], as the SPARK
/// controller reads them ([`SparkController::inputs`]).
pub(super) fn inputs_f32(obs: &Observation) -> [f32; 4] {
    SparkController::inputs(obs).map(|v| v as f32)
}
