//! The sensor suite as an arena file writes it: a preset name and optional overrides.

use serde::{Deserialize, Serialize};

use super::super::sensors::{DistanceSensorSpec, SensorSuite};

/// The sensor suite as written in the file: a preset name and optional overrides.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorSuiteSpec {
    /// `"spark"` (§7.7.1) or `"representation"` (§7.4); default `"spark"`.
    pub preset: String,
    /// Replaces the preset's distance sensors altogether.
    #[serde(default)]
    pub distance_sensors: Option<Vec<DistanceSensorSpec>>,
    /// Rays per cone for every distance sensor (≥ 1; presets use 5).
    #[serde(default)]
    pub rays_per_cone: Option<u32>,
    /// Range of every distance sensor, px (overrides the preset's ranges).
    #[serde(default)]
    pub range_px: Option<f32>,
    /// Whether the rover has the unlimited-range target phase sensor.
    #[serde(default)]
    pub target_phase: Option<bool>,
    /// Whether the rover has the target distance and orientation sensors limited to each
    /// target's visibility radius.
    #[serde(default)]
    pub target_range: Option<bool>,
}

impl Default for SensorSuiteSpec {
    fn default() -> Self {
        Self {
            preset: "spark".into(),
            distance_sensors: None,
            rays_per_cone: None,
            range_px: None,
            target_phase: None,
            target_range: None,
        }
    }
}

impl SensorSuiteSpec {
    /// The preset with the overrides applied, or the problems found.
    pub fn resolve(&self) -> Result<SensorSuite, Vec<String>> {
        let mut problems = Vec::new();
        let mut suite = match SensorSuite::preset(&self.preset) {
            Some(s) => s,
            None => {
                problems.push(format!(
                    "sensors.preset: unknown preset {:?} (known: {})",
                    self.preset,
                    SensorSuite::PRESETS.join(", ")
                ));
                SensorSuite::spark()
            }
        };
        if let Some(list) = &self.distance_sensors {
            suite.distance = list.clone();
        }
        if let Some(n) = self.rays_per_cone {
            for s in &mut suite.distance {
                s.rays = n;
            }
        }
        if let Some(r) = self.range_px {
            for s in &mut suite.distance {
                s.range_px = r;
            }
        }
        if let Some(b) = self.target_phase {
            suite.target_phase = b;
        }
        if let Some(b) = self.target_range {
            suite.target_range = b;
        }
        for (i, s) in suite.distance.iter().enumerate() {
            let at = format!("sensors.distance_sensors[{i}] ({:?})", s.role);
            if !(s.range_px.is_finite() && s.range_px > 0.0) {
                problems.push(format!("{at}: range_px must be > 0, got {}", s.range_px));
            }
            if !s.angle_rad.is_finite() {
                problems.push(format!(
                    "{at}: angle_rad must be finite, got {}",
                    s.angle_rad
                ));
            }
            if !(s.half_cone_rad.is_finite()
                && s.half_cone_rad >= 0.0
                && s.half_cone_rad < std::f32::consts::PI)
            {
                problems.push(format!(
                    "{at}: half_cone_rad must be in [0, π), got {}",
                    s.half_cone_rad
                ));
            }
            if s.rays == 0 || s.rays > 64 {
                problems.push(format!("{at}: rays must be in 1..=64, got {}", s.rays));
            }
        }
        if problems.is_empty() {
            Ok(suite)
        } else {
            Err(problems)
        }
    }
}
