//! Brains validated at load like arenas: the RON text may hold no unknown field
//! and no number that is not finite, and the learned values must keep their invariants
//! (sorted sensing levels, weights on the simplex, unique pattern codes within the capacity);
//! every error names the field's path, e.g. `patterns.slots[3].data.a_q`.

use std::collections::HashSet;

use serde::de::DeserializeOwned;

use crate::cnn::RdCnnParams;
use crate::error::{Error, Result};
use crate::perception::{
    ActionElement, ActionParams, PatternVector, SensingNeuron, AMPLITUDE_LIMIT, H_LIMIT,
    LEVEL_LIMIT,
};

fn bad(origin: &str, what: &str, path: &str, why: impl std::fmt::Display) -> Error {
    Error::InvalidParam(format!("{origin}: not a valid {what}: {path}: {why}"))
}

/// Parse a `what` from RON `text` (`origin` names it in errors), refusing unknown fields and
/// numbers that are not finite, each with its path; a text that does not parse (a wrong type,
/// a wrong array length, a negative count) names the line, column and field path where it
/// stopped ([`crate::ronfile::parse_error`]).
pub(crate) fn parse<T: DeserializeOwned>(text: &str, origin: &str, what: &str) -> Result<T> {
    let refused = |path: &str, e: &ron::error::SpannedError| {
        crate::ronfile::parse_error(origin, what, &crate::input::ron_error(text, path, e))
    };
    let mut unknown = Vec::new();
    let mut de = ron::Deserializer::from_str(text).map_err(|e| refused("", &e))?;
    let mut ignored = |path: serde_ignored::Path| unknown.push(path.to_string());
    let parsed: std::result::Result<T, _> =
        serde_path_to_error::deserialize(serde_ignored::Deserializer::new(&mut de, &mut ignored));
    let value = match parsed {
        Ok(v) => v,
        Err(e) => {
            let path = e.path().to_string();
            return Err(refused(&path, &de.span_error(e.into_inner())));
        }
    };
    de.end().map_err(|e| refused("", &de.span_error(e)))?;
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

/// What a check found: the field's path and why it is refused.
pub(crate) type Problem = (String, String);

/// The result of a check.
pub(crate) type Checked = std::result::Result<(), Problem>;

/// A parameters' check that found `problem`, as the error their `validate` returns:
/// "WHAT: PATH: WHY" (exit 2).
pub(crate) fn refused(what: &'static str) -> impl FnOnce(Problem) -> Error {
    move |(path, why)| Error::InvalidParam(format!("{what}: {path}: {why}"))
}

/// The largest magnitude of a gain or weight (reward gains, behaviour gains, search amplitudes):
/// every reward and every explored action stays finite, far beyond any value used.
pub(crate) const GAIN_LIMIT: f64 = 1e6;

/// The largest exploration width (a Gaussian's standard deviation, in the action's units: a
/// modulation's weight, a module, radians); with a_q ≤ [`AMPLITUDE_LIMIT`] the explored
/// action stays where the simplex projection is exact to ≈ 1e-12.
pub(crate) const SIGMA_LIMIT: f64 = 10.0;

/// The largest step, px (the rover's full speed is 10 px per action).
pub(crate) const STEP_LIMIT_PX: f64 = 1e3;

/// The largest angle of a turn limit, rad (a full turn).
pub(crate) const ANGLE_LIMIT_RAD: f64 = std::f64::consts::TAU;

/// The largest pattern vector: a 4 × 4 grid has 2^16 patterns.
pub(crate) const PATTERN_CAPACITY_LIMIT: usize = 1 << 16;

/// The largest memory size (STM length, LTM capacity, tracking window).
pub(crate) const MEMORY_LIMIT: usize = 1 << 20;

/// `v` in [lo, hi] (and finite), else why not.
pub(crate) fn within(path: impl Into<String>, v: f64, lo: f64, hi: f64) -> Checked {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err((path.into(), format!("{v:?} is not in [{lo}, {hi}]")))
    }
}

/// `v` in (0, hi] (and finite), else why not.
pub(crate) fn positive(path: impl Into<String>, v: f64, hi: f64) -> Checked {
    if v.is_finite() && v > 0.0 && v <= hi {
        Ok(())
    } else {
        Err((path.into(), format!("{v:?} is not in (0, {hi}]")))
    }
}

/// A count in [lo, hi].
pub(crate) fn count(path: impl Into<String>, v: usize, lo: usize, hi: usize) -> Checked {
    if (lo..=hi).contains(&v) {
        Ok(())
    } else {
        Err((path.into(), format!("{v} is not in [{lo}, {hi}]")))
    }
}

/// A learning rate: the fraction of the way to its target a quantity moves per update (η_a of
/// (7.42), ρ of (7.41)), in [0, 1] — above 1 the update overshoots its target and can diverge.
/// The one rule for every such parameter of either brain.
pub(crate) fn rate(path: impl Into<String>, v: f64) -> Checked {
    within(path, v, 0.0, 1.0)
}

/// The action network's constants (Appendix II), shared by both brains: η_a and ρ_b are rates
/// ([`rate`]), a_init and a_∞ amplitudes in [0, [`AMPLITUDE_LIMIT`]]; `at` is the path's
/// prefix.
pub(crate) fn action_params(at: &str, a: &ActionParams) -> Checked {
    within(format!("{at}a_init"), a.a_init, 0.0, AMPLITUDE_LIMIT)?;
    rate(format!("{at}eta_a"), a.eta_a)?;
    within(format!("{at}a_inf"), a.a_inf, 0.0, AMPLITUDE_LIMIT)?;
    rate(format!("{at}rho_b"), a.rho_b)
}

/// The RD-CNN's constants ([`RdCnnParams::problems`]); `at` is the path's prefix.
pub(crate) fn cnn(at: &str, p: &RdCnnParams) -> Checked {
    match p.problems().into_iter().next() {
        Some((field, why)) => Err((format!("{at}{field}"), why)),
        None => Ok(()),
    }
}

/// Sensing neurons: levels within ±[`LEVEL_LIMIT`] and non-decreasing, h in [0, [`H_LIMIT`]]
/// (7.9–7.11); learning keeps all three.
pub(crate) fn sensing(neurons: &[SensingNeuron]) -> Checked {
    for (k, n) in neurons.iter().enumerate() {
        for (i, &l) in n.levels.iter().enumerate() {
            within(
                format!("sensing[{k}].levels[{i}]"),
                l,
                -LEVEL_LIMIT,
                LEVEL_LIMIT,
            )?;
        }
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
        within(format!("sensing[{k}].h"), n.h, 0.0, H_LIMIT)?;
    }
    Ok(())
}

/// A pattern vector: at most `capacity` slots (its own and the params'), unique codes, and
/// each element's a_q in [0, [`AMPLITUDE_LIMIT`]] and finite b_q; `action` checks each learned
/// action.
pub(crate) fn patterns<A>(
    patterns: &PatternVector<ActionElement<A>>,
    capacity: usize,
    action: impl Fn(&A) -> Checked,
) -> Checked {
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
        within(
            format!("patterns.slots[{i}].data.a_q"),
            e.a_q,
            0.0,
            AMPLITUDE_LIMIT,
        )?;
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
pub(crate) fn invariant(origin: &str, what: &str, checked: Checked) -> Result<()> {
    checked.map_err(|(path, why)| bad(origin, what, &path, why))
}

/// [`invariant`] for the brain parsed from RON `text`: the error names the line and column
/// where the text holds the field (or the deepest part of its path that it holds,
/// [`crate::input::locate_ron`]), `origin:line:column: not a valid what: path: why`.
pub(crate) fn invariant_in(text: &str, origin: &str, what: &str, checked: Checked) -> Result<()> {
    checked.map_err(|(path, why)| match crate::input::locate_ron(text, &path) {
        Some((line, column)) => Error::InvalidParam(format!(
            "{origin}:{line}:{column}: not a valid {what}: {path}: {why}"
        )),
        None => bad(origin, what, &path, why),
    })
}
