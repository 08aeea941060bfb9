//! Validation of an arena: every problem listed at once, with where it is, and the limits an
//! arena must keep.

use rapier2d::math::Vector;

use super::schema::{finite2, Arena, ObstacleShape, PointPx};
use crate::sim::ArenaError;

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

impl Arena {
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
}
