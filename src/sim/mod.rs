//! The Rapier2d arena world: arenas, the wheeled rover, its sensors (§7.4, §7.7; SPEC §6–§8).
//!
//! - [`Arena`]: the RON arena schema, parsing with file/line/column errors, validation.
//! - [`World`]: the Rapier world; [`World::step`] executes one [`Command`] and returns a
//!   [`StepOutcome`].
//! - [`Observation`]: what the sensors report each tick, the controllers' only input.
//!
//! Randomness: every random concern draws from its own ChaCha8 stream of the run's seed
//! ([`rng_stream`]), so adding a random feature does not change the others' draws.

use std::path::PathBuf;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

mod arena;
mod sensors;
mod world;

pub use arena::{
    Arena, Obstacle, ObstacleShape, PointPx, Rover, SensorSuiteSpec, Target, TargetRule, Wall,
};
pub use sensors::{
    angle_reading, bearing_rad, read_distance_sensor, scale_distance, wrap_angle_rad, AngleReading,
    DistanceReading, DistanceSensorSpec, Observation, RoverPose, SensorRole, SensorSuite,
    TargetRangeReading, DEFAULT_HALF_CONE_RAD, DEFAULT_RAYS_PER_CONE, REPRESENTATION_RANGE_PX,
};
pub use world::{
    CollisionCount, Command, ContactResponse, StepOutcome, TargetState, World, WorldParams,
    MAX_SUBSTEPS,
};

/// ChaCha8 stream of the world's target placement (`ReappearRandomFree`).
pub const STREAM_TARGETS: u64 = 1;
/// ChaCha8 stream of a controller's own randomness (modulation draws, exploration).
pub const STREAM_CONTROLLER: u64 = 2;
/// ChaCha8 stream of the RD-CNN's initial second-layer state.
pub const STREAM_CNN_INIT: u64 = 3;

/// The ChaCha8 generator for one concern: key from `seed`, stream number `stream`
/// (`ChaCha8Rng::seed_from_u64(seed)` then `set_stream(stream)`; rand_chacha 0.9).
pub fn rng_stream(seed: u64, stream: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(stream);
    rng
}

/// An arena file that cannot be read, does not parse, or makes no sense.
#[derive(Debug, thiserror::Error)]
pub enum ArenaError {
    /// The file cannot be read (missing, unreadable).
    #[error("cannot read arena {path}: {source}")]
    Read {
        path: PathBuf,
        #[source]
        source: std::io::Error,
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
