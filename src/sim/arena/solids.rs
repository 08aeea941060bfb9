//! The Rapier shapes of an arena's solids: its four border walls, its walls and its
//! obstacles.

use rapier2d::math::{Pose, Vector};
use rapier2d::parry::shape::SharedShape;

use super::schema::{finite2, Arena};

impl Arena {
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

    pub(super) fn solid_shapes(&self) -> Vec<(Pose, SharedShape)> {
        self.solid_shapes_with_attributes()
            .into_iter()
            .map(|(p, s, _)| (p, s))
            .collect()
    }
}
