//! The recorder as an episode observer: turns the world and the controller's telemetry into
//! [`TickFrame`]s each tick (the glue between `sim`/`control` and the plain-data recorder).

use std::path::Path;
use std::sync::Arc;

use super::live::{LiveServer, Pacer};
use super::{
    ArenaScene, Event, EventKind, McapRecorder, Pose2, Ray, RecordOptions, RecordingSummary,
    RunMetadata, SensorReading, Shape, ShapeKind, TargetMark, TargetState, TickFrame, Wall,
};
use crate::control::{EpisodeObserver, EpisodeSummary, SparkParams, Telemetry, TickRecord};
use crate::error::Result;
use crate::perception::{drf, reward_spark, SparkRewardGains};
use crate::sim::TargetState as TargetStateOfWorld;
use crate::sim::{Arena, DistanceSensorSpec, ObstacleShape, RoverPose, SensorRole, World};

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

fn target_mark(t: &TargetStateOfWorld, just_reached: Option<u32>) -> TargetMark {
    TargetMark {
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

/// One tick as the episode's thread copies it: what [`FrameBuilder`] needs to build the
/// [`TickFrame`] on the writer's side, so the episode does not pay for the frame's strings,
/// rays and maps. Filled again in place when the writer hands it back.
#[derive(Debug, Default)]
pub(crate) struct RawTick {
    pub(crate) tick: u64,
    pub(crate) time_s: f64,
    /// The pose after the tick.
    pose: RoverPose,
    /// The pose the observation was taken at (the start of the tick).
    seen: RoverPose,
    /// Raw and scaled reading of each distance sensor, in the suite's order.
    distance: Vec<(f32, f32)>,
    /// The target phase reading: angle and scaled value.
    phase: Option<(f32, f32)>,
    telemetry: Telemetry,
    turn_rad: f32,
    step_px: f32,
    collisions_total: u64,
    /// Collisions this tick as the world counts them (an action in contact, or contact starts).
    collisions_counted: u32,
    target_reached: Option<u32>,
    targets_changed: Option<Vec<TargetMark>>,
}

/// The static part of the frames (sensor layout, rover radius) and the running values
/// (targets so far, the last turn and reward): turns [`RawTick`]s into [`TickFrame`]s, in
/// order, on the writer's side.
#[derive(Debug)]
pub(crate) struct FrameBuilder {
    radius_px: f64,
    sensors: Vec<DistanceSensorSpec>,
    targets_so_far: u64,
    /// The controller's scalar names of the last frame, in order.
    scalar_names: Vec<&'static str>,
    /// The gains of the reward computed for controllers that compute none.
    gains: SparkRewardGains,
    /// The last tick's turn, rad.
    previous_turn_rad: f32,
    /// The last tick's `rf`.
    previous_rf: Option<f64>,
}

impl FrameBuilder {
    fn new(world: &World) -> Self {
        Self {
            radius_px: world.arena().rover.radius_px as f64,
            sensors: world.sensor_suite().distance.clone(),
            targets_so_far: 0,
            scalar_names: Vec::new(),
            gains: SparkParams::default().reward,
            previous_turn_rad: 0.0,
            previous_rf: None,
        }
    }

    /// SPARK's reward (7.17) of the tick's readings with the default gains, after the last
    /// tick's turn, as [`crate::control::SparkController`] computes it when it acts: the
    /// `rf` of controllers that compute no reward (basic, random), so that their recordings
    /// plot what SPARK would have been rewarded with.
    fn spark_reward(&self, raw: &RawTick) -> f64 {
        let scaled = |role: SensorRole| {
            self.sensors
                .iter()
                .zip(&raw.distance)
                .find(|(spec, _)| spec.role == role)
                .map_or(1.0, |(_, &(_, scaled))| scaled)
        };
        reward_spark(
            f64::from(self.previous_turn_rad),
            f64::from(scaled(SensorRole::Front)),
            f64::from(scaled(SensorRole::Left)),
            f64::from(scaled(SensorRole::Right)),
            f64::from(raw.phase.map_or(0.0, |(_, scaled)| scaled)),
            &self.gains,
        )
    }

    /// The frame of `raw`, written into `frame` (whose allocations are reused where they
    /// can be; the result is the same as a fresh frame).
    pub(crate) fn build(&mut self, raw: &RawTick, frame: &mut TickFrame) {
        let (x, y, heading) = (
            raw.pose.x_px as f64,
            raw.pose.y_px as f64,
            raw.pose.heading_rad as f64,
        );
        let radius = self.radius_px;
        // The observation the controller acted on was taken at the start of the tick; the
        // rays are drawn from the pose it was taken at.
        let (sx, sy, sh) = (
            raw.seen.x_px as f64,
            raw.seen.y_px as f64,
            raw.seen.heading_rad as f64,
        );
        frame.rays.clear();
        let mut n_sensors = 0;
        let mut reading = |name: &str, raw_px: f64, scaled: f64| {
            match frame.sensors.get_mut(n_sensors) {
                Some(s) => {
                    if s.name != name {
                        s.name.clear();
                        s.name.push_str(name);
                    }
                    (s.raw_px, s.scaled) = (raw_px, scaled);
                }
                None => frame.sensors.push(SensorReading {
                    name: name.to_string(),
                    raw_px,
                    scaled,
                }),
            }
            n_sensors += 1;
        };
        for (spec, &(raw_px, scaled)) in self.sensors.iter().zip(&raw.distance) {
            let n = spec.rays.max(1);
            for k in 0..n {
                let f = if n == 1 {
                    0.5
                } else {
                    k as f64 / (n - 1) as f64
                };
                let a = sh + spec.angle_rad as f64 + (2.0 * f - 1.0) * spec.half_cone_rad as f64;
                // Cast from the centre, measured from the surface (`sim::sensors`).
                frame.rays.push(Ray {
                    origin_px: (sx, sy),
                    angle_rad: a,
                    start_px: radius,
                    length_px: raw_px as f64,
                    range_px: spec.range_px as f64,
                    hit: raw_px < spec.range_px,
                });
            }
            reading(spec.role.name(), raw_px as f64, scaled as f64);
        }
        if let Some((angle_rad, scaled)) = raw.phase {
            reading("phase", angle_rad as f64, scaled as f64);
        }
        frame.sensors.truncate(n_sensors);
        // The scalars: the controller's (a later duplicate wins), then the episode's own. The
        // map keeps its keys from tick to tick: only the values are written while the names
        // stay the same.
        let scalars = &mut frame.scalars;
        let same_names = raw.telemetry.scalars.len() == self.scalar_names.len()
            && raw
                .telemetry
                .scalars
                .iter()
                .zip(&self.scalar_names)
                .all(|((k, _), last)| k == last);
        if !same_names {
            scalars.clear();
            self.scalar_names.clear();
            self.scalar_names
                .extend(raw.telemetry.scalars.iter().map(|(k, _)| *k));
        }
        let episode = [
            ("turn_rad", raw.turn_rad as f64),
            ("step_px", raw.step_px as f64),
            ("collisions", raw.collisions_total as f64),
        ];
        let supplied = |name: &str| {
            raw.telemetry
                .scalars
                .iter()
                .rev()
                .find(|(k, _)| *k == name)
                .map(|&(_, v)| v)
        };
        // The reward and its change for every controller: its own, or SPARK's (7.17)
        // computed here, and DRF (7.18) from the recorded RF when the controller gives none.
        let rf = supplied("rf").unwrap_or_else(|| self.spark_reward(raw));
        let d = supplied("drf").unwrap_or_else(|| drf(rf, self.previous_rf));
        self.previous_rf = Some(rf);
        self.previous_turn_rad = raw.turn_rad;
        let reward = [("rf", rf), ("drf", d)];
        for &(k, v) in raw.telemetry.scalars.iter().chain(&episode).chain(&reward) {
            match scalars.get_mut(k) {
                Some(slot) => *slot = v,
                None => {
                    scalars.insert(k.to_string(), v);
                }
            }
        }
        frame.events.clear();
        frame
            .events
            .extend(raw.telemetry.events.iter().map(|(kind, message)| Event {
                kind: *kind,
                message: message.clone(),
            }));
        for _ in 0..raw.collisions_counted {
            frame.events.push(Event {
                kind: EventKind::Collision,
                message: format!("collision at ({x:.1}, {y:.1})"),
            });
        }
        if let Some(n) = raw.target_reached {
            self.targets_so_far += 1;
            frame.events.push(Event {
                kind: EventKind::TargetReached,
                message: format!("target {n} reached"),
            });
        }
        frame.targets_changed.clone_from(&raw.targets_changed);
        match frame.scalars.get_mut("targets") {
            Some(slot) => *slot = self.targets_so_far as f64,
            None => {
                frame
                    .scalars
                    .insert("targets".into(), self.targets_so_far as f64);
            }
        }
        frame.tick = raw.tick;
        frame.time_s = raw.time_s;
        frame.pose = Pose2 {
            x_px: x,
            y_px: y,
            angle_rad: heading,
        };
        frame.rover_radius_px = radius;
        match (&raw.telemetry.pattern, &mut frame.pattern) {
            (None, p) => *p = None,
            (Some(src), Some(p)) => p.clone_from(src),
            (Some(src), p) => *p = Some(src.clone()),
        }
    }
}

/// Records an episode to MCAP, one frame per tick, and/or streams it live
/// ([`super::live::LiveServer`]).
///
/// On the episode's thread it only copies the tick (a [`RawTick`], allocation-free once the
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
        let scene = arena_scene(arena, world);
        let last_targets = scene.targets.clone();
        let paced = live.and_then(|l| l.speed());
        let recorder = match file {
            Some((path, force)) => {
                let builder = FrameBuilder::new(world);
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
                let mut builder = FrameBuilder::new(world);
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::{Episode, EpisodeLimits, SparkController};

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
            builder: FrameBuilder::new(&world),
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
