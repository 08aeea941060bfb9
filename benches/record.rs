//! Cost of [`McapRecorder::record`] per tick for a typical frame (3 sensors × 5 rays, a 4 × 4
//! pattern, 11 scalars, the synthetic episode's events), and the bytes per tick it writes.
//! Throughput is in ticks: time per tick = 1 / thrpt.
//!
//! `cargo bench --bench record`; compare against a saved baseline with
//! `cargo bench --bench record -- --save-baseline before` then `-- --baseline before`.

use criterion::{criterion_group, criterion_main, BatchSize, Criterion, Throughput};
use spark_rover::record::{synthetic, McapRecorder, RunMetadata};

const TICKS: u64 = 2000;

fn record_ticks(c: &mut Criterion) {
    let dir = tempfile::tempdir().expect("temp dir");
    let frames: Vec<_> = (0..TICKS).map(synthetic::frame).collect();
    let metadata = RunMetadata::default();
    let scene = synthetic::scene();

    // Bytes per tick, printed once.
    let path = dir.path().join("size.mcap");
    let mut recorder = McapRecorder::create(&path, true, &metadata, &scene).expect("create");
    for frame in &frames {
        recorder.record(frame).expect("record");
    }
    let summary = recorder.finish().expect("finish");
    eprintln!(
        "record: {TICKS} ticks → {} bytes, {:.0} bytes/tick, {} messages",
        summary.bytes,
        summary.bytes as f64 / TICKS as f64,
        summary.messages
    );

    let mut group = c.benchmark_group("record");
    group.throughput(Throughput::Elements(TICKS));
    group.sample_size(20);
    group.bench_function("2000 ticks incl. create+finish", |b| {
        let path = dir.path().join("bench.mcap");
        b.iter(|| {
            let mut recorder =
                McapRecorder::create(&path, true, &metadata, &scene).expect("create");
            for frame in &frames {
                recorder.record(frame).expect("record");
            }
            recorder.finish().expect("finish")
        })
    });
    // record() alone: creating the file is setup, and the recorder is dropped (closed and
    // deleted) outside the measurement, so the last partial chunk's compression is not counted.
    group.bench_function("2000 ticks record() only", |b| {
        let path = dir.path().join("bench_only.mcap");
        b.iter_batched(
            || McapRecorder::create(&path, true, &metadata, &scene).expect("create"),
            |mut recorder| {
                for frame in &frames {
                    recorder.record(frame).expect("record");
                }
                recorder
            },
            BatchSize::PerIteration,
        )
    });
    group.finish();
}

criterion_group!(benches, record_ticks);
criterion_main!(benches);
