//! Arena files: the RON schema, parsing with located errors, and validation that lists every
//! problem at once (§7.4 Fig. 7.12, §7.7 Fig. 7.19).
//!
//! Coordinates are pixels with the origin at the arena's lower-left corner, x to the right and
//! y up; angles are radians, counter-clockwise from +x. The arena is `[0, w] × [0, h]`; its four
//! border walls are implied (they sit just outside that rectangle).

mod builtins;
pub mod generate;
mod load;
mod schema;
mod shape;
mod solids;
mod suite;
mod validation;

pub use builtins::BuiltinArena;
pub use schema::{Arena, Obstacle, ObstacleShape, PointPx, Rover, Target, TargetRule, Wall};
pub use suite::SensorSuiteSpec;
