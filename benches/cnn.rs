//! Settle time of the RD-CNN: the fast integrator beside a plain explicit Euler (dt 0.004), for
//! the Table 7.1 input (γ = 5) and the robot's input (γ = 20, six sensor cells from [−1, 1]).
//!
//! `settle/fast/…` is the path this CPU runs by default; `settle/fast_portable/…`,
//! `settle/fast_avx2/…`, `settle/fast_avx512/…` force each path the CPU has
//! (`RdCnn::with_kernel`; `SPARK_ROVER_KERNEL` changes only the default one).
//!
//! `cargo bench --bench cnn`; compare against a saved baseline with
//! `cargo bench --bench cnn -- --save-baseline before` then `-- --baseline before`.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use spark_rover::cnn::{trials, KernelPath, RdCnn, RdCnnParams};

/// The robot's input: the six sensor cells of Fig. 7.2b from U[−1, 1], the rest 0.
fn robot_inputs(count: usize, seed: u64) -> Vec<trials::Initial> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..count)
        .map(|_| {
            let mut x1 = vec![0.0; 16];
            // Front C(1,1), Right C(1,4), Left C(4,1), Back C(4,4), T C(2,2)+C(3,3), O C(2,3)+C(3,2).
            for c in [0, 3, 12, 15] {
                x1[c] = rng.random_range(-1.0..=1.0);
            }
            let t = rng.random_range(-1.0..=1.0);
            let o = rng.random_range(-1.0..=1.0);
            x1[5] = t;
            x1[10] = t;
            x1[6] = o;
            x1[9] = o;
            let x2 = (0..16)
                .map(|_| rng.random_range(-trials::X2_NOISE..=trials::X2_NOISE))
                .collect();
            trials::Initial { x1, x2 }
        })
        .collect()
}

/// The median over inputs of each input's settle time (best of `reps` runs): criterion's
/// figures below average over the inputs, this is the median the issue asks for.
fn median_over_inputs(
    cnn: &RdCnn,
    inputs: &[trials::Initial],
    reps: usize,
    euler: bool,
) -> std::time::Duration {
    let mut per_input: Vec<std::time::Duration> = inputs
        .iter()
        .map(|t| {
            (0..reps)
                .map(|_| {
                    let start = std::time::Instant::now();
                    let s = if euler {
                        cnn.settle_euler(&t.x1, &t.x2, 0.004)
                    } else {
                        cnn.settle(&t.x1, &t.x2)
                    };
                    std::hint::black_box(s.unwrap().pattern);
                    start.elapsed()
                })
                .min()
                .unwrap_or_default()
        })
        .collect();
    per_input.sort();
    per_input[per_input.len() / 2]
}

fn bench(c: &mut Criterion) {
    for (name, gamma, inputs) in [
        (
            "table_7_1_gamma5",
            5.0,
            trials::random_trials(16, 64, 7).unwrap(),
        ),
        ("robot_gamma20", 20.0, robot_inputs(64, 7)),
    ] {
        let cnn = RdCnn::new(RdCnnParams::with_gamma(gamma)).unwrap();
        let fast = median_over_inputs(&cnn, &inputs, 200, false);
        let euler = median_over_inputs(&cnn, &inputs, 3, true);
        println!(
            "median over 64 inputs, {name}: fast ({:?}) {:.2} µs, euler dt 0.004 {:.1} µs, ratio {:.0}×",
            cnn.kernel(),
            fast.as_secs_f64() * 1e6,
            euler.as_secs_f64() * 1e6,
            euler.as_secs_f64() / fast.as_secs_f64()
        );
        for path in KernelPath::available_paths() {
            let forced = RdCnn::with_kernel(RdCnnParams::with_gamma(gamma), path).unwrap();
            let t = median_over_inputs(&forced, &inputs, 200, false);
            println!(
                "median over 64 inputs, {name}: fast_{} {:.2} µs, ratio to euler {:.0}×",
                path.name(),
                t.as_secs_f64() * 1e6,
                euler.as_secs_f64() / t.as_secs_f64()
            );
        }
    }
    let cases = [
        (
            "table_7_1_gamma5",
            5.0,
            trials::random_trials(16, 64, 7).unwrap(),
        ),
        ("robot_gamma20", 20.0, robot_inputs(64, 7)),
    ];
    let mut group = c.benchmark_group("settle");
    for (name, gamma, inputs) in &cases {
        let cnn = RdCnn::new(RdCnnParams::with_gamma(*gamma)).unwrap();
        let mut i = 0;
        group.bench_function(BenchmarkId::new("fast", name), |b| {
            b.iter(|| {
                i = (i + 1) % inputs.len();
                cnn.settle(&inputs[i].x1, &inputs[i].x2).unwrap().pattern
            })
        });
        for path in KernelPath::available_paths() {
            let forced = RdCnn::with_kernel(RdCnnParams::with_gamma(*gamma), path).unwrap();
            let mut i = 0;
            group.bench_function(
                BenchmarkId::new(format!("fast_{}", path.name()), name),
                |b| {
                    b.iter(|| {
                        i = (i + 1) % inputs.len();
                        forced.settle(&inputs[i].x1, &inputs[i].x2).unwrap().pattern
                    })
                },
            );
        }
        let mut i = 0;
        group.sample_size(10);
        group.bench_function(BenchmarkId::new("euler_dt0.004", name), |b| {
            b.iter(|| {
                i = (i + 1) % inputs.len();
                cnn.settle_euler(&inputs[i].x1, &inputs[i].x2, 0.004)
                    .unwrap()
                    .pattern
            })
        });
        group.sample_size(100);
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
