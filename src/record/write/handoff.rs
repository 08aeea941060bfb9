//! The writer thread: [`writer_main`] takes the ticks in batches, in order, and runs the
//! [`Writer`] on them; [`Handoff`] is the episode's side of it.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, Receiver, Sender, SyncSender};
use std::sync::Arc;
use std::thread::JoinHandle;

use super::watched::FirstError;
use super::writer::{Work, Writer, WriterDone};
use crate::error::{Error, Result};

/// Ticks handed to the writer thread at once: one channel operation (and at most one wake-up of
/// the writer) per batch instead of per tick.
pub(super) const BATCH_TICKS: usize = 64;
/// Batches queued for the writer before [`McapRecorder::record`](crate::record::McapRecorder::record) waits for it: when the writer
/// is slower than the episode, the episode runs at the writer's pace from here on.
const BATCHES_IN_FLIGHT: usize = 16;
/// At most this many processed episode ticks are kept for reuse.
pub(super) const SPARE_TICKS: usize = BATCH_TICKS * (BATCHES_IN_FLIGHT + 2);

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
pub(super) struct Handoff {
    /// The batch being filled.
    pub(super) pending: Vec<Work>,
    /// `None` once the recorder hung up.
    batches: Option<SyncSender<Vec<Work>>>,
    spent: Receiver<Vec<Work>>,
    thread: Option<JoinHandle<WriterDone>>,
    pub(super) abort: Arc<AtomicBool>,
}

impl Handoff {
    /// Starts the writer thread on `writer`; its failures go to `write_error`.
    pub(super) fn spawn(writer: Writer, write_error: &FirstError) -> Result<Self> {
        let (batches, batches_rx) = mpsc::sync_channel(BATCHES_IN_FLIGHT);
        let (spent_tx, spent) = mpsc::channel();
        let abort = Arc::new(AtomicBool::new(false));
        let (error, stop) = (write_error.clone(), abort.clone());
        let thread = std::thread::Builder::new()
            .name("mcap-writer".to_string())
            .spawn(move || writer_main(writer, batches_rx, spent_tx, error, stop))
            .map_err(|e| Error::Record(format!("cannot start the writer thread: {e}")))?;
        Ok(Self {
            pending: Vec::with_capacity(BATCH_TICKS),
            batches: Some(batches),
            spent,
            thread: Some(thread),
            abort,
        })
    }

    /// Hands the pending batch to the writer (waiting while [`BATCHES_IN_FLIGHT`] are queued)
    /// and starts a new one, reusing a spent batch's allocation and its compact ticks.
    pub(super) fn send(&mut self, spare: &mut Vec<Work>) -> std::result::Result<(), ()> {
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
    pub(super) fn join(&mut self, spare: &mut Vec<Work>) -> Option<WriterDone> {
        if !self.pending.is_empty() {
            let _ = self.send(spare);
        }
        self.batches = None;
        self.thread.take()?.join().ok()
    }
}
