//! The RD-CNN's parameters (§7.2, eq. 7.1–7.3), with the chapter's defaults.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// The largest grid the pattern code (7.6) can hold: one bit per cell in a `u64`.
pub const MAX_CELLS: usize = 64;

/// γ of the pattern analysis: Table 7.1 and Figs. 7.3–7.6 (§7.2); [`RdCnnParams::default`]'s.
pub const GAMMA_PATTERNS: f64 = 5.0;

/// γ of both robot controllers (39 patterns, Figs. 7.7–7.8, §7.2).
pub const GAMMA_ROBOT: f64 = 20.0;

/// Parameters of the two-layer RD-CNN (7.1) and of its settling.
///
/// The model integrated is (7.1) with `D1 = 1/γ` and `D2 = d/γ` (the time scale of (7.1), so
/// `γ = 5` gives `D2 = 60`):
///
/// ```text
/// ẋ1 = −x1 + (1+µ+ε)·y1 − s·y2 + D1·∇²x1
/// ẋ2 = −x2 + s·y1 + (1+µ−ε)·y2 + D2·∇²x2,     y = ½(|x+1| − |x−1|)
/// ```
///
/// on an `rows × cols` grid with zero-flux borders.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RdCnnParams {
    /// µ of (7.1): self-feedback offset of both layers; Turing needs µ < 0 (7.4). Default −0.7.
    pub mu: f64,
    /// ε of (7.1): activator/inhibitor asymmetry. Default 1.1.
    pub epsilon: f64,
    /// s of (7.1): cross-coupling between the layers. Default 0.9.
    pub s: f64,
    /// d = D2/D1 of (7.3): ratio of the diffusion coefficients. Default 300.
    pub d: f64,
    /// γ = 1/D1 of (7.3): strength of the reaction term. Default 5 (Table 7.1); the robot uses 20.
    pub gamma: f64,
    /// M: grid rows. Default 4.
    pub rows: usize,
    /// N: grid columns. Default 4. `rows · cols ≤ 64`.
    pub cols: usize,
    /// Steady-state test: settled when max |ẋ| < tolerance. Default 1e-4.
    pub tolerance: f64,
    /// Simulated time (units of (7.1)) after which a settle is reported "not converged". Default 500 (the slowest
    /// non-saturated steady states of Table 7.1 need ≈ 170).
    pub time_cap: f64,
    /// Smallest (and first) step of the fast integrator, in time units of (7.1).
    /// Default 0.0625.
    ///
    /// The settle uses a second-order exponential integrator (ETD2RK): the linear part
    /// −x + D·∇²x exactly (no stability limit from D2), the reaction to second order. The step
    /// doubles (up to `dt_max`) where the local error estimate is below a quarter of
    /// `step_tolerance` and halves, rejecting the step, above it. The pattern statistics agree
    /// with an explicit-Euler reference at dt = 0.004 (see the tests in `cnn::settle`).
    pub dt: f64,
    /// Largest step of the fast integrator. Default 2.
    pub dt_max: f64,
    /// Local error per step (∞-norm of the state: the gap between the first- and second-order
    /// stages) above which a step is rejected and halved. Default 0.05.
    pub step_tolerance: f64,
}

impl Default for RdCnnParams {
    fn default() -> Self {
        Self {
            mu: -0.7,
            epsilon: 1.1,
            s: 0.9,
            d: 300.0,
            gamma: GAMMA_PATTERNS,
            rows: 4,
            cols: 4,
            tolerance: 1e-4,
            time_cap: 500.0,
            dt: 0.0625,
            dt_max: 2.0,
            step_tolerance: 0.05,
        }
    }
}

impl RdCnnParams {
    /// The chapter's parameters with another γ.
    pub fn with_gamma(gamma: f64) -> Self {
        Self {
            gamma,
            ..Self::default()
        }
    }

    /// Number of cells M·N.
    pub fn cells(&self) -> usize {
        self.rows * self.cols
    }

    /// D1 = 1/γ, the first layer's diffusion coefficient in (7.1).
    pub fn d1(&self) -> f64 {
        1.0 / self.gamma
    }

    /// D2 = d/γ, the second layer's diffusion coefficient in (7.1).
    pub fn d2(&self) -> f64 {
        self.d / self.gamma
    }

    /// Check every field; parameters that break a Turing condition are allowed (see
    /// [`crate::cnn::TuringConditions`]), values outside the model's domain are not, nor values
    /// whose arithmetic could overflow the settle's single precision or whose settle could not
    /// end in bounded work (each number has a fixed range, orders of magnitude wider than any
    /// value the chapter uses, and `time_cap / dt` is at most [`MAX_TIME_CAP_STEPS`]).
    pub fn validate(&self) -> Result<()> {
        let problems = self.problems();
        if problems.is_empty() {
            Ok(())
        } else {
            Err(Error::InvalidParam(
                problems
                    .iter()
                    .map(|(field, why)| format!("{field} {why}"))
                    .collect::<Vec<_>>()
                    .join("; "),
            ))
        }
    }

    /// Every field out of its range, as (field, why): what [`Self::validate`] refuses, for
    /// callers that name the field by its path (a brain's `params.cnn.dt`).
    pub fn problems(&self) -> Vec<(String, String)> {
        let mut problems = Vec::new();
        for (name, v) in self.numbers() {
            let (lo, hi, lo_open) = range_of(name);
            let inside = v.is_finite() && (if lo_open { v > lo } else { v >= lo }) && v <= hi;
            if !inside {
                let open = if lo_open { "(" } else { "[" };
                problems.push((
                    name.to_string(),
                    format!("must be in {open}{lo:?}, {hi:?}] (got {v:?})"),
                ));
            }
        }
        if self.dt.is_finite() && self.dt_max.is_finite() && !(self.dt <= self.dt_max) {
            problems.push((
                "dt".into(),
                format!(
                    "must be ≤ dt_max (got dt = {:?}, dt_max = {:?})",
                    self.dt, self.dt_max
                ),
            ));
        }
        let steps = self.time_cap / self.dt;
        if self.time_cap > 0.0 && self.dt > 0.0 && !(steps <= MAX_TIME_CAP_STEPS) {
            problems.push((
                "time_cap".into(),
                format!(
                    "must be ≤ {MAX_TIME_CAP_STEPS} · dt, so that the settle ends in bounded \
                     work (got time_cap = {:?}, dt = {:?})",
                    self.time_cap, self.dt
                ),
            ));
        }
        let cells = self.rows.checked_mul(self.cols);
        match cells {
            Some(c) if c > 0 && c <= MAX_CELLS => {}
            _ => problems.push((
                "rows × cols".into(),
                format!(
                    "grid {}×{} must have between 1 and {MAX_CELLS} cells",
                    self.rows, self.cols
                ),
            )),
        }
        problems
    }

    fn numbers(&self) -> [(&'static str, f64); 10] {
        [
            ("mu", self.mu),
            ("epsilon", self.epsilon),
            ("s", self.s),
            ("d", self.d),
            ("gamma", self.gamma),
            ("tolerance", self.tolerance),
            ("time_cap", self.time_cap),
            ("dt", self.dt),
            ("dt_max", self.dt_max),
            ("step_tolerance", self.step_tolerance),
        ]
    }
}

/// The range of each number of [`RdCnnParams`]: (field, lowest, highest, lowest excluded).
///
/// The bounds keep the settle's arithmetic finite in single precision (reaction coefficients
/// and diffusion coefficients far below 3.4e38 whatever the state) and its steps finite
/// (dt ≥ 1e-6); they are orders of magnitude wider than any value the chapter or this crate
/// uses (γ 5 and 20, d 300, dt 0.0625).
pub const RANGES: [(&str, f64, f64, bool); 10] = [
    ("mu", -1e3, 1e3, false),
    ("epsilon", -1e3, 1e3, false),
    ("s", -1e3, 1e3, false),
    ("d", 0.0, 1e6, true),
    ("gamma", 1e-3, 1e6, false),
    ("tolerance", 0.0, 1e3, true),
    ("time_cap", 0.0, 1e6, true),
    ("dt", 1e-6, 10.0, false),
    ("dt_max", 1e-6, 10.0, false),
    ("step_tolerance", 0.0, 1e3, true),
];

fn range_of(name: &str) -> (f64, f64, bool) {
    RANGES
        .iter()
        .find(|r| r.0 == name)
        .map_or((f64::NEG_INFINITY, f64::INFINITY, false), |r| {
            (r.1, r.2, r.3)
        })
}

/// The largest `time_cap / dt`: every accepted step of the settle advances time by at least
/// dt, so at most this many are accepted before the time cap, and each rejected step undoes
/// one doubling of the step (at most one per accepted step). With the default 500 / 0.0625 =
/// 8000.
pub const MAX_TIME_CAP_STEPS: f64 = 262_144.0;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_match_the_chapter() {
        let p = RdCnnParams::default();
        p.validate().unwrap();
        assert_eq!(
            (p.mu, p.epsilon, p.s, p.d, p.gamma),
            (-0.7, 1.1, 0.9, 300.0, 5.0)
        );
        assert!((p.d2() - 60.0).abs() < 1e-12);
    }

    #[test]
    fn bad_values_are_rejected_with_their_names() {
        let bad = RdCnnParams {
            gamma: 0.0,
            d: f64::NAN,
            rows: 9,
            cols: 8,
            ..Default::default()
        };
        let msg = bad.validate().unwrap_err().to_string();
        assert!(
            msg.contains("gamma must be in [0.001, 1000000.0] (got 0.0)"),
            "{msg}"
        );
        assert!(
            msg.contains("d must be in (0.0, 1000000.0] (got NaN)"),
            "{msg}"
        );
        assert!(msg.contains("9×8"), "{msg}");
        let zero = RdCnnParams {
            rows: 0,
            ..Default::default()
        };
        assert!(zero.validate().is_err());
    }

    #[test]
    fn values_that_overflow_or_never_end_are_refused() {
        // A brain with dt 1e-300 once passed validation and its first settle never ended.
        for (field, p) in [
            (
                "dt",
                RdCnnParams {
                    dt: 1e-300,
                    ..Default::default()
                },
            ),
            (
                "time_cap",
                RdCnnParams {
                    time_cap: 1e308,
                    ..Default::default()
                },
            ),
            (
                "time_cap",
                RdCnnParams {
                    dt: 1e-5,
                    ..Default::default()
                },
            ),
            (
                "mu",
                RdCnnParams {
                    mu: 1e308,
                    ..Default::default()
                },
            ),
            (
                "gamma",
                RdCnnParams {
                    gamma: 1e-300,
                    ..Default::default()
                },
            ),
            (
                "d",
                RdCnnParams {
                    d: 1e300,
                    ..Default::default()
                },
            ),
            (
                "dt",
                RdCnnParams {
                    dt: 4.0,
                    ..Default::default()
                },
            ),
        ] {
            let problems = p.problems();
            assert!(
                problems.iter().any(|(f, _)| f == field),
                "{field}: {problems:?}"
            );
            assert!(p.validate().is_err());
        }
        // The edges are valid.
        RdCnnParams {
            dt: 1e-6,
            time_cap: 0.26,
            dt_max: 1e-6,
            ..Default::default()
        }
        .validate()
        .unwrap();
    }
}
