//! Boxes around the arena's fixed walls and obstacles, so that scene queries skip Rapier's
//! query-pipeline tree.
//!
//! Walls and obstacles never move, so their axis-aligned bounding boxes are computed once per
//! world. A shape cast, an intersection test or a ray cast can only report a wall or obstacle
//! whose shape the cast disc, the tested disc or the ray reaches, and every shape lies inside
//! its box. So [`crate::sim::World::step`] asks nothing when no box is within reach, and
//! otherwise makes the query's own leaf test (the same `parry` call, dispatcher and frames as
//! `QueryPipeline::cast_shape`, `intersect_shape`, `cast_ray`) directly on the few solids whose
//! boxes are within reach, keeping the nearest answer as the pipeline's tree would. Where the
//! tree could keep another answer — two hits within [`near_tie`] of each other or of the
//! query's limit, which it may prune by its own boxes — the pipeline itself is asked. The
//! answers are thus those of the pipeline, bit for bit (a test drives a world that skips and
//! one that asks every query through every shipped arena and compares each tick); what is
//! saved is the tree traversal.
//!
//! The boxes are widened by [`margin_px`] (far larger than the queries' rounding, far smaller
//! than anything the rover perceives), and every test says "maybe" when an input is not finite.

use rapier2d::math::Vector;
use rapier2d::parry::bounding_volume::Aabb;
use rapier2d::prelude::ColliderHandle;

/// How far each box is widened beyond its shape, px: 0.05 px plus 1e-4 of the arena's largest
/// coordinate (so the margin stays far above `f32` rounding in large arenas too).
pub(super) fn margin_px(largest_coordinate_px: f32) -> f32 {
    0.05 + 1e-4 * largest_coordinate_px.abs()
}

/// Two times of impact (or ray distances) closer than this, or one this close to the query's
/// limit, are a near tie: the query pipeline's tree, which prunes by its own boxes, could then
/// pick another answer than the nearest one found directly, so the query itself is asked.
pub(super) fn near_tie(a: f32, b: f32) -> bool {
    if a.is_finite() && b == f32::INFINITY {
        return false;
    }
    !((b - a).abs() > 1e-3 + 1e-5 * a.abs().max(b.abs()))
}

/// The widened boxes of the fixed solids, `[min_x, min_y, max_x, max_y]`, and their colliders.
#[derive(Debug, Clone, Default)]
pub(super) struct SolidBounds {
    boxes: Vec<[f32; 4]>,
    handles: Vec<ColliderHandle>,
}

impl SolidBounds {
    /// The colliders with their boxes `aabbs`, each widened by `margin` px on every side.
    pub(super) fn new(
        solids: impl IntoIterator<Item = (ColliderHandle, Aabb)>,
        margin: f32,
    ) -> SolidBounds {
        let (handles, boxes) = solids
            .into_iter()
            .map(|(h, a)| {
                let b = [
                    a.mins.x - margin,
                    a.mins.y - margin,
                    a.maxs.x + margin,
                    a.maxs.y + margin,
                ];
                (h, b)
            })
            .unzip();
        SolidBounds { boxes, handles }
    }

    /// The collider of box `i`.
    pub(super) fn handle(&self, i: u32) -> ColliderHandle {
        self.handles[i as usize]
    }

    /// The indices of the boxes that meet the bounding box of a disc of `radius` swept from
    /// `start` along `motion`, into `out` (cleared first).
    pub(super) fn near_swept_disc(
        &self,
        start: Vector,
        motion: Vector,
        radius: f32,
        out: &mut Vec<u32>,
    ) {
        out.clear();
        let end = start + motion;
        let lo = start.min(end) - Vector::splat(radius);
        let hi = start.max(end) + Vector::splat(radius);
        let finite = lo.is_finite() && hi.is_finite();
        out.extend(
            self.boxes
                .iter()
                .enumerate()
                .filter(|(_, b)| {
                    !finite || !(lo.x > b[2] || lo.y > b[3] || hi.x < b[0] || hi.y < b[1])
                })
                .map(|(i, _)| i as u32),
        );
    }

    /// Whether the ray `origin + t·dir`, `0 ≤ t ≤ max_t`, meets box `i`.
    pub(super) fn ray_meets(&self, i: u32, origin: Vector, dir: Vector, max_t: f32) -> bool {
        ray_meets_box(origin, dir, max_t, &self.boxes[i as usize])
    }

    /// The indices of the boxes within `radius` of `centre` (a disc of that radius there
    /// overlaps no wall or obstacle but those).
    pub(super) fn each_near_disc(
        &self,
        centre: Vector,
        radius: f32,
    ) -> impl Iterator<Item = u32> + '_ {
        let r2 = radius * radius;
        self.boxes
            .iter()
            .enumerate()
            .filter(move |(_, b)| !(dist2_to_box(centre, b) > r2))
            .map(|(i, _)| i as u32)
    }

    /// [`Self::each_near_disc`], into `out` (cleared first).
    pub(super) fn near(&self, centre: Vector, radius: f32, out: &mut Vec<u32>) {
        out.clear();
        out.extend(self.each_near_disc(centre, radius));
    }
}

/// Squared distance from `p` to the box (0 inside; NaN if `p` is not finite).
fn dist2_to_box(p: Vector, b: &[f32; 4]) -> f32 {
    let dx = (b[0] - p.x).max(p.x - b[2]).max(0.0);
    let dy = (b[1] - p.y).max(p.y - b[3]).max(0.0);
    if p.x.is_finite() && p.y.is_finite() {
        dx * dx + dy * dy
    } else {
        f32::NAN
    }
}

/// Slab test of the segment `origin + t·dir`, `0 ≤ t ≤ max_t`, against the box; true whenever
/// an input is not finite.
fn ray_meets_box(origin: Vector, dir: Vector, max_t: f32, b: &[f32; 4]) -> bool {
    let finite = origin.is_finite() && dir.is_finite() && !max_t.is_nan();
    if !finite {
        return true;
    }
    let mut t0 = 0.0f32;
    let mut t1 = max_t;
    for (o, d, lo, hi) in [(origin.x, dir.x, b[0], b[2]), (origin.y, dir.y, b[1], b[3])] {
        if d == 0.0 {
            if o < lo || o > hi {
                return false;
            }
            continue;
        }
        let inv = 1.0 / d;
        let (a, c) = ((lo - o) * inv, (hi - o) * inv);
        let (near, far) = if a <= c { (a, c) } else { (c, a) };
        t0 = t0.max(near);
        t1 = t1.min(far);
        if t0 > t1 {
            return false;
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    use super::*;
    use crate::sim::{Arena, BuiltinArena, Command, ContactResponse, World, WorldParams};

    /// Skipping the queries the boxes prove empty changes nothing: two worlds, one skipping
    /// and one asking every query, driven by the same commands through every shipped arena
    /// under both contact responses, give the same outcome and observation at every tick
    /// (compared through `Debug`, which tells every `f32` bit pattern apart but NaN's). The
    /// commands alternate random wandering with runs of full-speed steps into whatever is
    /// ahead, so the rover spends many ticks pinned against walls and obstacles as well as in
    /// the open; both kinds of tick are counted to show both branches ran.
    #[test]
    fn skipping_provably_empty_queries_changes_nothing() {
        for builtin in BuiltinArena::all() {
            let arena = Arena::from_ron_str(builtin.text, builtin.name).unwrap();
            for contact in [ContactResponse::Stop, ContactResponse::Slide] {
                let params = WorldParams {
                    contact,
                    ..WorldParams::default()
                };
                let mut pruned = World::with_params(&arena, params.clone(), 3).unwrap();
                let mut full = World::with_params(&arena, params, 3).unwrap();
                full.prune_queries = false;
                let mut rng = ChaCha8Rng::seed_from_u64(11);
                let (mut open, mut near) = (0u32, 0u32);
                for tick in 0..3000 {
                    let cmd = if (tick / 50) % 2 == 0 {
                        Command {
                            turn_rad: rng.random_range(-1.0..=1.0),
                            step_px: rng.random_range(-4.0..=10.0),
                        }
                    } else {
                        Command {
                            turn_rad: rng.random_range(-0.05..=0.05),
                            step_px: 10.0,
                        }
                    };
                    let a = pruned.step(&cmd);
                    let b = full.step(&cmd);
                    assert_eq!(
                        format!("{a:?} {:?}", pruned.observation()),
                        format!("{b:?} {:?}", full.observation()),
                        "{} {contact:?} tick {tick}",
                        builtin.name
                    );
                    let reach = pruned.rover_radius_px + 10.0;
                    let centre = pruned.rover_centre();
                    if touches(&pruned.solids, centre, reach) {
                        near += 1;
                    } else {
                        open += 1;
                    }
                }
                assert!(
                    open > 100 && near > 100,
                    "{} {contact:?}: {open} ticks in the open, {near} near a solid",
                    builtin.name
                );
            }
        }
    }

    fn unit_box() -> SolidBounds {
        // The box [10, 20] × [10, 20], not widened.
        SolidBounds::new(
            [(
                ColliderHandle::invalid(),
                Aabb::new(Vector::new(10.0, 10.0), Vector::new(20.0, 20.0)),
            )],
            0.0,
        )
    }

    fn touches(b: &SolidBounds, centre: Vector, radius: f32) -> bool {
        b.each_near_disc(centre, radius).next().is_some()
    }

    fn swept_touches(b: &SolidBounds, start: Vector, motion: Vector, radius: f32) -> bool {
        let mut out = Vec::new();
        b.near_swept_disc(start, motion, radius, &mut out);
        !out.is_empty()
    }

    #[test]
    fn discs_touch_only_within_reach() {
        let b = unit_box();
        assert!(touches(&b, Vector::new(15.0, 15.0), 0.1));
        assert!(touches(&b, Vector::new(5.0, 15.0), 5.0));
        assert!(!touches(&b, Vector::new(5.0, 15.0), 4.9));
        // Corner: distance √2 · 3 ≈ 4.24.
        assert!(!touches(&b, Vector::new(7.0, 7.0), 4.2));
        assert!(touches(&b, Vector::new(7.0, 7.0), 4.3));
        assert!(touches(&b, Vector::new(f32::NAN, 0.0), 1.0));
    }

    #[test]
    fn swept_discs_cover_the_whole_motion() {
        let b = unit_box();
        let start = Vector::new(0.0, 15.0);
        assert!(!swept_touches(&b, start, Vector::new(4.0, 0.0), 5.0));
        assert!(swept_touches(&b, start, Vector::new(5.5, 0.0), 5.0));
        assert!(swept_touches(&b, start, Vector::new(30.0, 0.0), 1.0));
        assert!(swept_touches(&b, start, Vector::new(f32::NAN, 0.0), 1.0));
    }

    #[test]
    fn rays_meet_boxes_in_range_and_direction() {
        let b = unit_box();
        let o = Vector::new(0.0, 15.0);
        assert!(b.ray_meets(0, o, Vector::new(1.0, 0.0), 10.0));
        assert!(!b.ray_meets(0, o, Vector::new(1.0, 0.0), 9.9));
        assert!(!b.ray_meets(0, o, Vector::new(-1.0, 0.0), 100.0));
        assert!(!b.ray_meets(0, o, Vector::new(0.0, 1.0), 100.0));
        // Inside the box every direction meets it at t = 0.
        assert!(b.ray_meets(0, Vector::new(15.0, 15.0), Vector::new(0.0, -1.0), 0.0));
        // Parallel to a face, inside and outside its slab.
        assert!(b.ray_meets(0, Vector::new(0.0, 10.0), Vector::new(1.0, 0.0), 50.0));
        assert!(!b.ray_meets(0, Vector::new(0.0, 9.99), Vector::new(1.0, 0.0), 50.0));
        assert!(b.ray_meets(0, o, Vector::new(f32::NAN, 0.0), 1.0));
        let mut near = Vec::new();
        b.near(o, 9.0, &mut near);
        assert!(near.is_empty());
        b.near(o, 10.0, &mut near);
        assert_eq!(near, vec![0]);
    }

    #[test]
    fn near_ties() {
        assert!(near_tie(10.0, 10.0005));
        assert!(!near_tie(10.0, 10.01));
        assert!(near_tie(3.0, f32::NAN));
        assert!(!near_tie(3.0, f32::INFINITY));
    }
}
