use super::arith::*;
use super::snap::snap_gain;
use super::*;
use crate::cnn::trials;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn fraction_of(h: &trials::Histogram, code: u64) -> f64 {
    h.patterns
        .iter()
        .find(|p| p.code == code)
        .map_or(0.0, |p| p.fraction)
}

/// The robot's input: the six sensor values of Fig. 7.2b in [−1, 1], the rest 0.
fn robot_inputs(count: usize, seed: u64) -> Vec<trials::Initial> {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    (0..count)
        .map(|_| {
            let mut x1 = vec![0.0; 16];
            for c in [0, 3, 12, 15, 5, 6] {
                x1[c] = rng.random_range(-1.0..=1.0);
            }
            x1[10] = x1[5];
            x1[9] = x1[6];
            let x2 = (0..16)
                .map(|_| rng.random_range(-trials::X2_NOISE..=trials::X2_NOISE))
                .collect();
            trials::Initial { x1, x2 }
        })
        .collect()
}

/// Settle `inputs` both ways; the share of identical patterns and the reference codes.
fn agreement(cnn: &RdCnn, inputs: &[trials::Initial]) -> (f64, Vec<u64>) {
    let mut same = 0;
    let mut reference = Vec::new();
    for t in inputs {
        let fast = cnn.settle(&t.x1, &t.x2).unwrap();
        let slow = cnn.settle_euler(&t.x1, &t.x2, 0.004).unwrap();
        assert!(slow.converged && fast.converged);
        same += (fast.pattern == slow.pattern) as usize;
        reference.push(slow.pattern.code);
    }
    (same as f64 / inputs.len() as f64, reference)
}

#[test]
fn fast_settle_agrees_with_the_explicit_euler_reference_on_table_7_1_inputs() {
    // 300 Table 7.1 trials, fixed seed: the same pattern in ≥ 98 % of them, and the four
    // main patterns' fractions within 2 points of the reference's.
    let cnn = RdCnn::new(RdCnnParams::default()).unwrap();
    let inputs = trials::random_trials(16, 300, 11).unwrap();
    let (same, reference) = agreement(&cnn, &inputs);
    assert!(same >= 0.98, "only {same} agree");
    let fast = trials::histogram(&cnn, &inputs).unwrap();
    for code in [255, 13107, 52428, 65280] {
        let r = reference.iter().filter(|&&c| c == code).count() as f64 / 300.0;
        let f = fraction_of(&fast, code);
        assert!((r - f).abs() <= 0.02, "{code}: fast {f}, reference {r}");
    }
}

#[test]
fn fast_settle_agrees_with_the_explicit_euler_reference_on_robot_inputs() {
    // γ = 20 with inputs in the linear region: patterns grow from the Turing instability
    // and many inputs lie near a basin boundary, so a few (≈ 4 %) differ in a cell or two.
    let cnn = RdCnn::new(RdCnnParams::with_gamma(20.0)).unwrap();
    let (same, _) = agreement(&cnn, &robot_inputs(200, 5));
    assert!(same >= 0.93, "only {same} agree");
}

#[test]
fn a_settled_state_is_a_steady_state() {
    let cnn = RdCnn::new(RdCnnParams::default()).unwrap();
    for t in trials::random_trials(16, 50, 3).unwrap() {
        let s = cnn.settle(&t.x1, &t.x2).unwrap();
        if s.converged {
            let (mut f1, mut f2) = (vec![0.0; 16], vec![0.0; 16]);
            assert!(cnn.derivative(s.x1(), s.x2(), &mut f1, &mut f2) < 1e-4);
            assert_eq!(s.pattern, Pattern::from_outputs(&s.y1(), 4, 4));
        }
    }
}

#[test]
fn portable_and_specialised_paths_agree_bit_for_bit() {
    // Every path this CPU can run, forced with `RdCnn::with_kernel`, against the portable
    // loop (any-grid instance with `f32::mul_add`, `settle_core::<MAX_CELLS, true>`) on the Table 7.1 input and the
    // robot's input: the same states to the bit, the same steps, time and convergence.
    let available = KernelPath::available_paths();
    for (gamma, inputs) in [
        (5.0, trials::random_trials(16, 40, 5).unwrap()),
        (20.0, robot_inputs(40, 6)),
    ] {
        let params = RdCnnParams::with_gamma(gamma);
        let default = RdCnn::new(params).unwrap();
        let forced: Vec<RdCnn> = available
            .iter()
            .map(|&p| RdCnn::with_kernel(params, p).unwrap())
            .collect();
        for (cnn, &p) in forced.iter().zip(&available) {
            assert_eq!(cnn.kernel().path(), p);
        }
        for t in &inputs {
            let portable = default.settle_core::<MAX_CELLS, true>(&t.x1, &t.x2);
            let mut others = vec![
                (
                    format!("default {:?}", default.kernel()),
                    default.settle(&t.x1, &t.x2).unwrap(),
                ),
                (
                    "Portable16".to_string(),
                    default.settle_core::<16, true>(&t.x1, &t.x2),
                ),
                (
                    "Portable16, fused multiply-adds through f64".to_string(),
                    default.settle_core::<16, false>(&t.x1, &t.x2),
                ),
                (
                    "PortableAny, fused multiply-adds through f64".to_string(),
                    default.settle_core::<MAX_CELLS, false>(&t.x1, &t.x2),
                ),
            ];
            #[cfg(target_arch = "x86_64")]
            if KernelPath::Avx2.available() {
                others.push((
                    "the portable loop compiled for AVX2 + FMA".to_string(),
                    unsafe { default.settle_16_avx2(&t.x1, &t.x2) },
                ));
            }
            for cnn in &forced {
                others.push((
                    format!("forced {:?}", cnn.kernel()),
                    cnn.settle(&t.x1, &t.x2).unwrap(),
                ));
            }
            for (what, other) in &others {
                assert_eq!(portable.x1(), other.x1(), "{what}, gamma {gamma}");
                assert_eq!(portable.x2(), other.x2(), "{what}, gamma {gamma}");
                assert_eq!(
                    (portable.steps, portable.time, portable.converged),
                    (other.steps, other.time, other.converged),
                    "{what}, gamma {gamma}"
                );
            }
        }
    }
    // A path this CPU cannot run is not checked here: say so, loudly, instead of passing
    // as if it had been (the kernel that runs by default is `RdCnn::kernel`).
    for p in KernelPath::ALL {
        if !available.contains(&p) {
            eprintln!(
                "WARNING: bit-identity NOT checked for the {} path (not on this CPU)",
                p.name()
            );
        }
    }
    let cnn = RdCnn::new(RdCnnParams::with_gamma(20.0)).unwrap();
    println!(
        "default kernel {:?}; paths checked: {} of {}",
        cnn.kernel(),
        available.len(),
        KernelPath::ALL.len()
    );
}

#[test]
fn forcing_a_path_the_cpu_lacks_is_an_error_and_names_are_exact() {
    for p in KernelPath::ALL {
        assert_eq!(KernelPath::parse(p.name()), Some(p));
        let r = RdCnn::with_kernel(RdCnnParams::default(), p);
        assert_eq!(r.is_ok(), p.available(), "{p:?}");
        if let Err(e) = r {
            assert!(e.to_string().contains("not available on this CPU"), "{e}");
        }
    }
    assert!(KernelPath::Portable.available());
    assert_eq!(KernelPath::parse("AVX2"), Some(KernelPath::Avx2));
    for bad in ["", "avx", "sse", "neon", "avx-512", "portable,avx2"] {
        assert_eq!(KernelPath::parse(bad), None, "{bad}");
    }
    // Other grids: the AVX-512 path runs the AVX2 + FMA loop there (the kernel is 4 × 4 only).
    #[cfg(target_arch = "x86_64")]
    if KernelPath::Avx512.available() {
        let p = RdCnnParams {
            rows: 3,
            cols: 5,
            ..Default::default()
        };
        let cnn = RdCnn::with_kernel(p, KernelPath::Avx512).unwrap();
        assert_eq!(cnn.kernel(), Kernel::Avx2Any);
    }
}

/// Run this test binary's test `name` again with `SPARK_ROVER_KERNEL=value`: whether it ran
/// (not filtered out) and passed.
fn rerun_with_kernel_env(name: &str, value: &str) -> bool {
    let out = std::process::Command::new(std::env::current_exe().unwrap())
        .args([name, "--exact", "--test-threads=1"])
        .env(KERNEL_ENV, value)
        .env("SPARK_ROVER_KERNEL_TEST_CHILD", value)
        .output()
        .unwrap();
    out.status.success() && String::from_utf8_lossy(&out.stdout).contains("1 passed")
}

#[test]
fn the_kernel_env_var_forces_a_path_or_is_refused() {
    // The variable is read once per process, so each value runs in a child process (this
    // same test, which then checks what `RdCnn::new` does under it).
    const NAME: &str = "cnn::settle::tests::the_kernel_env_var_forces_a_path_or_is_refused";
    if let Ok(value) = std::env::var("SPARK_ROVER_KERNEL_TEST_CHILD") {
        let r = RdCnn::new(RdCnnParams::default());
        match KernelPath::parse(&value) {
            Some(p) if p.available() => assert_eq!(r.unwrap().kernel().path(), p),
            Some(_) => assert!(r.unwrap_err().to_string().contains("not available")),
            None => {
                let e = r.unwrap_err().to_string();
                assert!(e.contains(KERNEL_ENV) && e.contains("not one of"), "{e}");
            }
        }
        // `with_kernel` ignores the variable.
        assert!(RdCnn::with_kernel(RdCnnParams::default(), KernelPath::Portable).is_ok());
        return;
    }
    for value in ["portable", "avx2", "avx512", "bogus", "neon"] {
        assert!(rerun_with_kernel_env(NAME, value), "{KERNEL_ENV}={value}");
    }
}

#[test]
fn other_grids_settle_too() {
    for (rows, cols) in [(1, 1), (3, 5), (8, 8)] {
        let cnn = RdCnn::new(RdCnnParams {
            rows,
            cols,
            ..Default::default()
        })
        .unwrap();
        let t = &trials::random_trials(rows * cols, 1, 2).unwrap()[0];
        let s = cnn.settle(&t.x1, &t.x2).unwrap();
        assert_eq!(s.x1().len(), rows * cols);
    }
}

#[test]
fn wrong_or_non_finite_inputs_are_errors_not_panics() {
    let cnn = RdCnn::new(RdCnnParams::default()).unwrap();
    assert!(cnn.settle(&[0.0; 15], &[0.0; 16]).is_err());
    let mut x1 = [0.0; 16];
    x1[3] = f64::NAN;
    assert!(cnn.settle(&x1, &[0.0; 16]).is_err());
    assert!(cnn.settle_euler(&[0.0; 16], &[0.0; 16], 0.0).is_err());
}

#[test]
fn snap_gain_bounds_the_flow() {
    // Numerically: max over t of s·(e^{−t} − e^{bt})/(−1−b) for b = µ−ε = −1.8.
    let g = snap_gain(0.9, -1.8);
    let numeric = (1..20000)
        .map(|i| {
            let t = i as f64 * 1e-3;
            0.9 * ((-t).exp() - (-1.8 * t).exp()) / 0.8
        })
        .fold(0.0, f64::max);
    assert!((g - numeric).abs() < 1e-6, "{g} vs {numeric}");
    assert!(snap_gain(0.9, 0.1).is_infinite());
}

#[test]
fn the_settle_stops_after_its_work_cap_whatever_the_time_cap() {
    // Issue 25, item 8: a settle whose time never reaches the cap (dt 1e-300 once passed
    // validation) looped forever. Validation now refuses such parameters; the loop is also
    // bounded by a count of step attempts. Here the time cap is unreachable and nothing
    // converges: the settle must still end, not converged, after MAX_SETTLE_ATTEMPTS attempts.
    let mut cnn = RdCnn::new(RdCnnParams::with_gamma(crate::cnn::GAMMA_ROBOT)).unwrap();
    cnn.params.time_cap = f64::INFINITY;
    cnn.params.tolerance = 0.0;
    cnn.snap_gain = f64::INFINITY; // no equilibrium jump either
    let t = &trials::random_trials(16, 1, 3).unwrap()[0];
    let s = cnn.settle(&t.x1, &t.x2).unwrap();
    assert!(!s.converged);
    assert!(s.steps <= MAX_SETTLE_ATTEMPTS, "{}", s.steps);
    // Rejections are at most as many as accepted steps.
    assert!(s.steps >= MAX_SETTLE_ATTEMPTS / 2, "{}", s.steps);
    // The portable loop too.
    let s = cnn.settle_core::<16, true>(&t.x1, &t.x2);
    assert!(!s.converged && s.steps <= MAX_SETTLE_ATTEMPTS);
}

#[test]
fn initial_states_beyond_single_precision_are_errors() {
    let cnn = RdCnn::new(RdCnnParams::default()).unwrap();
    let mut x1 = [0.0; 16];
    x1[0] = 1e300;
    assert!(cnn.settle(&x1, &[0.0; 16]).is_err());
    x1[0] = 1e6;
    assert!(cnn.settle(&x1, &[0.0; 16]).is_ok());
}

#[test]
fn fused_multiply_add_through_f64_is_the_fused_one() {
    let exact = |a: f32, b: f32, c: f32| a.mul_add(b, c);
    let same = |a: f32, b: f32, c: f32| {
        let (x, y) = (fma_via_f64(a, b, c), exact(a, b, c));
        assert!(
            x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan()),
            "fma({a:e}, {b:e}, {c:e}): {x:e} against {y:e}"
        );
    };
    // Halfway after the rounding to f64: a·b = (2^30 ± 1)·2^-54 beside c, so that c + a·b
    // rounds in f64 to exactly a midpoint between two floats; rounding that to f32 again
    // (ties to even) is wrong in both cases, the fused result is not.
    let (a, b) = (33025.0 * 2f32.powi(-27), 32513.0 * 2f32.powi(-27)); // 2^30 + 1
    let naive = |a: f32, b: f32, c: f32| (f64::from(a) * f64::from(b) + f64::from(c)) as f32;
    assert_eq!(exact(a, b, 1.0), 1.0 + f32::EPSILON);
    assert_eq!(naive(a, b, 1.0), 1.0);
    same(a, b, 1.0);
    same(-a, b, -1.0);
    let (a, b) = (21483.0 * 2f32.powi(-27), 49981.0 * 2f32.powi(-27)); // 2^30 − 1
    let c = 1.0 + f32::EPSILON;
    assert_eq!(exact(a, b, c), c);
    assert_eq!(naive(a, b, c), 1.0 + 2.0 * f32::EPSILON);
    same(a, b, c);
    same(a, -b, -c);
    // Random operands: any bit patterns (subnormals, infinities, NaN included), and the
    // settle's own range.
    let mut rng = ChaCha8Rng::seed_from_u64(31);
    for _ in 0..200_000 {
        let [a, b, c] = [0; 3].map(|_: u8| f32::from_bits(rng.random()));
        same(a, b, c);
        let [a, b, c] = [0; 3].map(|_: u8| rng.random_range(-4.0f32..4.0));
        same(a, b, c);
        same(a * 1e-20, b * 1e-19, c * 1e-38);
    }
}
