//! What a recording holds, as plain data: the topic names, frame ids and metadata names, the
//! arena scene drawn once, the frame of each control tick, the marks of targets and the run's
//! metadata. Every other part of `record` (the writer, the live server, the reader and the
//! episode observer) speaks in these types; this module uses none of them.

use std::collections::BTreeMap;

use serde::Serialize;

use crate::error::Error;

pub use crate::control::{EventKind, PatternFrame};

/// The name of the MCAP metadata record holding [`RunMetadata`].
pub const METADATA_NAME: &str = "spark-rover";

/// The metadata record a recording stopped by SIGINT or SIGTERM ends with.
pub const INTERRUPTED_METADATA: &str = "spark-rover.interrupted";

/// Topic names, shared by the recorder, `inspect`, the tests and the Foxglove layout.
pub mod topics {
    /// The arena scene (`foxglove.SceneUpdate`).
    pub const ARENA: &str = "/arena";
    /// The `world` → `rover` transform (`foxglove.FrameTransform`).
    pub const TF: &str = "/tf";
    /// The rover body and heading (`foxglove.SceneUpdate`, frame `rover`).
    pub const ROVER: &str = "/rover";
    /// The rover's path (`foxglove.SceneUpdate`, frame `world`).
    pub const TRAJECTORY: &str = "/rover/trajectory";
    /// The distance sensors' rays (`foxglove.SceneUpdate`, frame `rover`).
    pub const RAYS: &str = "/sensors/rays";
    /// The sensor readings (JSON).
    pub const READINGS: &str = "/sensors/readings";
    /// The first-layer pattern (`foxglove.RawImage`).
    pub const PATTERN: &str = "/perception/pattern";
    /// The controller's scalars (JSON).
    pub const SCALARS: &str = "/controller/scalars";
    /// Events (`foxglove.Log`).
    pub const EVENTS: &str = "/events";
    /// The first-layer pattern as a grid of cubes beside the arena (`foxglove.SceneUpdate`).
    pub const GRID: &str = "/perception/grid";
    /// Every topic, in the order the recorder creates their channels.
    pub const ALL: [&str; 10] = [
        ARENA, ROVER, TF, TRAJECTORY, RAYS, READINGS, PATTERN, SCALARS, EVENTS, GRID,
    ];
}

/// The frame ids used in the scene.
pub mod frames {
    /// The arena's fixed frame (pixels, y up as in the arena file).
    pub const WORLD: &str = "world";
    /// The rover's body frame (x forward).
    pub const ROVER: &str = "rover";
}

/// A 2-D pose in the world frame.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Pose2 {
    /// Position x, pixels.
    pub x_px: f64,
    /// Position y, pixels.
    pub y_px: f64,
    /// Heading (x axis of the body), radians, counter-clockwise from world x.
    pub angle_rad: f64,
}

/// A wall as the recording draws it (a segment in world pixels; `sim::Wall` is the arena file's).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WallMark {
    /// One end, world pixels.
    pub from_px: (f64, f64),
    /// The other end, world pixels.
    pub to_px: (f64, f64),
    /// Thickness, pixels.
    pub thickness_px: f64,
}

/// The geometry of an obstacle in its own frame (centred on its pose).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub enum ShapeKind {
    /// An axis-aligned rectangle in the obstacle frame.
    Rect {
        /// Width along the obstacle's x, pixels.
        width_px: f64,
        /// Height along the obstacle's y, pixels.
        height_px: f64,
    },
    /// A disc.
    Circle {
        /// Radius, pixels.
        radius_px: f64,
    },
    /// A closed polygon; vertices in the obstacle frame, pixels. Drawn as an outline.
    Polygon {
        /// The vertices, pixels.
        points_px: Vec<(f64, f64)>,
    },
}

/// An obstacle: geometry, pose and attribute (the attribute picks its colour).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Shape {
    /// Geometry in the obstacle frame.
    pub kind: ShapeKind,
    /// Pose of the obstacle frame in the world.
    pub pose: Pose2,
    /// The obstacle's attribute (colour class).
    pub attribute: u32,
}

/// A drawn target's state, which picks its colour (`sim::TargetState` is the world's live target).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum TargetMarkState {
    /// Can be reached now.
    Active,
    /// Not reachable at the moment.
    Disabled,
    /// Already reached.
    Reached,
}

/// A target as drawn in the scene.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TargetMark {
    /// The target's number, drawn as text.
    pub number: u32,
    /// Centre x, world pixels.
    pub x_px: f64,
    /// Centre y, world pixels.
    pub y_px: f64,
    /// Reach radius, pixels (filled disc).
    pub reach_radius_px: f64,
    /// Visibility radius, pixels (faint disc).
    pub visibility_radius_px: f64,
    /// Current state.
    pub state: TargetMarkState,
}

/// The static arena plus the initial targets.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct ArenaScene {
    /// Arena size (width, height), pixels; the floor is drawn from (0, 0) to this corner.
    pub size_px: (f64, f64),
    /// The walls.
    pub walls: Vec<WallMark>,
    /// The obstacles.
    pub obstacles: Vec<Shape>,
    /// The targets at the start of the episode.
    pub targets: Vec<TargetMark>,
}

/// One distance-sensor ray, in the world frame. It is drawn from `origin_px` to
/// `start_px + length_px` along `angle_rad`, coloured by `length_px / range_px`.
///
/// Rays of one tick that start at the same point (the rover's sensors cast them from its
/// centre) share that point in the recording.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Ray {
    /// Start point, world pixels.
    pub origin_px: (f64, f64),
    /// Direction, world radians.
    pub angle_rad: f64,
    /// Where along the ray, from `origin_px`, the measured length starts, pixels: the rover's
    /// radius for a ray cast from its centre whose length is measured from its surface, 0 for
    /// a ray measured from its origin.
    pub start_px: f64,
    /// Measured length (to the hit, or the range when nothing was hit), pixels.
    pub length_px: f64,
    /// The sensor's maximum range, pixels.
    pub range_px: f64,
    /// Whether the ray hit something.
    pub hit: bool,
}

/// One sensor reading.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SensorReading {
    /// The sensor's name (used as a JSON key).
    pub name: String,
    /// The raw distance, pixels.
    pub raw_px: f64,
    /// The scaled value the controller sees, in [−1, 1].
    pub scaled: f64,
}

/// An event of one tick.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Event {
    /// What happened.
    pub kind: EventKind,
    /// A human-readable line.
    pub message: String,
}

/// Everything recorded for one control tick.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct TickFrame {
    /// The tick index.
    pub tick: u64,
    /// Simulated time, seconds (≥ 0, never decreasing); becomes the MCAP log time.
    pub time_s: f64,
    /// The rover's pose.
    pub pose: Pose2,
    /// The rover's body radius, pixels.
    pub rover_radius_px: f64,
    /// The distance sensors' rays.
    pub rays: Vec<Ray>,
    /// The sensor readings.
    pub sensors: Vec<SensorReading>,
    /// The perception's pattern, if the controller has one.
    pub pattern: Option<PatternFrame>,
    /// The controller's scalars (rf, drf, a_q, k_o, k_a, k_p, turn_rad, step_px, collisions, …).
    pub scalars: BTreeMap<String, f64>,
    /// The events of this tick.
    pub events: Vec<Event>,
    /// The new target marks when any target changed state during this tick.
    pub targets_changed: Option<Vec<TargetMark>>,
}

/// What the metadata record holds.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct RunMetadata {
    /// The arena file or name.
    pub arena: String,
    /// The controller's name.
    pub controller: String,
    /// The run's seed.
    pub seed: u64,
    /// The spark-rover version.
    pub version: String,
    /// Any other parameters, written as `param.KEY`.
    pub parameters: BTreeMap<String, String>,
}

impl RunMetadata {
    /// The flat key–value map written to the MCAP metadata record.
    pub fn to_map(&self) -> BTreeMap<String, String> {
        let mut map = BTreeMap::new();
        map.insert("arena".to_string(), self.arena.clone());
        map.insert("controller".to_string(), self.controller.clone());
        map.insert("seed".to_string(), self.seed.to_string());
        map.insert("version".to_string(), self.version.clone());
        for (key, value) in &self.parameters {
            map.insert(format!("param.{key}"), value.clone());
        }
        map
    }
}

/// A recording's failure to encode or write, as the crate's error.
pub(crate) fn record_error(e: impl std::fmt::Display) -> Error {
    Error::Record(e.to_string())
}
