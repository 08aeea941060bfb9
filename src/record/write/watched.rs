//! A writer that remembers its first I/O error. The SDK's channels log write failures and go
//! on, so without this a failed write in the middle of an episode could still end up renamed
//! under the final name; with it, [`McapRecorder`](crate::record::McapRecorder) stops at the next tick and never
//! publishes the file. The writer thread records its other failures here too.

use std::io::{self, Seek, SeekFrom, Write};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

/// The first error seen, shared between the writer (owned by the SDK, on the writer thread)
/// and the recorder; [`failed`](Self::failed) is one atomic load, cheap enough for every tick.
#[derive(Debug, Clone, Default)]
pub(crate) struct FirstError(Arc<Inner>);

#[derive(Debug, Default)]
struct Inner {
    failed: AtomicBool,
    message: Mutex<Option<String>>,
}

impl FirstError {
    /// Whether any write, seek or recorded step failed.
    pub(crate) fn failed(&self) -> bool {
        self.0.failed.load(Ordering::Acquire)
    }

    /// The first error's message, if any write or seek failed.
    pub(crate) fn get(&self) -> Option<String> {
        if !self.failed() {
            return None;
        }
        self.0
            .message
            .lock()
            .map_or_else(|p| p.into_inner().clone(), |g| g.clone())
    }

    /// Remember `message` unless an earlier error is already kept.
    pub(crate) fn set_message(&self, message: String) {
        let mut guard = self.0.message.lock().unwrap_or_else(|p| p.into_inner());
        if guard.is_none() {
            *guard = Some(message);
        }
        self.0.failed.store(true, Ordering::Release);
    }

    fn set(&self, e: &io::Error) {
        self.set_message(e.to_string());
    }
}

/// Wraps `W`, recording the first failure in a [`FirstError`].
#[derive(Debug)]
pub(crate) struct WatchedWriter<W> {
    inner: W,
    error: FirstError,
}

impl<W> WatchedWriter<W> {
    pub(crate) fn new(inner: W, error: FirstError) -> Self {
        Self { inner, error }
    }

    pub(crate) fn into_inner(self) -> W {
        self.inner
    }

    fn watch<T>(&self, result: io::Result<T>) -> io::Result<T> {
        if let Err(e) = &result {
            self.error.set(e);
        }
        result
    }
}

impl<W: Write> Write for WatchedWriter<W> {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        let r = self.inner.write(buf);
        self.watch(r)
    }

    fn flush(&mut self) -> io::Result<()> {
        let r = self.inner.flush();
        self.watch(r)
    }
}

impl<W: Seek> Seek for WatchedWriter<W> {
    fn seek(&mut self, pos: SeekFrom) -> io::Result<u64> {
        let r = self.inner.seek(pos);
        self.watch(r)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct FailsAfter(usize);

    impl Write for FailsAfter {
        fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
            if self.0 < buf.len() {
                return Err(io::Error::other("disk full"));
            }
            self.0 -= buf.len();
            Ok(buf.len())
        }
        fn flush(&mut self) -> io::Result<()> {
            Ok(())
        }
    }

    #[test]
    fn the_first_error_is_kept() {
        let error = FirstError::default();
        let mut w = WatchedWriter::new(FailsAfter(4), error.clone());
        assert!(w.write_all(b"abcd").is_ok());
        assert_eq!(error.get(), None);
        assert!(w.write_all(b"efgh").is_err());
        assert_eq!(error.get().as_deref(), Some("disk full"));
        assert!(error.failed());
        error.set_message("later".to_string());
        assert_eq!(error.get().as_deref(), Some("disk full"));
    }
}
