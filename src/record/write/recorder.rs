//! [`McapRecorder`]: one episode → one MCAP file, written under a temporary name and renamed
//! when it is complete.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use serde::Serialize;

use super::channels::LiveLink;
use super::frame_builder::{FrameBuilder, RawTick};
use super::handoff::{Handoff, BATCH_TICKS, SPARE_TICKS};
use super::options::RecordOptions;
use super::watched::FirstError;
use super::writer::{Work, Writer};
use crate::error::{Error, Result};
use crate::record::schema::{ArenaScene, RunMetadata, TickFrame};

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

/// The temporary files of recordings to `path` still present in its folder
/// (`.NAME.XXXXXX.partial`, unique per recording; see [`crate::output`]).
pub fn partial_paths(path: &Path) -> Vec<PathBuf> {
    crate::output::partials_of(path)
}

enum Mode {
    Inline(Box<Writer>),
    Thread(Handoff),
}

/// Records one episode to an MCAP file. See the [module docs](crate::record) for the topics.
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

    /// [`create_with_options`](Self::create_with_options) for [`McapObserver`](crate::record::McapObserver), whose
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
        let opened = Writer::open(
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
            Ok(mode) => Ok(Self::assemble(
                Some((final_path, partial_path, force)),
                write_error,
                interrupted,
                mode,
            )),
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
        let mut writer = Writer::open(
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
        Ok(Self::assemble(None, write_error, interrupted, mode))
    }

    /// A recorder that has recorded no tick yet, its writer started as `mode`. `file` is the
    /// final path, the temporary path and `force` of the file it writes; `None` for the live
    /// stream alone (empty paths, nothing to rename or delete).
    fn assemble(
        file: Option<(PathBuf, PathBuf, bool)>,
        write_error: FirstError,
        interrupted: Arc<AtomicBool>,
        mode: Mode,
    ) -> Self {
        let has_file = file.is_some();
        let (final_path, partial_path, force) = file.unwrap_or_default();
        Self {
            final_path,
            partial_path,
            force,
            file: has_file,
            flush_every_tick: false,
            write_error,
            interrupted,
            mode: Some(mode),
            spare: Vec::new(),
            first_ns: None,
            last_ns: 0,
            ticks: 0,
        }
    }

    /// Hand every tick to the writer thread at once instead of in batches (a paced live
    /// stream, whose viewer should see each tick when it happens).
    pub(crate) fn set_flush_every_tick(&mut self, yes: bool) {
        self.flush_every_tick = yes;
    }

    fn start(writer: Writer, write_error: &FirstError, thread: bool) -> Result<Mode> {
        if !thread {
            return Ok(Mode::Inline(Box::new(writer)));
        }
        Handoff::spawn(writer, write_error).map(Mode::Thread)
    }

    /// The final path of the recording.
    pub fn path(&self) -> &Path {
        &self.final_path
    }

    /// Marks the episode as stopped by a signal: [`finish`](Self::finish) then adds a metadata
    /// record [`INTERRUPTED_METADATA`] `{interrupted: "true"}` before closing the file.
    ///
    /// [`INTERRUPTED_METADATA`]: crate::record::INTERRUPTED_METADATA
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

    /// [`record`](Self::record) for [`McapObserver`](crate::record::McapObserver)'s compact ticks.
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
