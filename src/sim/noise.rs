//! Seeded sensor and actuation noise: the arena file's `noise: (…)` section ([`NoiseSpec`]),
//! the `--sensor-noise` / `--actuation-noise` overrides, and the world's noisy readings and
//! slipping wheels ([`NoiseState`]).
//!
//! Four noises, each drawn from its own ChaCha8 stream of the run's seed, so a noisy run is as
//! deterministic as a clean one and a noise on one quantity leaves every other draw alone:
//!
//! - `range_sigma` ([`STREAM_RANGE_NOISE`]): Gaussian noise on each distance ray that hits
//!   something, standard deviation `range_sigma × the sensor's range`; a ray that hits nothing
//!   reads nothing (the sensor's range). The sensor reads the nearest of its noisy rays,
//!   clamped to `[0, range]`. One draw per ray per tick, hit or not.
//! - `dropout` ([`STREAM_DROPOUT`]): the probability that a ray reads nothing this tick. One
//!   draw per ray per tick.
//! - `turn_sigma` ([`STREAM_TURN_NOISE`]): the executed turn is `turn × (1 + turn_sigma·N)`,
//!   `N` standard normal: heading noise proportional to the commanded turn (a wheel's slip
//!   grows with its travel; a straight step turns nothing). One draw per action.
//! - `step_sigma` ([`STREAM_STEP_NOISE`]): the executed step is `step × (1 + step_sigma·N)`.
//!   One draw per action.
//!
//! Every field defaults to 0; a quantity whose noise is 0 draws nothing and reads exactly as
//! without noise, so an arena with `noise: ()` or all zeros gives the noiseless run's bytes.
//! Noise applies after the command is clamped to the rover's limits, so a slipping step may
//! exceed `max_step_px` by its slip.

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use rapier2d::math::Vector;
use rapier2d::prelude::Ray;
use serde::{Deserialize, Serialize};

use super::sensors::{
    fan_rays, read_distance_sensor_with, scale_distance, DistanceReading, DistanceSensorSpec,
};
use super::{rng_stream, Command};
pub use crate::rng::{STREAM_DROPOUT, STREAM_RANGE_NOISE, STREAM_STEP_NOISE, STREAM_TURN_NOISE};

/// The largest noise fraction or probability accepted (each field is in `[0, MAX_NOISE]`).
pub const MAX_NOISE: f32 = 1.0;

/// The arena file's `noise: (…)` section; every field optional, default 0 (no noise).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NoiseSpec {
    /// Gaussian noise on each distance ray's hit, std as a fraction of the sensor's range
    /// (0.05 = 2 px on the 40 px front sensor); default 0.
    #[serde(default)]
    pub range_sigma: f32,
    /// Probability that a ray reads nothing this tick; default 0.
    #[serde(default)]
    pub dropout: f32,
    /// Heading noise on each turn, std as a fraction of the commanded turn; default 0.
    #[serde(default)]
    pub turn_sigma: f32,
    /// Length noise on each step (wheels slip), std as a fraction of the commanded step;
    /// default 0.
    #[serde(default)]
    pub step_sigma: f32,
}

impl NoiseSpec {
    /// No noise at all.
    pub fn is_zero(&self) -> bool {
        self.range_sigma == 0.0
            && self.dropout == 0.0
            && self.turn_sigma == 0.0
            && self.step_sigma == 0.0
    }

    /// Each field outside `[0, 1]` or not finite, as a problem of the arena file.
    pub fn problems(&self) -> Vec<String> {
        [
            ("range_sigma", self.range_sigma),
            ("dropout", self.dropout),
            ("turn_sigma", self.turn_sigma),
            ("step_sigma", self.step_sigma),
        ]
        .iter()
        .filter(|(_, v)| !(v.is_finite() && (0.0..=MAX_NOISE).contains(v)))
        .map(|(name, v)| format!("noise.{name} must be in [0, {MAX_NOISE}], got {v}"))
        .collect()
    }

    /// `base` (the arena's section) with the command line's overrides: `sensor` sets
    /// `range_sigma`, `actuation` sets `turn_sigma` and `step_sigma`. `None` when nothing is
    /// noisy.
    pub fn with_overrides(
        base: Option<NoiseSpec>,
        sensor: Option<f32>,
        actuation: Option<f32>,
    ) -> Option<NoiseSpec> {
        let mut n = base.unwrap_or_default();
        if let Some(s) = sensor {
            n.range_sigma = s;
        }
        if let Some(a) = actuation {
            n.turn_sigma = a;
            n.step_sigma = a;
        }
        (!n.is_zero()).then_some(n)
    }
}

/// A `--sensor-noise` / `--actuation-noise` value: a number in `[0, 1]`, else bad input.
pub fn parse_fraction(s: &str) -> Result<f32, String> {
    let v: f32 = s
        .trim()
        .parse()
        .map_err(|_| format!("{s:?} is not a number (a fraction in [0, 1], e.g. 0.05)"))?;
    if !(v.is_finite() && (0.0..=MAX_NOISE).contains(&v)) {
        return Err(format!(
            "{s} is outside [0, {MAX_NOISE}] (a fraction of the range or step: 0.05 = 5 %)"
        ));
    }
    Ok(v)
}

/// A world's noise: the spec and one generator per noisy quantity.
#[derive(Debug, Clone)]
pub struct NoiseState {
    spec: NoiseSpec,
    range: Option<ChaCha8Rng>,
    dropout: Option<ChaCha8Rng>,
    turn: Option<ChaCha8Rng>,
    step: Option<ChaCha8Rng>,
}

impl NoiseState {
    /// The noise of `spec` for a run of `seed`; `None` when there is none (the world then runs
    /// exactly as without a `noise` section).
    pub fn new(spec: Option<&NoiseSpec>, seed: u64) -> Option<NoiseState> {
        let spec = *spec?;
        if spec.is_zero() {
            return None;
        }
        let stream = |on: f32, s: u64| (on > 0.0).then(|| rng_stream(seed, s));
        Some(NoiseState {
            range: stream(spec.range_sigma, STREAM_RANGE_NOISE),
            dropout: stream(spec.dropout, STREAM_DROPOUT),
            turn: stream(spec.turn_sigma, STREAM_TURN_NOISE),
            step: stream(spec.step_sigma, STREAM_STEP_NOISE),
            spec,
        })
    }

    /// The spec.
    pub fn spec(&self) -> &NoiseSpec {
        &self.spec
    }
}

/// The executed command: `cmd` with the turn's and the step's slip (unchanged without noise).
pub fn perturb_command(noise: Option<&mut NoiseState>, cmd: Command) -> Command {
    let Some(n) = noise else { return cmd };
    let mut out = cmd;
    if let Some(rng) = n.turn.as_mut() {
        let z: f32 = rng.sample(StandardNormal);
        out.turn_rad = cmd.turn_rad * (1.0 + n.spec.turn_sigma * z);
    }
    if let Some(rng) = n.step.as_mut() {
        let z: f32 = rng.sample(StandardNormal);
        out.step_px = cmd.step_px * (1.0 + n.spec.step_sigma * z);
    }
    out
}

/// One distance sensor's reading, noisy when `noise` has range noise or dropout, else exactly
/// [`read_distance_sensor`](super::sensors::read_distance_sensor)'s.
///
/// `cast(&ray, max_toi)` is the world's ray cast (the nearest hit closer than `max_toi`, as its
/// time of impact and the hit collider's attribute; see `sensors::read_distance_sensor_with`).
pub(crate) fn read_distance(
    noise: Option<&mut NoiseState>,
    centre: Vector,
    heading_rad: f32,
    rover_radius_px: f32,
    spec: &DistanceSensorSpec,
    mut cast: impl FnMut(&Ray, f32) -> Option<(f32, Option<u32>)>,
) -> DistanceReading {
    let n = match noise {
        Some(n) if n.range.is_some() || n.dropout.is_some() => n,
        _ => return read_distance_sensor_with(centre, heading_rad, rover_radius_px, spec, cast),
    };
    let sigma_px = n.spec.range_sigma * spec.range_px;
    let max_toi = rover_radius_px + spec.range_px;
    let mut best = spec.range_px;
    let mut attribute = None;
    for ray in fan_rays(centre, heading_rad, spec) {
        // Both draws happen for every ray, so each stream's use is the same whatever is hit.
        let z: f32 = n.range.as_mut().map_or(0.0, |r| r.sample(StandardNormal));
        let dropped = n
            .dropout
            .as_mut()
            .is_some_and(|r| r.random::<f32>() < n.spec.dropout);
        if dropped {
            continue;
        }
        // Only a hit nearer than `best` after its noise matters: toi − r + σz < best.
        let reach = (best + rover_radius_px - sigma_px * z).min(max_toi);
        if reach <= 0.0 {
            continue;
        }
        if let Some((toi, hit_attribute)) = cast(&ray, reach) {
            let d = (toi - rover_radius_px + sigma_px * z).clamp(0.0, spec.range_px);
            if d < best {
                best = d;
                attribute = hit_attribute;
            }
        }
    }
    DistanceReading {
        role: spec.role,
        raw_px: best,
        scaled: scale_distance(best, spec.range_px),
        range_px: spec.range_px,
        attribute,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zero_noise_is_no_noise() {
        assert!(NoiseState::new(Some(&NoiseSpec::default()), 1).is_none());
        assert!(NoiseState::new(None, 1).is_none());
        assert_eq!(NoiseSpec::with_overrides(None, Some(0.0), Some(0.0)), None);
        let cmd = Command {
            turn_rad: 0.5,
            step_px: 10.0,
        };
        assert_eq!(perturb_command(None, cmd), cmd);
    }

    #[test]
    fn overrides_replace_the_file_values() {
        let base = NoiseSpec {
            dropout: 0.1,
            range_sigma: 0.3,
            ..NoiseSpec::default()
        };
        let n = NoiseSpec::with_overrides(Some(base), Some(0.05), Some(0.1)).unwrap();
        assert_eq!(n.range_sigma, 0.05);
        assert_eq!(n.dropout, 0.1);
        assert_eq!((n.turn_sigma, n.step_sigma), (0.1, 0.1));
    }

    #[test]
    fn bad_values_are_refused() {
        for s in ["-0.1", "NaN", "inf", "1.5", "x"] {
            assert!(parse_fraction(s).is_err(), "{s}");
        }
        assert_eq!(parse_fraction("0.05"), Ok(0.05));
        let bad = NoiseSpec {
            range_sigma: -1.0,
            dropout: 2.0,
            turn_sigma: f32::NAN,
            step_sigma: 0.5,
        };
        assert_eq!(bad.problems().len(), 3);
    }

    #[test]
    fn the_slip_has_the_asked_spread() {
        let spec = NoiseSpec {
            step_sigma: 0.1,
            ..NoiseSpec::default()
        };
        let mut n = NoiseState::new(Some(&spec), 3).unwrap();
        let cmd = Command {
            turn_rad: 0.3,
            step_px: 10.0,
        };
        let steps: Vec<f64> = (0..4000)
            .map(|_| {
                let c = perturb_command(Some(&mut n), cmd);
                assert_eq!(c.turn_rad, 0.3, "no turn noise asked");
                f64::from(c.step_px)
            })
            .collect();
        let mean = steps.iter().sum::<f64>() / steps.len() as f64;
        let sd = (steps.iter().map(|s| (s - mean).powi(2)).sum::<f64>() / 3999.0).sqrt();
        // 10 px ± 1 px: the mean within 4 standard errors (0.016 px each), the sd within 5 %.
        assert!((mean - 10.0).abs() < 0.064, "mean {mean}");
        assert!((sd - 1.0).abs() < 0.05, "sd {sd}");
    }
}
