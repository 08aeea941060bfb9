//! The scene encoders' tests.

use super::*;

#[test]
fn distance_steps_go_from_red_near_to_green_far() {
    assert_eq!(distance_step(0.0), 0);
    assert_eq!(distance_step(1.0), DISTANCE_STEPS);
    assert_eq!(distance_step(7.0), DISTANCE_STEPS);
    assert_eq!(distance_step(-1.0), 0);
    assert_eq!(distance_step(f64::NAN), DISTANCE_STEPS);
    let near = step_color(0);
    let far = step_color(DISTANCE_STEPS);
    assert_eq!((near.r, near.g), (1.0, 0.0));
    assert_eq!((far.r, far.g), (0.0, 1.0));
}

#[test]
fn the_pattern_image_maps_minus_one_to_black_and_scales_each_cell() {
    let pattern = PatternFrame {
        rows: 2,
        cols: 2,
        y1: vec![-1.0, 1.0, 0.0, f64::NAN],
        code: 0,
    };
    let image = pattern_image(0, &pattern, 2);
    assert_eq!((image.width, image.height, image.step), (4, 4, 4));
    assert_eq!(
        image.data.as_ref(),
        &[0, 0, 255, 255, 0, 0, 255, 255, 128, 128, 0, 0, 128, 128, 0, 0]
    );
    // A short y1 is drawn black, not a panic.
    let short = PatternFrame {
        rows: 4,
        cols: 4,
        y1: vec![1.0],
        code: 0,
    };
    assert_eq!(pattern_image(0, &short, 1).data.len(), 16);
}

#[test]
fn rays_are_moved_into_the_rover_frame() {
    let pose2 = Pose2 {
        x_px: 100.0,
        y_px: 50.0,
        angle_rad: std::f64::consts::FRAC_PI_2,
    };
    // A ray from the rover centre straight ahead (world +y) of length 10.
    let ray = Ray {
        origin_px: (100.0, 50.0),
        angle_rad: std::f64::consts::FRAC_PI_2,
        start_px: 0.0,
        length_px: 10.0,
        range_px: 20.0,
        hit: true,
    };
    let update = rays_update(0, pose2, &[ray]);
    let line = &update.entities[0].lines[0];
    assert_eq!((line.points[0].x, line.points[0].y), (0.0, 0.0));
    assert_eq!((line.points[1].x, line.points[1].y), (10.0, 0.0));
    assert_eq!(line.color, Some(step_color(4)));
}

#[test]
fn rays_from_one_point_share_it_and_reach_past_their_start() {
    let pose2 = Pose2::default();
    // Two rays cast from the centre, measured from a 5 px surface; the same colour step.
    let ray = |angle_rad: f64| Ray {
        origin_px: (0.0, 0.0),
        angle_rad,
        start_px: 5.0,
        length_px: 10.0,
        range_px: 20.0,
        hit: true,
    };
    let update = rays_update(0, pose2, &[ray(0.0), ray(std::f64::consts::FRAC_PI_2)]);
    let line = &update.entities[0].lines[0];
    let xy: Vec<_> = line.points.iter().map(|p| (p.x, p.y)).collect();
    assert_eq!(xy, [(0.0, 0.0), (15.0, 0.0), (0.0, 15.0)]);
    assert_eq!(line.indices, [0, 1, 0, 2]);
    assert_eq!(line.color, Some(step_color(4)));
    // Rays from different points need no indices.
    let mut apart = ray(0.0);
    apart.origin_px = (1.0, 0.0);
    let update = rays_update(0, pose2, &[ray(0.0), apart]);
    assert!(update.entities[0].lines[0].indices.is_empty());
    assert_eq!(update.entities[0].lines[0].points.len(), 4);
}

#[test]
fn the_reused_rays_and_transform_equal_fresh_ones() {
    let mut rays = RaysUpdate::default();
    let mut tf = FrameTransform::default();
    for tick in [0u64, 1, 57, 200, 201] {
        let frame = crate::record::synthetic::frame(tick);
        // Fewer rays now and then, so buckets empty and fill again.
        let n = if tick % 2 == 0 { frame.rays.len() } else { 4 };
        let ns = tick * 50_000_000;
        rays.set(ns, frame.pose, &frame.rays[..n]);
        assert_eq!(rays.update, rays_update(ns, frame.pose, &frame.rays[..n]));
        set_rover_transform(&mut tf, ns, frame.pose);
        assert_eq!(tf, rover_transform(ns, frame.pose));
    }
}

#[test]
fn the_pattern_image_frames_its_cells_with_grey_lines() {
    let pattern = PatternFrame {
        rows: 1,
        cols: 2,
        y1: vec![-1.0, 1.0],
        code: 0,
    };
    let image = pattern_image(0, &pattern, 3);
    assert_eq!((image.width, image.height, image.step), (7, 4, 7));
    let l = PATTERN_LINE;
    #[rustfmt::skip]
    let expected = [
        l, l, l, l, l, l, l,
        l, 0, 0, l, 255, 255, l,
        l, 0, 0, l, 255, 255, l,
        l, l, l, l, l, l, l,
    ];
    assert_eq!(image.data.as_ref(), &expected);
}

#[test]
fn the_grid_draws_a_cube_per_cell_that_is_not_black_beside_the_arena() {
    let pattern = PatternFrame {
        rows: 2,
        cols: 2,
        y1: vec![1.0, -1.0, 0.1, f64::NAN],
        code: 0,
    };
    let levels: Vec<u8> = (0..4).map(|i| grid_level(&pattern, i / 2, i % 2)).collect();
    assert_eq!(levels, [255, 0, 255, 0]);
    let update = pattern_grid(0, (300.0, 200.0), 2, 2, &levels);
    let e = &update.entities[0];
    assert_eq!(e.frame_id, frames::WORLD);
    // The black square, then the white cells: top left and bottom left (y1 = 0.1 > 0).
    assert_eq!(e.cubes.len(), 3);
    let at = |i: usize| {
        let p = e.cubes[i].pose.as_ref().unwrap().position.as_ref().unwrap();
        (p.x, p.y)
    };
    let cell = GRID_SIDE_PX / 2.0;
    let left = 300.0 + GRID_GAP_PX;
    assert_eq!(at(1), (left + 0.5 * cell, 200.0 - 0.5 * cell));
    assert_eq!(at(2), (left + 0.5 * cell, 200.0 - 1.5 * cell));
    assert_eq!(e.cubes[1].color.as_ref().unwrap().r, 1.0);
    assert!(at(0).0 > 300.0, "beside the arena, not on it");
}

#[test]
fn timestamps_split_nanoseconds() {
    let t = timestamp(3_250_000_001);
    assert_eq!((t.sec(), t.nsec()), (3, 250_000_001));
}
