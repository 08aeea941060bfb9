//! The Rapier2d arena world: arenas, the wheeled rover, its sensors (§7.4, §7.7).
//!
//! - [`Arena`]: the RON arena schema, parsing with file/line/column errors, validation.
//! - [`World`]: the Rapier world; [`World::step`] executes one [`Command`] and returns a
//!   [`StepOutcome`].
//! - [`Observation`]: what the sensors report each tick, the controllers' only input.
//!
//! Randomness: every random concern draws from its own ChaCha8 stream of the run's seed
//! ([`rng_stream`]), so adding a random feature does not change the others' draws.

use std::path::PathBuf;

mod arena;
mod command;
pub mod noise;
mod sensors;
mod world;

pub use arena::{
    Arena, BuiltinArena, Obstacle, ObstacleShape, PointPx, Rover, SensorSuiteSpec, Target,
    TargetRule, Wall,
};
pub use command::Command;
pub use sensors::{
    angle_reading, bearing_rad, read_distance_sensor, scale_distance, wrap_angle_rad, AngleReading,
    DistanceReading, DistanceSensorSpec, Observation, RoverPose, SensorRole, SensorSuite,
    TargetRangeReading, DEFAULT_HALF_CONE_RAD, DEFAULT_RAYS_PER_CONE, REPRESENTATION_RANGE_PX,
};
pub use world::{
    CollisionCount, ContactResponse, StepOutcome, StopCast, TargetState, World, WorldParams,
    MAX_SUBSTEPS,
};

pub use crate::rng::{rng_stream, STREAM_CNN_INIT, STREAM_CONTROLLER, STREAM_TARGETS};
// Sensor noise and generated arenas.
pub use crate::rng::STREAM_ARENA_LAYOUT;
pub use arena::generate::{self, ArenaKind, GenerateParams};
pub use noise::NoiseSpec;

/// An arena file that cannot be read, does not parse, or makes no sense.
#[derive(Debug, thiserror::Error)]
pub enum ArenaError {
    /// The file cannot be read (missing, unreadable); `hint` names the built-in arena a
    /// missing `arenas/NAME.ron` was probably meant to be (empty otherwise).
    #[error("cannot read arena {path}: {source}{hint}")]
    Read {
        path: PathBuf,
        #[source]
        source: std::io::Error,
        hint: String,
    },
    /// The RON does not parse into the schema.
    #[error("{file}:{line}:{column}: {message}")]
    Parse {
        file: String,
        line: usize,
        column: usize,
        message: String,
    },
    /// The arena parses but makes no sense; every problem found is listed.
    #[error("arena {file} is invalid ({} problem{}):\n  - {}", problems.len(), if problems.len() == 1 { "" } else { "s" }, problems.join("\n  - "))]
    Invalid { file: String, problems: Vec<String> },
}
