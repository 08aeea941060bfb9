//! The observer's compact ticks: [`RawTick`], what the episode's thread copies of a tick, and
//! [`FrameBuilder`], which turns them into [`TickFrame`]s on the writer's side.

use crate::control::{SparkParams, Telemetry};
use crate::perception::{drf, reward_spark, SparkRewardGains};
use crate::record::schema::{Event, EventKind, Pose2, Ray, SensorReading, TargetMark, TickFrame};
use crate::sim::{DistanceSensorSpec, RoverPose, SensorRole};

/// One tick as the episode's thread copies it: what [`FrameBuilder`] needs to build the
/// [`TickFrame`] on the writer's side, so the episode does not pay for the frame's strings,
/// rays and maps. Filled again in place when the writer hands it back.
#[derive(Debug, Default)]
pub(crate) struct RawTick {
    pub(crate) tick: u64,
    pub(crate) time_s: f64,
    /// The pose after the tick.
    pub(crate) pose: RoverPose,
    /// The pose the observation was taken at (the start of the tick).
    pub(crate) seen: RoverPose,
    /// Raw and scaled reading of each distance sensor, in the suite's order.
    pub(crate) distance: Vec<(f32, f32)>,
    /// The target phase reading: angle and scaled value.
    pub(crate) phase: Option<(f32, f32)>,
    pub(crate) telemetry: Telemetry,
    pub(crate) turn_rad: f32,
    pub(crate) step_px: f32,
    pub(crate) collisions_total: u64,
    /// Collisions this tick as the world counts them (an action in contact, or contact starts).
    pub(crate) collisions_counted: u32,
    pub(crate) target_reached: Option<u32>,
    pub(crate) targets_changed: Option<Vec<TargetMark>>,
}

/// The static part of the frames (sensor layout, rover radius) and the running values
/// (targets so far, the last turn and reward): turns [`RawTick`]s into [`TickFrame`]s, in
/// order, on the writer's side.
#[derive(Debug)]
pub(crate) struct FrameBuilder {
    radius_px: f64,
    sensors: Vec<DistanceSensorSpec>,
    pub(crate) targets_so_far: u64,
    /// The controller's scalar names of the last frame, in order.
    scalar_names: Vec<&'static str>,
    /// The gains of the reward computed for controllers that compute none.
    gains: SparkRewardGains,
    /// The last tick's turn, rad.
    previous_turn_rad: f32,
    /// The last tick's `rf`.
    previous_rf: Option<f64>,
}

impl FrameBuilder {
    /// The builder of a rover of `radius_px` with these distance sensors.
    pub(crate) fn new(radius_px: f64, sensors: Vec<DistanceSensorSpec>) -> Self {
        Self {
            radius_px,
            sensors,
            targets_so_far: 0,
            scalar_names: Vec::new(),
            gains: SparkParams::default().reward,
            previous_turn_rad: 0.0,
            previous_rf: None,
        }
    }

    /// SPARK's reward (7.17) of the tick's readings with the default gains, after the last
    /// tick's turn, as [`crate::control::SparkController`] computes it when it acts: the
    /// `rf` of controllers that compute no reward (basic, random), so that their recordings
    /// plot what SPARK would have been rewarded with.
    pub(crate) fn spark_reward(&self, raw: &RawTick) -> f64 {
        let scaled = |role: SensorRole| {
            self.sensors
                .iter()
                .zip(&raw.distance)
                .find(|(spec, _)| spec.role == role)
                .map_or(1.0, |(_, &(_, scaled))| scaled)
        };
        reward_spark(
            f64::from(self.previous_turn_rad),
            f64::from(scaled(SensorRole::Front)),
            f64::from(scaled(SensorRole::Left)),
            f64::from(scaled(SensorRole::Right)),
            f64::from(raw.phase.map_or(0.0, |(_, scaled)| scaled)),
            &self.gains,
        )
    }

    /// The frame of `raw`, written into `frame` (whose allocations are reused where they
    /// can be; the result is the same as a fresh frame).
    pub(crate) fn build(&mut self, raw: &RawTick, frame: &mut TickFrame) {
        let (x, y, heading) = (
            raw.pose.x_px as f64,
            raw.pose.y_px as f64,
            raw.pose.heading_rad as f64,
        );
        let radius = self.radius_px;
        // The observation the controller acted on was taken at the start of the tick; the
        // rays are drawn from the pose it was taken at.
        let (sx, sy, sh) = (
            raw.seen.x_px as f64,
            raw.seen.y_px as f64,
            raw.seen.heading_rad as f64,
        );
        frame.rays.clear();
        let mut n_sensors = 0;
        let mut reading = |name: &str, raw_px: f64, scaled: f64| {
            match frame.sensors.get_mut(n_sensors) {
                Some(s) => {
                    if s.name != name {
                        s.name.clear();
                        s.name.push_str(name);
                    }
                    (s.raw_px, s.scaled) = (raw_px, scaled);
                }
                None => frame.sensors.push(SensorReading {
                    name: name.to_string(),
                    raw_px,
                    scaled,
                }),
            }
            n_sensors += 1;
        };
        for (spec, &(raw_px, scaled)) in self.sensors.iter().zip(&raw.distance) {
            let n = spec.rays.max(1);
            for k in 0..n {
                let f = if n == 1 {
                    0.5
                } else {
                    k as f64 / (n - 1) as f64
                };
                let a = sh + spec.angle_rad as f64 + (2.0 * f - 1.0) * spec.half_cone_rad as f64;
                // Cast from the centre, measured from the surface (`sim::sensors`).
                frame.rays.push(Ray {
                    origin_px: (sx, sy),
                    angle_rad: a,
                    start_px: radius,
                    length_px: raw_px as f64,
                    range_px: spec.range_px as f64,
                    hit: raw_px < spec.range_px,
                });
            }
            reading(spec.role.name(), raw_px as f64, scaled as f64);
        }
        if let Some((angle_rad, scaled)) = raw.phase {
            reading("phase", angle_rad as f64, scaled as f64);
        }
        frame.sensors.truncate(n_sensors);
        // The scalars: the controller's (a later duplicate wins), then the episode's own. The
        // map keeps its keys from tick to tick: only the values are written while the names
        // stay the same.
        let scalars = &mut frame.scalars;
        let same_names = raw.telemetry.scalars.len() == self.scalar_names.len()
            && raw
                .telemetry
                .scalars
                .iter()
                .zip(&self.scalar_names)
                .all(|((k, _), last)| k == last);
        if !same_names {
            scalars.clear();
            self.scalar_names.clear();
            self.scalar_names
                .extend(raw.telemetry.scalars.iter().map(|(k, _)| *k));
        }
        let episode = [
            ("turn_rad", raw.turn_rad as f64),
            ("step_px", raw.step_px as f64),
            ("collisions", raw.collisions_total as f64),
        ];
        let supplied = |name: &str| {
            raw.telemetry
                .scalars
                .iter()
                .rev()
                .find(|(k, _)| *k == name)
                .map(|&(_, v)| v)
        };
        // The reward and its change for every controller: its own, or SPARK's (7.17)
        // computed here, and DRF (7.18) from the recorded RF when the controller gives none.
        let rf = supplied("rf").unwrap_or_else(|| self.spark_reward(raw));
        let d = supplied("drf").unwrap_or_else(|| drf(rf, self.previous_rf));
        self.previous_rf = Some(rf);
        self.previous_turn_rad = raw.turn_rad;
        let reward = [("rf", rf), ("drf", d)];
        for &(k, v) in raw.telemetry.scalars.iter().chain(&episode).chain(&reward) {
            match scalars.get_mut(k) {
                Some(slot) => *slot = v,
                None => {
                    scalars.insert(k.to_string(), v);
                }
            }
        }
        frame.events.clear();
        frame
            .events
            .extend(raw.telemetry.events.iter().map(|(kind, message)| Event {
                kind: *kind,
                message: message.clone(),
            }));
        for _ in 0..raw.collisions_counted {
            frame.events.push(Event {
                kind: EventKind::Collision,
                message: format!("collision at ({x:.1}, {y:.1})"),
            });
        }
        if let Some(n) = raw.target_reached {
            self.targets_so_far += 1;
            frame.events.push(Event {
                kind: EventKind::TargetReached,
                message: format!("target {n} reached"),
            });
        }
        frame.targets_changed.clone_from(&raw.targets_changed);
        match frame.scalars.get_mut("targets") {
            Some(slot) => *slot = self.targets_so_far as f64,
            None => {
                frame
                    .scalars
                    .insert("targets".into(), self.targets_so_far as f64);
            }
        }
        frame.tick = raw.tick;
        frame.time_s = raw.time_s;
        frame.pose = Pose2 {
            x_px: x,
            y_px: y,
            angle_rad: heading,
        };
        frame.rover_radius_px = radius;
        match (&raw.telemetry.pattern, &mut frame.pattern) {
            (None, p) => *p = None,
            (Some(src), Some(p)) => p.clone_from(src),
            (Some(src), p) => *p = Some(src.clone()),
        }
    }
}
