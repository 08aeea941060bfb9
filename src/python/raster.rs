//! The RGB frames of `render()`.

use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use rapier2d::math::{Pose, Vector};
use rapier2d::parry::shape::SharedShape;

use crate::sim::{Arena, World as SimWorld};

/// A tiny rasteriser of an arena: the solid shapes drawn once, the targets and the rover per
/// frame.
pub(super) struct Raster {
    width: usize,
    height: usize,
    margin: f32,
    background: Vec<u8>,
}

impl Raster {
    pub(super) fn new(arena: &Arena) -> Self {
        let margin = arena.border_thickness_px.max(0.0).ceil();
        let w = (arena.size_px.0 + 2.0 * margin).clamp(1.0, 4096.0) as usize;
        let h = (arena.size_px.1 + 2.0 * margin).clamp(1.0, 4096.0) as usize;
        let shapes: Vec<(Pose, SharedShape, u32)> = arena.solid_shapes_with_attributes();
        let mut background = vec![255u8; w * h * 3];
        for row in 0..h {
            for col in 0..w {
                let p = Self::centre(margin, h, row, col);
                if shapes.iter().any(|(pose, s, _)| s.contains_point(pose, p)) {
                    let i = (row * w + col) * 3;
                    background[i..i + 3].copy_from_slice(&[90, 90, 90]);
                }
            }
        }
        Self {
            width: w,
            height: h,
            margin,
            background,
        }
    }

    /// The arena point at the centre of pixel (row, col); row 0 is the top (largest y).
    fn centre(margin: f32, h: usize, row: usize, col: usize) -> Vector {
        Vector::new(
            col as f32 + 0.5 - margin,
            (h - 1 - row) as f32 + 0.5 - margin,
        )
    }

    fn disc(&self, img: &mut [u8], c: (f32, f32), r: f32, rgb: [u8; 3]) {
        let (w, h, m) = (self.width, self.height, self.margin);
        let col0 = ((c.0 - r + m).floor().max(0.0) as usize).min(w);
        let col1 = ((c.0 + r + m).ceil().max(0.0) as usize).min(w);
        let row_of = |y: f32| (h as f32 - 1.0 - (y + m)).max(0.0);
        let row0 = (row_of(c.1 + r).floor() as usize).min(h);
        let row1 = ((row_of(c.1 - r).ceil() as usize) + 1).min(h);
        for row in row0..row1 {
            for col in col0..col1 {
                let p = Self::centre(m, h, row, col);
                if (p.x - c.0).powi(2) + (p.y - c.1).powi(2) <= r * r {
                    let i = (row * w + col) * 3;
                    img[i..i + 3].copy_from_slice(&rgb);
                }
            }
        }
    }

    pub(super) fn draw<'py>(
        &self,
        py: Python<'py>,
        world: &SimWorld,
    ) -> PyResult<Bound<'py, PyAny>> {
        let mut img = self.background.clone();
        for t in world.targets() {
            let rgb = if t.enabled {
                [40, 170, 60]
            } else {
                [190, 220, 190]
            };
            self.disc(&mut img, t.position_px, t.reach_radius_px.max(2.0), rgb);
        }
        let pose = world.pose();
        let r = world.arena().rover.radius_px.max(1.5);
        self.disc(&mut img, (pose.x_px, pose.y_px), r, [30, 80, 200]);
        let (s, c) = pose.heading_rad.sin_cos();
        let nose = (pose.x_px + c * r * 0.7, pose.y_px + s * r * 0.7);
        self.disc(&mut img, nose, (r * 0.35).max(1.0), [230, 60, 40]);
        let arr = PyArray1::from_vec(py, img);
        Ok(arr.reshape([self.height, self.width, 3])?.into_any())
    }
}
