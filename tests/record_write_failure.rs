//! A write failure on the writer thread stops the recording: the next `record()` or `finish()`
//! fails, and no file is left, neither under the final name nor the temporary one.

use spark_rover::record::{self, synthetic, McapRecorder, RecordOptions};
use spark_rover::Error;

mod common;
use common::synthetic_metadata as meta;

/// Writes beyond `RLIMIT_FSIZE` fail with EFBIG (SIGXFSZ ignored). This binary holds only this
/// test, so the limit cannot disturb another test's files.
#[test]
fn a_write_failure_on_the_writer_thread_fails_the_recording_and_leaves_no_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("full.mcap");
    let mut old = libc::rlimit {
        rlim_cur: 0,
        rlim_max: 0,
    };
    // SAFETY: plain libc calls on valid pointers; the limit is restored below.
    unsafe {
        libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
        assert_eq!(libc::getrlimit(libc::RLIMIT_FSIZE, &mut old), 0);
        let small = libc::rlimit {
            rlim_cur: 64 * 1024,
            rlim_max: old.rlim_max,
        };
        assert_eq!(libc::setrlimit(libc::RLIMIT_FSIZE, &small), 0);
    }
    let mut rec = McapRecorder::create_with_options(
        &path,
        false,
        &meta(),
        &synthetic::scene(),
        RecordOptions::default(),
    )
    .unwrap();
    let mut failed_at = None;
    for tick in 0..20_000 {
        if let Err(e) = rec.record(&synthetic::frame(tick)) {
            failed_at = Some((tick, e));
            break;
        }
    }
    // The first chunk (1 MiB before compression) is written after a few thousand ticks, so
    // the failure surfaces at a later `record()`, long before the last tick.
    let result = failed_at.map(|(tick, e)| {
        // Once failed, every further tick fails too, and so does finish.
        let again = rec.record(&synthetic::frame(tick + 1));
        (tick, e, again, rec.finish())
    });
    // SAFETY: restores the limit read above.
    unsafe {
        libc::setrlimit(libc::RLIMIT_FSIZE, &old);
    }
    let (tick, e, again, finished) = result.expect("a record() call failed");
    assert!(matches!(e, Error::Record(_)), "tick {tick}: {e}");
    assert!(e.to_string().contains("File too large"), "{e}");
    assert!(again.is_err());
    let err = finished.unwrap_err();
    assert!(matches!(err, Error::Record(_)), "{err}");
    assert!(!path.exists());
    assert!(record::partial_paths(&path).is_empty());
}
