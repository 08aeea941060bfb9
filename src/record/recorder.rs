//! [`McapRecorder`]: one episode → one MCAP file, written under a temporary name and renamed
//! when it is complete.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::Arc;

use foxglove::messages::{log, FrameTransform, Log, RawImage, SceneUpdate};
use foxglove::{
    Channel, Context, McapCompression, McapWriteOptions, McapWriterHandle, PartialMetadata,
    RawChannel, Schema,
};
use serde::Serialize;

use super::scene::{self, quantize};
use super::watched::{FirstError, WatchedWriter};
use super::{
    topics, ArenaScene, EventKind, RunMetadata, SensorReading, TargetMark, TickFrame, METADATA_NAME,
};
use crate::error::{Error, Result};

/// How often the recorder republishes what does not change every tick.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordOptions {
    /// Period of the `/arena` and `/rover` republication, seconds of simulated time, so that a
    /// backward seek in Foxglove still finds them. Default 5 s.
    pub arena_every_s: f64,
    /// Period of the `/rover/trajectory` publication, ticks. Default 50 (5 s at 0.1 s a tick):
    /// the whole path is republished each time, so this sets most of the file size.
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
}

impl Default for RecordOptions {
    fn default() -> Self {
        Self {
            arena_every_s: 5.0,
            trajectory_every_ticks: 50,
            trajectory_step_px: 2.0,
            trajectory_max_points: 500,
            pattern_scale: 4,
            every_ticks: 1,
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

const READINGS_SCHEMA: &str = r#"{"title":"spark_rover.SensorReadings","type":"object","properties":{"tick":{"type":"integer"},"time_s":{"type":"number"},"sensors":{"type":"object","additionalProperties":{"type":"object","properties":{"raw_px":{"type":"number"},"scaled":{"type":"number"}}}}}}"#;
const SCALARS_SCHEMA: &str = r#"{"title":"spark_rover.ControllerScalars","type":"object","properties":{"tick":{"type":"integer"},"time_s":{"type":"number"}},"additionalProperties":{"type":["number","null"]}}"#;

struct Channels {
    arena: Channel<SceneUpdate>,
    rover: Channel<SceneUpdate>,
    tf: Channel<FrameTransform>,
    trajectory: Channel<SceneUpdate>,
    rays: Channel<SceneUpdate>,
    readings: Arc<RawChannel>,
    pattern: Channel<RawImage>,
    scalars: Arc<RawChannel>,
    events: Channel<Log>,
}

impl Channels {
    fn new(context: &Arc<Context>) -> Result<Self> {
        let json = |topic: &str, name: &str, schema: &'static str| {
            context
                .channel_builder(topic)
                .message_encoding("json")
                .schema(Schema::new(name, "jsonschema", schema.as_bytes()))
                .build_raw()
                .map_err(|e| Error::Record(e.to_string()))
        };
        Ok(Self {
            arena: context.channel_builder(topics::ARENA).build(),
            rover: context.channel_builder(topics::ROVER).build(),
            tf: context.channel_builder(topics::TF).build(),
            trajectory: context.channel_builder(topics::TRAJECTORY).build(),
            rays: context.channel_builder(topics::RAYS).build(),
            readings: json(
                topics::READINGS,
                "spark_rover.SensorReadings",
                READINGS_SCHEMA,
            )?,
            pattern: context.channel_builder(topics::PATTERN).build(),
            scalars: json(
                topics::SCALARS,
                "spark_rover.ControllerScalars",
                SCALARS_SCHEMA,
            )?,
            events: context.channel_builder(topics::EVENTS).build(),
        })
    }
}

/// The temporary name a recording is written under: `.NAME.partial` in the same folder.
pub fn partial_path(path: &Path) -> Option<PathBuf> {
    let name = path.file_name()?.to_string_lossy();
    let mut partial = path.to_path_buf();
    partial.set_file_name(format!(".{name}.partial"));
    Some(partial)
}

/// Records one episode to an MCAP file. See the [module docs](super) for the topics.
///
/// Lifecycle: [`create`](Self::create) (fails early on a bad path), [`record`](Self::record)
/// once per tick, [`finish`](Self::finish) to close and rename. Dropping it without `finish`
/// (an error, a panic) deletes the temporary file: nothing appears under the final name.
pub struct McapRecorder {
    final_path: PathBuf,
    partial_path: PathBuf,
    force: bool,
    options: RecordOptions,
    // Kept alive for the channels' sake; one context per file keeps recordings independent.
    _context: Arc<Context>,
    handle: Option<McapWriterHandle<WatchedWriter<BufWriter<File>>>>,
    write_error: FirstError,
    channels: Channels,
    scene: ArenaScene,
    targets: Vec<TargetMark>,
    first_ns: Option<u64>,
    last_ns: u64,
    next_arena_ns: u64,
    rover_radius_px: Option<f64>,
    trajectory_px: Vec<(f64, f64)>,
    ticks: u64,
    sampled: u64,
    messages: u64,
    targets_reached: u64,
    collisions: u64,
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

/// `/controller/scalars`: `{tick, time_s, pattern_code?, NAME: value…}`; non-finite values are
/// written as `null` (serde_json's rule); scalars named `tick` or `time_s` are left out, and
/// `pattern_code` is added from the pattern only when the controller did not supply one.
struct ScalarsDoc<'a>(&'a TickFrame);

impl Serialize for ScalarsDoc<'_> {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let frame = self.0;
        let mut map = serializer.serialize_map(None)?;
        map.serialize_entry("tick", &frame.tick)?;
        map.serialize_entry("time_s", &frame.time_s)?;
        if let Some(pattern) = &frame.pattern {
            if !frame.scalars.contains_key("pattern_code") {
                map.serialize_entry("pattern_code", &pattern.code)?;
            }
        }
        for (key, value) in &frame.scalars {
            if key != "tick" && key != "time_s" {
                map.serialize_entry(key, value)?;
            }
        }
        map.end()
    }
}

/// `/sensors/readings`: `{tick, time_s, sensors: {NAME: {raw_px, scaled}}}`.
struct ReadingsDoc<'a>(&'a TickFrame);

impl Serialize for ReadingsDoc<'_> {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        struct Sensors<'a>(&'a [SensorReading]);
        impl Serialize for Sensors<'_> {
            fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
                let mut map = serializer.serialize_map(Some(self.0.len()))?;
                for s in self.0 {
                    map.serialize_entry(
                        &s.name,
                        &Reading {
                            raw_px: s.raw_px,
                            scaled: s.scaled,
                        },
                    )?;
                }
                map.end()
            }
        }
        #[derive(Serialize)]
        struct Reading {
            raw_px: f64,
            scaled: f64,
        }
        let frame = self.0;
        let mut map = serializer.serialize_map(Some(3))?;
        map.serialize_entry("tick", &frame.tick)?;
        map.serialize_entry("time_s", &frame.time_s)?;
        map.serialize_entry("sensors", &Sensors(&frame.sensors))?;
        map.end()
    }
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
        let final_path = path.as_ref().to_path_buf();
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
        let partial_path =
            partial_path(&final_path).ok_or_else(|| unwritable("no file name".to_string()))?;
        let file = File::create(&partial_path).map_err(|e| Error::Unwritable {
            path: partial_path.clone(),
            reason: e.to_string(),
        })?;

        // Single-threaded zstd: the multi-threaded compressor's output depends on the number
        // of cores, which would break "same frames, same bytes" across machines.
        let write_options = McapWriteOptions::new()
            .compression(Some(McapCompression::Zstd))
            .compression_threads(0)
            .compression_level(1);
        let write_error = FirstError::default();
        let context = Context::new();
        let channels = Channels::new(&context);
        let handle = context
            .mcap_writer_with_options(write_options)
            .create(WatchedWriter::new(
                BufWriter::new(file),
                write_error.clone(),
            ))
            .map_err(record_error);
        let (channels, handle) = match (channels, handle) {
            (Ok(c), Ok(h)) => (c, h),
            (Err(e), _) | (_, Err(e)) => {
                let _ = std::fs::remove_file(&partial_path);
                return Err(e);
            }
        };
        let recorder = Self {
            final_path,
            partial_path,
            force,
            options,
            _context: context,
            handle: Some(handle),
            write_error,
            channels,
            scene: scene.clone(),
            targets: scene.targets.clone(),
            first_ns: None,
            last_ns: 0,
            next_arena_ns: 0,
            rover_radius_px: None,
            trajectory_px: Vec::new(),
            ticks: 0,
            sampled: 0,
            messages: 0,
            targets_reached: 0,
            collisions: 0,
        };
        if let Some(handle) = &recorder.handle {
            handle
                .write_metadata(METADATA_NAME, metadata.to_map())
                .map_err(record_error)?;
        }
        Ok(recorder)
    }

    /// The final path of the recording.
    pub fn path(&self) -> &Path {
        &self.final_path
    }

    /// The temporary path written until [`finish`](Self::finish).
    pub fn partial(&self) -> &Path {
        &self.partial_path
    }

    /// Records one tick. `frame.time_s` must be finite, ≥ 0 and not before the previous tick's.
    ///
    /// The SDK's channels do not report write failures, so the file's writer remembers the
    /// first one: the tick after it fails with [`Error::Record`], and so does
    /// [`finish`](Self::finish), which then deletes the file instead of publishing it.
    pub fn record(&mut self, frame: &TickFrame) -> Result<()> {
        if let Some(e) = self.write_error.get() {
            return Err(self.write_failed(e));
        }
        if !(frame.time_s >= 0.0) || !frame.time_s.is_finite() {
            return Err(Error::InvalidParam(format!(
                "tick {}: time_s = {} is not a finite time ≥ 0",
                frame.tick, frame.time_s
            )));
        }
        let ns = (frame.time_s * 1e9).round() as u64;
        if self.first_ns.is_some() && ns < self.last_ns {
            return Err(Error::InvalidParam(format!(
                "tick {}: time_s = {} goes back in time",
                frame.tick, frame.time_s
            )));
        }
        let first = self.first_ns.is_none();
        self.first_ns.get_or_insert(ns);
        self.last_ns = ns;

        // The arena and the rover body: on the first tick, periodically, and on changes.
        if let Some(targets) = &frame.targets_changed {
            self.targets.clone_from(targets);
        }
        let periodic = first || ns >= self.next_arena_ns;
        if periodic || frame.targets_changed.is_some() {
            let update = scene::arena_update(ns, &self.scene, &self.targets);
            self.channels.arena.log_with_time(&update, ns);
            self.messages += 1;
            if periodic {
                let period_ns = (self.options.arena_every_s.max(0.0) * 1e9) as u64;
                self.next_arena_ns = ns.saturating_add(period_ns.max(1));
            }
        }
        if periodic || self.rover_radius_px != Some(frame.rover_radius_px) {
            self.rover_radius_px = Some(frame.rover_radius_px);
            let update = scene::rover_update(ns, frame.rover_radius_px);
            self.channels.rover.log_with_time(&update, ns);
            self.messages += 1;
        }

        self.push_trajectory(frame.pose.x_px, frame.pose.y_px);
        if self.ticks.is_multiple_of(self.options.every_ticks.max(1)) {
            self.record_sampled(frame, ns, periodic)?;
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
            self.channels.events.log_with_time(&msg, ns);
            self.messages += 1;
        }

        self.ticks += 1;
        Ok(())
    }

    /// The per-tick topics of a sampled tick (see [`RecordOptions::every_ticks`]).
    fn record_sampled(&mut self, frame: &TickFrame, ns: u64, periodic: bool) -> Result<()> {
        self.channels
            .tf
            .log_with_time(&scene::rover_transform(ns, frame.pose), ns);
        self.messages += 1;

        let every = self.options.trajectory_every_ticks.max(1);
        if periodic || self.sampled.is_multiple_of(every) {
            let update = scene::trajectory_update(ns, &self.trajectory_px);
            self.channels.trajectory.log_with_time(&update, ns);
            self.messages += 1;
        }

        if !frame.rays.is_empty() {
            let update = scene::rays_update(ns, frame.pose, &frame.rays);
            self.channels.rays.log_with_time(&update, ns);
            self.messages += 1;
        }

        if !frame.sensors.is_empty() {
            self.log_json(&self.channels.readings, &ReadingsDoc(frame), ns)?;
            self.messages += 1;
        }

        if let Some(pattern) = &frame.pattern {
            let image = scene::pattern_image(ns, pattern, self.options.pattern_scale);
            self.channels.pattern.log_with_time(&image, ns);
            self.messages += 1;
        }

        self.log_json(&self.channels.scalars, &ScalarsDoc(frame), ns)?;
        self.messages += 1;

        self.sampled += 1;
        Ok(())
    }

    fn log_json(&self, channel: &RawChannel, doc: &impl Serialize, ns: u64) -> Result<()> {
        let bytes = serde_json::to_vec(doc).map_err(record_error)?;
        channel.log_with_meta(&bytes, PartialMetadata { log_time: Some(ns) });
        Ok(())
    }

    fn write_failed(&self, reason: String) -> Error {
        Error::Record(format!(
            "writing {} failed: {reason}",
            self.partial_path.display()
        ))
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

    /// Closes the file, moves it to its final name and returns what it holds.
    ///
    /// Fails with [`Error::AlreadyExists`] if, without `force`, a file appeared under the final
    /// name meanwhile; the recording is then left under its temporary name.
    pub fn finish(mut self) -> Result<RecordingSummary> {
        let handle = self
            .handle
            .take()
            .ok_or_else(|| Error::Record("recording already closed".to_string()))?;
        let closed = handle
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
            });
        let closed = match (closed, self.write_error.get()) {
            (Ok(_), Some(e)) => Err(self.write_failed(e)),
            (closed, _) => closed,
        };
        let bytes = match closed {
            Ok(bytes) => bytes,
            Err(e) => {
                let _ = std::fs::remove_file(&self.partial_path);
                return Err(e);
            }
        };
        if !self.force && self.final_path.exists() {
            return Err(Error::AlreadyExists {
                path: self.final_path.clone(),
            });
        }
        std::fs::rename(&self.partial_path, &self.final_path).map_err(|e| Error::Unwritable {
            path: self.final_path.clone(),
            reason: e.to_string(),
        })?;
        let first = self.first_ns.unwrap_or(0);
        Ok(RecordingSummary {
            path: self.final_path.clone(),
            ticks: self.ticks,
            messages: self.messages,
            bytes,
            duration_s: (self.last_ns.saturating_sub(first)) as f64 * 1e-9,
            targets_reached: self.targets_reached,
            collisions: self.collisions,
        })
    }
}

impl Drop for McapRecorder {
    fn drop(&mut self) {
        if let Some(handle) = self.handle.take() {
            // Not finished: close the SDK's writer, then delete the unfinished file.
            let _ = handle.close();
            let _ = std::fs::remove_file(&self.partial_path);
        }
    }
}
