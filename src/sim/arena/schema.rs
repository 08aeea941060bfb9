//! The arena file's schema: every RON key, its unit and its default.

use serde::{Deserialize, Serialize};

use super::suite::SensorSuiteSpec;

/// A point or size in pixels, written `(x, y)` in RON.
pub type PointPx = (f32, f32);

/// A whole arena file. Field docs give the RON key, unit and default.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Arena {
    /// A display name; defaults to the file stem (or the name given to `from_ron_str`).
    #[serde(default)]
    pub name: String,
    /// Width and height of the arena, px (the chapter's arenas are 300 × 300).
    pub size_px: PointPx,
    /// Attribute of the border walls (the colour id the distance sensors report when they hit
    /// them, which the memory block keeps); default 0.
    #[serde(default)]
    pub wall_attribute: u32,
    /// Thickness of the implied border walls, px, placed outside the arena; default 20.
    #[serde(default = "default_border_thickness_px")]
    pub border_thickness_px: f32,
    /// Extra wall segments inside the arena.
    #[serde(default)]
    pub walls: Vec<Wall>,
    /// Obstacles: rectangles, circles and convex polygons, each with an attribute.
    #[serde(default)]
    pub obstacles: Vec<Obstacle>,
    /// Target positions, each with a number unique in the arena.
    pub targets: Vec<Target>,
    /// The rover's start pose and body radius.
    pub rover: Rover,
    /// What happens when a target is reached.
    pub target_rule: TargetRule,
    /// The rover's sensor suite: a preset with optional overrides.
    #[serde(default)]
    pub sensors: SensorSuiteSpec,
    /// Sensor and actuation noise (`sim::noise`): `noise: (range_sigma: 0.05, dropout: 0.01,
    /// turn_sigma: 0.05, step_sigma: 0.05)`, every field optional; default none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub noise: Option<crate::sim::noise::NoiseSpec>,
}

fn default_border_thickness_px() -> f32 {
    20.0
}

/// A wall segment: a rectangle of `thickness_px` around the segment `from_px`–`to_px`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Wall {
    /// One end, px.
    pub from_px: PointPx,
    /// The other end, px.
    pub to_px: PointPx,
    /// Thickness, px; default 4.
    #[serde(default = "default_wall_thickness_px")]
    pub thickness_px: f32,
    /// Attribute; defaults to the arena's `wall_attribute`.
    #[serde(default)]
    pub attribute: Option<u32>,
}

fn default_wall_thickness_px() -> f32 {
    4.0
}

/// An obstacle: a shape and its attribute (colour id seen by the distance sensors).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Obstacle {
    /// The obstacle's shape and placement.
    pub shape: ObstacleShape,
    /// Colour id reported by the distance sensors that hit it.
    pub attribute: u32,
}

/// The shape of an obstacle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum ObstacleShape {
    /// A rectangle centred on `center_px`, `half_extents_px` (half width, half height), rotated
    /// by `angle_rad` (default 0).
    Rect {
        center_px: PointPx,
        half_extents_px: PointPx,
        #[serde(default)]
        angle_rad: f32,
    },
    /// A disc.
    Circle { center_px: PointPx, radius_px: f32 },
    /// A convex polygon given by its vertices in order (either winding), px.
    Polygon { points_px: Vec<PointPx> },
}

/// A target position.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Target {
    /// The target's number (the chapter's numbered positions, Fig. 7.19b); unique.
    pub number: u32,
    /// Centre, px.
    pub position_px: PointPx,
    /// The target is reached when the rover's centre is within this distance, px; default 10.
    #[serde(default = "default_reach_radius_px")]
    pub reach_radius_px: f32,
    /// The representation rover's target sensors see it within this distance, px (Fig. 7.12a);
    /// default 80.
    #[serde(default = "default_visibility_radius_px")]
    pub visibility_radius_px: f32,
}

fn default_reach_radius_px() -> f32 {
    10.0
}

fn default_visibility_radius_px() -> f32 {
    80.0
}

/// The rover's start pose and size.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Rover {
    /// Start position of the centre, px.
    pub position_px: PointPx,
    /// Start heading, rad (counter-clockwise from +x); default 0.
    #[serde(default)]
    pub heading_rad: f32,
    /// Body radius, px; default 5.
    #[serde(default = "default_rover_radius_px")]
    pub radius_px: f32,
}

fn default_rover_radius_px() -> f32 {
    5.0
}

/// What happens to targets when one is reached.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum TargetRule {
    /// All targets are enabled; a reached target is disabled (neither sensed nor reachable)
    /// until another one is reached (§7.4).
    DisabledUntilAnotherReached,
    /// One target, the first listed, is active; when reached it reappears at a random free
    /// place (§7.7 learning).
    ReappearRandomFree,
    /// Targets are active one at a time in increasing number; after the last the sequence
    /// starts again (§7.7 testing, Fig. 7.19b).
    NumberedSequence,
}

/// Whether both coordinates of a point are finite.
pub(super) fn finite2(p: PointPx) -> bool {
    p.0.is_finite() && p.1.is_finite()
}
