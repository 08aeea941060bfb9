//! Generated arenas (`spark-rover arena generate`): a seeded layout of obstacles, a start and
//! targets that never overlap, every target checked reachable by the rover's disc with a flood
//! fill on a grid ([`Arena::reachable_targets`]). The same parameters give the same arena, and
//! [`to_ron`] the same bytes.
//!
//! Layout: every obstacle (a circle, a rotated rectangle or a convex polygon of 3–6 vertices)
//! fits in a bounding disc of radius 12–28 px (scaled by the arena's smaller side over 300 px);
//! bounding discs keep [`GAP_PX`] beyond the rover's diameter between each other and from the
//! border, so the arena is open (not a maze) like the chapter's Fig. 7.19. Targets and the start
//! keep clear of every bounding disc and of each other. A layout whose flood fill misses a
//! target is drawn again from the same stream (up to [`MAX_LAYOUTS`] times).

use std::collections::VecDeque;
use std::f32::consts::PI;

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rapier2d::math::Vector;
use serde::{Deserialize, Serialize};

use super::schema::{Arena, Obstacle, ObstacleShape, Rover, Target, TargetRule};
use super::suite::SensorSuiteSpec;
use crate::sim::{rng_stream, ArenaError, STREAM_ARENA_LAYOUT};

/// What the arena is for: its targets, target rule and sensor preset.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum ArenaKind {
    /// A SPARK testing arena (Fig. 7.19b): ten numbered targets visited in order
    /// (`NumberedSequence`), the `spark` sensor preset; 7 obstacles by default.
    #[default]
    Spark,
    /// A representation arena (Fig. 7.12a): three targets seen within 100 px, a reached one
    /// disabled until another is reached, the `representation` preset; 3 obstacles by default.
    Representation,
}

impl ArenaKind {
    /// The preset's name (`spark`, `representation`).
    pub fn name(self) -> &'static str {
        match self {
            ArenaKind::Spark => "spark",
            ArenaKind::Representation => "representation",
        }
    }

    /// Obstacles without `--obstacles`.
    pub fn default_obstacles(self) -> usize {
        match self {
            ArenaKind::Spark => 7,
            ArenaKind::Representation => 3,
        }
    }

    fn targets(self) -> usize {
        match self {
            ArenaKind::Spark => 10,
            ArenaKind::Representation => 3,
        }
    }
}

/// The generator's inputs.
#[derive(Debug, Clone, PartialEq)]
pub struct GenerateParams {
    /// The seed of the layout stream.
    pub seed: u64,
    /// Width and height, px (each in [`MIN_SIDE_PX`, `MAX_SIDE_PX`]).
    pub size_px: (f32, f32),
    /// Obstacles to place (at most [`MAX_GENERATED_OBSTACLES`]).
    pub obstacles: usize,
    /// What the arena is for.
    pub kind: ArenaKind,
}

impl GenerateParams {
    /// A 300 × 300 px arena of `kind` with its default obstacle count.
    pub fn new(seed: u64, kind: ArenaKind) -> Self {
        Self {
            seed,
            size_px: (300.0, 300.0),
            obstacles: kind.default_obstacles(),
            kind,
        }
    }
}

/// The smallest side of a generated arena, px.
pub const MIN_SIDE_PX: f32 = 100.0;
/// The largest side of a generated arena, px.
pub const MAX_SIDE_PX: f32 = 3000.0;
/// The most obstacles of a generated arena.
pub const MAX_GENERATED_OBSTACLES: usize = 200;
/// Room kept between bounding discs, and between a disc and the border, beyond the rover's
/// diameter, px.
pub const GAP_PX: f32 = 6.0;
/// Layouts drawn before giving up.
pub const MAX_LAYOUTS: usize = 50;
/// Grid cell of the reachability flood fill, px.
pub const REACH_CELL_PX: f32 = 2.0;

const ROVER_RADIUS_PX: f32 = 5.0;
const REACH_RADIUS_PX: f32 = 10.0;

/// Round to 0.1 px, so the file holds short numbers that read back exactly as written.
fn r1(v: f32) -> f32 {
    (v * 10.0).round() / 10.0
}

fn r2(v: f32) -> f32 {
    (v * 100.0).round() / 100.0
}

fn invalid(problems: Vec<String>) -> ArenaError {
    ArenaError::Invalid {
        file: "arena generate".into(),
        problems,
    }
}

/// Generate the arena: valid (it passes [`Arena::problems`]) and every target reachable, or a
/// bad-input error saying why (parameters out of range, or no layout fits).
pub fn generate(p: &GenerateParams) -> Result<Arena, ArenaError> {
    let (w, h) = p.size_px;
    let mut problems = Vec::new();
    for (what, v) in [("width", w), ("height", h)] {
        if !(v.is_finite() && (MIN_SIDE_PX..=MAX_SIDE_PX).contains(&v)) {
            problems.push(format!(
                "size: the {what} must be in {MIN_SIDE_PX}..={MAX_SIDE_PX} px, got {v}"
            ));
        }
    }
    if p.obstacles > MAX_GENERATED_OBSTACLES {
        problems.push(format!(
            "obstacles: at most {MAX_GENERATED_OBSTACLES}, got {}",
            p.obstacles
        ));
    }
    if !problems.is_empty() {
        return Err(invalid(problems));
    }
    let mut rng = rng_stream(p.seed, STREAM_ARENA_LAYOUT);
    let mut last = String::new();
    for _ in 0..MAX_LAYOUTS {
        match layout(p, &mut rng) {
            Ok(arena) => {
                let problems = arena.problems();
                if !problems.is_empty() {
                    last = problems.join("; ");
                    continue;
                }
                let reach = arena.reachable_targets(REACH_CELL_PX);
                if reach.iter().all(|&r| r) {
                    return Ok(arena);
                }
                last = "a target was not reachable".into();
            }
            Err(why) => last = why,
        }
    }
    Err(invalid(vec![format!(
        "no layout of {} obstacles and {} targets fits in {w} × {h} px after {MAX_LAYOUTS} \
         draws (last: {last}); ask for fewer obstacles or a larger --size",
        p.obstacles,
        p.kind.targets()
    )]))
}

/// A disc kept clear: centre and radius.
type Disc = (f32, f32, f32);

fn far_from(discs: &[Disc], x: f32, y: f32, r: f32, gap: f32) -> bool {
    discs
        .iter()
        .all(|&(cx, cy, cr)| ((cx - x).powi(2) + (cy - y).powi(2)).sqrt() >= cr + r + gap)
}

/// One layout draw; `Err` says what did not fit.
fn layout(p: &GenerateParams, rng: &mut ChaCha8Rng) -> Result<Arena, String> {
    let (w, h) = p.size_px;
    let scale = w.min(h) / 300.0;
    let rr = ROVER_RADIUS_PX;
    let gap = 2.0 * rr + GAP_PX;
    let edge = rr + 10.0;
    let point = |rng: &mut ChaCha8Rng, m: f32| {
        (
            r1(rng.random_range(m..=(w - m))),
            r1(rng.random_range(m..=(h - m))),
        )
    };
    // The start first, then obstacles clear of it, then targets clear of both.
    let start = point(rng, edge);
    let mut keep_out: Vec<Disc> = vec![(start.0, start.1, rr)];
    let mut obstacles = Vec::with_capacity(p.obstacles);
    let mut discs: Vec<Disc> = Vec::with_capacity(p.obstacles);
    for i in 0..p.obstacles {
        let mut placed = false;
        for _ in 0..400 {
            let radius = r1(rng.random_range(12.0..=28.0) * scale);
            let m = radius + gap;
            if 2.0 * m >= w || 2.0 * m >= h {
                continue;
            }
            let (x, y) = point(rng, m);
            // + 0.2 px: rounding the vertices to 0.1 px may move them out of the disc.
            if !far_from(&discs, x, y, radius + 0.2, gap) || !far_from(&keep_out, x, y, radius, gap)
            {
                continue;
            }
            obstacles.push(Obstacle {
                shape: obstacle_shape(rng, x, y, radius),
                attribute: 1 + (i as u32 % 4),
            });
            discs.push((x, y, radius + 0.2));
            placed = true;
            break;
        }
        if !placed {
            return Err(format!("obstacle {} did not fit", i + 1));
        }
    }
    let n_targets = p.kind.targets();
    let apart = match p.kind {
        ArenaKind::Spark => 40.0 * scale,
        ArenaKind::Representation => 80.0 * scale,
    };
    let mut targets = Vec::with_capacity(n_targets);
    let mut placed_targets: Vec<Disc> = Vec::new();
    for number in 1..=n_targets as u32 {
        let mut placed = false;
        for _ in 0..400 {
            let (x, y) = point(rng, edge);
            if !far_from(&discs, x, y, rr, 2.0)
                || !far_from(&keep_out, x, y, 0.0, apart)
                || !far_from(&placed_targets, x, y, 0.0, apart)
            {
                continue;
            }
            placed_targets.push((x, y, 0.0));
            targets.push(Target {
                number,
                position_px: (x, y),
                reach_radius_px: REACH_RADIUS_PX,
                visibility_radius_px: match p.kind {
                    ArenaKind::Spark => 80.0,
                    ArenaKind::Representation => 100.0,
                },
            });
            placed = true;
            break;
        }
        if !placed {
            return Err(format!("target {number} did not fit"));
        }
    }
    keep_out.clear();
    Ok(Arena {
        name: format!(
            "generated-{}-seed{}{}",
            p.kind.name(),
            p.seed,
            if (w, h) == (300.0, 300.0) && p.obstacles == p.kind.default_obstacles() {
                String::new()
            } else {
                format!("-{w}x{h}-{}obstacles", p.obstacles)
            }
        ),
        size_px: (w, h),
        wall_attribute: 0,
        border_thickness_px: 20.0,
        walls: Vec::new(),
        obstacles,
        targets,
        rover: Rover {
            position_px: start,
            heading_rad: r2(rng.random_range(-PI..PI)),
            radius_px: rr,
        },
        target_rule: match p.kind {
            ArenaKind::Spark => TargetRule::NumberedSequence,
            ArenaKind::Representation => TargetRule::DisabledUntilAnotherReached,
        },
        sensors: SensorSuiteSpec {
            preset: p.kind.name().into(),
            ..SensorSuiteSpec::default()
        },
        noise: None,
    })
}

/// A circle, rectangle or convex polygon inside the disc `(x, y, radius)`.
fn obstacle_shape(rng: &mut ChaCha8Rng, x: f32, y: f32, radius: f32) -> ObstacleShape {
    match rng.random_range(0..3u8) {
        0 => ObstacleShape::Circle {
            center_px: (x, y),
            radius_px: radius,
        },
        1 => {
            // Half extents on the disc's edge: a·a + b·b = radius², from bars to squares.
            let phi = rng.random_range(0.2..=(PI / 4.0));
            let (s, c) = phi.sin_cos();
            ObstacleShape::Rect {
                center_px: (x, y),
                half_extents_px: (r1(radius * c - 0.1), r1(radius * s - 0.1)),
                angle_rad: r2(rng.random_range(0.0..PI)),
            }
        }
        _ => {
            // k vertices on the circle, evenly spread with some jitter: convex.
            let k = rng.random_range(3..=6u32);
            let theta0 = rng.random_range(0.0..(2.0 * PI));
            let step = 2.0 * PI / k as f32;
            let points_px = (0..k)
                .map(|i| {
                    let a = theta0 + step * i as f32 + rng.random_range(-0.25..=0.25) * step;
                    let (s, c) = a.sin_cos();
                    (r1(x + radius * c), r1(y + radius * s))
                })
                .collect();
            ObstacleShape::Polygon { points_px }
        }
    }
}

/// The arena as RON, with a leading comment giving the command that makes it.
pub fn to_ron(arena: &Arena, p: &GenerateParams) -> Result<String, ron::Error> {
    let config = ron::ser::PrettyConfig::new()
        .depth_limit(3)
        .indentor("    ".to_string())
        .struct_names(false);
    let body = ron::ser::to_string_pretty(arena, config)?;
    Ok(format!(
        "// Generated arena (`spark-rover arena generate --seed {} --size {}x{} --obstacles {} \
         --kind {}`): {} obstacles, {} targets, every target reachable by the rover's disc \
         (flood fill on a {REACH_CELL_PX} px grid).\n{body}\n",
        p.seed,
        p.size_px.0,
        p.size_px.1,
        p.obstacles,
        p.kind.name(),
        arena.obstacles.len(),
        arena.targets.len(),
    ))
}

impl Arena {
    /// For each target (in file order), whether the rover's disc can reach it from its start:
    /// a flood fill over a grid of `cell_px` cells. A cell is free when the rover centred on it
    /// keeps `cell_px / 2` plus the contact tolerance (0.1 px) from every wall and obstacle, so
    /// the straight move between two neighbouring free cells never touches anything; the fill
    /// starts from the free cells the rover can move to straight from its start, and a target
    /// is reachable when a filled cell lies within its reach radius. The test is conservative: a
    /// passage narrower than the rover plus one cell may count as closed.
    pub fn reachable_targets(&self, cell_px: f32) -> Vec<bool> {
        let solids = self.solid_shapes();
        let clearance = |x: f32, y: f32| -> f32 {
            let v = Vector::new(x, y);
            solids
                .iter()
                .map(|(pose, shape)| shape.distance_to_point(pose, v, true))
                .fold(f32::INFINITY, f32::min)
        };
        let (w, h) = self.size_px;
        let r = self.rover.radius_px;
        if !(cell_px.is_finite() && cell_px > 0.0 && w.is_finite() && h.is_finite()) {
            return vec![false; self.targets.len()];
        }
        let (nx, ny) = ((w / cell_px).ceil() as usize, (h / cell_px).ceil() as usize);
        let centre = |i: usize, j: usize| ((i as f32 + 0.5) * cell_px, (j as f32 + 0.5) * cell_px);
        let need = r + cell_px / 2.0 + 0.1;
        let mut free = vec![false; nx * ny];
        for j in 0..ny {
            for i in 0..nx {
                let (x, y) = centre(i, j);
                free[j * nx + i] = clearance(x, y) >= need;
            }
        }
        let mut seen = vec![false; nx * ny];
        let mut queue = VecDeque::new();
        let (sx, sy) = self.rover.position_px;
        let room = clearance(sx, sy) - r;
        if room >= 0.0 {
            for (k, is_free) in free.iter().enumerate() {
                let (x, y) = centre(k % nx, k / nx);
                if *is_free && ((x - sx).powi(2) + (y - sy).powi(2)).sqrt() <= room {
                    seen[k] = true;
                    queue.push_back(k);
                }
            }
        }
        while let Some(k) = queue.pop_front() {
            let (i, j) = (k % nx, k / nx);
            let mut visit = |n: usize| {
                if free[n] && !seen[n] {
                    seen[n] = true;
                    queue.push_back(n);
                }
            };
            if i > 0 {
                visit(k - 1);
            }
            if i + 1 < nx {
                visit(k + 1);
            }
            if j > 0 {
                visit(k - nx);
            }
            if j + 1 < ny {
                visit(k + nx);
            }
        }
        self.targets
            .iter()
            .map(|t| {
                let (tx, ty) = t.position_px;
                let reach = t.reach_radius_px;
                let (i0, i1) = (
                    ((tx - reach) / cell_px).floor().max(0.0) as usize,
                    (((tx + reach) / cell_px).ceil() as usize).min(nx),
                );
                let (j0, j1) = (
                    ((ty - reach) / cell_px).floor().max(0.0) as usize,
                    (((ty + reach) / cell_px).ceil() as usize).min(ny),
                );
                (j0..j1).any(|j| {
                    (i0..i1).any(|i| {
                        let (x, y) = centre(i, j);
                        seen[j * nx + i] && ((x - tx).powi(2) + (y - ty).powi(2)).sqrt() <= reach
                    })
                })
            })
            .collect()
    }
}
