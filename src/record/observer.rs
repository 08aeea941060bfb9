//! The recorder as an episode observer: turns the world and the controller's telemetry into
//! [`TickFrame`](crate::record::TickFrame)s each tick (the glue between `sim`/`control` and the
//! plain-data recorder). This is the one file of `record` that knows the control loop's
//! [`TickRecord`] and the [`World`]: it copies each tick into the writer's compact
//! [`RawTick`], which the writer side turns into the frame.

use std::path::Path;
use std::sync::Arc;

use super::live::{LiveServer, Pacer};
use super::schema::{
    ArenaScene, Pose2, RunMetadata, Shape, ShapeKind, TargetMark, TargetMarkState, WallMark,
};
use super::write::{FrameBuilder, McapRecorder, RawTick, RecordOptions, RecordingSummary};
use crate::control::{EpisodeObserver, EpisodeSummary, TickRecord};
use crate::error::Result;
use crate::sim::TargetState;
use crate::sim::{Arena, ObstacleShape, World};

/// `metadata` with what the world was, for a replay to tell: the arena's sensor and actuation
/// noise (`param.noise.range_sigma`, `…dropout`, `…turn_sigma`, `…step_sigma`) when it has
/// any, and the name of an arena `arena generate` made (`param.arena_name`:
/// `generated-KIND-seedS…`, which names the generator's kind and seed) when the metadata's
/// `arena` is another name for it (its file), and the basic behaviours of a set other than the
/// chapter's (`param.behaviours`: `optomotor,avoidance,phonotaxis,wander`). A noiseless shipped
/// arena and the chapter's behaviours add nothing.
fn described(metadata: &RunMetadata, world: &World, options: &RecordOptions) -> RunMetadata {
    let mut out = metadata.clone();
    if let Some(set) = options.behaviours.as_ref().filter(|b| !b.is_chapter()) {
        out.parameters
            .entry("behaviours".to_string())
            .or_insert_with(|| set.to_string());
    }
    let arena = world.arena();
    if let Some(noise) = arena.noise.as_ref().filter(|n| !n.is_zero()) {
        for (key, value) in [
            ("noise.range_sigma", noise.range_sigma),
            ("noise.dropout", noise.dropout),
            ("noise.turn_sigma", noise.turn_sigma),
            ("noise.step_sigma", noise.step_sigma),
        ] {
            out.parameters
                .entry(key.to_string())
                .or_insert_with(|| value.to_string());
        }
    }
    if arena.name.starts_with("generated-") && !metadata.arena.contains(&arena.name) {
        out.parameters
            .entry("arena_name".to_string())
            .or_insert_with(|| arena.name.clone());
    }
    out
}

/// The writer-side frame builder of `world`'s rover and distance sensors.
fn frame_builder(world: &World) -> FrameBuilder {
    FrameBuilder::new(
        world.arena().rover.radius_px as f64,
        world.sensor_suite().distance.clone(),
    )
}

/// The arena as a scene: the implied border walls (outside the arena), the extra walls, the
/// obstacles with their attributes and the targets.
pub fn arena_scene(arena: &Arena, world: &World) -> ArenaScene {
    let (w, h) = (arena.size_px.0 as f64, arena.size_px.1 as f64);
    let t = arena.border_thickness_px as f64;
    let half = 0.5 * t;
    let wall = |a: (f64, f64), b: (f64, f64), thickness_px| WallMark {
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

fn target_mark(t: &TargetState, just_reached: Option<u32>) -> TargetMark {
    TargetMark {
        number: t.number,
        x_px: t.position_px.0 as f64,
        y_px: t.position_px.1 as f64,
        reach_radius_px: t.reach_radius_px as f64,
        visibility_radius_px: t.visibility_radius_px as f64,
        state: if just_reached == Some(t.number) {
            TargetMarkState::Reached
        } else if t.enabled {
            TargetMarkState::Active
        } else {
            TargetMarkState::Disabled
        },
    }
}

fn target_marks(world: &World, just_reached: Option<u32>) -> Vec<TargetMark> {
    world
        .targets()
        .iter()
        .map(|t| target_mark(t, just_reached))
        .collect()
}

/// Whether the world's targets still look like `marks` (compared without allocating).
fn same_marks(world: &World, marks: &[TargetMark]) -> bool {
    let targets = world.targets();
    targets.len() == marks.len()
        && targets
            .iter()
            .zip(marks)
            .all(|(t, m)| target_mark(t, None) == *m)
}

/// The controllers without a Turing pattern: their recordings' pattern panel shows a caption
/// saying so ([`RecordOptions::pattern_note`]).
const WITHOUT_PATTERN: [&str; 3] = ["basic", "random", "random-motor"];

/// Records an episode to MCAP, one frame per tick, and/or streams it live
/// ([`super::live::LiveServer`]).
///
/// On the episode's thread it only copies the tick (a `RawTick`, allocation-free once the
/// writer hands ticks back); the frame is built on the recorder's writer thread. With a file
/// and the live server, that one writer logs each message to both.
///
/// Live without a file: while no client is subscribed the observer only counts the tick (no
/// copy, no writer); when one subscribes it starts a writer from the world as it is then (the
/// scene at once, the path drawn from then on, `targets` counted from the episode's start,
/// `drf` 0 on that first tick), and stops it when the last one leaves.
///
/// An episode may span several worlds (an experiment that restarts the rover in a fresh world
/// after a failed cycle): the recording's tick and time then continue from the last tick
/// instead of going back to zero.
pub struct McapObserver {
    /// The file's writer (with the live channels too when both), or the live-only writer
    /// while a client watches.
    recorder: Option<McapRecorder>,
    /// Live without a file.
    live: Option<LiveOnly>,
    /// `--speed`: keeps simulated time behind real time × speed.
    pacer: Option<Pacer>,
    /// Whether ticks go to the writer one by one (paced live streams).
    flush_every_tick: bool,
    /// Added to the world's tick, so that a restarted world continues the recording's clock.
    tick_offset: u64,
    /// The last tick recorded (with the offset).
    last_tick: Option<u64>,
    last_targets: Vec<TargetMark>,
    summary: Option<RecordingSummary>,
}

/// The state of a live-only stream kept while nobody watches: enough to start a writer that
/// continues the episode's counts when a client subscribes.
struct LiveOnly {
    server: Arc<LiveServer>,
    /// The arena without its targets' current state (filled in when a writer starts).
    scene: ArenaScene,
    options: RecordOptions,
    /// Ticks of the episode so far, streamed or not.
    ticks: u64,
    /// Targets reached so far.
    targets_found: u64,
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
        Self::open(Some((path, force)), None, metadata, arena, world, options)
    }

    /// A recording to `file` (path, force), a live stream to `live`, or both (the same
    /// messages to each). `live`'s pacing ([`LiveServer::speed`]) paces the episode. Each
    /// observer with `live` is a new episode for its clients ([`LiveServer::new_episode`],
    /// named `name` of the metadata's controller and seed).
    pub fn open(
        file: Option<(&Path, bool)>,
        live: Option<&Arc<LiveServer>>,
        metadata: &RunMetadata,
        arena: &Arena,
        world: &World,
        options: RecordOptions,
    ) -> Result<Self> {
        let described = described(metadata, world, &options);
        let metadata = &described;
        let mut options = options;
        if options.pattern_note.is_none() && WITHOUT_PATTERN.contains(&metadata.controller.as_str())
        {
            options.pattern_note = Some(metadata.controller.clone());
        }
        let scene = arena_scene(arena, world);
        let last_targets = scene.targets.clone();
        let paced = live.and_then(|l| l.speed());
        // The episode's name, before its writer links (which logs it on its first live tick).
        if let Some(server) = live {
            let phase = metadata
                .parameters
                .get("phase")
                .map_or(String::new(), |p| format!("{p} "));
            server.new_episode(&format!(
                "{phase}{} seed {} in {}",
                metadata.controller, metadata.seed, metadata.arena
            ));
        }
        let recorder = match file {
            Some((path, force)) => {
                let builder = frame_builder(world);
                let mut recorder = McapRecorder::create_inner(
                    path,
                    force,
                    metadata,
                    &scene,
                    options.clone(),
                    Some(builder),
                    live.map(|l| l.link()),
                )?;
                recorder.set_flush_every_tick(paced.is_some());
                Some(recorder)
            }
            None if live.is_none() => {
                return Err(crate::error::Error::InvalidParam(
                    "an episode observer needs a file or a live server".into(),
                ))
            }
            None => None,
        };
        let live = match (file, live) {
            (None, Some(server)) => Some(LiveOnly {
                server: server.clone(),
                scene: ArenaScene {
                    targets: Vec::new(),
                    ..scene
                },
                options,
                ticks: 0,
                targets_found: 0,
            }),
            _ => None,
        };
        Ok(Self {
            recorder,
            live,
            pacer: paced.map(Pacer::new),
            flush_every_tick: paced.is_some(),
            tick_offset: 0,
            last_tick: None,
            last_targets,
            summary: None,
        })
    }

    /// The finished recording's summary, after the episode ended (none for a live stream
    /// without a file).
    pub fn summary(&self) -> Option<&RecordingSummary> {
        self.summary.as_ref()
    }

    /// Live without a file: starts the writer when a client subscribed, stops it when the
    /// last one left, and counts the tick.
    fn follow_watchers(&mut self, world: &World, record: &TickRecord<'_>) -> Result<()> {
        let Some(live) = self.live.as_mut() else {
            return Ok(());
        };
        match (live.server.watched(), self.recorder.is_some()) {
            (true, false) => {
                let targets = target_marks(world, None);
                let scene = ArenaScene {
                    targets: targets.clone(),
                    ..live.scene.clone()
                };
                let mut builder = frame_builder(world);
                builder.targets_so_far = live.targets_found;
                let mut recorder = McapRecorder::live_only(
                    &scene,
                    live.options.clone(),
                    builder,
                    live.server.link(),
                    live.ticks,
                )?;
                recorder.set_flush_every_tick(self.flush_every_tick);
                self.last_targets = targets;
                self.recorder = Some(recorder);
            }
            (false, true) => {
                if let Some(rec) = self.recorder.take() {
                    rec.finish()?;
                }
            }
            _ => {}
        }
        live.ticks += 1;
        if record.outcome.target_reached.is_some() {
            live.targets_found += 1;
        }
        Ok(())
    }
}

impl EpisodeObserver for McapObserver {
    fn on_tick(&mut self, world: &World, record: &TickRecord<'_>) -> Result<()> {
        let mut tick = world.tick() + self.tick_offset;
        if let Some(last) = self.last_tick {
            if tick <= last {
                // A fresh world: continue the clock.
                self.tick_offset = last + 1 - world.tick();
                tick = last + 1;
            }
        }
        self.last_tick = Some(tick);
        self.follow_watchers(world, record)?;
        if let Some(rec) = self.recorder.as_mut() {
            let mut raw = rec.spare_raw();
            raw.fill(world, tick, record, &mut self.last_targets);
            rec.record_raw(raw)?;
        }
        if let Some(pacer) = self.pacer.as_mut() {
            pacer.pace(tick as f64 * world.params().dt_s as f64);
        }
        Ok(())
    }

    fn on_episode_end(&mut self, _world: &World, summary: &EpisodeSummary) -> Result<()> {
        if let Some(mut rec) = self.recorder.take() {
            if summary.interrupted {
                rec.mark_interrupted();
            }
            let finished = rec.finish()?;
            if self.live.is_none() {
                self.summary = Some(finished);
            }
        }
        Ok(())
    }
}

impl RawTick {
    /// Copy the tick `r` of `world` into `self` as the recording's tick `tick`, reusing its
    /// allocations; `last_targets` are the target marks last recorded, updated when they
    /// changed.
    fn fill(
        &mut self,
        world: &World,
        tick: u64,
        r: &TickRecord<'_>,
        last_targets: &mut Vec<TargetMark>,
    ) {
        let seen = r.observation;
        self.tick = tick;
        self.time_s = tick as f64 * world.params().dt_s as f64;
        self.pose = r.outcome.pose;
        self.seen = seen.pose;
        self.distance.clear();
        self.distance
            .extend(seen.distance.iter().map(|d| (d.raw_px, d.scaled)));
        self.phase = seen.target_phase.as_ref().map(|p| (p.angle_rad, p.scaled));
        self.telemetry.clear();
        r.controller.telemetry(&mut self.telemetry);
        self.turn_rad = r.command.turn_rad;
        self.step_px = r.command.step_px;
        self.collisions_total = r.collisions_total;
        self.collisions_counted = match world.params().collisions {
            crate::sim::CollisionCount::ActionsInContact => u32::from(r.outcome.in_contact),
            crate::sim::CollisionCount::ContactStarts => r.outcome.collisions_started,
        };
        self.target_reached = r.outcome.target_reached;
        self.targets_changed = match r.outcome.target_reached {
            Some(n) => Some(target_marks(world, Some(n))),
            None if !same_marks(world, last_targets) => Some(target_marks(world, None)),
            None => None,
        };
        if let Some(t) = &self.targets_changed {
            last_targets.clone_from(t);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::{Episode, EpisodeLimits, SparkController};
    use crate::record::schema::TickFrame;

    /// Fills the observer's compact ticks and compares the reward the recorder computes for
    /// controllers without one with SPARK's own `rf` on the same ticks.
    struct Compare {
        builder: FrameBuilder,
        raw: RawTick,
        frame: TickFrame,
        last_targets: Vec<TargetMark>,
        compared: u64,
    }

    impl EpisodeObserver for Compare {
        fn on_tick(&mut self, world: &World, r: &TickRecord<'_>) -> Result<()> {
            self.raw
                .fill(world, world.tick(), r, &mut self.last_targets);
            let own = self
                .raw
                .telemetry
                .scalars
                .iter()
                .find(|(k, _)| *k == "rf")
                .map(|&(_, v)| v);
            if let Some(own) = own {
                assert_eq!(
                    self.builder.spark_reward(&self.raw),
                    own,
                    "tick {}",
                    world.tick()
                );
                self.compared += 1;
            }
            self.builder.build(&self.raw, &mut self.frame);
            if own.is_some() {
                assert_eq!(self.frame.scalars.get("rf"), own.as_ref());
            }
            Ok(())
        }
    }

    #[test]
    fn the_reward_recorded_for_controllers_without_one_is_spark_s_own() {
        let arena = Arena::load(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/arenas/spark-testing.ron"
        ))
        .unwrap();
        let mut world = World::new(&arena, 1).unwrap();
        let mut spark = SparkController::new(1).unwrap();
        let mut compare = Compare {
            builder: frame_builder(&world),
            raw: RawTick::default(),
            frame: TickFrame::default(),
            last_targets: Vec::new(),
            compared: 0,
        };
        Episode::run(
            &mut world,
            &mut spark,
            EpisodeLimits::ticks(300),
            &mut compare,
        )
        .unwrap();
        assert!(
            compare.compared > 250,
            "{} ticks compared",
            compare.compared
        );
    }
}
