//! [`McapRecorder`]: one episode → one MCAP file, written under a temporary name and renamed
//! when it is complete.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::marker::PhantomData;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, Receiver, Sender, SyncSender};
use std::sync::Arc;
use std::thread::JoinHandle;

use foxglove::messages::{log, FrameTransform, Log, RawImage, SceneUpdate};
use foxglove::{
    Context, Encode, McapCompression, McapWriteOptions, McapWriterHandle, PartialMetadata,
    RawChannel, Schema,
};
use serde::Serialize;

use super::episode::{FrameBuilder, RawTick};
use super::scene::{self, quantize};
use super::watched::{FirstError, WatchedWriter};
use super::{topics, ArenaScene, EventKind, RunMetadata, TargetMark, TickFrame, METADATA_NAME};
use crate::error::{Error, Result};

/// How often the recorder republishes what does not change every tick.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordOptions {
    /// Period of the `/arena` and `/rover` republication, seconds of simulated time, so that a
    /// backward seek in Foxglove still finds them. Default 5 s.
    pub arena_every_s: f64,
    /// Longest period of the `/rover/trajectory` publication, ticks. The path is first
    /// published on the first recorded tick where it has two points (a line to draw), then on
    /// the first recorded tick at least 1, 2, 4, … ticks after the last publication, the gap
    /// doubling up to this many. Default 100 (10 s at 0.1 s a tick): the whole path is
    /// republished each time, so that a backward seek still shows it.
    pub trajectory_every_ticks: u64,
    /// A trajectory point is kept when the rover moved at least this far from the last kept
    /// one, pixels. Default 2 px.
    pub trajectory_step_px: f64,
    /// At most this many trajectory points are kept; beyond it every other point is dropped.
    /// Default 500.
    pub trajectory_max_points: usize,
    /// Each pattern cell is drawn as `pattern_scale` × `pattern_scale` image pixels. Default 4.
    pub pattern_scale: usize,
    /// Record the per-tick topics on every `every_ticks`-th call to [`McapRecorder::record`]
    /// only (the first call included); the other calls still write their events and target
    /// changes, so counts stay right. Default 1 (full rate).
    pub every_ticks: u64,
    /// Build, encode, compress and write the messages on a writer thread of the recording's
    /// own, so that [`McapRecorder::record`] only hands the tick off. Default true; false runs
    /// all of it inside `record` (same bytes; for measuring the writer's work alone).
    pub writer_thread: bool,
    /// Compress the chunks with zstd (level 1). Default true; false writes them uncompressed,
    /// about 5 times the bytes: `benches/episode.rs` measures with it what the writer costs
    /// without any compression (44 % fewer instructions, but only 10–25 % less CPU time here).
    pub compressed: bool,
}

impl Default for RecordOptions {
    fn default() -> Self {
        Self {
            arena_every_s: 5.0,
            trajectory_every_ticks: 100,
            trajectory_step_px: 2.0,
            trajectory_max_points: 500,
            pattern_scale: 4,
            every_ticks: 1,
            writer_thread: true,
            compressed: true,
        }
    }
}

/// What a finished recording holds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RecordingSummary {
    /// The final path of the file.
    pub path: PathBuf,
    /// Ticks recorded.
    pub ticks: u64,
    /// Messages written (the metadata record excluded).
    pub messages: u64,
    /// File size, bytes.
    pub bytes: u64,
    /// Simulated time from the first to the last tick, seconds.
    pub duration_s: f64,
    /// `TargetReached` events recorded.
    pub targets_reached: u64,
    /// `Collision` events recorded.
    pub collisions: u64,
}

/// The scalars of `/controller/scalars` that the JSON schema declares: name, JSON type and
/// what it is. Foxglove's and Lichtblick's schema parser only reads `properties` (never
/// `additionalProperties`), so a scalar a plot or the path editor is to find must be here;
/// `tests/record_layout.rs` fails on a recorded scalar missing from this list.
const SCALAR_FIELDS: [(&str, &str, &str); 17] = [
    ("tick", "integer", "control tick"),
    ("time_s", "number", "simulated time, s"),
    ("rf", "number", "reward RF: SPARK's (7.17), the representation experiment's (7.8); for controllers that compute none, SPARK's (7.17) computed by the recorder from the same readings"),
    ("drf", "number", "DRF(t) = RF(t) - RF(t-1); 0 on the first tick"),
    ("a_q", "number", "SPARK: the action element's a_q"),
    ("k_o", "number", "modulation of the optomotor reflex"),
    ("k_a", "number", "modulation of obstacle avoidance"),
    ("k_p", "number", "modulation of phonotaxis"),
    ("pattern_code", "integer", "the Turing pattern's code (7.6)"),
    ("new_pattern", "integer", "1 when the pattern is new to the pattern vector"),
    ("from_memory", "integer", "representation: 1 when the action came from memory"),
    ("action_module", "number", "representation: the motor action's module"),
    ("action_phase_rad", "number", "representation: the motor action's phase, rad"),
    ("turn_rad", "number", "the command's turn, rad"),
    ("step_px", "number", "the command's step, px"),
    ("collisions", "integer", "collisions so far"),
    ("targets", "integer", "targets reached so far"),
];

/// The sensor names of `/sensors/readings`: the distance sensors' roles and the target phase.
const SENSOR_NAMES: [&str; 6] = ["front", "left", "right", "back", "other", "phase"];

/// The JSON schema of `/controller/scalars`: every [`SCALAR_FIELDS`] entry under
/// `properties`; other names a caller of [`McapRecorder::record`] adds are allowed
/// (`additionalProperties`) but not offered by the viewers. Non-finite values are written as
/// `null`.
fn scalars_schema() -> String {
    let properties: serde_json::Map<String, serde_json::Value> = SCALAR_FIELDS
        .iter()
        .map(|&(name, kind, what)| {
            (
                name.to_string(),
                serde_json::json!({"type": kind, "description": what}),
            )
        })
        .collect();
    serde_json::json!({
        "title": "spark_rover.ControllerScalars",
        "type": "object",
        "properties": properties,
        "additionalProperties": {"type": "number"},
    })
    .to_string()
}

/// The JSON schema of `/sensors/readings`: `sensors` declares each of [`SENSOR_NAMES`] with
/// its `raw_px` and `scaled`.
fn readings_schema() -> String {
    let reading = serde_json::json!({
        "type": "object",
        "properties": {
            "raw_px": {"type": "number", "description": "raw distance, px (phase: angle to the target, rad)"},
            "scaled": {"type": "number", "description": "the value the controller sees, in [-1, 1]"},
        },
    });
    let sensors: serde_json::Map<String, serde_json::Value> = SENSOR_NAMES
        .iter()
        .map(|&name| (name.to_string(), reading.clone()))
        .collect();
    serde_json::json!({
        "title": "spark_rover.SensorReadings",
        "type": "object",
        "properties": {
            "tick": {"type": "integer", "description": "control tick"},
            "time_s": {"type": "number", "description": "simulated time, s"},
            "sensors": {"type": "object", "properties": sensors, "additionalProperties": reading},
        },
    })
    .to_string()
}

/// The nine channels of one context: a recording's own, or the live server's (which keeps
/// them for the whole run, so that a client's subscriptions outlive the episodes). Created in
/// the order of [`topics::ALL`]'s first writes, as they always were (the file's channel ids).
#[derive(Clone)]
pub(crate) struct ChannelSet {
    arena: Arc<RawChannel>,
    rover: Arc<RawChannel>,
    tf: Arc<RawChannel>,
    trajectory: Arc<RawChannel>,
    rays: Arc<RawChannel>,
    readings: Arc<RawChannel>,
    pattern: Arc<RawChannel>,
    scalars: Arc<RawChannel>,
    events: Arc<RawChannel>,
}

impl ChannelSet {
    pub(crate) fn new(context: &Arc<Context>) -> Result<Self> {
        fn proto<T: Encode>(context: &Arc<Context>, topic: &str) -> Arc<RawChannel> {
            context.channel_builder(topic).build::<T>().into_inner()
        }
        let json = |topic: &str, name: &str, schema: String| {
            context
                .channel_builder(topic)
                .message_encoding("json")
                .schema(Schema::new(name, "jsonschema", schema.into_bytes()))
                .build_raw()
                .map_err(|e| Error::Record(e.to_string()))
        };
        Ok(Self {
            arena: proto::<SceneUpdate>(context, topics::ARENA),
            rover: proto::<SceneUpdate>(context, topics::ROVER),
            tf: proto::<FrameTransform>(context, topics::TF),
            trajectory: proto::<SceneUpdate>(context, topics::TRAJECTORY),
            rays: proto::<SceneUpdate>(context, topics::RAYS),
            readings: json(
                topics::READINGS,
                "spark_rover.SensorReadings",
                readings_schema(),
            )?,
            pattern: proto::<RawImage>(context, topics::PATTERN),
            scalars: json(
                topics::SCALARS,
                "spark_rover.ControllerScalars",
                scalars_schema(),
            )?,
            events: proto::<Log>(context, topics::EVENTS),
        })
    }

    /// Every channel, in creation order.
    pub(crate) fn all(&self) -> [&Arc<RawChannel>; 9] {
        [
            &self.arena,
            &self.rover,
            &self.tf,
            &self.trajectory,
            &self.rays,
            &self.readings,
            &self.pattern,
            &self.scalars,
            &self.events,
        ]
    }
}

/// What a writer needs of the live server ([`super::live::LiveServer`]): its channels, and
/// the flag a newly subscribed client raises so that the scene is sent again at once.
#[derive(Clone)]
pub(crate) struct LiveLink {
    pub(crate) channels: ChannelSet,
    /// Set when a client subscribed to a channel; the writer then republishes `/arena`,
    /// `/rover` and `/rover/trajectory` to the live channels only (never to the file).
    pub(crate) resync: Arc<AtomicBool>,
}

/// One topic's outputs: the file's channel and the live server's, each when present. A message
/// is encoded once and logged to both, with the same log time.
struct Out {
    file: Option<Arc<RawChannel>>,
    live: Option<Arc<RawChannel>>,
}

impl Out {
    fn new(
        file: Option<&ChannelSet>,
        live: Option<&ChannelSet>,
        pick: fn(&ChannelSet) -> &Arc<RawChannel>,
    ) -> Self {
        Self {
            file: file.map(|c| pick(c).clone()),
            live: live.map(|c| pick(c).clone()),
        }
    }

    fn log(&self, bytes: &[u8], ns: u64) {
        if let Some(raw) = &self.file {
            log_raw(raw, bytes, ns);
        }
        if let Some(raw) = &self.live {
            // Without a subscribed client the SDK returns at once (no sink).
            log_raw(raw, bytes, ns);
        }
    }

    fn log_live(&self, bytes: &[u8], ns: u64) {
        if let Some(raw) = &self.live {
            log_raw(raw, bytes, ns);
        }
    }
}

/// A channel of one of the SDK's message types (its schema, its encoding), logged through its
/// raw channels after encoding into a buffer the writer reuses: the typed `Channel::log_*`
/// encodes into a fresh stack buffer whose `BufMut` costs a capacity check per byte, which
/// made prost's varints the largest part of a tick's encoding. Same bytes either way.
struct Proto<T> {
    out: Out,
    _message: PhantomData<fn(&T)>,
}

impl<T: Encode> Proto<T> {
    fn new(
        file: Option<&ChannelSet>,
        live: Option<&ChannelSet>,
        pick: fn(&ChannelSet) -> &Arc<RawChannel>,
    ) -> Self {
        Self {
            out: Out::new(file, live, pick),
            _message: PhantomData,
        }
    }

    fn encode(msg: &T, buf: &mut Vec<u8>) -> Result<()> {
        buf.clear();
        msg.encode(buf).map_err(record_error)
    }

    fn log(&self, msg: &T, ns: u64, buf: &mut Vec<u8>) -> Result<()> {
        Self::encode(msg, buf)?;
        self.out.log(buf, ns);
        Ok(())
    }

    /// To the live channel only (a late client's scene; the file never sees it).
    fn log_live(&self, msg: &T, ns: u64, buf: &mut Vec<u8>) -> Result<()> {
        if self.out.live.is_some() {
            Self::encode(msg, buf)?;
            self.out.log_live(buf, ns);
        }
        Ok(())
    }
}

struct Channels {
    arena: Proto<SceneUpdate>,
    rover: Proto<SceneUpdate>,
    tf: Proto<FrameTransform>,
    trajectory: Proto<SceneUpdate>,
    rays: Proto<SceneUpdate>,
    readings: Out,
    pattern: Proto<RawImage>,
    scalars: Out,
    events: Proto<Log>,
}

impl Channels {
    /// The outputs of a recording (`file`), of the live stream (`live`) or of both.
    fn new(file: Option<&ChannelSet>, live: Option<&ChannelSet>) -> Self {
        Self {
            arena: Proto::new(file, live, |c| &c.arena),
            rover: Proto::new(file, live, |c| &c.rover),
            tf: Proto::new(file, live, |c| &c.tf),
            trajectory: Proto::new(file, live, |c| &c.trajectory),
            rays: Proto::new(file, live, |c| &c.rays),
            readings: Out::new(file, live, |c| &c.readings),
            pattern: Proto::new(file, live, |c| &c.pattern),
            scalars: Out::new(file, live, |c| &c.scalars),
            events: Proto::new(file, live, |c| &c.events),
        }
    }
}

/// The temporary files of recordings to `path` still present in its folder
/// (`.NAME.XXXXXX.partial`, unique per recording; see [`crate::output`]).
pub fn partial_paths(path: &Path) -> Vec<PathBuf> {
    crate::output::partials_of(path)
}

/// The metadata record a recording stopped by SIGINT or SIGTERM ends with.
pub const INTERRUPTED_METADATA: &str = "spark-rover.interrupted";

/// Ticks handed to the writer thread at once: one channel operation (and at most one wake-up of
/// the writer) per batch instead of per tick.
const BATCH_TICKS: usize = 64;
/// Batches queued for the writer before [`McapRecorder::record`] waits for it: when the writer
/// is slower than the episode, the episode runs at the writer's pace from here on.
const BATCHES_IN_FLIGHT: usize = 16;
/// At most this many processed episode ticks are kept for reuse.
const SPARE_TICKS: usize = BATCH_TICKS * (BATCHES_IN_FLIGHT + 2);

/// Every this many ticks the writer starts the writeback of what it wrote so far.
const WRITEBACK_TICKS: u64 = 1024;

/// Starts writing the file's dirty pages from byte `from` to its current end to disk without
/// waiting for it, so the `sync_all` in [`McapRecorder::finish`] finds little left to write
/// (without it, a recording's whole file is still in the page cache at the end, and the episode
/// waits for all of it there). Returns the end, where the next call starts: each call covers
/// only what was written since the last, because a whole-file range makes the kernel walk all
/// the file's pages every time (kernel time growing with the recording's length).
#[cfg(target_os = "linux")]
fn start_writeback(file: &File, from: u64) -> u64 {
    use std::os::fd::AsRawFd;
    let Ok(end) = file.metadata().map(|m| m.len()) else {
        return from;
    };
    if end > from {
        // SAFETY: a valid open descriptor; SYNC_FILE_RANGE_WRITE only starts the writeback
        // of the given range. A failure here is harmless: the final sync writes everything.
        unsafe {
            libc::sync_file_range(
                file.as_raw_fd(),
                from as libc::off64_t,
                (end - from) as libc::off64_t,
                libc::SYNC_FILE_RANGE_WRITE,
            );
        }
    }
    end
}

#[cfg(not(target_os = "linux"))]
fn start_writeback(_file: &File, from: u64) -> u64 {
    from
}

/// One tick for the writer: a finished frame (the public [`McapRecorder::record`]), or the
/// compact tick of [`super::McapObserver`], which the writer turns into a frame itself.
pub(crate) enum Work {
    Frame(TickFrame),
    Raw(RawTick),
}

impl Work {
    fn tick(&self) -> u64 {
        match self {
            Work::Frame(f) => f.tick,
            Work::Raw(r) => r.tick,
        }
    }

    fn time_s(&self) -> f64 {
        match self {
            Work::Frame(f) => f.time_s,
            Work::Raw(r) => r.time_s,
        }
    }
}

/// What the writer reports when it is done.
struct WriterDone {
    /// The closed file's size, or why closing failed.
    closed: Result<u64>,
    messages: u64,
    targets_reached: u64,
    collisions: u64,
}

/// Everything that builds, encodes and writes the messages: runs on the writer thread (or
/// inside [`McapRecorder::record`] without one), in tick order, so the bytes do not depend on
/// where it runs.
struct Writer {
    options: RecordOptions,
    // Kept alive for the channels' sake; one context per file keeps recordings independent.
    // `None` for the live stream alone (its channels belong to the live server's context).
    _context: Option<Arc<Context>>,
    /// The file's MCAP writer; `None` for the live stream alone and once closed.
    handle: Option<McapWriterHandle<WatchedWriter<BufWriter<File>>>>,
    /// Whether this writer writes a file (else only the live stream).
    file: bool,
    /// The live server's resync flag, when streaming.
    resync: Option<Arc<AtomicBool>>,
    channels: Channels,
    scene: ArenaScene,
    targets: Vec<TargetMark>,
    started: bool,
    next_arena_ns: u64,
    rover_radius_px: Option<f64>,
    trajectory_px: Vec<(f64, f64)>,
    ticks: u64,
    sampled: u64,
    /// The tick (counted as [`Self::ticks`]) of the last `/rover/trajectory`.
    trajectory_tick: Option<u64>,
    /// Ticks from the last `/rover/trajectory` to the next: 1, doubling up to
    /// [`RecordOptions::trajectory_every_ticks`].
    trajectory_gap: u64,
    messages: u64,
    targets_reached: u64,
    collisions: u64,
    /// Turns the observer's compact ticks into frames.
    builder: Option<FrameBuilder>,
    /// The frame built from the last compact tick, reused.
    scratch: TickFrame,
    /// The encoding buffer, reused.
    buf: Vec<u8>,
    /// The per-tick messages, rewritten in place each tick.
    tf: FrameTransform,
    rays: scene::RaysUpdate,
    /// The file again, to start its writeback now and then (see [`start_writeback`]).
    writeback: Option<File>,
    /// Where the next writeback starts: the file's end at the last one.
    written_back: u64,
    /// Set by [`McapRecorder::mark_interrupted`]: closing then adds the
    /// [`INTERRUPTED_METADATA`] record (an uninterrupted recording's bytes are unchanged).
    interrupted: Arc<AtomicBool>,
}

impl Writer {
    fn work(&mut self, work: &mut Work) -> Result<()> {
        match work {
            Work::Frame(frame) => self.write(frame),
            Work::Raw(raw) => {
                let builder = self
                    .builder
                    .as_mut()
                    .ok_or_else(|| Error::Record("no frame builder".to_string()))?;
                let mut frame = std::mem::take(&mut self.scratch);
                builder.build(raw, &mut frame);
                let written = self.write(&frame);
                self.scratch = frame;
                written
            }
        }
    }

    /// One tick's messages; the tick's time was checked by [`McapRecorder::record`].
    fn write(&mut self, frame: &TickFrame) -> Result<()> {
        let ns = (frame.time_s * 1e9).round() as u64;
        let first = !self.started;
        self.started = true;

        // The arena and the rover body: on the first tick, periodically, and whenever a
        // target changes, the whole arena: a seek shows only the last message of each topic,
        // so each `/arena` message holds the floor, the walls, the obstacles and every target.
        let periodic = first || ns >= self.next_arena_ns;
        let mut whole = periodic;
        if let Some(targets) = &frame.targets_changed {
            whole |= *targets != self.targets;
            self.targets.clone_from(targets);
        }
        // A client subscribed since the last tick: it gets the scene now (live only; what
        // the file holds does not depend on who watches).
        let resync = !first
            && self
                .resync
                .as_ref()
                .is_some_and(|flag| flag.swap(false, Ordering::AcqRel));
        if resync {
            let update = scene::arena_update(ns, &self.scene, &self.targets);
            self.channels.arena.log_live(&update, ns, &mut self.buf)?;
            if let Some(radius) = self.rover_radius_px {
                let update = scene::rover_update(ns, radius);
                self.channels.rover.log_live(&update, ns, &mut self.buf)?;
            }
            if self.trajectory_px.len() >= 2 {
                let update = scene::trajectory_update(ns, &self.trajectory_px);
                self.channels
                    .trajectory
                    .log_live(&update, ns, &mut self.buf)?;
            }
        }
        if whole {
            let update = scene::arena_update(ns, &self.scene, &self.targets);
            self.channels.arena.log(&update, ns, &mut self.buf)?;
            self.messages += 1;
        }
        if periodic {
            let period_ns = (self.options.arena_every_s.max(0.0) * 1e9) as u64;
            self.next_arena_ns = ns.saturating_add(period_ns.max(1));
        }
        if periodic || self.rover_radius_px != Some(frame.rover_radius_px) {
            self.rover_radius_px = Some(frame.rover_radius_px);
            let update = scene::rover_update(ns, frame.rover_radius_px);
            self.channels.rover.log(&update, ns, &mut self.buf)?;
            self.messages += 1;
        }

        self.push_trajectory(frame.pose.x_px, frame.pose.y_px);
        if self.ticks.is_multiple_of(self.options.every_ticks.max(1)) {
            self.write_sampled(frame, ns)?;
        }

        for event in &frame.events {
            let level = match event.kind {
                EventKind::Collision => log::Level::Warning,
                _ => log::Level::Info,
            };
            match event.kind {
                EventKind::TargetReached => self.targets_reached += 1,
                EventKind::Collision => self.collisions += 1,
                _ => {}
            }
            let msg = Log {
                timestamp: Some(scene::timestamp(ns)),
                level: level as i32,
                message: event.message.clone(),
                name: event.kind.as_str().to_string(),
                file: String::new(),
                line: 0,
            };
            self.channels.events.log(&msg, ns, &mut self.buf)?;
            self.messages += 1;
        }

        self.ticks += 1;
        if self.ticks.is_multiple_of(WRITEBACK_TICKS) {
            if let Some(file) = &self.writeback {
                self.written_back = start_writeback(file, self.written_back);
            }
        }
        Ok(())
    }

    /// The per-tick topics of a sampled tick (see [`RecordOptions::every_ticks`]).
    fn write_sampled(&mut self, frame: &TickFrame, ns: u64) -> Result<()> {
        scene::set_rover_transform(&mut self.tf, ns, frame.pose);
        self.channels.tf.log(&self.tf, ns, &mut self.buf)?;
        self.messages += 1;

        let due = match self.trajectory_tick {
            None => self.trajectory_px.len() >= 2,
            Some(last) => self.ticks >= last + self.trajectory_gap,
        };
        if due {
            if self.trajectory_tick.is_some() {
                let every = self.options.trajectory_every_ticks.max(1);
                self.trajectory_gap = (2 * self.trajectory_gap).min(every);
            }
            self.trajectory_tick = Some(self.ticks);
            let update = scene::trajectory_update(ns, &self.trajectory_px);
            self.channels.trajectory.log(&update, ns, &mut self.buf)?;
            self.messages += 1;
        }

        if !frame.rays.is_empty() {
            self.rays.set(ns, frame.pose, &frame.rays);
            self.channels
                .rays
                .log(&self.rays.update, ns, &mut self.buf)?;
            self.messages += 1;
        }

        if !frame.sensors.is_empty() {
            self.buf.clear();
            json::readings(frame, &mut self.buf);
            self.channels.readings.log(&self.buf, ns);
            self.messages += 1;
        }

        if let Some(pattern) = &frame.pattern {
            let image = scene::pattern_image(ns, pattern, self.options.pattern_scale);
            self.channels.pattern.log(&image, ns, &mut self.buf)?;
            self.messages += 1;
        }

        self.buf.clear();
        json::scalars(frame, &mut self.buf);
        self.channels.scalars.log(&self.buf, ns);
        self.messages += 1;

        self.sampled += 1;
        Ok(())
    }

    fn push_trajectory(&mut self, x_px: f64, y_px: f64) {
        if !(x_px.is_finite() && y_px.is_finite()) {
            return;
        }
        let p = (quantize(x_px), quantize(y_px));
        if let Some(&(lx, ly)) = self.trajectory_px.last() {
            if (p.0 - lx).hypot(p.1 - ly) < self.options.trajectory_step_px {
                return;
            }
        }
        self.trajectory_px.push(p);
        if self.trajectory_px.len() > self.options.trajectory_max_points.max(2) {
            let last = self.trajectory_px.len() - 1;
            let mut i = 0usize;
            self.trajectory_px.retain(|_| {
                let keep = i.is_multiple_of(2) || i == last;
                i += 1;
                keep
            });
        }
    }

    /// Closes the MCAP writer and the file (flushed and synced); the file's size.
    fn close(&mut self) -> Result<u64> {
        if !self.file {
            return Ok(0);
        }
        let handle = self
            .handle
            .take()
            .ok_or_else(|| Error::Record("recording already closed".to_string()))?;
        if self.interrupted.load(Ordering::SeqCst) {
            let map = [("interrupted".to_string(), "true".to_string())].into();
            handle
                .write_metadata(INTERRUPTED_METADATA, map)
                .map_err(record_error)?;
        }
        handle
            .close()
            .map_err(record_error)
            .and_then(|w| {
                w.into_inner()
                    .into_inner()
                    .map_err(|e| Error::Io(e.into_error()))
            })
            .and_then(|mut file| {
                file.flush()?;
                file.sync_all()?;
                Ok(file.metadata()?.len())
            })
    }

    fn done(mut self) -> WriterDone {
        WriterDone {
            closed: self.close(),
            messages: self.messages,
            targets_reached: self.targets_reached,
            collisions: self.collisions,
        }
    }
}

impl Drop for Writer {
    fn drop(&mut self) {
        if let Some(handle) = self.handle.take() {
            // Not closed by `done`: release the SDK's writer; the recorder deletes the file.
            let _ = handle.close();
        }
    }
}

fn log_raw(channel: &RawChannel, bytes: &[u8], ns: u64) {
    channel.log_with_meta(bytes, PartialMetadata { log_time: Some(ns) });
}

/// The writer thread: batches in order until the recorder hangs up, then close the file.
/// After a failure (or when the recorder is dropped unfinished) the remaining ticks are
/// skipped, but batches are still taken and handed back, so the recorder never waits forever.
fn writer_main(
    mut writer: Writer,
    batches: Receiver<Vec<Work>>,
    spent: Sender<Vec<Work>>,
    error: FirstError,
    abort: Arc<AtomicBool>,
) -> WriterDone {
    while let Ok(mut batch) = batches.recv() {
        for work in batch.iter_mut() {
            if error.failed() || abort.load(Ordering::Relaxed) {
                break;
            }
            if let Err(e) = writer.work(work) {
                error.set_message(e.to_string());
            }
        }
        // Frames are dropped here, off the episode's thread; compact ticks go back for reuse.
        batch.retain(|w| matches!(w, Work::Raw(_)));
        let _ = spent.send(batch);
    }
    if abort.load(Ordering::Relaxed) {
        // Dropped unfinished: the file is deleted anyway, skip the flush and sync.
        drop(writer);
        return WriterDone {
            closed: Err(Error::Record("recording dropped unfinished".to_string())),
            messages: 0,
            targets_reached: 0,
            collisions: 0,
        };
    }
    writer.done()
}

/// The episode's side of the writer thread.
struct Handoff {
    /// The batch being filled.
    pending: Vec<Work>,
    /// `None` once the recorder hung up.
    batches: Option<SyncSender<Vec<Work>>>,
    spent: Receiver<Vec<Work>>,
    thread: Option<JoinHandle<WriterDone>>,
    abort: Arc<AtomicBool>,
}

impl Handoff {
    /// Hands the pending batch to the writer (waiting while [`BATCHES_IN_FLIGHT`] are queued)
    /// and starts a new one, reusing a spent batch's allocation and its compact ticks.
    fn send(&mut self, spare: &mut Vec<Work>) -> std::result::Result<(), ()> {
        let mut next = None;
        while let Ok(mut batch) = self.spent.try_recv() {
            let room = SPARE_TICKS.saturating_sub(spare.len());
            if room > 0 {
                let n = batch.len().min(room);
                spare.extend(batch.drain(..n));
            }
            batch.clear();
            next.get_or_insert(batch);
        }
        let next = next.unwrap_or_else(|| Vec::with_capacity(BATCH_TICKS));
        let batch = std::mem::replace(&mut self.pending, next);
        match &self.batches {
            Some(tx) => tx.send(batch).map_err(|_| ()),
            None => Err(()),
        }
    }

    /// Sends what is pending, hangs up and waits for the writer; `None` if it panicked.
    fn join(&mut self, spare: &mut Vec<Work>) -> Option<WriterDone> {
        if !self.pending.is_empty() {
            let _ = self.send(spare);
        }
        self.batches = None;
        self.thread.take()?.join().ok()
    }
}

enum Mode {
    Inline(Box<Writer>),
    Thread(Handoff),
}

/// Records one episode to an MCAP file. See the [module docs](super) for the topics.
///
/// Lifecycle: [`create`](Self::create) (fails early on a bad path), [`record`](Self::record)
/// once per tick, [`finish`](Self::finish) to close and rename. Dropping it without `finish`
/// (an error, a panic) deletes the temporary file: nothing appears under the final name.
///
/// By default ([`RecordOptions::writer_thread`]) the messages are built, encoded, compressed
/// and written by a writer thread of the recorder's own: `record` checks the tick's time and
/// hands the tick off. The writer takes the ticks in order and zstd stays single-threaded, so
/// the bytes are the same as without the thread.
pub struct McapRecorder {
    final_path: PathBuf,
    partial_path: PathBuf,
    force: bool,
    /// Whether there is a file (else only the live stream: nothing to rename or delete).
    file: bool,
    /// See [`Self::set_flush_every_tick`].
    flush_every_tick: bool,
    write_error: FirstError,
    interrupted: Arc<AtomicBool>,
    /// `None` once finished.
    mode: Option<Mode>,
    /// Processed compact ticks, for [`Self::spare_raw`].
    spare: Vec<Work>,
    first_ns: Option<u64>,
    last_ns: u64,
    ticks: u64,
}

impl std::fmt::Debug for McapRecorder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("McapRecorder")
            .field("final_path", &self.final_path)
            .field("partial_path", &self.partial_path)
            .field("ticks", &self.ticks)
            .finish_non_exhaustive()
    }
}

fn record_error(e: impl std::fmt::Display) -> Error {
    Error::Record(e.to_string())
}

impl McapRecorder {
    /// Opens a recording at `path` with the default [`RecordOptions`].
    ///
    /// Fails with [`Error::AlreadyExists`] if `path` exists and `force` is false, and with
    /// [`Error::Unwritable`] if the temporary file beside it cannot be created; both before any
    /// tick runs. Writes the metadata record at once.
    pub fn create(
        path: impl AsRef<Path>,
        force: bool,
        metadata: &RunMetadata,
        scene: &ArenaScene,
    ) -> Result<Self> {
        Self::create_with_options(path, force, metadata, scene, RecordOptions::default())
    }

    /// [`create`](Self::create) with explicit options.
    pub fn create_with_options(
        path: impl AsRef<Path>,
        force: bool,
        metadata: &RunMetadata,
        scene: &ArenaScene,
        options: RecordOptions,
    ) -> Result<Self> {
        Self::create_inner(path.as_ref(), force, metadata, scene, options, None, None)
    }

    /// [`create_with_options`](Self::create_with_options) for [`super::McapObserver`], whose
    /// compact ticks `builder` turns into frames on the writer's side; with `live`, every
    /// message also goes to the live server's channels.
    pub(crate) fn create_inner(
        path: &Path,
        force: bool,
        metadata: &RunMetadata,
        scene: &ArenaScene,
        options: RecordOptions,
        builder: Option<FrameBuilder>,
        live: Option<LiveLink>,
    ) -> Result<Self> {
        let final_path = path.to_path_buf();
        let unwritable = |reason: String| Error::Unwritable {
            path: final_path.clone(),
            reason,
        };
        if final_path.is_dir() {
            return Err(unwritable("is a directory".to_string()));
        }
        if final_path.exists() && !force {
            return Err(Error::AlreadyExists { path: final_path });
        }
        // A unique temporary name: concurrent recordings to one path never share it.
        let (file, partial_path) = crate::output::temp_file_kept(&final_path)?;
        let write_error = FirstError::default();
        let interrupted = Arc::new(AtomicBool::new(false));
        let opened = Self::open_writer(
            Some((file, metadata)),
            &write_error,
            scene,
            &options,
            builder,
            &interrupted,
            live,
        )
        .and_then(|writer| Self::start(writer, &write_error, options.writer_thread));
        match opened {
            Ok(mode) => Ok(Self {
                final_path,
                partial_path,
                force,
                file: true,
                flush_every_tick: false,
                write_error,
                interrupted,
                mode: Some(mode),
                spare: Vec::new(),
                first_ns: None,
                last_ns: 0,
                ticks: 0,
            }),
            Err(e) => {
                let _ = std::fs::remove_file(&partial_path);
                Err(e)
            }
        }
    }

    /// The live stream alone (no file): the same writer, its messages logged to the live
    /// server's channels only. `ticks_before` is the number of ticks the episode ran before
    /// this stream started (a client joined late), so that `every_ticks` samples the same
    /// ticks as a recording of the whole episode would.
    pub(crate) fn live_only(
        scene: &ArenaScene,
        options: RecordOptions,
        builder: FrameBuilder,
        live: LiveLink,
        ticks_before: u64,
    ) -> Result<Self> {
        let write_error = FirstError::default();
        let interrupted = Arc::new(AtomicBool::new(false));
        let mut writer = Self::open_writer(
            None,
            &write_error,
            scene,
            &options,
            Some(builder),
            &interrupted,
            Some(live),
        )?;
        writer.ticks = ticks_before;
        let mode = Self::start(writer, &write_error, options.writer_thread)?;
        Ok(Self {
            final_path: PathBuf::new(),
            partial_path: PathBuf::new(),
            force: false,
            file: false,
            flush_every_tick: false,
            write_error,
            interrupted,
            mode: Some(mode),
            spare: Vec::new(),
            first_ns: None,
            last_ns: 0,
            ticks: 0,
        })
    }

    /// Hand every tick to the writer thread at once instead of in batches (a paced live
    /// stream, whose viewer should see each tick when it happens).
    pub(crate) fn set_flush_every_tick(&mut self, yes: bool) {
        self.flush_every_tick = yes;
    }

    fn open_writer(
        file: Option<(File, &RunMetadata)>,
        write_error: &FirstError,
        scene: &ArenaScene,
        options: &RecordOptions,
        builder: Option<FrameBuilder>,
        interrupted: &Arc<AtomicBool>,
        live: Option<LiveLink>,
    ) -> Result<Writer> {
        let has_file = file.is_some();
        let (context, handle, writeback, metadata, file_channels) = match file {
            Some((file, metadata)) => {
                // Single-threaded zstd: the multi-threaded compressor's output depends on the
                // number of cores, which would break "same frames, same bytes" across machines.
                let write_options = McapWriteOptions::new()
                    .compression(options.compressed.then_some(McapCompression::Zstd))
                    .compression_threads(0)
                    .compression_level(1);
                let writeback = file.try_clone().ok();
                let context = Context::new();
                let channels = ChannelSet::new(&context)?;
                let handle = context
                    .mcap_writer_with_options(write_options)
                    .create(WatchedWriter::new(
                        BufWriter::new(file),
                        write_error.clone(),
                    ))
                    .map_err(record_error)?;
                (
                    Some(context),
                    Some(handle),
                    writeback,
                    Some(metadata),
                    Some(channels),
                )
            }
            None => (None, None, None, None, None),
        };
        let channels = Channels::new(
            file_channels.as_ref(),
            live.as_ref().map(|link| &link.channels),
        );
        let writer = Writer {
            options: options.clone(),
            _context: context,
            handle,
            file: has_file,
            resync: live.map(|link| link.resync),
            channels,
            scene: scene.clone(),
            targets: scene.targets.clone(),
            started: false,
            next_arena_ns: 0,
            rover_radius_px: None,
            trajectory_px: Vec::new(),
            ticks: 0,
            sampled: 0,
            trajectory_tick: None,
            trajectory_gap: 1,
            messages: 0,
            targets_reached: 0,
            collisions: 0,
            builder,
            scratch: TickFrame::default(),
            buf: Vec::with_capacity(64 * 1024),
            tf: FrameTransform::default(),
            rays: scene::RaysUpdate::default(),
            writeback,
            written_back: 0,
            interrupted: interrupted.clone(),
        };
        if let (Some(handle), Some(metadata)) = (&writer.handle, metadata) {
            handle
                .write_metadata(METADATA_NAME, metadata.to_map())
                .map_err(record_error)?;
        }
        Ok(writer)
    }

    fn start(writer: Writer, write_error: &FirstError, thread: bool) -> Result<Mode> {
        if !thread {
            return Ok(Mode::Inline(Box::new(writer)));
        }
        let (batches, batches_rx) = mpsc::sync_channel(BATCHES_IN_FLIGHT);
        let (spent_tx, spent) = mpsc::channel();
        let abort = Arc::new(AtomicBool::new(false));
        let (error, stop) = (write_error.clone(), abort.clone());
        let thread = std::thread::Builder::new()
            .name("mcap-writer".to_string())
            .spawn(move || writer_main(writer, batches_rx, spent_tx, error, stop))
            .map_err(|e| Error::Record(format!("cannot start the writer thread: {e}")))?;
        Ok(Mode::Thread(Handoff {
            pending: Vec::with_capacity(BATCH_TICKS),
            batches: Some(batches),
            spent,
            thread: Some(thread),
            abort,
        }))
    }

    /// The final path of the recording.
    pub fn path(&self) -> &Path {
        &self.final_path
    }

    /// Marks the episode as stopped by a signal: [`finish`](Self::finish) then adds a metadata
    /// record [`INTERRUPTED_METADATA`] `{interrupted: "true"}` before closing the file.
    pub fn mark_interrupted(&mut self) {
        self.interrupted.store(true, Ordering::SeqCst);
    }

    /// The temporary path written until [`finish`](Self::finish).
    pub fn partial(&self) -> &Path {
        &self.partial_path
    }

    /// Records one tick. `frame.time_s` must be finite, ≥ 0 and not before the previous tick's.
    ///
    /// With the writer thread this checks the time, copies the frame and hands it off; see
    /// [`record_owned`](Self::record_owned) to move it instead. Write failures are reported
    /// late: the SDK's channels do not report them, so the file's writer remembers the first
    /// one, and the writer thread any other failure: the next call fails with
    /// [`Error::Record`], and so does [`finish`](Self::finish), which then deletes the file
    /// instead of publishing it.
    pub fn record(&mut self, frame: &TickFrame) -> Result<()> {
        self.check()?;
        self.submit(Work::Frame(frame.clone()))
    }

    /// [`record`](Self::record), moving the frame to the writer instead of copying it.
    pub fn record_owned(&mut self, frame: TickFrame) -> Result<()> {
        self.submit(Work::Frame(frame))
    }

    /// A processed compact tick to fill again (its allocations reused), or a new one.
    pub(crate) fn spare_raw(&mut self) -> RawTick {
        while let Some(work) = self.spare.pop() {
            if let Work::Raw(raw) = work {
                return raw;
            }
        }
        RawTick::default()
    }

    /// [`record`](Self::record) for [`super::McapObserver`]'s compact ticks.
    pub(crate) fn record_raw(&mut self, raw: RawTick) -> Result<()> {
        self.submit(Work::Raw(raw))
    }

    /// The first failure of the writer, if any.
    fn check(&self) -> Result<()> {
        match self.write_error.get() {
            Some(e) => Err(self.write_failed(e)),
            None => Ok(()),
        }
    }

    fn submit(&mut self, mut work: Work) -> Result<()> {
        self.check()?;
        let (tick, time_s) = (work.tick(), work.time_s());
        if !(time_s >= 0.0) || !time_s.is_finite() {
            return Err(Error::InvalidParam(format!(
                "tick {tick}: time_s = {time_s} is not a finite time ≥ 0"
            )));
        }
        let ns = (time_s * 1e9).round() as u64;
        if self.first_ns.is_some() && ns < self.last_ns {
            return Err(Error::InvalidParam(format!(
                "tick {tick}: time_s = {time_s} goes back in time"
            )));
        }
        match self.mode.as_mut() {
            None => return Err(Error::Record("recording already closed".to_string())),
            Some(Mode::Inline(writer)) => {
                let written = writer.work(&mut work);
                if matches!(work, Work::Raw(_)) && self.spare.len() < SPARE_TICKS {
                    self.spare.push(work);
                }
                if let Err(e) = written {
                    self.write_error.set_message(e.to_string());
                    return Err(e);
                }
            }
            Some(Mode::Thread(handoff)) => {
                handoff.pending.push(work);
                let full = handoff.pending.len() >= BATCH_TICKS || self.flush_every_tick;
                if full && handoff.send(&mut self.spare).is_err() {
                    self.check()?;
                    return Err(Error::Record(
                        "the recording's writer thread stopped".into(),
                    ));
                }
            }
        }
        self.first_ns.get_or_insert(ns);
        self.last_ns = ns;
        self.ticks += 1;
        Ok(())
    }

    fn write_failed(&self, reason: String) -> Error {
        Error::Record(format!(
            "writing {} failed: {reason}",
            self.partial_path.display()
        ))
    }

    /// Closes the file, moves it to its final name and returns what it holds. With the writer
    /// thread, waits for it to write the ticks still queued.
    ///
    /// Fails with [`Error::AlreadyExists`] if, without `force`, a file appeared under the final
    /// name meanwhile (another run's, which is kept); the temporary file is then deleted.
    pub fn finish(mut self) -> Result<RecordingSummary> {
        let mode = self
            .mode
            .take()
            .ok_or_else(|| Error::Record("recording already closed".to_string()))?;
        let done = match mode {
            Mode::Inline(writer) => Ok(writer.done()),
            Mode::Thread(mut handoff) => handoff
                .join(&mut self.spare)
                .ok_or_else(|| Error::Record("the recording's writer thread panicked".into())),
        };
        let closed = done.and_then(|d| {
            let counts = (d.messages, d.targets_reached, d.collisions);
            d.closed.map(|bytes| (bytes, counts))
        });
        let closed = match (closed, self.write_error.get()) {
            (Ok(_), Some(e)) => Err(self.write_failed(e)),
            (closed, _) => closed,
        };
        let (bytes, (messages, targets_reached, collisions)) = match closed {
            Ok(closed) => closed,
            Err(e) => {
                if self.file {
                    let _ = std::fs::remove_file(&self.partial_path);
                }
                return Err(e);
            }
        };
        // Without `force`, never replaces a file that appeared meanwhile (another run's): the
        // temporary file is then deleted and the other file kept.
        if self.file {
            crate::output::persist_kept(&self.partial_path, &self.final_path, self.force)?;
        }
        let first = self.first_ns.unwrap_or(0);
        Ok(RecordingSummary {
            path: self.final_path.clone(),
            ticks: self.ticks,
            messages,
            bytes,
            duration_s: (self.last_ns.saturating_sub(first)) as f64 * 1e-9,
            targets_reached,
            collisions,
        })
    }
}

impl Drop for McapRecorder {
    fn drop(&mut self) {
        if let Some(mode) = self.mode.take() {
            // Not finished: stop the writer (it skips what is queued), then delete the file.
            match mode {
                Mode::Inline(writer) => drop(writer),
                Mode::Thread(mut handoff) => {
                    handoff.abort.store(true, Ordering::Relaxed);
                    handoff.pending.clear();
                    let _ = handoff.join(&mut self.spare);
                }
            }
            if self.file {
                let _ = std::fs::remove_file(&self.partial_path);
            }
        }
    }
}

/// The two JSON topics, written straight into the encoding buffer: the same bytes as
/// serializing the documents with serde_json (which writes every number and string here, so
/// the number format and the escaping are serde_json's), without its per-entry overhead.
mod json {
    use super::TickFrame;

    fn number(buf: &mut Vec<u8>, v: impl serde::Serialize) {
        // Writing into a Vec cannot fail, and numbers always serialize (non-finite as null).
        let _ = serde_json::to_writer(&mut *buf, &v);
    }

    /// A real number with the precision of an `f32` (its shortest round-trip form): the
    /// readings and the command are `f32` to begin with, and seven significant digits are
    /// more than a plot shows, while f64's seventeen made most of these documents. Values
    /// beyond the `f32` range keep their `f64` form; non-finite values are `null`.
    fn real(buf: &mut Vec<u8>, v: f64) {
        let f = v as f32;
        if f.is_finite() || !v.is_finite() {
            number(buf, f);
        } else {
            number(buf, v);
        }
    }

    /// The start both documents share: `{"tick":…,"time_s":…`.
    fn open_with_time(frame: &TickFrame, buf: &mut Vec<u8>) {
        buf.extend_from_slice(b"{\"tick\":");
        number(buf, frame.tick);
        buf.extend_from_slice(b",\"time_s\":");
        real(buf, frame.time_s);
    }

    fn key(buf: &mut Vec<u8>, k: &str) {
        let _ = serde_json::to_writer(&mut *buf, k);
        buf.push(b':');
    }

    /// `/controller/scalars`: `{tick, time_s, pattern_code?, NAME: value…}`; non-finite values
    /// are written as `null` (serde_json's rule); scalars named `tick` or `time_s` are left
    /// out, and `pattern_code` is added from the pattern only when the controller did not
    /// supply one.
    pub(super) fn scalars(frame: &TickFrame, buf: &mut Vec<u8>) {
        open_with_time(frame, buf);
        if let Some(pattern) = &frame.pattern {
            if !frame.scalars.contains_key("pattern_code") {
                buf.extend_from_slice(b",\"pattern_code\":");
                number(buf, pattern.code);
            }
        }
        for (k, v) in &frame.scalars {
            if k != "tick" && k != "time_s" {
                buf.push(b',');
                key(buf, k);
                real(buf, *v);
            }
        }
        buf.push(b'}');
    }

    /// `/sensors/readings`: `{tick, time_s, sensors: {NAME: {raw_px, scaled}}}`.
    pub(super) fn readings(frame: &TickFrame, buf: &mut Vec<u8>) {
        open_with_time(frame, buf);
        buf.extend_from_slice(b",\"sensors\":{");
        for (i, s) in frame.sensors.iter().enumerate() {
            if i > 0 {
                buf.push(b',');
            }
            key(buf, &s.name);
            buf.extend_from_slice(b"{\"raw_px\":");
            real(buf, s.raw_px);
            buf.extend_from_slice(b",\"scaled\":");
            real(buf, s.scaled);
            buf.push(b'}');
        }
        buf.extend_from_slice(b"}}");
    }

    #[cfg(test)]
    mod tests {
        use crate::record::{SensorReading, TickFrame};
        use serde::Serialize;

        /// A real as the documents write it: the `f32` value, or the `f64` one beyond the
        /// `f32` range.
        struct Real(f64);

        impl Serialize for Real {
            fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
                let f = self.0 as f32;
                if f.is_finite() || !self.0.is_finite() {
                    f.serialize(serializer)
                } else {
                    self.0.serialize(serializer)
                }
            }
        }

        // The documents written with serde: the reference for the bytes.
        /// `/controller/scalars`: `{tick, time_s, pattern_code?, NAME: value…}`; non-finite values are
        /// written as `null` (serde_json's rule); scalars named `tick` or `time_s` are left out, and
        /// `pattern_code` is added from the pattern only when the controller did not supply one.
        pub(super) struct ScalarsDoc<'a>(&'a TickFrame);

        impl Serialize for ScalarsDoc<'_> {
            fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
                use serde::ser::SerializeMap;
                let frame = self.0;
                let mut map = serializer.serialize_map(None)?;
                map.serialize_entry("tick", &frame.tick)?;
                map.serialize_entry("time_s", &Real(frame.time_s))?;
                if let Some(pattern) = &frame.pattern {
                    if !frame.scalars.contains_key("pattern_code") {
                        map.serialize_entry("pattern_code", &pattern.code)?;
                    }
                }
                for (key, value) in &frame.scalars {
                    if key != "tick" && key != "time_s" {
                        map.serialize_entry(key, &Real(*value))?;
                    }
                }
                map.end()
            }
        }

        /// `/sensors/readings`: `{tick, time_s, sensors: {NAME: {raw_px, scaled}}}`.
        pub(super) struct ReadingsDoc<'a>(&'a TickFrame);

        impl Serialize for ReadingsDoc<'_> {
            fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
                use serde::ser::SerializeMap;
                struct Sensors<'a>(&'a [SensorReading]);
                impl Serialize for Sensors<'_> {
                    fn serialize<S: serde::Serializer>(
                        &self,
                        serializer: S,
                    ) -> Result<S::Ok, S::Error> {
                        let mut map = serializer.serialize_map(Some(self.0.len()))?;
                        for s in self.0 {
                            map.serialize_entry(
                                &s.name,
                                &Reading {
                                    raw_px: Real(s.raw_px),
                                    scaled: Real(s.scaled),
                                },
                            )?;
                        }
                        map.end()
                    }
                }
                #[derive(Serialize)]
                struct Reading {
                    raw_px: Real,
                    scaled: Real,
                }
                let frame = self.0;
                let mut map = serializer.serialize_map(Some(3))?;
                map.serialize_entry("tick", &frame.tick)?;
                map.serialize_entry("time_s", &Real(frame.time_s))?;
                map.serialize_entry("sensors", &Sensors(&frame.sensors))?;
                map.end()
            }
        }

        #[test]
        fn the_json_documents_equal_serde_json_s() {
            let mut frames: Vec<TickFrame> =
                (0..300).map(crate::record::synthetic::frame).collect();
            let mut odd = crate::record::synthetic::frame(7);
            odd.scalars.insert("RF".into(), f64::INFINITY);
            odd.scalars.insert("tick".into(), 3.0);
            odd.scalars.insert("quote\"and\\back\u{1}".into(), -0.0);
            odd.scalars.insert("pattern_code".into(), 1e300);
            odd.scalars.insert("tiny".into(), 1e-45);
            odd.scalars.insert("big".into(), -3.5e38);
            odd.sensors.push(SensorReading {
                name: "naïve \"x\"".into(),
                raw_px: f64::NAN,
                scaled: 1e-310,
            });
            odd.time_s = 1234.5678901234567;
            frames.push(odd);
            let mut none = crate::record::synthetic::frame(8);
            none.pattern = None;
            none.sensors.clear();
            none.scalars.clear();
            frames.push(none);
            for frame in &frames {
                let mut buf = Vec::new();
                super::scalars(frame, &mut buf);
                assert_eq!(buf, serde_json::to_vec(&ScalarsDoc(frame)).unwrap());
                buf.clear();
                super::readings(frame, &mut buf);
                assert_eq!(buf, serde_json::to_vec(&ReadingsDoc(frame)).unwrap());
            }
        }
    }
}
