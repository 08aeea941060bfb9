//! An obstacle's shape: its outline, its problems, its Rapier shape.

use rapier2d::math::{Pose, Vector};
use rapier2d::parry::shape::SharedShape;

use super::schema::{finite2, ObstacleShape, PointPx};
use super::validation::MAX_POLYGON_POINTS;

impl ObstacleShape {
    /// The closed outline, px (the first point repeated at the end): a rectangle's four
    /// corners, a circle as `circle_segments` chords, a polygon's vertices. What every figure
    /// draws of an obstacle.
    pub fn outline_px(&self, circle_segments: usize) -> Vec<(f32, f32)> {
        match self {
            ObstacleShape::Rect {
                center_px,
                half_extents_px,
                angle_rad,
            } => {
                let (s, c) = angle_rad.sin_cos();
                let (hx, hy) = *half_extents_px;
                [(-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy), (-hx, -hy)]
                    .iter()
                    .map(|(x, y)| (center_px.0 + c * x - s * y, center_px.1 + s * x + c * y))
                    .collect()
            }
            ObstacleShape::Circle {
                center_px,
                radius_px,
            } => {
                let n = circle_segments.max(3);
                (0..=n)
                    .map(|k| {
                        let t = k as f32 / n as f32 * std::f32::consts::TAU;
                        (
                            center_px.0 + radius_px * t.cos(),
                            center_px.1 + radius_px * t.sin(),
                        )
                    })
                    .collect()
            }
            ObstacleShape::Polygon { points_px } => {
                let mut v: Vec<(f32, f32)> = points_px.iter().map(|p| (p.0, p.1)).collect();
                if let Some(&p) = v.first() {
                    v.push(p);
                }
                v
            }
        }
    }

    /// What is wrong with this shape (empty when it is fine).
    pub fn problems(&self) -> Vec<String> {
        let mut p = Vec::new();
        match self {
            ObstacleShape::Rect {
                center_px,
                half_extents_px,
                angle_rad,
            } => {
                if !finite2(*center_px) || !angle_rad.is_finite() {
                    p.push("Rect: center_px and angle_rad must be finite".into());
                }
                let (hx, hy) = *half_extents_px;
                if !(hx.is_finite() && hy.is_finite() && hx > 0.0 && hy > 0.0) {
                    p.push(format!(
                        "Rect: half_extents_px must be > 0, got ({hx}, {hy})"
                    ));
                }
            }
            ObstacleShape::Circle {
                center_px,
                radius_px,
            } => {
                if !finite2(*center_px) {
                    p.push("Circle: center_px must be finite".into());
                }
                if !(radius_px.is_finite() && *radius_px > 0.0) {
                    p.push(format!("Circle: radius_px must be > 0, got {radius_px}"));
                }
            }
            ObstacleShape::Polygon { points_px } => {
                if points_px.len() > MAX_POLYGON_POINTS {
                    p.push(format!(
                        "Polygon: {} points, above the limit of {}",
                        points_px.len(),
                        MAX_POLYGON_POINTS
                    ));
                } else if points_px.len() < 3 {
                    p.push(format!(
                        "Polygon: needs at least 3 points, got {}",
                        points_px.len()
                    ));
                } else if points_px.iter().any(|q| !finite2(*q)) {
                    p.push("Polygon: points must be finite".into());
                } else if !is_strictly_convex(points_px) {
                    p.push(
                        "Polygon: points must form a convex polygon in order, with non-zero area"
                            .into(),
                    );
                }
            }
        }
        p
    }

    /// The Rapier shape and its pose, or `None` when it cannot be built.
    pub fn to_shape(&self) -> Option<(Pose, SharedShape)> {
        match self {
            ObstacleShape::Rect {
                center_px,
                half_extents_px,
                angle_rad,
            } => Some((
                Pose::new(Vector::new(center_px.0, center_px.1), *angle_rad),
                SharedShape::cuboid(half_extents_px.0, half_extents_px.1),
            )),
            ObstacleShape::Circle {
                center_px,
                radius_px,
            } => Some((
                Pose::translation(center_px.0, center_px.1),
                SharedShape::ball(*radius_px),
            )),
            ObstacleShape::Polygon { points_px } => {
                let pts: Vec<Vector> = points_px.iter().map(|p| Vector::new(p.0, p.1)).collect();
                SharedShape::convex_hull(&pts).map(|s| (Pose::IDENTITY, s))
            }
        }
    }
}

/// True when the points, in order, form a convex polygon with non-zero area.
fn is_strictly_convex(pts: &[PointPx]) -> bool {
    let n = pts.len();
    let mut sign = 0.0f32;
    for i in 0..n {
        let a = pts[i];
        let b = pts[(i + 1) % n];
        let c = pts[(i + 2) % n];
        let cross = (b.0 - a.0) * (c.1 - b.1) - (b.1 - a.1) * (c.0 - b.0);
        if cross.abs() <= f32::EPSILON {
            return false;
        }
        if sign == 0.0 {
            sign = cross.signum();
        } else if cross.signum() != sign {
            return false;
        }
    }
    true
}
