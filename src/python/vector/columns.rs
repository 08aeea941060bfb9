//! The batch's results in Rust before they become NumPy arrays: the per-env quantities of a
//! step gathered in env order ([`Columns`]), an `(n, 4)` observation array ([`rows4`]), and
//! the caller's actions read as one `(n, dim)` float32 array ([`convert_actions`]).

use numpy::{PyArray2, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::intern;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use super::pool::Pool;
use super::slot::Autoreset;

/// The per-env quantities of the last step, gathered from the slots in env order (kept
/// between steps so that a step allocates no Rust memory).
#[derive(Default)]
pub(super) struct Columns {
    pub(super) obs: Vec<f32>,
    pub(super) reward: Vec<f64>,
    pub(super) terminated: Vec<bool>,
    pub(super) truncated: Vec<bool>,
    pub(super) in_contact: Vec<bool>,
    pub(super) turn_rad: Vec<f32>,
    pub(super) target_reached: Vec<i64>,
    /// The envs whose info this step reports: stepped (`NextStep`, `Disabled`), or stepped
    /// and not ended (`SameStep`, where an ended env's info goes to `final_info`).
    pub(super) info_mask: Vec<bool>,
    /// `SameStep`: the envs that ended at this step, and the observations they ended on.
    pub(super) ended: Vec<bool>,
    pub(super) final_obs: Vec<f32>,
}

impl Columns {
    pub(super) fn gather(&mut self, pool: &Pool) {
        let same_step = pool.mode() == Autoreset::SameStep;
        macro_rules! clear {
            ($($f:ident),*) => { $(self.$f.clear();)* };
        }
        clear!(
            obs,
            reward,
            terminated,
            truncated,
            in_contact,
            turn_rad,
            target_reached,
            info_mask,
            ended,
            final_obs
        );
        pool.for_each_slot(|_, s| {
            let o = &s.out;
            self.obs.extend_from_slice(&o.obs);
            self.reward.push(o.reward);
            self.terminated.push(o.terminated);
            self.truncated.push(o.truncated);
            self.in_contact.push(o.in_contact);
            self.turn_rad.push(o.turn_rad);
            self.target_reached
                .push(o.target_reached.map_or(-1, i64::from));
            if same_step {
                let ended = s.ended_now();
                self.info_mask.push(s.stepped && !ended);
                self.ended.push(ended);
                self.final_obs.extend_from_slice(&s.final_obs);
            } else {
                self.info_mask.push(s.stepped);
            }
        });
    }
}

/// An `(n, 4)` float32 array of `data` (row-major).
pub(super) fn rows4<'py>(py: Python<'py>, data: &[f32]) -> Bound<'py, PyArray2<f32>> {
    let a = PyArray2::<f32>::zeros(py, [data.len() / 4, 4], false);
    // SAFETY: `a` was just created, is C-contiguous and nothing else refers to it yet.
    unsafe { a.as_slice_mut() }
        .expect("a new array is contiguous")
        .copy_from_slice(data);
    a
}

/// `actions` as a C-contiguous float32 `(n, dim)` array (an `(n,)` one for `dim` = 1);
/// anything else is a `ValueError` naming the shape wanted.
pub(super) fn convert_actions<'py>(
    actions: &Bound<'py, PyAny>,
    n: usize,
    dim: usize,
) -> PyResult<Bound<'py, PyArray2<f32>>> {
    let py = actions.py();
    let np = py.import(intern!(py, "numpy"))?;
    let kw = PyDict::new(py);
    kw.set_item("dtype", intern!(py, "float32"))?;
    let bad = |e: String| {
        PyValueError::new_err(format!(
            "actions must be a float array of shape ({n}, {dim}): {e}"
        ))
    };
    let a = np
        .call_method("ascontiguousarray", (actions,), Some(&kw))
        .map_err(|e| bad(e.to_string()))?;
    let shape: Vec<usize> = a.getattr("shape")?.extract()?;
    let a = if dim == 1 && shape == [n] {
        a.call_method1("reshape", ((n, 1),))?
    } else {
        a
    };
    let shape: Vec<usize> = a.getattr("shape")?.extract()?;
    if shape != [n, dim] {
        return Err(PyValueError::new_err(format!(
            "actions have shape {shape:?}, the batch's action space ({n}, {dim})"
        )));
    }
    a.cast_into::<PyArray2<f32>>()
        .map_err(|e| bad(e.to_string()))
}
