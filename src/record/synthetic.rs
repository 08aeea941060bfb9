//! A synthetic episode (no physics, no controller) for the recorder's tests, its benchmark and
//! for trying the Foxglove layout: the rover circles the arena, 3 sensors × 5 rays, a 4 × 4
//! pattern, ten scalars, a target reached every 100 ticks and a collision every 37. Pure
//! functions of the tick index, so two calls give the same frames.

use std::collections::BTreeMap;

use super::schema::{
    ArenaScene, Event, EventKind, PatternFrame, Pose2, Ray, SensorReading, Shape, ShapeKind,
    TargetMark, TargetMarkState, TickFrame, WallMark,
};

/// Control tick period of the synthetic episode, seconds.
pub const TICK_S: f64 = 0.05;

/// A 600 × 400 px arena with 4 walls, 3 obstacles and 5 targets.
pub fn scene() -> ArenaScene {
    let (w, h) = (600.0, 400.0);
    let wall = |a, b| WallMark {
        from_px: a,
        to_px: b,
        thickness_px: 6.0,
    };
    ArenaScene {
        size_px: (w, h),
        walls: vec![
            wall((0.0, 0.0), (w, 0.0)),
            wall((w, 0.0), (w, h)),
            wall((w, h), (0.0, h)),
            wall((0.0, h), (0.0, 0.0)),
        ],
        obstacles: vec![
            Shape {
                kind: ShapeKind::Rect {
                    width_px: 60.0,
                    height_px: 30.0,
                },
                pose: Pose2 {
                    x_px: 150.0,
                    y_px: 120.0,
                    angle_rad: 0.3,
                },
                attribute: 0,
            },
            Shape {
                kind: ShapeKind::Circle { radius_px: 25.0 },
                pose: Pose2 {
                    x_px: 420.0,
                    y_px: 260.0,
                    angle_rad: 0.0,
                },
                attribute: 1,
            },
            Shape {
                kind: ShapeKind::Polygon {
                    points_px: vec![(-20.0, -20.0), (25.0, -10.0), (0.0, 30.0)],
                },
                pose: Pose2 {
                    x_px: 300.0,
                    y_px: 330.0,
                    angle_rad: 0.0,
                },
                attribute: 2,
            },
        ],
        targets: targets(0),
    }
}

/// The targets after `reached` of them were reached (in number order).
pub fn targets(reached: usize) -> Vec<TargetMark> {
    (0..5)
        .map(|i| TargetMark {
            number: i as u32 + 1,
            x_px: 80.0 + 110.0 * i as f64,
            y_px: if i % 2 == 0 { 60.0 } else { 340.0 },
            reach_radius_px: 12.0,
            visibility_radius_px: 80.0,
            state: if i < reached {
                TargetMarkState::Reached
            } else if i == reached {
                TargetMarkState::Active
            } else {
                TargetMarkState::Disabled
            },
        })
        .collect()
}

/// The frame of tick `tick`.
pub fn frame(tick: u64) -> TickFrame {
    let t = tick as f64 * TICK_S;
    let phase = 0.2 * t;
    let pose = Pose2 {
        x_px: 300.0 + 200.0 * phase.cos(),
        y_px: 200.0 + 120.0 * phase.sin(),
        angle_rad: phase + std::f64::consts::FRAC_PI_2,
    };
    let radius_px = 10.0;
    let mut rays = Vec::with_capacity(15);
    let mut sensors = Vec::with_capacity(3);
    for (s, (name, mount_rad)) in [("left", 0.8), ("front", 0.0), ("right", -0.8)]
        .into_iter()
        .enumerate()
    {
        let range_px = 120.0;
        let mut min_px = range_px;
        for r in 0..5 {
            let angle_rad = pose.angle_rad + mount_rad + 0.15 * (r as f64 - 2.0);
            let length_px = (60.0 + 55.0 * (0.7 * t + s as f64 + 0.4 * r as f64).sin()).max(5.0);
            let hit = length_px < range_px;
            min_px = min_px.min(length_px);
            rays.push(Ray {
                origin_px: (
                    pose.x_px + radius_px * (pose.angle_rad + mount_rad).cos(),
                    pose.y_px + radius_px * (pose.angle_rad + mount_rad).sin(),
                ),
                angle_rad,
                start_px: 0.0,
                length_px,
                range_px,
                hit,
            });
        }
        sensors.push(SensorReading {
            name: name.to_string(),
            raw_px: min_px,
            scaled: 2.0 * min_px / range_px - 1.0,
        });
    }
    let code = (tick / 20) % 7;
    let y1 = (0..16)
        .map(|i| {
            if (code >> (i % 3)) & 1 == 1 {
                1.0
            } else {
                -1.0
            }
        })
        .collect();
    let pattern = PatternFrame {
        rows: 4,
        cols: 4,
        y1,
        code,
    };
    let mut scalars = BTreeMap::new();
    let k = |x: f64| (0.5 + 0.5 * x).clamp(0.0, 1.0);
    scalars.insert("rf".to_string(), (0.3 * t).sin());
    scalars.insert("drf".to_string(), 0.3 * (0.3 * t).cos());
    scalars.insert("a_q".to_string(), k((0.1 * t).sin()));
    scalars.insert("k_o".to_string(), k((0.2 * t).cos()));
    scalars.insert("k_a".to_string(), k((0.25 * t).sin()));
    scalars.insert("k_p".to_string(), k((0.15 * t).cos()));
    scalars.insert("turn_rad".to_string(), 0.01);
    scalars.insert("step_px".to_string(), 2.0);
    scalars.insert("collisions".to_string(), (tick / 37) as f64);
    scalars.insert("targets".to_string(), (tick / 100).min(5) as f64);
    scalars.insert(
        "new_pattern".to_string(),
        f64::from(tick.is_multiple_of(20)),
    );
    let mut events = Vec::new();
    let mut targets_changed = None;
    if tick > 0 && tick.is_multiple_of(100) && tick / 100 <= 5 {
        let n = (tick / 100) as usize;
        events.push(Event {
            kind: EventKind::TargetReached,
            message: format!("target {n} reached at tick {tick}"),
        });
        targets_changed = Some(targets(n));
    }
    if tick > 0 && tick.is_multiple_of(37) {
        events.push(Event {
            kind: EventKind::Collision,
            message: format!("collision at tick {tick}"),
        });
    }
    if tick.is_multiple_of(20) {
        events.push(Event {
            kind: EventKind::NewPattern,
            message: format!("new pattern {code}"),
        });
    }
    TickFrame {
        tick,
        time_s: t,
        pose,
        rover_radius_px: radius_px,
        rays,
        sensors,
        pattern: Some(pattern),
        scalars,
        events,
        targets_changed,
    }
}
