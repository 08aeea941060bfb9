//! The writer thread changes where the work runs, not what is written: the same frames give
//! the same bytes with and without it (a write failure on the writer thread:
//! `record_write_failure.rs`).

use spark_rover::record::{synthetic, McapRecorder, RecordOptions};

mod common;
use common::synthetic_metadata as meta;

fn options(writer_thread: bool) -> RecordOptions {
    RecordOptions {
        writer_thread,
        ..RecordOptions::default()
    }
}

#[test]
fn the_writer_thread_writes_the_same_bytes_as_the_inline_writer() {
    let dir = tempfile::tempdir().unwrap();
    let mut files = Vec::new();
    for (name, thread, owned) in [
        ("inline.mcap", false, false),
        ("thread.mcap", true, false),
        ("owned.mcap", true, true),
    ] {
        let path = dir.path().join(name);
        let mut rec = McapRecorder::create_with_options(
            &path,
            false,
            &meta(),
            &synthetic::scene(),
            options(thread),
        )
        .unwrap();
        // Not a multiple of the hand-off batch, so finish sends a partial batch.
        for tick in 0..3001 {
            if owned {
                rec.record_owned(synthetic::frame(tick)).unwrap();
            } else {
                rec.record(&synthetic::frame(tick)).unwrap();
            }
        }
        let summary = rec.finish().unwrap();
        assert_eq!(summary.ticks, 3001);
        files.push((summary, std::fs::read(&path).unwrap()));
    }
    for (summary, data) in &files[1..] {
        assert_eq!(summary.messages, files[0].0.messages);
        assert_eq!(summary.targets_reached, files[0].0.targets_reached);
        assert_eq!(summary.collisions, files[0].0.collisions);
        assert!(*data == files[0].1, "bytes differ");
    }
}
