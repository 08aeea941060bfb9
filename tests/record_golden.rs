//! The synthetic episode's recording is pinned by size and digest, so a change of bytes (an SDK,
//! mcap or zstd upgrade, a machine with more cores, a new field) is seen, not guessed.
//!
//! Regenerate after an intended change:
//! `SPARK_ROVER_BLESS=1 cargo test --release --test record_golden`

use spark_rover::record::{synthetic, McapRecorder, RunMetadata};

const GOLDEN: &str = "tests/data/record_golden.txt";

/// FNV-1a, 64 bit: enough to notice a changed byte, no extra dependency.
fn fnv1a64(data: &[u8]) -> u64 {
    data.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

#[test]
fn the_synthetic_recording_matches_its_golden_digest() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("golden.mcap");
    let metadata = RunMetadata {
        arena: "synthetic".into(),
        controller: "synthetic".into(),
        seed: 1,
        version: "golden".into(),
        parameters: Default::default(),
    };
    let mut recorder = McapRecorder::create(&path, false, &metadata, &synthetic::scene()).unwrap();
    for tick in 0..1000 {
        recorder.record(&synthetic::frame(tick)).unwrap();
    }
    recorder.finish().unwrap();
    let data = std::fs::read(&path).unwrap();
    let line = format!("bytes={} fnv1a64={:016x}\n", data.len(), fnv1a64(&data));
    let golden = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(GOLDEN);
    if std::env::var_os("SPARK_ROVER_BLESS").is_some() {
        std::fs::write(&golden, &line).unwrap();
    }
    let expected = std::fs::read_to_string(&golden).unwrap();
    assert_eq!(
        line, expected,
        "recording bytes changed; if intended: SPARK_ROVER_BLESS=1 cargo test --release --test record_golden"
    );
}
