//! Cost of [`McapRecorder::record`] per tick for a typical frame (3 sensors × 5 rays, a 4 × 4
//! pattern, 11 scalars, the synthetic episode's events), and the bytes per tick it writes.
//! Throughput is in ticks: time per tick = 1 / thrpt.
//!
//! - `incl. create+finish`: the whole recording, the writer thread joined and the file synced;
//! - `record() only`: the calls alone with the writer thread (the default); the writer runs
//!   meanwhile, and once its queue (1024 ticks) is full `record` waits for it;
//! - `record() hand-off, queue not full`: 512 ticks, so `record` never waits: the episode's
//!   cost of a tick (time check, frame copy, hand-off);
//! - `inline writer, record() only`: [`RecordOptions::writer_thread`] off, so `record` does the
//!   writer's work itself: what the writer thread spends per tick.
//!
//! `cargo bench --bench record`; compare against a saved baseline with
//! `cargo bench --bench record -- --save-baseline before` then `-- --baseline before`.

use criterion::{criterion_group, criterion_main, BatchSize, Criterion, Throughput};
use spark_rover::record::{synthetic, McapRecorder, RecordOptions, RunMetadata};

const TICKS: u64 = 2000;
/// Fewer ticks than the writer's queue holds, so `record` never waits for the writer.
const HANDOFF_TICKS: usize = 512;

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
    let only = |b: &mut criterion::Bencher, name: &str, ticks: usize, writer_thread: bool| {
        let path = dir.path().join(name);
        let options = RecordOptions {
            writer_thread,
            ..RecordOptions::default()
        };
        b.iter_batched(
            || {
                McapRecorder::create_with_options(&path, true, &metadata, &scene, options.clone())
                    .expect("create")
            },
            |mut recorder| {
                for frame in &frames[..ticks] {
                    recorder.record(frame).expect("record");
                }
                recorder
            },
            BatchSize::PerIteration,
        )
    };
    group.bench_function("2000 ticks record() only", |b| {
        only(b, "bench_only.mcap", TICKS as usize, true)
    });
    group.bench_function("2000 ticks inline writer, record() only", |b| {
        only(b, "bench_inline.mcap", TICKS as usize, false)
    });
    group.throughput(Throughput::Elements(HANDOFF_TICKS as u64));
    group.bench_function("512 ticks record() hand-off, queue not full", |b| {
        only(b, "bench_handoff.mcap", HANDOFF_TICKS, true)
    });
    group.finish();
}

criterion_group!(benches, record_ticks);
criterion_main!(benches);
