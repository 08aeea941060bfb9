//! Building Foxglove scene messages (`foxglove.SceneUpdate` and friends) from the plain
//! recorder inputs. Pure functions: no I/O, no clock.

use foxglove::messages::{
    line_primitive, ArrowPrimitive, Color, CubePrimitive, CylinderPrimitive, FrameTransform,
    LinePrimitive, Point3, Pose, Quaternion, RawImage, SceneEntity, SceneUpdate, TextPrimitive,
    Timestamp, Vector3,
};

use crate::record::schema::{
    frames, ArenaScene, PatternFrame, Pose2, Ray, ShapeKind, TargetMark, TargetMarkState,
};

/// Height of walls and obstacles above the floor, pixels (the scene is viewed from above).
const SOLID_HEIGHT_PX: f64 = 8.0;

/// Rounds a coordinate to 1/16 px: invisible on screen, and repeated values compress well.
pub(crate) fn quantize(x: f64) -> f64 {
    (x * 16.0).round() / 16.0
}

/// Simulated nanoseconds as a foxglove timestamp.
/// A `SceneUpdate` that deletes every entity the topic drew before (its deletion stamped at
/// the latest time a `Timestamp` holds, as the viewers delete only entities stamped earlier
/// than it): what a live stream sends before a new episode's arena, whose walls, obstacles and
/// targets have other ids than the last episode's (which a viewer would otherwise keep
/// drawing beside them).
pub(crate) fn delete_all() -> SceneUpdate {
    SceneUpdate {
        deletions: vec![foxglove::messages::SceneEntityDeletion {
            timestamp: Some(Timestamp::new(u32::MAX, 999_999_999)),
            r#type: foxglove::messages::scene_entity_deletion::Type::All as i32,
            id: String::new(),
        }],
        entities: Vec::new(),
    }
}

pub(crate) fn timestamp(time_ns: u64) -> Timestamp {
    let sec = (time_ns / 1_000_000_000).min(u64::from(u32::MAX)) as u32;
    Timestamp::new(sec, (time_ns % 1_000_000_000) as u32)
}

fn color(r: f64, g: f64, b: f64, a: f64) -> Color {
    Color { r, g, b, a }
}

fn yaw(angle_rad: f64) -> Quaternion {
    let half = 0.5 * angle_rad;
    Quaternion {
        x: 0.0,
        y: 0.0,
        z: half.sin(),
        w: half.cos(),
    }
}

fn pose(x: f64, y: f64, z: f64, angle_rad: f64) -> Pose {
    Pose {
        position: Some(Vector3 { x, y, z }),
        orientation: Some(yaw(angle_rad)),
    }
}

fn point(x: f64, y: f64, z: f64) -> Point3 {
    Point3 { x, y, z }
}

/// The colour of an obstacle attribute: a fixed palette, cycled.
pub(crate) fn attribute_color(attribute: u32) -> Color {
    const PALETTE: [(f64, f64, f64); 8] = [
        (0.35, 0.55, 0.85),
        (0.85, 0.45, 0.25),
        (0.55, 0.35, 0.75),
        (0.25, 0.70, 0.65),
        (0.80, 0.30, 0.55),
        (0.60, 0.60, 0.25),
        (0.45, 0.45, 0.45),
        (0.30, 0.45, 0.30),
    ];
    let (r, g, b) = PALETTE[attribute as usize % PALETTE.len()];
    color(r, g, b, 1.0)
}

/// The colour of a target state.
pub(crate) fn target_color(state: TargetMarkState) -> Color {
    match state {
        TargetMarkState::Active => color(1.0, 0.80, 0.10, 0.9),
        TargetMarkState::Disabled => color(0.55, 0.55, 0.55, 0.6),
        TargetMarkState::Reached => color(0.20, 0.80, 0.30, 0.9),
    }
}

/// The number of colour steps from red (near) to green (far).
const DISTANCE_STEPS: usize = 8;

/// The colour step of a ray whose length is `fraction` of its range (NaN counts as far).
pub(crate) fn distance_step(fraction: f64) -> usize {
    let f = if fraction.is_finite() {
        fraction.clamp(0.0, 1.0)
    } else {
        1.0
    };
    (f * DISTANCE_STEPS as f64).round() as usize
}

/// Red at step 0 (near), green at [`DISTANCE_STEPS`] (far).
pub(crate) fn step_color(step: usize) -> Color {
    let f = step.min(DISTANCE_STEPS) as f64 / DISTANCE_STEPS as f64;
    color(1.0 - f, f, 0.0, 1.0)
}

fn entity(time_ns: u64, frame_id: &str, id: &str) -> SceneEntity {
    SceneEntity {
        timestamp: Some(timestamp(time_ns)),
        frame_id: frame_id.to_string(),
        id: id.to_string(),
        ..Default::default()
    }
}

/// The arena: floor, walls, obstacles and targets, all in the `world` frame.
pub(crate) fn arena_update(
    time_ns: u64,
    scene: &ArenaScene,
    targets: &[TargetMark],
) -> SceneUpdate {
    let mut entities = Vec::new();

    let (w, h) = scene.size_px;
    let mut floor = entity(time_ns, frames::WORLD, "floor");
    floor.cubes.push(CubePrimitive {
        pose: Some(pose(0.5 * w, 0.5 * h, -1.0, 0.0)),
        size: Some(Vector3 { x: w, y: h, z: 1.0 }),
        color: Some(color(0.93, 0.93, 0.90, 1.0)),
    });
    entities.push(floor);

    let mut walls = entity(time_ns, frames::WORLD, "walls");
    for wall in &scene.walls {
        let (x0, y0) = wall.from_px;
        let (x1, y1) = wall.to_px;
        let (dx, dy) = (x1 - x0, y1 - y0);
        let length = dx.hypot(dy);
        walls.cubes.push(CubePrimitive {
            pose: Some(pose(
                0.5 * (x0 + x1),
                0.5 * (y0 + y1),
                0.5 * SOLID_HEIGHT_PX,
                dy.atan2(dx),
            )),
            size: Some(Vector3 {
                x: length + wall.thickness_px,
                y: wall.thickness_px,
                z: SOLID_HEIGHT_PX,
            }),
            color: Some(color(0.2, 0.2, 0.2, 1.0)),
        });
    }
    entities.push(walls);

    for (i, obstacle) in scene.obstacles.iter().enumerate() {
        let mut e = entity(time_ns, frames::WORLD, &format!("obstacle/{i}"));
        let c = attribute_color(obstacle.attribute);
        let p = obstacle.pose;
        match &obstacle.kind {
            ShapeKind::Rect {
                width_px,
                height_px,
            } => e.cubes.push(CubePrimitive {
                pose: Some(pose(p.x_px, p.y_px, 0.5 * SOLID_HEIGHT_PX, p.angle_rad)),
                size: Some(Vector3 {
                    x: *width_px,
                    y: *height_px,
                    z: SOLID_HEIGHT_PX,
                }),
                color: Some(c),
            }),
            ShapeKind::Circle { radius_px } => {
                e.cylinders.push(disc(p.x_px, p.y_px, *radius_px, c))
            }
            ShapeKind::Polygon { points_px } => e.lines.push(LinePrimitive {
                r#type: line_primitive::Type::LineLoop as i32,
                pose: Some(pose(p.x_px, p.y_px, 0.5 * SOLID_HEIGHT_PX, p.angle_rad)),
                thickness: 3.0,
                scale_invariant: true,
                points: points_px.iter().map(|&(x, y)| point(x, y, 0.0)).collect(),
                color: Some(c),
                ..Default::default()
            }),
        }
        e.metadata.push(foxglove::messages::KeyValuePair {
            key: "attribute".to_string(),
            value: obstacle.attribute.to_string(),
        });
        entities.push(e);
    }

    entities.extend(targets.iter().map(|t| target_entity(time_ns, t)));

    SceneUpdate {
        deletions: Vec::new(),
        entities,
    }
}

/// A target: its visibility and reach discs coloured by state, and its number.
fn target_entity(time_ns: u64, target: &TargetMark) -> SceneEntity {
    let mut e = entity(time_ns, frames::WORLD, &format!("target/{}", target.number));
    let c = target_color(target.state);
    let faint = Color { a: 0.15, ..c };
    for (radius, col, z) in [
        (target.visibility_radius_px, faint, 0.1),
        (target.reach_radius_px, c, 0.2),
    ] {
        e.cylinders.push(CylinderPrimitive {
            pose: Some(pose(target.x_px, target.y_px, z, 0.0)),
            size: Some(Vector3 {
                x: 2.0 * radius,
                y: 2.0 * radius,
                z: 0.1,
            }),
            bottom_scale: 1.0,
            top_scale: 1.0,
            color: Some(col),
        });
    }
    e.texts.push(TextPrimitive {
        pose: Some(pose(target.x_px, target.y_px, 1.0, 0.0)),
        billboard: true,
        font_size: 14.0,
        scale_invariant: true,
        color: Some(color(0.0, 0.0, 0.0, 1.0)),
        text: target.number.to_string(),
    });
    e
}

/// A disc of `radius_px` centred at (x, y), standing on the floor.
fn disc(x_px: f64, y_px: f64, radius_px: f64, c: Color) -> CylinderPrimitive {
    CylinderPrimitive {
        pose: Some(pose(x_px, y_px, 0.5 * SOLID_HEIGHT_PX, 0.0)),
        size: Some(Vector3 {
            x: 2.0 * radius_px,
            y: 2.0 * radius_px,
            z: SOLID_HEIGHT_PX,
        }),
        bottom_scale: 1.0,
        top_scale: 1.0,
        color: Some(c),
    }
}

/// The rover body (a disc) and its heading (an arrow), in the `rover` frame.
pub(crate) fn rover_update(time_ns: u64, radius_px: f64) -> SceneUpdate {
    let mut e = entity(time_ns, frames::ROVER, "rover");
    e.frame_locked = true;
    e.cylinders
        .push(disc(0.0, 0.0, radius_px, color(0.15, 0.35, 0.90, 0.9)));
    e.arrows.push(ArrowPrimitive {
        pose: Some(pose(0.0, 0.0, SOLID_HEIGHT_PX + 1.0, 0.0)),
        shaft_length: 1.2 * radius_px,
        shaft_diameter: 0.15 * radius_px,
        head_length: 0.5 * radius_px,
        head_diameter: 0.4 * radius_px,
        color: Some(color(1.0, 1.0, 1.0, 1.0)),
    });
    SceneUpdate {
        deletions: Vec::new(),
        entities: vec![e],
    }
}

/// The `world` → `rover` transform.
pub(crate) fn rover_transform(time_ns: u64, pose2: Pose2) -> FrameTransform {
    FrameTransform {
        timestamp: Some(timestamp(time_ns)),
        parent_frame_id: frames::WORLD.to_string(),
        child_frame_id: frames::ROVER.to_string(),
        translation: Some(Vector3 {
            x: pose2.x_px,
            y: pose2.y_px,
            z: 0.0,
        }),
        rotation: Some(yaw(pose2.angle_rad)),
    }
}

/// The rays in the `rover` frame (world rays are moved into the body frame), coloured by
/// their length over their range: one line list per colour step, so no per-point colours.
/// Rays of a step that start at the same point share it through the line's `indices`.
#[cfg(test)]
pub(crate) fn rays_update(time_ns: u64, pose2: Pose2, rays: &[Ray]) -> SceneUpdate {
    let mut update = RaysUpdate::default();
    update.set(time_ns, pose2, rays);
    update.update
}

/// One colour step's line list being built: its points, and its indices while a start point
/// is shared.
#[derive(Debug, Default)]
struct Bucket {
    points: Vec<Point3>,
    indices: Vec<u32>,
    /// The index of the last start point.
    last_start: Option<u32>,
}

/// [`rays_update`] kept between ticks: [`set`](Self::set) rewrites the message in place, its
/// strings, point and index lists reused, so a tick's rays cost no allocation. The message
/// equals what [`rays_update`] builds for the same input.
#[derive(Debug, Default)]
pub(crate) struct RaysUpdate {
    /// The message of the last [`set`](Self::set).
    pub(crate) update: SceneUpdate,
    buckets: [Bucket; DISTANCE_STEPS + 1],
    spare: Vec<(Vec<Point3>, Vec<u32>)>,
}

impl RaysUpdate {
    pub(crate) fn set(&mut self, time_ns: u64, pose2: Pose2, rays: &[Ray]) {
        let (sin, cos) = (-pose2.angle_rad).sin_cos();
        let to_rover = |x: f64, y: f64| {
            let (dx, dy) = (x - pose2.x_px, y - pose2.y_px);
            point(
                quantize(cos * dx - sin * dy),
                quantize(sin * dx + cos * dy),
                0.0,
            )
        };
        for ray in rays {
            let (ox, oy) = ray.origin_px;
            let (s, c) = ray.angle_rad.sin_cos();
            let reach = ray.start_px + ray.length_px;
            let b = &mut self.buckets[distance_step(ray.length_px / ray.range_px)];
            let start = to_rover(ox, oy);
            let shared = b.last_start.filter(|&i| b.points[i as usize] == start);
            let i = match shared {
                Some(i) => i,
                None => {
                    b.points.push(start);
                    (b.points.len() - 1) as u32
                }
            };
            b.last_start = Some(i);
            b.points.push(to_rover(ox + c * reach, oy + s * reach));
            b.indices
                .extend_from_slice(&[i, (b.points.len() - 1) as u32]);
        }
        if self.update.entities.is_empty() {
            let mut e = entity(time_ns, frames::ROVER, "rays");
            e.frame_locked = true;
            self.update.entities.push(e);
        }
        let e = &mut self.update.entities[0];
        e.timestamp = Some(timestamp(time_ns));
        for mut line in e.lines.drain(..) {
            line.points.clear();
            line.indices.clear();
            self.spare.push((line.points, line.indices));
        }
        for (step, b) in self.buckets.iter_mut().enumerate() {
            b.last_start = None;
            if b.points.is_empty() {
                continue;
            }
            if b.indices.len() == b.points.len() {
                // Nothing shared: the indices would be 0, 1, 2, …, the default.
                b.indices.clear();
            }
            let (points, indices) = self.spare.pop().unwrap_or_default();
            e.lines.push(LinePrimitive {
                r#type: line_primitive::Type::LineList as i32,
                // No pose and z = 0: default fields cost no bytes (the floor is below z = 0).
                pose: None,
                thickness: 2.0,
                scale_invariant: true,
                points: std::mem::replace(&mut b.points, points),
                color: Some(step_color(step)),
                colors: Vec::new(),
                indices: std::mem::replace(&mut b.indices, indices),
            });
        }
    }
}

/// [`rover_transform`] written into `t`, keeping its frame-id strings.
pub(crate) fn set_rover_transform(t: &mut FrameTransform, time_ns: u64, pose2: Pose2) {
    if t.parent_frame_id != frames::WORLD || t.child_frame_id != frames::ROVER {
        *t = rover_transform(time_ns, pose2);
        return;
    }
    t.timestamp = Some(timestamp(time_ns));
    t.translation = Some(Vector3 {
        x: pose2.x_px,
        y: pose2.y_px,
        z: 0.0,
    });
    t.rotation = Some(yaw(pose2.angle_rad));
}

/// The trajectory so far as one line strip in the `world` frame.
pub(crate) fn trajectory_update(time_ns: u64, points_px: &[(f64, f64)]) -> SceneUpdate {
    let mut e = entity(time_ns, frames::WORLD, "trajectory");
    e.lines.push(LinePrimitive {
        r#type: line_primitive::Type::LineStrip as i32,
        pose: None,
        thickness: 2.0,
        scale_invariant: true,
        points: points_px.iter().map(|&(x, y)| point(x, y, 0.0)).collect(),
        color: Some(color(0.15, 0.35, 0.90, 0.7)),
        ..Default::default()
    });
    SceneUpdate {
        deletions: Vec::new(),
        entities: vec![e],
    }
}

/// The grey of the lines between the pattern image's cells: apart from black and white, so
/// that a white cell does not melt into a light panel background nor a black one into a dark.
pub(crate) const PATTERN_LINE: u8 = 96;

/// The first-layer outputs as a mono8 image, each cell `scale` × `scale` pixels; y1 = −1 is
/// black, +1 white. Missing values (a short `y1`) and NaN are drawn black. With `scale` ≥ 3
/// the cells are framed by one-pixel lines of [`PATTERN_LINE`] grey (each cell's first row
/// and column, and a last row and column closing the grid: `cols × scale + 1` pixels wide),
/// so that the grid reads as cells in any viewer.
pub(crate) fn pattern_image(time_ns: u64, pattern: &PatternFrame, scale: usize) -> RawImage {
    let scale = scale.max(1);
    let lines = scale >= 3;
    let extra = usize::from(lines);
    let width = pattern.cols * scale + extra;
    let height = pattern.rows * scale + extra;
    let mut data = Vec::with_capacity(width * height);
    let rule = vec![PATTERN_LINE; width];
    for row in 0..pattern.rows {
        let mut line: Vec<u8> = Vec::with_capacity(width);
        for col in 0..pattern.cols {
            let v = pattern_level(pattern, row, col);
            if lines {
                line.push(PATTERN_LINE);
                line.extend(std::iter::repeat_n(v, scale - 1));
            } else {
                line.extend(std::iter::repeat_n(v, scale));
            }
        }
        if lines {
            line.push(PATTERN_LINE);
            data.extend_from_slice(&rule);
        }
        for _ in extra..scale {
            data.extend_from_slice(&line);
        }
    }
    if lines {
        data.extend_from_slice(&rule);
    }
    rover_mono8(time_ns, width, height, data)
}

/// A `width` × `height` grey image (`mono8`, rows of `width` bytes) at `time_ns`, in the
/// rover's frame: the rover's perception, a frame of the transform tree.
pub(crate) fn rover_mono8(time_ns: u64, width: usize, height: usize, data: Vec<u8>) -> RawImage {
    RawImage {
        timestamp: Some(timestamp(time_ns)),
        frame_id: frames::ROVER.to_string(),
        width: width as u32,
        height: height as u32,
        encoding: "mono8".to_string(),
        step: width as u32,
        data: data.into(),
    }
}

/// The grey level (0 black … 255 white) of a first-layer output: y1 = −1 black, +1 white;
/// missing values and NaN black.
pub(crate) fn pattern_level(pattern: &PatternFrame, row: usize, col: usize) -> u8 {
    let y = pattern
        .y1
        .get(row * pattern.cols + col)
        .copied()
        .unwrap_or(-1.0);
    if y.is_finite() {
        ((y.clamp(-1.0, 1.0) + 1.0) * 127.5).round() as u8
    } else {
        0
    }
}

/// A cell's level on the grid: white (255) where y1 > 0, black (0) elsewhere (NaN and
/// missing values too): the cells as the pattern code (7.6) reads them, bit set where
/// y1 > 0. The grid is therefore written again only when the pattern code changes, not on
/// every small change of an unsaturated cell (the image has the grey levels).
pub(crate) fn grid_level(pattern: &PatternFrame, row: usize, col: usize) -> u8 {
    let y = pattern.y1.get(row * pattern.cols + col).copied();
    if matches!(y, Some(y) if y > 0.0) {
        255
    } else {
        0
    }
}

/// The side of the pattern grid drawn beside the arena, pixels (scene units).
pub(crate) const GRID_SIDE_PX: f64 = 120.0;
/// The gap between the arena's right edge and the grid, pixels.
pub(crate) const GRID_GAP_PX: f64 = 20.0;

/// Where the pattern grid is drawn in the `world` frame: its top-left corner (x, y) and the
/// side of a cell. Beside the arena (to the right of its floor, top edges level), so a
/// top-down 3D view of the arena shows it too.
pub(crate) fn grid_placement(size_px: (f64, f64), rows: usize, cols: usize) -> (f64, f64, f64) {
    let cell = GRID_SIDE_PX / rows.max(cols).max(1) as f64;
    (size_px.0 + GRID_GAP_PX, size_px.1, cell)
}

/// The first layer as a grid of cubes beside the arena (`world` frame), black and white as
/// the pattern code reads it (row 0 at the top, as in [`pattern_image`]): the pattern in any 3D panel, whether or not the
/// viewer's Image panel draws the image. `levels` are the cells' levels, row-major
/// ([`grid_level`]). A black square carries one cube per cell that is not black (black
/// cells are the square showing through), so that a message holds only
/// what differs from an all-black grid.
pub(crate) fn pattern_grid(
    time_ns: u64,
    size_px: (f64, f64),
    rows: usize,
    cols: usize,
    levels: &[u8],
) -> SceneUpdate {
    let (left, top, cell) = grid_placement(size_px, rows, cols);
    let (w, h) = (cols as f64 * cell, rows as f64 * cell);
    // No timestamp: the frame is the fixed one, and a message is then the same bytes each
    // time the same pattern comes back (the patterns recur), which compresses to little.
    let _ = time_ns;
    let mut e = SceneEntity {
        frame_id: frames::WORLD.to_string(),
        id: "pattern".to_string(),
        ..Default::default()
    };
    let border = 0.06 * cell;
    e.cubes.push(CubePrimitive {
        pose: Some(pose(left + 0.5 * w, top - 0.5 * h, -0.5, 0.0)),
        size: Some(Vector3 {
            x: w + 2.0 * border,
            y: h + 2.0 * border,
            z: 1.0,
        }),
        color: Some(color(0.0, 0.0, 0.0, 1.0)),
    });
    for row in 0..rows {
        for col in 0..cols {
            let level = levels.get(row * cols + col).copied().unwrap_or(0);
            if level == 0 {
                continue;
            }
            let v = f64::from(level) / 255.0;
            e.cubes.push(CubePrimitive {
                pose: Some(pose(
                    left + (col as f64 + 0.5) * cell,
                    top - (row as f64 + 0.5) * cell,
                    0.5,
                    0.0,
                )),
                size: Some(Vector3 {
                    x: cell - 2.0 * border,
                    y: cell - 2.0 * border,
                    z: 1.0,
                }),
                color: Some(color(v, v, v, 1.0)),
            });
        }
    }
    SceneUpdate {
        deletions: Vec::new(),
        entities: vec![e],
    }
}

#[cfg(test)]
mod tests;
