//! The recorder as an episode observer: turns the world and the controller's telemetry into
//! [`TickFrame`]s each tick (the glue between `sim`/`control` and the plain-data recorder).

use std::collections::BTreeMap;
use std::path::Path;

use super::{
    ArenaScene, Event, EventKind, McapRecorder, PatternFrame, Pose2, Ray, RecordOptions,
    RecordingSummary, RunMetadata, SensorReading, Shape, ShapeKind, TargetMark, TargetState,
    TickFrame, Wall,
};
use crate::control::{EpisodeObserver, EpisodeSummary, Telemetry, TickRecord};
use crate::error::Result;
use crate::sim::{Arena, ObstacleShape, World};

/// The arena as a scene: the implied border walls (outside the arena), the extra walls, the
/// obstacles with their attributes and the targets.
pub fn arena_scene(arena: &Arena, world: &World) -> ArenaScene {
    let (w, h) = (arena.size_px.0 as f64, arena.size_px.1 as f64);
    let t = arena.border_thickness_px as f64;
    let half = 0.5 * t;
    let wall = |a: (f64, f64), b: (f64, f64), thickness_px| Wall {
        from_px: a,
        to_px: b,
        thickness_px,
    };
    let mut walls = vec![
        wall((-t, -half), (w + t, -half), t),
        wall((w + half, -t), (w + half, h + t), t),
        wall((w + t, h + half), (-t, h + half), t),
        wall((-half, h + t), (-half, -t), t),
    ];
    walls.extend(arena.walls.iter().map(|x| {
        wall(
            (x.from_px.0 as f64, x.from_px.1 as f64),
            (x.to_px.0 as f64, x.to_px.1 as f64),
            x.thickness_px as f64,
        )
    }));
    let obstacles = arena
        .obstacles
        .iter()
        .map(|o| {
            let (kind, pose) = match &o.shape {
                ObstacleShape::Rect {
                    center_px,
                    half_extents_px,
                    angle_rad,
                } => (
                    ShapeKind::Rect {
                        width_px: 2.0 * half_extents_px.0 as f64,
                        height_px: 2.0 * half_extents_px.1 as f64,
                    },
                    Pose2 {
                        x_px: center_px.0 as f64,
                        y_px: center_px.1 as f64,
                        angle_rad: *angle_rad as f64,
                    },
                ),
                ObstacleShape::Circle {
                    center_px,
                    radius_px,
                } => (
                    ShapeKind::Circle {
                        radius_px: *radius_px as f64,
                    },
                    Pose2 {
                        x_px: center_px.0 as f64,
                        y_px: center_px.1 as f64,
                        angle_rad: 0.0,
                    },
                ),
                ObstacleShape::Polygon { points_px } => (
                    ShapeKind::Polygon {
                        points_px: points_px.iter().map(|p| (p.0 as f64, p.1 as f64)).collect(),
                    },
                    Pose2::default(),
                ),
            };
            Shape {
                kind,
                pose,
                attribute: o.attribute,
            }
        })
        .collect();
    ArenaScene {
        size_px: (w, h),
        walls,
        obstacles,
        targets: target_marks(world, None),
    }
}

fn target_marks(world: &World, just_reached: Option<u32>) -> Vec<TargetMark> {
    world
        .targets()
        .iter()
        .map(|t| TargetMark {
            number: t.number,
            x_px: t.position_px.0 as f64,
            y_px: t.position_px.1 as f64,
            reach_radius_px: t.reach_radius_px as f64,
            visibility_radius_px: t.visibility_radius_px as f64,
            state: if just_reached == Some(t.number) {
                TargetState::Reached
            } else if t.enabled {
                TargetState::Active
            } else {
                TargetState::Disabled
            },
        })
        .collect()
}

/// Records an episode to MCAP, one frame per tick.
///
/// An episode may span several worlds (an experiment that restarts the rover in a fresh world
/// after a failed cycle): the recording's tick and time then continue from the last tick
/// instead of going back to zero.
pub struct McapObserver {
    recorder: Option<McapRecorder>,
    /// Added to the world's tick, so that a restarted world continues the recording's clock.
    tick_offset: u64,
    /// The last tick recorded (with the offset).
    last_tick: Option<u64>,
    telemetry: Telemetry,
    targets_so_far: u64,
    last_targets: Vec<TargetMark>,
    summary: Option<RecordingSummary>,
}

impl McapObserver {
    /// Open the recording (under a temporary name until the episode ends) before the episode
    /// runs: an unwritable or existing path fails here, before any work.
    pub fn create(
        path: &Path,
        force: bool,
        metadata: &RunMetadata,
        arena: &Arena,
        world: &World,
        options: RecordOptions,
    ) -> Result<Self> {
        let scene = arena_scene(arena, world);
        let last_targets = scene.targets.clone();
        let recorder = McapRecorder::create_with_options(path, force, metadata, &scene, options)?;
        Ok(Self {
            recorder: Some(recorder),
            tick_offset: 0,
            last_tick: None,
            telemetry: Telemetry::default(),
            targets_so_far: 0,
            last_targets,
            summary: None,
        })
    }

    /// The finished recording's summary, after the episode ended.
    pub fn summary(&self) -> Option<&RecordingSummary> {
        self.summary.as_ref()
    }

    fn frame(&mut self, world: &World, r: &TickRecord<'_>) -> TickFrame {
        let pose = r.outcome.pose;
        let (x, y, heading) = (pose.x_px as f64, pose.y_px as f64, pose.heading_rad as f64);
        let radius = world.arena().rover.radius_px as f64;
        // The observation the controller acted on was taken at the start of the tick; the
        // rays are drawn from the pose it was taken at.
        let seen = r.observation;
        let (sx, sy, sh) = (
            seen.pose.x_px as f64,
            seen.pose.y_px as f64,
            seen.pose.heading_rad as f64,
        );
        let mut rays = Vec::new();
        let mut sensors = Vec::new();
        for (spec, reading) in world.sensor_suite().distance.iter().zip(&seen.distance) {
            let n = spec.rays.max(1);
            for k in 0..n {
                let f = if n == 1 {
                    0.5
                } else {
                    k as f64 / (n - 1) as f64
                };
                let a = sh + spec.angle_rad as f64 + (2.0 * f - 1.0) * spec.half_cone_rad as f64;
                rays.push(Ray {
                    origin_px: (sx + radius * a.cos(), sy + radius * a.sin()),
                    angle_rad: a,
                    length_px: reading.raw_px as f64,
                    range_px: spec.range_px as f64,
                    hit: reading.raw_px < spec.range_px,
                });
            }
            sensors.push(SensorReading {
                name: spec.role.name().to_string(),
                raw_px: reading.raw_px as f64,
                scaled: reading.scaled as f64,
            });
        }
        if let Some(phase) = &seen.target_phase {
            sensors.push(SensorReading {
                name: "phase".into(),
                raw_px: phase.angle_rad as f64,
                scaled: phase.scaled as f64,
            });
        }
        self.telemetry.clear();
        r.controller.telemetry(&mut self.telemetry);
        let mut scalars: BTreeMap<String, f64> = self
            .telemetry
            .scalars
            .iter()
            .map(|(k, v)| (k.to_string(), *v))
            .collect();
        scalars.insert("turn_rad".into(), r.command.turn_rad as f64);
        scalars.insert("step_px".into(), r.command.step_px as f64);
        scalars.insert("collisions".into(), r.collisions_total as f64);
        let mut events: Vec<Event> = self
            .telemetry
            .events
            .iter()
            .map(|(kind, message)| Event {
                kind: match *kind {
                    "new_pattern" => EventKind::NewPattern,
                    "ltm_promotion" => EventKind::LtmPromotion,
                    "ltm_replay" => EventKind::LtmReplay,
                    _ => EventKind::Info,
                },
                message: message.clone(),
            })
            .collect();
        for _ in 0..r.outcome.collisions_started {
            events.push(Event {
                kind: EventKind::Collision,
                message: format!("collision at ({x:.1}, {y:.1})"),
            });
        }
        let mut targets_changed = None;
        if let Some(n) = r.outcome.target_reached {
            self.targets_so_far += 1;
            events.push(Event {
                kind: EventKind::TargetReached,
                message: format!("target {n} reached"),
            });
            targets_changed = Some(target_marks(world, Some(n)));
        } else {
            let now = target_marks(world, None);
            if now != self.last_targets {
                targets_changed = Some(now);
            }
        }
        if let Some(t) = &targets_changed {
            self.last_targets = t.clone();
        }
        scalars.insert("targets".into(), self.targets_so_far as f64);
        let mut tick = world.tick() + self.tick_offset;
        if let Some(last) = self.last_tick {
            if tick <= last {
                // A fresh world: continue the clock.
                self.tick_offset = last + 1 - world.tick();
                tick = last + 1;
            }
        }
        self.last_tick = Some(tick);
        TickFrame {
            tick,
            time_s: tick as f64 * world.params().dt_s as f64,
            pose: Pose2 {
                x_px: x,
                y_px: y,
                angle_rad: heading,
            },
            rover_radius_px: radius,
            rays,
            sensors,
            pattern: self
                .telemetry
                .pattern
                .as_ref()
                .map(|(rows, cols, y1, code)| PatternFrame {
                    rows: *rows,
                    cols: *cols,
                    y1: y1.clone(),
                    code: *code,
                }),
            scalars,
            events,
            targets_changed,
        }
    }
}

impl EpisodeObserver for McapObserver {
    fn on_tick(&mut self, world: &World, record: &TickRecord<'_>) -> Result<()> {
        let frame = self.frame(world, record);
        if let Some(rec) = self.recorder.as_mut() {
            rec.record(&frame)?;
        }
        Ok(())
    }

    fn on_episode_end(&mut self, _world: &World, _summary: &EpisodeSummary) -> Result<()> {
        if let Some(rec) = self.recorder.take() {
            self.summary = Some(rec.finish()?);
        }
        Ok(())
    }
}
