//! What recording costs a real episode (issue 6: "recording costs ≤ 30 % of the tick time"):
//! `basic` on `arenas/spark-testing.ron`, seed 1, [`TICKS`] control ticks, the same run three
//! ways —
//!
//! - `without recording`: [`Episode::run`] with no observer;
//! - `recording (writer thread)`: the default [`McapObserver`] at full rate; the episode's
//!   thread builds a compact tick and hands it off, a writer thread builds the messages,
//!   encodes, compresses and writes; the measurement ends when the file is closed (the writer
//!   joined, the file synced and renamed);
//! - `recording (inline writer)`: the same with [`RecordOptions::writer_thread`] off, so all
//!   the recording work runs on the episode's thread: its cost over `without` is what the writer
//!   costs in CPU per tick.
//!
//! Before criterion runs, the bench prints its own interleaved measurement: 21 rounds of the
//! variants in turn (also recording every 10th tick, and all of it again for the `spark`
//! controller, whose ticks settle the RD-CNN and record its pattern). For each variant: the
//! median wall time per tick and its ratio (with − without) / without; the median of the
//! per-round ratios ("paired": slow drifts of the load cancel within a round); the best round
//! (the shared machine's noise only ever adds); the CPU time per tick of the episode's thread
//! and of the whole process (episode + writer).
//!
//! `cargo bench --bench episode` (quick: `-- --warm-up-time 1 --measurement-time 3`).

mod common;

use std::hint::black_box;
use std::path::Path;
use std::time::{Duration, Instant};

use common::{arena, cpu_s, median, metadata};
use criterion::{criterion_group, criterion_main, BatchSize, Criterion, Throughput};
use spark_rover::control::Controller;
use spark_rover::record::{McapObserver, RecordOptions};
use spark_rover::sim::{Arena, World};

/// Control ticks per episode.
const TICKS: u64 = 10_000;
/// Rounds of the printed interleaved measurement.
const ROUNDS: usize = 21;

fn setup(arena: &Arena) -> (World, Box<dyn Controller>) {
    common::setup(arena, "basic")
}

fn observer(path: &Path, arena: &Arena, world: &World, writer_thread: bool) -> McapObserver {
    observer_every(path, arena, world, writer_thread, 1, true)
}

fn observer_every(
    path: &Path,
    arena: &Arena,
    world: &World,
    writer_thread: bool,
    every_ticks: u64,
    compressed: bool,
) -> McapObserver {
    let options = RecordOptions {
        writer_thread,
        every_ticks,
        compressed,
        ..RecordOptions::default()
    };
    McapObserver::create(path, true, &metadata("bench"), arena, world, options).expect("create")
}

fn run(world: &mut World, controller: &mut dyn Controller, rec: Option<&mut McapObserver>) -> u64 {
    black_box(common::run(world, controller, TICKS, rec).ticks)
}

#[derive(Default)]
struct Samples {
    wall: Vec<f64>,
    thread_cpu: Vec<f64>,
    process_cpu: Vec<f64>,
}

/// The variants of the interleaved measurement: name, and the recording (writer thread,
/// every K-th tick, compressed) if any. `inline, uncompressed` is the floor of the writer's
/// work with the SDK and `mcap`: all of it but the compression.
/// A recording variant: writer thread, every K-th tick, compressed.
type Recording = (bool, u64, bool);

const VARIANTS: [(&str, Option<Recording>); 5] = [
    ("without recording", None),
    ("recording (writer thread)", Some((true, 1, true))),
    ("recording (inline writer)", Some((false, 1, true))),
    ("inline, uncompressed", Some((false, 1, false))),
    ("recording every 10th tick", Some((true, 10, true))),
];

/// Rounds of the variants in turn for `controller`; prints medians per tick and the ratios.
fn interleaved(arena: &Arena, dir: &Path, controller_name: &str) {
    let path = dir.join("interleaved.mcap");
    let mut samples: [Samples; VARIANTS.len()] = Default::default();
    let mut bytes = [0u64; VARIANTS.len()];
    for _ in 0..ROUNDS {
        for (variant, s) in samples.iter_mut().enumerate() {
            let (mut world, mut controller) = common::setup(arena, controller_name);
            let mut rec = VARIANTS[variant].1.map(|(thread, every, compressed)| {
                observer_every(&path, arena, &world, thread, every, compressed)
            });
            let (t0, c0, p0) = (
                Instant::now(),
                cpu_s(libc::CLOCK_THREAD_CPUTIME_ID),
                cpu_s(libc::CLOCK_PROCESS_CPUTIME_ID),
            );
            run(&mut world, controller.as_mut(), rec.as_mut());
            let per_tick = |x: f64| x / TICKS as f64 * 1e6;
            s.wall.push(per_tick(t0.elapsed().as_secs_f64()));
            s.thread_cpu
                .push(per_tick(cpu_s(libc::CLOCK_THREAD_CPUTIME_ID) - c0));
            s.process_cpu
                .push(per_tick(cpu_s(libc::CLOCK_PROCESS_CPUTIME_ID) - p0));
            if let Some(summary) = rec.as_ref().and_then(|r| r.summary()) {
                bytes[variant] = summary.bytes;
            }
        }
    }
    eprintln!(
        "episode: {controller_name} on spark-testing.ron, {TICKS} ticks, median of {ROUNDS} interleaved rounds, µs per tick:"
    );
    let base = median(&samples[0].wall);
    let base_cpu = median(&samples[0].process_cpu);
    let best = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
    let base_best = best(&samples[0].wall);
    for (((name, _), s), bytes) in VARIANTS.iter().zip(&samples).zip(bytes) {
        let (wall, thread, process) = (
            median(&s.wall),
            median(&s.thread_cpu),
            median(&s.process_cpu),
        );
        let wall_best = best(&s.wall);
        // The ratio within each round (the variant against `without` run just before it),
        // then its median: slow drifts of the machine's load cancel within a round.
        let paired: Vec<f64> = s
            .wall
            .iter()
            .zip(&samples[0].wall)
            .map(|(w, b)| (w - b) / b)
            .collect();
        eprintln!(
            "  {name:27} wall {wall:6.2} ({:+6.1} %, paired {:+6.1} %)  best {wall_best:6.2} ({:+6.1} %)  episode-thread CPU {thread:6.2}  process CPU {process:6.2} ({:+6.1} %)  {:4.0} bytes/tick",
            100.0 * (wall - base) / base,
            100.0 * median(&paired),
            100.0 * (wall_best - base_best) / base_best,
            100.0 * (process - base_cpu) / base_cpu,
            bytes as f64 / TICKS as f64,
        );
    }
}

fn episode(c: &mut Criterion) {
    let arena = arena();
    let dir = tempfile::tempdir().expect("temp dir");
    interleaved(&arena, dir.path(), "basic");
    interleaved(&arena, dir.path(), "spark");

    let mut group = c.benchmark_group("episode basic spark-testing");
    group.throughput(Throughput::Elements(TICKS));
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(10));
    group.bench_function("without recording", |b| {
        b.iter_batched(
            || setup(&arena),
            |(mut world, mut controller)| run(&mut world, controller.as_mut(), None),
            BatchSize::PerIteration,
        )
    });
    for (name, writer_thread) in [
        ("recording (writer thread)", true),
        ("recording (inline writer)", false),
    ] {
        let path = dir.path().join("criterion.mcap");
        group.bench_function(name, |b| {
            b.iter_batched(
                || {
                    let (world, controller) = setup(&arena);
                    let rec = observer(&path, &arena, &world, writer_thread);
                    (world, controller, rec)
                },
                |(mut world, mut controller, mut rec)| {
                    run(&mut world, controller.as_mut(), Some(&mut rec))
                },
                BatchSize::PerIteration,
            )
        });
    }
    group.finish();
}

criterion_group!(benches, episode);
criterion_main!(benches);
