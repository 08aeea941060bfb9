//! Recording a synthetic episode and reading it back with the `mcap` crate (issue 6).

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use foxglove::messages::{FrameTransform, Log, RawImage, SceneUpdate};
use foxglove::Decode;
use spark_rover::record::{self, synthetic, topics, McapRecorder, RecordingSummary, RunMetadata};

const TICKS: u64 = 500;

fn metadata() -> RunMetadata {
    let mut parameters = BTreeMap::new();
    parameters.insert("ticks".to_string(), TICKS.to_string());
    RunMetadata {
        arena: "synthetic".to_string(),
        controller: "fake".to_string(),
        seed: 7,
        version: env!("CARGO_PKG_VERSION").to_string(),
        parameters,
    }
}

fn record_episode(path: &Path, ticks: u64) -> RecordingSummary {
    record_episode_with(path, ticks, record::RecordOptions::default())
}

fn record_episode_with(
    path: &Path,
    ticks: u64,
    options: record::RecordOptions,
) -> RecordingSummary {
    let mut recorder =
        McapRecorder::create_with_options(path, false, &metadata(), &synthetic::scene(), options)
            .expect("create");
    for tick in 0..ticks {
        recorder.record(&synthetic::frame(tick)).expect("record");
    }
    recorder.finish().expect("finish")
}

#[test]
fn every_message_decodes_with_its_schema_and_time_never_goes_back() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("episode.mcap");
    let summary = record_episode(&path, TICKS);
    assert!(record::partial_paths(&path).is_empty());
    let data = std::fs::read(&path).unwrap();
    assert_eq!(summary.bytes, data.len() as u64);

    let mut seen = BTreeMap::<String, u64>::new();
    let mut last_time = 0u64;
    for message in mcap::MessageStream::new(&data).unwrap() {
        let message = message.unwrap();
        assert!(message.log_time >= last_time, "log time went back");
        last_time = message.log_time;
        let channel = &message.channel;
        let schema = channel
            .schema
            .as_ref()
            .unwrap_or_else(|| panic!("{} has no schema", channel.topic));
        assert!(!schema.data.is_empty());
        let bytes = message.data.as_ref();
        match (schema.encoding.as_str(), schema.name.as_str()) {
            ("protobuf", "foxglove.SceneUpdate") => {
                let update = SceneUpdate::decode(bytes).unwrap();
                assert!(!update.entities.is_empty());
            }
            ("protobuf", "foxglove.FrameTransform") => {
                let tf = FrameTransform::decode(bytes).unwrap();
                assert_eq!(
                    (tf.parent_frame_id.as_str(), tf.child_frame_id.as_str()),
                    ("world", "rover")
                );
            }
            ("protobuf", "foxglove.RawImage") => {
                let image = RawImage::decode(bytes).unwrap();
                assert_eq!(image.data.len(), (image.step * image.height) as usize);
                // 4 x 4 cells of 4 pixels (default scale), one-pixel grey lines between and
                // around the cells: 4 * 4 + 1.
                assert_eq!((image.width, image.height), (17, 17));
            }
            ("protobuf", "foxglove.Log") => {
                let log = Log::decode(bytes).unwrap();
                assert!(!log.name.is_empty());
                let ts = log.timestamp.unwrap();
                assert_eq!(
                    u64::from(ts.sec()) * 1_000_000_000 + u64::from(ts.nsec()),
                    message.log_time
                );
            }
            ("jsonschema", _) => {
                assert_eq!(channel.message_encoding, "json");
                let _: serde_json::Value =
                    serde_json::from_str(&schema_text(&schema.data)).unwrap();
                let doc: serde_json::Value = serde_json::from_slice(bytes).unwrap();
                assert!(doc.get("tick").and_then(|t| t.as_u64()).is_some());
            }
            other => panic!("unexpected schema {other:?} on {}", channel.topic),
        }
        *seen.entry(channel.topic.clone()).or_insert(0) += 1;
    }
    let expected: BTreeSet<&str> = topics::ALL.into_iter().collect();
    let got: BTreeSet<&str> = seen.keys().map(String::as_str).collect();
    assert_eq!(got, expected);
    assert_eq!(seen[topics::TF], TICKS);
    assert_eq!(seen[topics::SCALARS], TICKS);
    assert_eq!(seen.values().sum::<u64>(), summary.messages);
    assert_eq!(
        last_time,
        ((TICKS - 1) as f64 * synthetic::TICK_S * 1e9).round() as u64
    );

    // The summary: statistics, chunk indexes with message indexes, the metadata index.
    let s = mcap::Summary::read(&data).unwrap().expect("summary");
    assert_eq!(s.stats.as_ref().unwrap().message_count, summary.messages);
    assert!(!s.chunk_indexes.is_empty());
    assert!(s
        .chunk_indexes
        .iter()
        .all(|c| !c.message_index_offsets.is_empty()));
    assert_eq!(s.metadata_indexes.len(), 1);

    let per_tick = summary.bytes as f64 / TICKS as f64;
    eprintln!(
        "{} ticks, {} messages, {} bytes, {per_tick:.0} bytes/tick",
        TICKS, summary.messages, summary.bytes
    );
    assert!(per_tick <= 1024.0, "{per_tick} bytes per tick");
}

fn schema_text(data: &[u8]) -> String {
    String::from_utf8(data.to_vec()).unwrap()
}

#[test]
fn the_metadata_record_is_there() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("meta.mcap");
    record_episode(&path, 10);
    let data = std::fs::read(&path).unwrap();
    let mut found = Vec::new();
    for record in mcap::read::LinearReader::new(&data).unwrap() {
        if let mcap::records::Record::Metadata(m) = record.unwrap() {
            found.push(m);
        }
    }
    assert_eq!(found.len(), 1);
    assert_eq!(found[0].name, record::METADATA_NAME);
    let m = &found[0].metadata;
    assert_eq!(m["arena"], "synthetic");
    assert_eq!(m["controller"], "fake");
    assert_eq!(m["seed"], "7");
    assert_eq!(m["version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(m["param.ticks"], TICKS.to_string());
}

#[test]
fn the_same_frames_give_byte_identical_files() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a.mcap"), dir.path().join("b.mcap"));
    record_episode(&a, TICKS);
    record_episode(&b, TICKS);
    assert!(std::fs::read(&a).unwrap() == std::fs::read(&b).unwrap());
}

#[test]
fn inspect_counts_the_events_like_the_recorder() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("inspect.mcap");
    let summary = record_episode(&path, TICKS);
    let report = record::read::inspect(&path).unwrap();
    assert_eq!(summary.targets_reached, 4); // ticks 100, 200, 300, 400
    assert_eq!(summary.collisions, 499 / 37);
    assert_eq!(report.targets_reached, summary.targets_reached);
    assert_eq!(report.collisions, summary.collisions);
    assert_eq!(report.events["new_pattern"], 25);
    assert_eq!(report.messages, summary.messages);
    assert!((report.duration_s - summary.duration_s).abs() < 1e-9);
    assert_eq!(report.topics.len(), topics::ALL.len());
    assert!(report.has_message_indexes && report.chunks >= 1);
    assert_eq!(report.metadata[record::METADATA_NAME]["seed"], "7");
}

#[test]
fn recording_every_k_ticks_keeps_every_event() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("every10.mcap");
    let options = record::RecordOptions {
        every_ticks: 10,
        ..Default::default()
    };
    let summary = record_episode_with(&path, TICKS, options);
    let report = record::read::inspect(&path).unwrap();
    let count = |topic: &str| {
        report
            .topics
            .iter()
            .find(|t| t.topic == topic)
            .map_or(0, |t| t.messages)
    };
    assert_eq!(count(topics::TF), TICKS / 10);
    assert_eq!(count(topics::SCALARS), TICKS / 10);
    assert_eq!(report.targets_reached, 4);
    assert_eq!(report.collisions, 499 / 37);
    assert_eq!(report.events["new_pattern"], 25);
    assert_eq!(summary.ticks, TICKS);
}

#[test]
fn recordings_made_in_parallel_threads_are_identical() {
    let dir = tempfile::tempdir().unwrap();
    let sequential = dir.path().join("seq.mcap");
    record_episode(&sequential, 200);
    let paths: Vec<_> = (0..3)
        .map(|i| dir.path().join(format!("par{i}.mcap")))
        .collect();
    std::thread::scope(|s| {
        for p in &paths {
            s.spawn(|| record_episode(p, 200));
        }
    });
    let expected = std::fs::read(&sequential).unwrap();
    for p in &paths {
        assert!(std::fs::read(p).unwrap() == expected, "{}", p.display());
    }
}

#[test]
fn an_uncompressed_recording_holds_the_same_messages() {
    let dir = tempfile::tempdir().unwrap();
    let (zstd, plain) = (dir.path().join("zstd.mcap"), dir.path().join("plain.mcap"));
    record_episode(&zstd, 300);
    let options = record::RecordOptions {
        compressed: false,
        ..Default::default()
    };
    record_episode_with(&plain, 300, options);
    let messages = |path: &Path| -> Vec<(String, u64, Vec<u8>)> {
        let bytes = std::fs::read(path).unwrap();
        mcap::MessageStream::new(&bytes)
            .unwrap()
            .map(|m| {
                let m = m.unwrap();
                (m.channel.topic.clone(), m.log_time, m.data.into_owned())
            })
            .collect()
    };
    let (a, b) = (messages(&zstd), messages(&plain));
    assert!(!a.is_empty());
    assert!(a == b, "the messages differ");
    let (za, pa) = (
        std::fs::metadata(&zstd).unwrap().len(),
        std::fs::metadata(&plain).unwrap().len(),
    );
    assert!(pa > 2 * za, "uncompressed {pa} bytes against {za}");
}
