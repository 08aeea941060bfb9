//! Arena files: the RON schema, parsing with located errors, and validation that lists every
//! problem at once (§7.4 Fig. 7.12, §7.7 Fig. 7.19; SPEC §6–§8).
//!
//! Coordinates are pixels with the origin at the arena's lower-left corner, x to the right and
//! y up; angles are radians, counter-clockwise from +x. The arena is `[0, w] × [0, h]`; its four
//! border walls are implied (they sit just outside that rectangle).

use std::path::Path;

use rapier2d::math::{Pose, Vector};
use rapier2d::parry::shape::SharedShape;
use serde::{Deserialize, Serialize};

use super::ArenaError;

pub mod generate;
mod shape;
mod suite;

pub use suite::SensorSuiteSpec;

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
    /// Attribute (colour id for the memory block, SPEC §5) of the border walls; default 0.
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
    pub noise: Option<super::noise::NoiseSpec>,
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
    /// Colour id reported by the distance sensors that hit it (SPEC §5).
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

/// The arenas shipped in `arenas/`, built into the binary.
const BUILTIN_ARENAS: &[(&str, &str)] = &[
    (
        "representation-learning",
        include_str!("../../arenas/representation-learning.ron"),
    ),
    (
        "representation-unknown",
        include_str!("../../arenas/representation-unknown.ron"),
    ),
    (
        "representation-unknown-central",
        include_str!("../../arenas/representation-unknown-central.ron"),
    ),
    (
        "representation-unknown-pockets",
        include_str!("../../arenas/representation-unknown-pockets.ron"),
    ),
    (
        "spark-learning",
        include_str!("../../arenas/spark-learning.ron"),
    ),
    (
        "spark-testing",
        include_str!("../../arenas/spark-testing.ron"),
    ),
    (
        "spark-testing-b",
        include_str!("../../arenas/spark-testing-b.ron"),
    ),
];

/// A shipped arena, built into the binary: its name (the file stem in `arenas/`) and its RON
/// text as shipped, comments included (`spark-rover arenas` lists them).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BuiltinArena {
    /// The file stem: `arenas/NAME.ron` loads it from any folder.
    pub name: &'static str,
    /// The file's text.
    pub text: &'static str,
}

impl BuiltinArena {
    /// Every shipped arena, in name order.
    pub fn all() -> Vec<BuiltinArena> {
        let mut all: Vec<BuiltinArena> = BUILTIN_ARENAS
            .iter()
            .map(|&(name, text)| BuiltinArena { name, text })
            .collect();
        all.sort_by_key(|a| a.name);
        all
    }

    /// The shipped arena called `name` (its file stem).
    pub fn find(name: &str) -> Option<BuiltinArena> {
        Self::all().into_iter().find(|a| a.name == name)
    }

    /// The file's leading `//` comment, its lines joined by spaces.
    pub fn comment(&self) -> String {
        self.text
            .lines()
            .map_while(|l| l.trim_start().strip_prefix("//"))
            .map(str::trim)
            .collect::<Vec<_>>()
            .join(" ")
    }

    /// What the arena is for: the leading comment's first clause (up to its first `:` or
    /// sentence end outside parentheses; "Fig. 7.12" is no end), else the arena's name.
    pub fn summary(&self) -> String {
        let comment = self.comment();
        let mut end = comment.len();
        let bytes = comment.as_bytes();
        let mut depth = 0usize;
        for (i, c) in comment.char_indices() {
            match c {
                '(' => depth += 1,
                ')' => depth = depth.saturating_sub(1),
                _ => {}
            }
            let next_blank = bytes.get(i + 1).is_none_or(|b| b.is_ascii_whitespace());
            let abbreviation = c == '.'
                && ["Fig", "Figs", "e.g", "i.e", "cf"]
                    .iter()
                    .any(|a| comment[..i].ends_with(a));
            if depth == 0 && (c == ':' || c == '.') && next_blank && !abbreviation {
                end = i;
                break;
            }
        }
        let summary = comment[..end].trim();
        if summary.is_empty() {
            self.name.to_string()
        } else {
            summary.to_string()
        }
    }

    /// The arena, parsed and validated.
    pub fn arena(&self) -> Result<Arena, ArenaError> {
        Arena::from_ron_str(self.text, &format!("arenas/{}.ron", self.name))
    }
}

/// The built-in copy of `path` when it names a shipped arena as `arenas/NAME.ron`.
fn builtin_arena(path: &Path) -> Option<&'static str> {
    let mut parts = path.components();
    let (dir, file) = (parts.next()?, parts.next()?);
    if parts.next().is_some() || dir.as_os_str() != "arenas" {
        return None;
    }
    let name = Path::new(file.as_os_str()).file_stem()?.to_str()?;
    if Path::new(file.as_os_str()).extension()? != "ron" {
        return None;
    }
    BUILTIN_ARENAS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, text)| *text)
}

impl Arena {
    /// Read, parse and validate an arena file.
    pub fn load(path: impl AsRef<Path>) -> Result<Arena, ArenaError> {
        let path = path.as_ref();
        let text = match crate::input::read_text(path) {
            Ok(text) => text,
            // A shipped arena named as in the checkout (`arenas/NAME.ron`, the commands'
            // defaults) is built in, so an installed binary runs from any folder.
            Err(source) => match builtin_arena(path) {
                Some(text) if source.kind() == std::io::ErrorKind::NotFound => text.to_string(),
                _ => {
                    return Err(ArenaError::Read {
                        path: path.to_path_buf(),
                        source,
                    })
                }
            },
        };
        let stem = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        let mut arena = Self::parse(&text, &path.display().to_string())?;
        if arena.name.is_empty() {
            arena.name = stem;
        }
        arena.validate(&path.display().to_string())?;
        Ok(arena)
    }

    /// The built-in copy of a shipped arena named as in the checkout, `arenas/NAME.ron`
    /// (`None` for any other path), parsed and validated.
    pub fn builtin(path: &Path) -> Option<Result<Arena, ArenaError>> {
        builtin_arena(path).map(|text| Self::from_ron_str(text, &path.display().to_string()))
    }

    /// Parse and validate an arena from RON text; `name` names it in errors and is its
    /// default `name`.
    pub fn from_ron_str(text: &str, name: &str) -> Result<Arena, ArenaError> {
        let mut arena = Self::parse(text, name)?;
        if arena.name.is_empty() {
            arena.name = name.to_string();
        }
        arena.validate(name)?;
        Ok(arena)
    }

    fn parse(text: &str, file: &str) -> Result<Arena, ArenaError> {
        // IMPLICIT_SOME: optional fields take a bare value (`attribute: 3`, not `Some(3)`).
        ron::Options::default()
            .with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME)
            .from_str::<Arena>(text)
            .map_err(|e| ArenaError::Parse {
                file: file.to_string(),
                line: e.span.start.line,
                column: e.span.start.col,
                message: e.code.to_string(),
            })
    }

    /// Check that the arena makes sense, collecting every problem into one error.
    pub fn validate(&self, file: &str) -> Result<(), ArenaError> {
        let problems = self.problems();
        if problems.is_empty() {
            Ok(())
        } else {
            Err(ArenaError::Invalid {
                file: file.to_string(),
                problems,
            })
        }
    }

    /// Every coordinate and size of the arena's geometry, with where it is.
    fn magnitudes(&self) -> Vec<(String, f32)> {
        let mut m = vec![
            ("size_px".to_string(), self.size_px.0),
            ("size_px".to_string(), self.size_px.1),
            ("border_thickness_px".to_string(), self.border_thickness_px),
        ];
        let mut pt = |at: String, p: PointPx| {
            m.push((at.clone(), p.0));
            m.push((at, p.1));
        };
        for (i, wall) in self.walls.iter().enumerate() {
            pt(format!("walls[{i}].from_px"), wall.from_px);
            pt(format!("walls[{i}].to_px"), wall.to_px);
        }
        for (i, o) in self.obstacles.iter().enumerate() {
            match &o.shape {
                ObstacleShape::Rect {
                    center_px,
                    half_extents_px,
                    ..
                } => {
                    pt(format!("obstacles[{i}].center_px"), *center_px);
                    pt(format!("obstacles[{i}].half_extents_px"), *half_extents_px);
                }
                ObstacleShape::Circle {
                    center_px,
                    radius_px,
                } => {
                    pt(format!("obstacles[{i}].center_px"), *center_px);
                    pt(format!("obstacles[{i}].radius_px"), (*radius_px, 0.0));
                }
                ObstacleShape::Polygon { points_px } => {
                    for (k, q) in points_px.iter().enumerate() {
                        pt(format!("obstacles[{i}].points_px[{k}]"), *q);
                    }
                }
            }
        }
        for (i, wall) in self.walls.iter().enumerate() {
            m.push((format!("walls[{i}].thickness_px"), wall.thickness_px));
        }
        m
    }

    /// Every problem found in the arena (empty when it is valid).
    pub fn problems(&self) -> Vec<String> {
        let mut p = Vec::new();
        // Counts first: above a limit nothing else is measured (the measures are quadratic).
        for (what, n, limit) in [
            ("walls", self.walls.len(), MAX_WALLS),
            ("obstacles", self.obstacles.len(), MAX_OBSTACLES),
            ("targets", self.targets.len(), MAX_TARGETS),
        ] {
            if n > limit {
                p.push(format!("{what}: {n} of them, above the limit of {limit}"));
            }
        }
        if let Some(list) = &self.sensors.distance_sensors {
            if list.len() > MAX_DISTANCE_SENSORS {
                p.push(format!(
                    "sensors.distance_sensors: {} of them, above the limit of {MAX_DISTANCE_SENSORS}",
                    list.len()
                ));
            }
        }
        if !p.is_empty() {
            return p;
        }
        for (at, v) in self.magnitudes() {
            if v.is_finite() && v.abs() > MAX_COORDINATE_PX {
                p.push(format!(
                    "{at}: {v} px is beyond ±{MAX_COORDINATE_PX} px, where f32 coordinates no \
                     longer resolve the 0.1 px a step needs"
                ));
            }
        }
        let (w, h) = self.size_px;
        let size_ok = w.is_finite() && h.is_finite() && w > 0.0 && h > 0.0;
        if !size_ok {
            p.push(format!("size_px must be finite and > 0, got ({w}, {h})"));
        }
        if !(self.border_thickness_px.is_finite() && self.border_thickness_px > 0.0) {
            p.push(format!(
                "border_thickness_px must be > 0, got {}",
                self.border_thickness_px
            ));
        }
        let inside = |pt: PointPx, margin: f32| {
            size_ok && pt.0 >= margin && pt.0 <= w - margin && pt.1 >= margin && pt.1 <= h - margin
        };
        for (i, wall) in self.walls.iter().enumerate() {
            if !finite2(wall.from_px) || !finite2(wall.to_px) {
                p.push(format!("walls[{i}]: coordinates must be finite"));
            } else if wall.from_px == wall.to_px {
                p.push(format!("walls[{i}]: from_px and to_px are the same point"));
            }
            if !(wall.thickness_px.is_finite() && wall.thickness_px > 0.0) {
                p.push(format!(
                    "walls[{i}]: thickness_px must be > 0, got {}",
                    wall.thickness_px
                ));
            }
        }
        for (i, o) in self.obstacles.iter().enumerate() {
            for msg in o.shape.problems() {
                p.push(format!("obstacles[{i}]: {msg}"));
            }
        }
        let solids = self.solid_shapes();
        // Distance from a point to the nearest wall or obstacle (0 inside one).
        let clearance = |pt: PointPx| -> f32 {
            let v = Vector::new(pt.0, pt.1);
            solids
                .iter()
                .map(|(pose, shape)| shape.distance_to_point(pose, v, true))
                .fold(f32::INFINITY, f32::min)
        };
        if self.targets.is_empty() {
            p.push("targets: at least one target is required".into());
        }
        let mut numbers = std::collections::BTreeMap::<u32, usize>::new();
        for (i, t) in self.targets.iter().enumerate() {
            let at = format!("targets[{i}] (number {})", t.number);
            if let Some(first) = numbers.insert(t.number, i) {
                p.push(format!(
                    "{at}: duplicate target number {} (also targets[{first}])",
                    t.number
                ));
            }
            if !(t.reach_radius_px.is_finite() && t.reach_radius_px > 0.0) {
                p.push(format!(
                    "{at}: reach_radius_px must be > 0, got {}",
                    t.reach_radius_px
                ));
            }
            if !(t.visibility_radius_px.is_finite() && t.visibility_radius_px > 0.0) {
                p.push(format!(
                    "{at}: visibility_radius_px must be > 0, got {}",
                    t.visibility_radius_px
                ));
            }
            if !finite2(t.position_px) {
                p.push(format!("{at}: position_px must be finite"));
            } else if !inside(t.position_px, 0.0) {
                p.push(format!(
                    "{at}: position_px {:?} is outside the arena",
                    t.position_px
                ));
            } else if clearance(t.position_px) <= 0.0 {
                p.push(format!(
                    "{at}: position_px {:?} is inside a wall or obstacle",
                    t.position_px
                ));
            }
        }
        let r = &self.rover;
        if !(r.radius_px.is_finite() && r.radius_px > 0.0) {
            p.push(format!("rover.radius_px must be > 0, got {}", r.radius_px));
        }
        if !r.heading_rad.is_finite() {
            p.push(format!(
                "rover.heading_rad must be finite, got {}",
                r.heading_rad
            ));
        }
        if !finite2(r.position_px) {
            p.push("rover.position_px must be finite".into());
        } else if !inside(r.position_px, r.radius_px.max(0.0)) {
            p.push(format!(
                "rover.position_px {:?} (radius {}) is outside the arena",
                r.position_px, r.radius_px
            ));
        } else if clearance(r.position_px) < r.radius_px {
            p.push(format!(
                "rover.position_px {:?} (radius {}) overlaps a wall or obstacle",
                r.position_px, r.radius_px
            ));
        }
        if let Err(mut more) = self.sensors.resolve() {
            p.append(&mut more);
        }
        if let Some(noise) = &self.noise {
            p.extend(noise.problems());
        }
        p
    }

    /// The Rapier shapes and poses of every solid collider: the four border walls, the extra
    /// walls and the obstacles, each with its attribute. Shapes that make no sense are skipped
    /// (validation reports them).
    pub fn solid_shapes_with_attributes(&self) -> Vec<(Pose, SharedShape, u32)> {
        let mut out = Vec::new();
        let (w, h) = self.size_px;
        let t = self.border_thickness_px;
        if w.is_finite() && h.is_finite() && w > 0.0 && h > 0.0 && t.is_finite() && t > 0.0 {
            let ht = t / 2.0;
            let a = self.wall_attribute;
            // Bottom, top, left, right; they overlap at the corners so no gap is left.
            out.push((
                Pose::translation(w / 2.0, -ht),
                SharedShape::cuboid(w / 2.0 + t, ht),
                a,
            ));
            out.push((
                Pose::translation(w / 2.0, h + ht),
                SharedShape::cuboid(w / 2.0 + t, ht),
                a,
            ));
            out.push((
                Pose::translation(-ht, h / 2.0),
                SharedShape::cuboid(ht, h / 2.0 + t),
                a,
            ));
            out.push((
                Pose::translation(w + ht, h / 2.0),
                SharedShape::cuboid(ht, h / 2.0 + t),
                a,
            ));
        }
        for wall in &self.walls {
            let (a, b) = (wall.from_px, wall.to_px);
            if !finite2(a)
                || !finite2(b)
                || a == b
                || wall.thickness_px.is_nan()
                || wall.thickness_px <= 0.0
            {
                continue;
            }
            let (dx, dy) = (b.0 - a.0, b.1 - a.1);
            let len = (dx * dx + dy * dy).sqrt();
            out.push((
                Pose::new(
                    Vector::new((a.0 + b.0) / 2.0, (a.1 + b.1) / 2.0),
                    dy.atan2(dx),
                ),
                SharedShape::cuboid(len / 2.0, wall.thickness_px / 2.0),
                wall.attribute.unwrap_or(self.wall_attribute),
            ));
        }
        for o in &self.obstacles {
            if !o.shape.problems().is_empty() {
                continue;
            }
            if let Some((pose, shape)) = o.shape.to_shape() {
                out.push((pose, shape, o.attribute));
            }
        }
        out
    }

    fn solid_shapes(&self) -> Vec<(Pose, SharedShape)> {
        self.solid_shapes_with_attributes()
            .into_iter()
            .map(|(p, s, _)| (p, s))
            .collect()
    }
}

/// The largest coordinate or size an arena may use, px: f32 spaces its values 0.0078 px
/// apart at 1e5 px, fine enough for 0.1 px steps; at 1e9 px a step rounds to nothing.
pub const MAX_COORDINATE_PX: f32 = 1e5;

/// The most walls an arena may have (besides its four borders). The limits keep an arena's
/// world small enough to build and to validate (each target's and the rover's clearance is
/// measured against every solid): 20,000 stacked circles took 1.6 GB in Rapier's broad phase.
/// The shipped arenas use at most a few dozen of each.
pub const MAX_WALLS: usize = 1000;
/// The most obstacles an arena may have.
pub const MAX_OBSTACLES: usize = 1000;
/// The most targets an arena may have.
pub const MAX_TARGETS: usize = 1000;
/// The most points of one polygon obstacle.
pub const MAX_POLYGON_POINTS: usize = 64;
/// The most distance sensors of a sensor suite (each has at most 64 rays).
pub const MAX_DISTANCE_SENSORS: usize = 32;

fn finite2(p: PointPx) -> bool {
    p.0.is_finite() && p.1.is_finite()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_shipped_arena_is_built_in_and_parses() {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/arenas");
        let mut files: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .filter_map(|e| {
                let p = e.unwrap().path();
                (p.extension()? == "ron").then(|| p.file_stem().unwrap().to_string_lossy().into())
            })
            .collect();
        files.sort();
        let mut built: Vec<String> = BUILTIN_ARENAS.iter().map(|(n, _)| n.to_string()).collect();
        built.sort();
        assert_eq!(files, built, "add new arenas to BUILTIN_ARENAS");
        for (name, text) in BUILTIN_ARENAS {
            assert_eq!(
                builtin_arena(Path::new(&format!("arenas/{name}.ron"))),
                Some(*text)
            );
            Arena::from_ron_str(text, name).unwrap();
        }
        assert_eq!(builtin_arena(Path::new("other/spark-testing.ron")), None);
        assert_eq!(builtin_arena(Path::new("arenas/spark-testing.txt")), None);
    }
}
