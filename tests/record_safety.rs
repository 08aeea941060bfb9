//! Nothing lost, nothing half-written: temporary names, --force, unwritable paths, bad input.

use spark_rover::record::{self, synthetic, McapRecorder};
use spark_rover::Error;

mod common;
use common::bin;
use common::synthetic_metadata as meta;

#[test]
fn the_file_appears_only_when_finished() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("ep.mcap");
    let mut rec = McapRecorder::create(&path, false, &meta(), &synthetic::scene()).unwrap();
    rec.record(&synthetic::frame(0)).unwrap();
    assert!(rec.partial().exists());
    assert!(!path.exists());
    rec.finish().unwrap();
    assert!(path.exists());
    assert!(record::partial_paths(&path).is_empty());
}

#[test]
fn dropping_without_finish_leaves_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("dropped.mcap");
    {
        let mut rec = McapRecorder::create(&path, false, &meta(), &synthetic::scene()).unwrap();
        for tick in 0..50 {
            rec.record(&synthetic::frame(tick)).unwrap();
        }
    }
    assert!(!path.exists());
    assert!(record::partial_paths(&path).is_empty());
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}

#[test]
fn a_panic_mid_episode_leaves_no_final_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("panicked.mcap");
    let p = path.clone();
    let result = std::panic::catch_unwind(move || {
        let mut rec = McapRecorder::create(&p, false, &meta(), &synthetic::scene()).unwrap();
        for tick in 0..50 {
            rec.record(&synthetic::frame(tick)).unwrap();
            if tick == 20 {
                panic!("simulated crash");
            }
        }
        rec.finish().unwrap();
    });
    assert!(result.is_err());
    assert!(!path.exists());
    assert!(record::partial_paths(&path).is_empty());
}

#[test]
fn an_existing_file_is_kept_without_force() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("exists.mcap");
    std::fs::write(&path, b"precious").unwrap();
    let err = McapRecorder::create(&path, false, &meta(), &synthetic::scene()).unwrap_err();
    assert!(matches!(err, Error::AlreadyExists { .. }), "{err}");
    assert_eq!(err.exit_code(), 2);
    assert_eq!(std::fs::read(&path).unwrap(), b"precious");

    let mut rec = McapRecorder::create(&path, true, &meta(), &synthetic::scene()).unwrap();
    rec.record(&synthetic::frame(0)).unwrap();
    rec.finish().unwrap();
    assert!(std::fs::read(&path).unwrap().starts_with(b"\x89MCAP0\r\n"));
}

#[test]
fn an_unwritable_path_fails_at_create_with_exit_code_2() {
    let dir = tempfile::tempdir().unwrap();
    for path in [
        dir.path().join("no/such/dir/ep.mcap"),
        dir.path().to_path_buf(),
    ] {
        let err = McapRecorder::create(&path, true, &meta(), &synthetic::scene()).unwrap_err();
        assert!(matches!(err, Error::Unwritable { .. }), "{err}");
        assert_eq!(err.exit_code(), 2);
    }
}

#[test]
fn time_going_back_or_nan_is_an_error_not_a_panic() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("time.mcap");
    let mut rec = McapRecorder::create(&path, false, &meta(), &synthetic::scene()).unwrap();
    rec.record(&synthetic::frame(10)).unwrap();
    let err = rec.record(&synthetic::frame(9)).unwrap_err();
    assert!(matches!(err, Error::InvalidParam(_)), "{err}");
    let mut bad = synthetic::frame(11);
    bad.time_s = f64::NAN;
    assert!(rec.record(&bad).is_err());
    // NaN inside the data is written, not a panic.
    let mut odd = synthetic::frame(12);
    odd.pose.x_px = f64::NAN;
    odd.scalars.insert("RF".into(), f64::INFINITY);
    rec.record(&odd).unwrap();
    rec.finish().unwrap();
    assert!(record::read::inspect(&path).is_ok());
    let data = std::fs::read(&path).unwrap();
    let last_scalars = mcap::MessageStream::new(&data)
        .unwrap()
        .map(Result::unwrap)
        .filter(|m| m.channel.topic == record::topics::SCALARS)
        .last()
        .unwrap();
    let doc: serde_json::Value = serde_json::from_slice(&last_scalars.data).unwrap();
    assert_eq!(doc["tick"], 12);
    assert!(doc["RF"].is_null());
}

#[test]
fn the_interrupt_flag_starts_clear() {
    spark_rover::interrupt::install().unwrap();
    spark_rover::interrupt::install().unwrap();
    assert!(!spark_rover::interrupt::interrupted());
}

#[test]
fn inspect_cli_reports_and_rejects_bad_files_with_exit_code_2() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("cli.mcap");
    let mut rec = McapRecorder::create(&path, false, &meta(), &synthetic::scene()).unwrap();
    for tick in 0..120 {
        rec.record(&synthetic::frame(tick)).unwrap();
    }
    let summary = rec.finish().unwrap();

    let doc = common::json_of(bin().arg("inspect").arg(&path).arg("--json"));
    assert_eq!(doc["targets_reached"], summary.targets_reached);
    assert_eq!(doc["collisions"], summary.collisions);
    assert_eq!(doc["messages"], summary.messages);

    let out = common::succeed(bin().arg("inspect").arg(&path));
    assert!(String::from_utf8_lossy(&out.stdout).contains("/controller/scalars"));

    let missing = dir.path().join("missing.mcap");
    let out = bin().arg("inspect").arg(&missing).output().unwrap();
    assert_eq!(out.status.code(), Some(2));

    let corrupt = dir.path().join("corrupt.mcap");
    let data = std::fs::read(&path).unwrap();
    std::fs::write(&corrupt, &data[..data.len() / 2]).unwrap();
    let out = bin().arg("inspect").arg(&corrupt).output().unwrap();
    assert_eq!(
        out.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    std::fs::write(&corrupt, b"not an mcap at all").unwrap();
    let out = bin().arg("inspect").arg(&corrupt).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
}
