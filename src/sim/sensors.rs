//! The rover's sensors: distance sensors as ray fans through Rapier's query pipeline, the target
//! phase sensor, and the range-limited target distance and orientation sensors; all readings
//! scaled to [−1, 1] (§7.4, §7.7.1).
//!
//! Distance is measured from the rover's surface along each ray (a ray starts at the rover's
//! centre and `radius_px` is subtracted), so `raw_px = 0` is touching and reads −1; nothing within
//! range reads `raw_px = range_px` and +1: `scaled = 2·raw_px/range_px − 1`.

use std::f32::consts::PI;

use rapier2d::math::Vector;
use rapier2d::prelude::{QueryPipeline, Ray};
use serde::{Deserialize, Serialize};

/// Which way a distance sensor looks, so controllers can find "front" without knowing the suite.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum SensorRole {
    /// On the heading.
    Front,
    /// To the left of the heading (positive angle).
    Left,
    /// To the right of the heading (negative angle).
    Right,
    /// Behind.
    Back,
    /// Anything else.
    Other,
}

impl SensorRole {
    /// A short lower-case name (`front`, `left`, …), used in traces.
    pub fn name(self) -> &'static str {
        match self {
            SensorRole::Front => "front",
            SensorRole::Left => "left",
            SensorRole::Right => "right",
            SensorRole::Back => "back",
            SensorRole::Other => "other",
        }
    }
}

/// One distance sensor: a fan of `rays` rays over `angle_rad ± half_cone_rad`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DistanceSensorSpec {
    /// What the sensor is for.
    pub role: SensorRole,
    /// Direction relative to the heading, rad (positive = left).
    pub angle_rad: f32,
    /// Range from the rover's surface, px; the reading saturates here.
    pub range_px: f32,
    /// Half the visual cone, rad (the chapter: 30° = π/6).
    pub half_cone_rad: f32,
    /// Number of rays spread evenly over the cone, edges included (≥ 5 in the presets).
    pub rays: u32,
}

/// A resolved sensor suite (a preset with overrides applied).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SensorSuite {
    /// The distance sensors, in the order they appear in [`Observation::distance`].
    pub distance: Vec<DistanceSensorSpec>,
    /// The unlimited-range target phase sensor (SPARK, §7.7.1).
    pub target_phase: bool,
    /// Target distance and orientation sensors limited to each target's visibility radius
    /// (representation experiment, §7.4, Fig. 7.12a).
    pub target_range: bool,
}

/// Default rays per cone in the presets.
pub const DEFAULT_RAYS_PER_CONE: u32 = 5;
/// Half-cone of every preset distance sensor: ±30° (§7.7.1).
pub const DEFAULT_HALF_CONE_RAD: f32 = PI / 6.0;
/// Range of every distance sensor of the `representation` preset, px. The chapter gives no
/// number for §7.4; 40 px is the SPARK front range, about a tenth of the 300 px arena.
pub const REPRESENTATION_RANGE_PX: f32 = 40.0;

impl SensorSuite {
    /// Names of the presets.
    pub const PRESETS: [&'static str; 2] = ["spark", "representation"];

    /// A preset by name.
    pub fn preset(name: &str) -> Option<SensorSuite> {
        match name {
            "spark" => Some(Self::spark()),
            "representation" => Some(Self::representation()),
            _ => None,
        }
    }

    /// SPARK (§7.7.1): front 40 px on the heading, left and right 20 px at ±45°, every cone
    /// ±30°, and the unlimited target phase sensor.
    pub fn spark() -> SensorSuite {
        let s = |role, angle_rad, range_px| DistanceSensorSpec {
            role,
            angle_rad,
            range_px,
            half_cone_rad: DEFAULT_HALF_CONE_RAD,
            rays: DEFAULT_RAYS_PER_CONE,
        };
        SensorSuite {
            distance: vec![
                s(SensorRole::Front, 0.0, 40.0),
                s(SensorRole::Left, PI / 4.0, 20.0),
                s(SensorRole::Right, -PI / 4.0, 20.0),
            ],
            target_phase: true,
            target_range: false,
        }
    }

    /// Representation (§7.4): front, left (+90°), right (−90°) and back obstacle sensors of
    /// [`REPRESENTATION_RANGE_PX`], ±30° cones, plus target distance and orientation within each
    /// target's visibility radius.
    pub fn representation() -> SensorSuite {
        let r = REPRESENTATION_RANGE_PX;
        let s = |role, angle_rad| DistanceSensorSpec {
            role,
            angle_rad,
            range_px: r,
            half_cone_rad: DEFAULT_HALF_CONE_RAD,
            rays: DEFAULT_RAYS_PER_CONE,
        };
        SensorSuite {
            distance: vec![
                s(SensorRole::Front, 0.0),
                s(SensorRole::Left, PI / 2.0),
                s(SensorRole::Right, -PI / 2.0),
                s(SensorRole::Back, PI),
            ],
            target_phase: false,
            target_range: true,
        }
    }
}

/// The rover's pose in the arena frame (`world_from_rover`).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct RoverPose {
    /// Centre x, px.
    pub x_px: f32,
    /// Centre y, px.
    pub y_px: f32,
    /// Heading, rad in (−π, π], counter-clockwise from +x.
    pub heading_rad: f32,
}

/// One distance sensor's reading.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DistanceReading {
    /// Which sensor.
    pub role: SensorRole,
    /// Distance from the rover's surface to the nearest hit, saturated at `range_px`.
    pub raw_px: f32,
    /// `2·raw_px/range_px − 1`: −1 touching, +1 nothing in range.
    pub scaled: f32,
    /// The sensor's range, px.
    pub range_px: f32,
    /// Attribute (colour id) of the nearest obstacle or wall hit, `None` when nothing is in range.
    pub attribute: Option<u32>,
}

/// An angle sensor's reading (target phase or orientation).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AngleReading {
    /// Angle from the heading to the target direction, rad in (−π, π] (positive = target to the
    /// left).
    pub angle_rad: f32,
    /// `angle_rad / π`, in [−1, 1].
    pub scaled: f32,
}

/// The range-limited target distance and orientation sensors (§7.4).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TargetRangeReading {
    /// Whether an enabled target is within its visibility radius. When `false` the readings are
    /// "no target visible": distance `raw_px = visibility radius` (scaled +1), orientation 0.
    pub visible: bool,
    /// Distance from the rover's centre to the target's centre, px (saturated).
    pub distance_px: f32,
    /// `2·distance/visibility_radius − 1`, in [−1, 1].
    pub distance_scaled: f32,
    /// Orientation of the target relative to the heading.
    pub orientation: AngleReading,
}

/// Everything the rover senses at one control tick, the controller's only input.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Observation {
    /// Control ticks elapsed in the episode (0 before the first action).
    pub tick: u64,
    /// Simulated time, s.
    pub time_s: f64,
    /// The rover's pose (ground truth, for observers and traces; the chapter's controllers do
    /// not use it).
    pub pose: RoverPose,
    /// The distance sensors, in the suite's order.
    pub distance: Vec<DistanceReading>,
    /// The number of the target the target sensors refer to (the nearest enabled one).
    pub target_number: Option<u32>,
    /// Target phase (SPARK); `None` when the suite has no phase sensor or no target is enabled.
    pub target_phase: Option<AngleReading>,
    /// Target distance and orientation (representation); `None` when the suite lacks them.
    pub target_range: Option<TargetRangeReading>,
}

impl Observation {
    /// The first distance sensor with this role.
    pub fn distance_by_role(&self, role: SensorRole) -> Option<&DistanceReading> {
        self.distance.iter().find(|d| d.role == role)
    }

    /// The scaled reading of the sensor with this role, +1 ("nothing seen") when there is none.
    pub fn scaled(&self, role: SensorRole) -> f32 {
        self.distance_by_role(role).map_or(1.0, |d| d.scaled)
    }
}

/// Wrap an angle to (−π, π].
pub fn wrap_angle_rad(a: f32) -> f32 {
    if !a.is_finite() {
        return 0.0;
    }
    let mut x = a % (2.0 * PI);
    if x <= -PI {
        x += 2.0 * PI;
    } else if x > PI {
        x -= 2.0 * PI;
    }
    x
}

/// Scale a distance to [−1, 1]: `2·d/range − 1` with `d` clamped to `[0, range]`.
pub fn scale_distance(d_px: f32, range_px: f32) -> f32 {
    (2.0 * (d_px / range_px).clamp(0.0, 1.0)) - 1.0
}

/// Read one distance sensor: cast its fan from the rover's centre and keep the nearest hit.
///
/// The reading's attribute is the low 32 bits of the nearest hit collider's `user_data`. The
/// query pipeline's filter must exclude the rover itself.
pub fn read_distance_sensor(
    query: &QueryPipeline<'_>,
    centre: Vector,
    heading_rad: f32,
    rover_radius_px: f32,
    spec: &DistanceSensorSpec,
) -> DistanceReading {
    read_distance_sensor_with(
        centre,
        heading_rad,
        rover_radius_px,
        spec,
        |ray, max_toi| {
            query.cast_ray(ray, max_toi, true).map(|(handle, toi)| {
                (
                    toi,
                    query.colliders.get(handle).map(|co| co.user_data as u32),
                )
            })
        },
    )
}

/// [`read_distance_sensor`] with the ray cast done by `cast(&ray, max_toi)`: the nearest hit
/// closer than `max_toi` (the nearest hit of the fan so far, or the sensor's reach) as its
/// distance and the hit collider's attribute, or `None`. Given the answers of
/// `QueryPipeline::cast_ray`, the reading is that of [`read_distance_sensor`], bit for bit.
pub(crate) fn read_distance_sensor_with(
    centre: Vector,
    heading_rad: f32,
    rover_radius_px: f32,
    spec: &DistanceSensorSpec,
    mut cast: impl FnMut(&Ray, f32) -> Option<(f32, Option<u32>)>,
) -> DistanceReading {
    let max_toi = rover_radius_px + spec.range_px;
    let mut best = max_toi;
    let mut attribute = None;
    for ray in fan_rays(centre, heading_rad, spec) {
        if let Some((toi, hit_attribute)) = cast(&ray, best) {
            if toi < best {
                best = toi;
                attribute = hit_attribute;
            }
        }
    }
    let raw_px = (best - rover_radius_px).clamp(0.0, spec.range_px);
    DistanceReading {
        role: spec.role,
        raw_px,
        scaled: scale_distance(raw_px, spec.range_px),
        range_px: spec.range_px,
        attribute,
    }
}

/// The rays of a distance sensor's fan from `centre`: `spec.rays` (at least one) spread evenly
/// over the cone `spec.angle_rad ± spec.half_cone_rad` about the heading, one ray on its axis
/// when there is one.
pub(crate) fn fan_rays(
    centre: Vector,
    heading_rad: f32,
    spec: &DistanceSensorSpec,
) -> impl Iterator<Item = Ray> + '_ {
    let n = spec.rays.max(1);
    (0..n).map(move |i| {
        let offset = if n == 1 {
            0.0
        } else {
            -spec.half_cone_rad + 2.0 * spec.half_cone_rad * (i as f32) / ((n - 1) as f32)
        };
        let (s, c) = (heading_rad + spec.angle_rad + offset).sin_cos();
        Ray::new(centre, Vector::new(c, s))
    })
}

/// The angle from the heading to the direction `from → to`, wrapped to (−π, π].
pub fn bearing_rad(from: Vector, heading_rad: f32, to: Vector) -> f32 {
    let d = to - from;
    if d.length_squared() == 0.0 {
        return 0.0;
    }
    wrap_angle_rad(d.y.atan2(d.x) - heading_rad)
}

/// An [`AngleReading`] for an angle in radians.
pub fn angle_reading(angle_rad: f32) -> AngleReading {
    let a = wrap_angle_rad(angle_rad);
    AngleReading {
        angle_rad: a,
        scaled: (a / PI).clamp(-1.0, 1.0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_is_half_open() {
        assert!((wrap_angle_rad(PI) - PI).abs() < 1e-6);
        assert!((wrap_angle_rad(-PI) - PI).abs() < 1e-6);
        assert!((wrap_angle_rad(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-5);
        assert_eq!(wrap_angle_rad(f32::NAN), 0.0);
    }

    #[test]
    fn scaling_ends() {
        assert_eq!(scale_distance(0.0, 40.0), -1.0);
        assert_eq!(scale_distance(40.0, 40.0), 1.0);
        assert_eq!(scale_distance(100.0, 40.0), 1.0);
        assert_eq!(scale_distance(20.0, 40.0), 0.0);
    }
}
