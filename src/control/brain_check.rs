//! Brains validated at load like arenas (issue 14): the RON text may hold no unknown field
//! and no number that is not finite, and the learned values must keep their invariants
//! (sorted sensing levels, weights on the simplex, unique pattern codes within the capacity);
//! every error names the field's path, e.g. `patterns.slots[3].data.a_q`.

use std::collections::HashSet;

use serde::de::DeserializeOwned;

use crate::error::{Error, Result};
use crate::perception::{ActionElement, PatternVector, SensingNeuron};

fn bad(origin: &str, what: &str, path: &str, why: impl std::fmt::Display) -> Error {
    Error::InvalidParam(format!("{origin}: not a valid {what}: {path}: {why}"))
}

/// Parse a `what` from RON `text` (`origin` names it in errors), refusing unknown fields and
/// numbers that are not finite, each with its path.
pub(crate) fn parse<T: DeserializeOwned>(text: &str, origin: &str, what: &str) -> Result<T> {
    let mut unknown = Vec::new();
    let mut de = ron::Deserializer::from_str(text)
        .map_err(|e| Error::InvalidParam(format!("{origin}: not a {what}: {e}")))?;
    let value: T = serde_ignored::deserialize(&mut de, |path| unknown.push(path.to_string()))
        .map_err(|e| Error::InvalidParam(format!("{origin}: not a {what}: {e}")))?;
    de.end()
        .map_err(|e| Error::InvalidParam(format!("{origin}: not a {what}: {e}")))?;
    if let Some(path) = unknown.first() {
        return Err(bad(origin, what, path, "unknown field"));
    }
    if let Ok(tree) = ron::from_str::<ron::Value>(text) {
        finite(&tree, &mut String::new())
            .map_err(|(path, v)| bad(origin, what, &path, format!("{v} is not a finite number")))?;
    }
    Ok(value)
}

/// The first number of `value` that is not finite, with its path.
fn finite(value: &ron::Value, path: &mut String) -> std::result::Result<(), (String, f64)> {
    match value {
        ron::Value::Number(n) => {
            let v = n.into_f64();
            if v.is_finite() {
                Ok(())
            } else {
                Err((path.clone(), v))
            }
        }
        ron::Value::Option(Some(v)) => finite(v, path),
        ron::Value::Seq(items) => {
            for (i, v) in items.iter().enumerate() {
                let len = path.len();
                path.push_str(&format!("[{i}]"));
                finite(v, path)?;
                path.truncate(len);
            }
            Ok(())
        }
        ron::Value::Map(map) => {
            for (k, v) in map.iter() {
                let len = path.len();
                let key = match k {
                    ron::Value::String(s) => s.clone(),
                    other => format!("{other:?}"),
                };
                if !path.is_empty() {
                    path.push('.');
                }
                path.push_str(&key);
                finite(v, path)?;
                path.truncate(len);
            }
            Ok(())
        }
        _ => Ok(()),
    }
}

/// Sensing neurons: non-decreasing levels, h ≥ 0 (7.9–7.11).
pub(crate) fn sensing(neurons: &[SensingNeuron]) -> std::result::Result<(), (String, String)> {
    for (k, n) in neurons.iter().enumerate() {
        if let Some(i) = n.levels.windows(2).position(|w| !(w[0] <= w[1])) {
            return Err((
                format!("sensing[{k}].levels[{}]", i + 1),
                format!(
                    "{} is below the level before it ({}): the levels are non-decreasing",
                    n.levels[i + 1],
                    n.levels[i]
                ),
            ));
        }
        if !(n.h >= 0.0 && n.h.is_finite()) {
            return Err((format!("sensing[{k}].h"), format!("{} is not ≥ 0", n.h)));
        }
    }
    Ok(())
}

/// A pattern vector: at most `capacity` slots (its own and the params'), unique codes, and
/// each element's a_q ≥ 0 and finite b_q; `action` checks each learned action.
pub(crate) fn patterns<A>(
    patterns: &PatternVector<ActionElement<A>>,
    capacity: usize,
    action: impl Fn(&A) -> std::result::Result<(), (String, String)>,
) -> std::result::Result<(), (String, String)> {
    if patterns.capacity() != capacity {
        return Err((
            "patterns.capacity".into(),
            format!(
                "{} differs from params.pattern_capacity ({capacity})",
                patterns.capacity()
            ),
        ));
    }
    if patterns.slots().len() > capacity {
        return Err((
            "patterns.slots".into(),
            format!(
                "{} slots exceed the capacity {capacity}",
                patterns.slots().len()
            ),
        ));
    }
    let mut codes = HashSet::new();
    for (i, s) in patterns.slots().iter().enumerate() {
        if !codes.insert(s.code) {
            return Err((
                format!("patterns.slots[{i}].code"),
                format!("pattern code {} appears twice", s.code),
            ));
        }
        let e = &s.data;
        if !(e.a_q >= 0.0 && e.a_q.is_finite()) {
            return Err((
                format!("patterns.slots[{i}].data.a_q"),
                format!("{} is not ≥ 0", e.a_q),
            ));
        }
        if !e.b_q.is_finite() {
            return Err((
                format!("patterns.slots[{i}].data.b_q"),
                format!("{} is not finite", e.b_q),
            ));
        }
        action(&e.w).map_err(|(p, why)| (format!("patterns.slots[{i}].data.w{p}"), why))?;
    }
    Ok(())
}

/// Turn an invariant failure into the brain's load error.
pub(crate) fn invariant(
    origin: &str,
    what: &str,
    checked: std::result::Result<(), (String, String)>,
) -> Result<()> {
    checked.map_err(|(path, why)| bad(origin, what, &path, why))
}
