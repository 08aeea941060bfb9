//! [`Writer`]: everything that builds, encodes and writes a recording's messages, tick by
//! tick; it runs on the writer thread ([`super::handoff`]) or inside
//! [`McapRecorder::record`](crate::record::McapRecorder::record) without one.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use foxglove::messages::FrameTransform;
use foxglove::{Context, McapCompression, McapWriteOptions, McapWriterHandle};

use super::channels::{ChannelSet, Channels, LiveLink};
use super::events;
use super::frame_builder::{FrameBuilder, RawTick};
use super::json;
use super::note;
use super::options::RecordOptions;
use super::scene::{self, quantize};
use super::watched::{FirstError, WatchedWriter};
use super::writeback::start_writeback;
use crate::error::{Error, Result};
use crate::record::schema::{
    record_error, ArenaScene, EventKind, RunMetadata, TargetMark, TickFrame, INTERRUPTED_METADATA,
    METADATA_NAME,
};

/// Every this many ticks the writer starts the writeback of what it wrote so far.
const WRITEBACK_TICKS: u64 = 1024;

/// The least real time between two publications of the simulated time to the live clients.
const CLOCK_EVERY: Duration = Duration::from_millis(40);

/// One tick for the writer: a finished frame (the public [`McapRecorder::record`](crate::record::McapRecorder::record)), or the
/// compact tick of [`McapObserver`](crate::record::McapObserver), which the writer turns into a frame itself.
pub(crate) enum Work {
    Frame(TickFrame),
    Raw(RawTick),
}

impl Work {
    pub(super) fn tick(&self) -> u64 {
        match self {
            Work::Frame(f) => f.tick,
            Work::Raw(r) => r.tick,
        }
    }

    pub(super) fn time_s(&self) -> f64 {
        match self {
            Work::Frame(f) => f.time_s,
            Work::Raw(r) => r.time_s,
        }
    }
}

/// What the writer reports when it is done.
pub(super) struct WriterDone {
    /// The closed file's size, or why closing failed.
    pub(super) closed: Result<u64>,
    pub(super) messages: u64,
    pub(super) targets_reached: u64,
    pub(super) collisions: u64,
}

/// Everything that builds, encodes and writes the messages: runs on the writer thread (or
/// inside [`McapRecorder::record`](crate::record::McapRecorder::record) without one), in tick order, so the bytes do not depend on
/// where it runs.
pub(super) struct Writer {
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
    /// Publishes the time of the tick just sent to the live clients.
    clock: Option<Arc<dyn Fn(u64) + Send + Sync>>,
    /// The least real time between two live frames (a stream not paced to real time).
    frame_every: Option<Duration>,
    /// When the last live frame was sent.
    last_live_frame: Option<Instant>,
    /// When the time was last published to the live clients.
    last_clock: Option<Instant>,
    /// Whether a scene topic (`/arena`, `/rover`, `/rover/trajectory`, `/perception/grid`)
    /// changed on a tick the live stream skipped: the next live frame sends the scene whole.
    live_stale: bool,
    /// Whether the last [`Self::write_sampled`] wrote a scene topic.
    scene_written: bool,
    /// The events of the ticks the live stream skipped, for its next frame.
    skipped_events: events::SkippedEvents,
    /// Whether a tick was sent live ([`Self::start_live`]).
    live_started: bool,
    /// The last tick's time, ns.
    last_ns: u64,
    /// The next resync deletes the scene the viewer drew before (see `start_live`).
    clear_scene: bool,
    /// The episode's line for the live `/events`, until the first live tick logs it.
    episode: Option<String>,
    channels: Channels,
    scene: ArenaScene,
    targets: Vec<TargetMark>,
    started: bool,
    next_arena_ns: u64,
    rover_radius_px: Option<f64>,
    trajectory_px: Vec<(f64, f64)>,
    pub(super) ticks: u64,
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
    /// The pattern grid last written to `/perception/grid`: rows, columns and cell levels.
    grid: Option<(usize, usize, Vec<u8>)>,
    /// The cell levels of this tick's pattern, reused.
    levels: Vec<u8>,
    /// The file again, to start its writeback now and then (see [`start_writeback`]).
    writeback: Option<File>,
    /// Where the next writeback starts: the file's end at the last one.
    written_back: u64,
    /// Set by [`McapRecorder::mark_interrupted`](crate::record::McapRecorder::mark_interrupted): closing then adds the
    /// [`INTERRUPTED_METADATA`] record (an uninterrupted recording's bytes are unchanged).
    interrupted: Arc<AtomicBool>,
}

impl Writer {
    /// The writer of a recording (`file`: the temporary file and the metadata record, written
    /// at once), of the live stream (`live`) or of both.
    pub(super) fn open(
        file: Option<(File, &RunMetadata)>,
        write_error: &FirstError,
        scene: &ArenaScene,
        options: &RecordOptions,
        builder: Option<FrameBuilder>,
        interrupted: &Arc<AtomicBool>,
        live: Option<LiveLink>,
    ) -> Result<Self> {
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
                let channels = ChannelSet::new(&context, options.behaviours.as_ref())?;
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
            clock: live.as_ref().map(|link| link.clock.clone()),
            frame_every: live.as_ref().and_then(|link| link.frame_every),
            last_live_frame: None,
            last_clock: None,
            live_stale: false,
            scene_written: false,
            skipped_events: events::SkippedEvents::default(),
            live_started: false,
            last_ns: 0,
            clear_scene: false,
            episode: live.as_ref().and_then(|link| link.episode.clone()),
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
            grid: None,
            levels: Vec::new(),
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

    pub(super) fn work(&mut self, work: &mut Work) -> Result<()> {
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

    /// One tick's messages; the tick's time was checked by [`McapRecorder::record`](crate::record::McapRecorder::record).
    fn write(&mut self, frame: &TickFrame) -> Result<()> {
        let ns = (frame.time_s * 1e9).round() as u64;
        self.last_ns = ns;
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
        // Not paced to real time, the live clients get a sampled tick (see
        // `RecordOptions::every_ticks`) at most every `frame_every` of real time (the file
        // gets every tick); a scene change on another tick goes to them with the next one.
        let sampled = self.ticks.is_multiple_of(self.options.every_ticks.max(1));
        let live_due = self.live_due(sampled);
        // A client subscribed since the last tick, or the scene changed on a skipped tick: it
        // gets the scene now (live only; what the file holds does not depend on who watches).
        let subscribed = self
            .resync
            .as_ref()
            .is_some_and(|flag| flag.swap(false, Ordering::AcqRel));
        self.live_stale |= subscribed;
        let resync = !first && live_due && self.live_stale;
        self.channels.open_live(live_due);
        let first_live = live_due && !self.live_started;
        if first_live {
            self.start_live(ns)?;
        }
        if live_due {
            // The first live frame asks for the scene again on the next (see `start_live`).
            self.live_stale = first_live;
        }
        if resync {
            if std::mem::take(&mut self.clear_scene) {
                // The last episode's arena, and its pattern grid (a controller without a
                // pattern draws none; one with a pattern gets it again below).
                let clear = scene::delete_all();
                self.channels.arena.log_live(&clear, ns, &mut self.buf)?;
                self.channels.grid.log_live(&clear, ns, &mut self.buf)?;
            }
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
            if let Some((rows, cols, levels)) = &self.grid {
                let update = scene::pattern_grid(ns, self.scene.size_px, *rows, *cols, levels);
                self.channels.grid.log_live(&update, ns, &mut self.buf)?;
            }
            if let Some(name) = &self.options.pattern_note {
                let note = note::note_image(ns, &note::no_pattern_lines(name));
                self.channels.pattern.log_live(&note, ns, &mut self.buf)?;
            }
        }
        // A controller without a pattern: the pattern panel says so, from the first tick.
        if first {
            if let Some(name) = &self.options.pattern_note {
                let note = note::note_image(ns, &note::no_pattern_lines(name));
                self.channels.pattern.log(&note, ns, &mut self.buf)?;
                self.messages += 1;
            }
        }
        if whole {
            let update = scene::arena_update(ns, &self.scene, &self.targets);
            self.channels.arena.log(&update, ns, &mut self.buf)?;
            self.messages += 1;
            self.live_stale |= !live_due;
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
            self.live_stale |= !live_due;
        }

        self.push_trajectory(frame.pose.x_px, frame.pose.y_px);
        if sampled {
            self.write_sampled(frame, ns)?;
            self.live_stale |= !live_due && self.scene_written;
        }
        if sampled && live_due {
            self.tell_time(ns);
        }
        // Every event goes to the file; to the live clients, those of the ticks they are sent
        // (every tick of a paced stream), after one line per kind counting the ones of the
        // ticks skipped since their last frame (see `events`).
        let live_events = live_due;
        self.channels.open_live(live_events);
        if live_events && self.clock.is_some() {
            for msg in self.skipped_events.take(ns) {
                self.channels.events.log_live(&msg, ns, &mut self.buf)?;
            }
        }
        for event in &frame.events {
            match event.kind {
                EventKind::TargetReached => self.targets_reached += 1,
                EventKind::Collision => self.collisions += 1,
                _ => {}
            }
            let msg = events::event_log(event.kind, &event.message, ns);
            self.channels.events.log(&msg, ns, &mut self.buf)?;
            self.messages += 1;
            if !live_events && self.clock.is_some() {
                self.skipped_events.add(event.kind);
            }
        }

        self.ticks += 1;
        if self.ticks.is_multiple_of(WRITEBACK_TICKS) {
            if let Some(file) = &self.writeback {
                self.written_back = start_writeback(file, self.written_back);
            }
        }
        Ok(())
    }

    /// The first tick sent live: its time is broadcast before any of its messages (for an
    /// episode after another, the viewer's seek back to it, so no message of the new episode
    /// is stamped with the old clock), then the episode's name is logged on `/events`.
    fn start_live(&mut self, ns: u64) -> Result<()> {
        self.live_started = true;
        if let Some(clock) = &self.clock {
            self.last_clock = Some(Instant::now());
            clock(ns);
        }
        // The SDK sends the time and the messages on separate queues, so a viewer may take
        // this tick's messages before the seek and drop them with it: the next live frame
        // sends the scene again, whole, after deleting what the last episode drew (its
        // walls, obstacles and targets have other ids than this one's).
        self.clear_scene = true;
        if let Some(line) = self.episode.take() {
            let msg = events::event_log(EventKind::Info, &line, ns);
            self.channels.events.log_live(&msg, ns, &mut self.buf)?;
        }
        Ok(())
    }

    /// Publishes `ns` to the live clients as the time, at most every [`CLOCK_EVERY`] of real
    /// time (the viewer's clock needs no more; each is a message to every client).
    fn tell_time(&mut self, ns: u64) {
        let Some(clock) = &self.clock else {
            return;
        };
        let now = Instant::now();
        if self
            .last_clock
            .is_none_or(|last| now.duration_since(last) >= CLOCK_EVERY)
        {
            self.last_clock = Some(now);
            clock(ns);
        }
    }

    /// Whether this tick's messages go to the live clients: always for a paced stream; for one
    /// as fast as it runs, a `sampled` tick at most every `frame_every` of real time.
    fn live_due(&mut self, sampled: bool) -> bool {
        let Some(every) = self.frame_every else {
            return true;
        };
        if !sampled {
            return false;
        }
        let now = Instant::now();
        let due = self
            .last_live_frame
            .is_none_or(|last| now.duration_since(last) >= every);
        if due {
            self.last_live_frame = Some(now);
        }
        due
    }

    /// The per-tick topics of a sampled tick (see [`RecordOptions::every_ticks`]); sets
    /// `scene_written` when it wrote a scene topic (the trajectory or the grid).
    fn write_sampled(&mut self, frame: &TickFrame, ns: u64) -> Result<()> {
        self.scene_written = false;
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
            self.scene_written = true;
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
            // The grid, whole, whenever the pattern code changes (a cell changes sign).
            let (rows, cols) = (pattern.rows, pattern.cols);
            self.levels.clear();
            for row in 0..rows {
                for col in 0..cols {
                    self.levels.push(scene::grid_level(pattern, row, col));
                }
            }
            let changed = !matches!(&self.grid,
                Some((r, c, levels)) if (*r, *c) == (rows, cols) && *levels == self.levels);
            if changed {
                let update = scene::pattern_grid(ns, self.scene.size_px, rows, cols, &self.levels);
                self.channels.grid.log(&update, ns, &mut self.buf)?;
                self.messages += 1;
                self.grid = Some((rows, cols, self.levels.clone()));
                self.scene_written = true;
            }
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
        // The live clients get the count of the events of the ticks skipped since the last
        // frame they were sent, at the last tick's time: their Log panel's counts add up to
        // the recording's.
        if self.clock.is_some() {
            for msg in self.skipped_events.take(self.last_ns) {
                self.channels
                    .events
                    .log_live(&msg, self.last_ns, &mut self.buf)?;
            }
        }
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

    pub(super) fn done(mut self) -> WriterDone {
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
