//! Issue 25, items 1, 8 and 14: brains the program writes load back, and no brain a user or an
//! adversary writes crashes or hangs the program.
//!
//! - save → load of both controllers' brains over 32 seeds (the representation brains written
//!   by the binary's `experiment representation --save-brain`), and the exact case of the
//!   issue: a learned phase one ulp past ±max_turn_rad;
//! - the probe's cases, each named: h = 1e308 (a panic), dt = 1e-300 (a settle that never
//!   ended), a wrong type, a wrong array length and a negative count (errors without a line or
//!   field), η_a = 5 (accepted by one brain, refused by the other), a parameter error without
//!   the file or the field;
//! - a seeded mutation loop over a small real brain of each kind: byte flips, numbers replaced
//!   by extremes, deleted and duplicated lines, truncations; each mutant loaded, run for 50
//!   ticks, saved and loaded again in-process under `catch_unwind` (no panic, under a second,
//!   and whatever it saves loads back), and a sample through the binary (exit 0 or 2, never
//!   101 or 134, killed if it overruns).

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::time::{Duration, Instant};

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use spark_rover::control::{
    Episode, EpisodeLimits, ReprMode, RepresentationBrain, RepresentationController,
    RepresentationParams, SparkBrain, SparkController,
};
use spark_rover::perception::{ActionElement, MotorAction};
use spark_rover::sim::{Arena, World};

mod common;
use common::{arena, bin, run_bounded};

#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    Spark,
    Repr,
}

impl Kind {
    fn controller(self) -> &'static str {
        match self {
            Kind::Spark => "spark",
            Kind::Repr => "representation",
        }
    }
    fn arena(self) -> String {
        arena(match self {
            Kind::Spark => "spark-testing.ron",
            Kind::Repr => "representation-unknown.ron",
        })
    }
}

fn learned_spark(seed: u64, ticks: u64) -> SparkBrain {
    let a = Arena::load(arena("spark-learning.ron")).unwrap();
    let mut world = World::new(&a, seed).unwrap();
    let mut c = SparkController::new(seed).unwrap();
    Episode::run(&mut world, &mut c, EpisodeLimits::ticks(ticks), &mut ()).unwrap();
    c.into_brain()
}

fn learned_repr(seed: u64, ticks: u64) -> RepresentationBrain {
    let a = Arena::load(arena("representation-learning.ron")).unwrap();
    let mut world = World::new(&a, seed).unwrap();
    let mut c = RepresentationController::new(seed).unwrap();
    Episode::run(&mut world, &mut c, EpisodeLimits::ticks(ticks), &mut ()).unwrap();
    c.into_brain()
}

/// `run --load-brain` of `text` for 50 ticks: (exit code, stderr, seconds).
fn run_brain(kind: Kind, text: &str, timeout: Duration) -> (Option<i32>, String, f64) {
    let dir = tempfile::tempdir().unwrap();
    let b = dir.path().join("b.ron");
    std::fs::write(&b, text).unwrap();
    let start = Instant::now();
    let out = run_bounded(
        bin()
            .args(["run", "--arena", &kind.arena(), "--controller"])
            .arg(kind.controller())
            .args(["--ticks", "50", "--load-brain"])
            .arg(&b),
        timeout,
    );
    let secs = start.elapsed().as_secs_f64();
    match out {
        Some(o) => (
            o.status.code(),
            String::from_utf8_lossy(&o.stderr).into_owned(),
            secs,
        ),
        None => (None, format!("killed after {timeout:?}"), secs),
    }
}

/// A brain refused with exit 2, its message naming every one of `named`.
fn refused(kind: Kind, text: &str, named: &[&str]) {
    let (code, err, _) = run_brain(kind, text, Duration::from_secs(20));
    assert_eq!(code, Some(2), "{kind:?} {named:?}: {err}");
    for n in named {
        assert!(err.contains(n), "{kind:?}: {n:?} not named in {err:?}");
    }
}

/// `text` with the first `from` after `after` replaced by `to`.
fn replace_after(text: &str, after: &str, from: &str, to: &str) -> String {
    let at = text
        .find(after)
        .unwrap_or_else(|| panic!("{after} not in the brain"));
    let rel = text[at..].find(from).unwrap();
    let mut t = text.to_string();
    t.replace_range(at + rel..at + rel + from.len(), to);
    t
}

/// The 1-based line of the first `needle` in `text`.
fn line_of(text: &str, needle: &str) -> usize {
    text[..text.find(needle).unwrap()].matches('\n').count() + 1
}

fn spark_text() -> String {
    learned_spark(1, 300).to_ron().unwrap()
}

fn repr_text() -> String {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("b.ron");
    learned_repr(1, 600).save(&p, true).unwrap();
    std::fs::read_to_string(&p).unwrap()
}

// ---------------------------------------------------------------------------------------------
// Item 1: whatever the program writes, it reads back.

#[test]
fn a_learned_phase_one_ulp_past_the_limit_is_confined_and_the_brain_loads() {
    // The case: w = executed = −π/4 and ρ = DRF − b_q = 0.0717… blend to
    // −0.7853981633974484, one ulp past −max_turn_rad, which the loader refused.
    let mut brain = RepresentationBrain::new(RepresentationParams::default());
    let (p, m) = (brain.params, brain.params.motor.max_turn_rad);
    let at_limit = MotorAction {
        module: 1.0,
        phase_rad: -m,
    };
    brain.patterns.observe(5, 1, || ActionElement {
        w: at_limit,
        a_q: 0.0,
        b_q: 0.0,
    });
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    brain.patterns.slot_mut(0).data.learn(
        &at_limit,
        0.071_767_953_518_387_43,
        &p.action,
        &p.motor,
        &mut rng,
    );
    let w = brain.patterns.slots()[0].data.w;
    assert!(w.phase_rad >= -m && w.module <= 1.0, "{w:?}");
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("b.ron");
    brain.save(&path, true).unwrap();
    assert_eq!(RepresentationBrain::load(&path).unwrap(), brain);
}

#[test]
fn a_brain_saved_before_the_fix_with_a_phase_one_ulp_past_the_limit_still_loads() {
    // What main at 44f3830 wrote for `experiment representation --seed 14`: a phase of
    // −0.7853981633974484. A rounding of a few ulps is accepted on load; a real excess is not.
    let text = repr_text();
    let at = text.find("phase_rad: ").expect("a learned phase") + "phase_rad: ".len();
    let end = at + text[at..].find([',', ')']).unwrap();
    for (phase, ok) in [
        ("-0.7853981633974484", true),
        ("0.7853981633974484", true),
        ("-0.786", false),
    ] {
        let mut t = text.clone();
        t.replace_range(at..end, phase);
        let loaded = RepresentationBrain::from_ron(&t, "old.ron");
        assert_eq!(loaded.is_ok(), ok, "{phase}: {loaded:?}");
        if !ok {
            let e = loaded.unwrap_err().to_string();
            assert!(e.contains("beyond ±max_turn_rad"), "{e}");
        }
    }
}

#[test]
fn representation_brains_the_experiment_saves_load_back_over_32_seeds() {
    let dir = tempfile::tempdir().unwrap();
    let out = run_bounded(
        bin()
            .args(["experiment", "representation", "--seeds", "32"])
            .args(["--cycles", "3", "--test-cycles", "1", "--cycle-cap", "300"])
            .args(["--basin-res", "2", "--json", "--save-brain"])
            .arg(dir.path().join("b.ron")),
        Duration::from_secs(120),
    )
    .expect("the experiment overran");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for seed in 1..=32 {
        let p = dir.path().join(format!("b-seed{seed}.ron"));
        let brain = RepresentationBrain::load(&p).unwrap_or_else(|e| panic!("seed {seed}: {e}"));
        assert!(!brain.patterns.slots().is_empty(), "seed {seed} learned");
        // It drives and saves again, and that loads too.
        let c = RepresentationController::with_brain(brain.clone(), ReprMode::Frozen, seed);
        assert!(c.is_ok(), "seed {seed}");
        assert_eq!(
            RepresentationBrain::from_ron(&brain.to_ron().unwrap(), "again").unwrap(),
            brain
        );
    }
    // And through the binary, as the probe did.
    let b = dir.path().join("b-seed14.ron");
    let text = std::fs::read_to_string(b).unwrap();
    let (code, err, _) = run_brain(Kind::Repr, &text, Duration::from_secs(20));
    assert_eq!(code, Some(0), "{err}");
}

#[test]
fn representation_brains_learned_in_process_load_back_over_32_seeds() {
    let dir = tempfile::tempdir().unwrap();
    for seed in 1..=32 {
        let brain = learned_repr(seed, 1500);
        let p = dir.path().join(format!("r{seed}.ron"));
        brain.save(&p, true).unwrap();
        let back = RepresentationBrain::load(&p).unwrap_or_else(|e| panic!("seed {seed}: {e}"));
        assert_eq!(back, brain, "seed {seed}");
    }
}

#[test]
fn spark_brains_load_back_over_32_seeds() {
    let dir = tempfile::tempdir().unwrap();
    for seed in 1..=32 {
        let brain = learned_spark(seed, 1500);
        assert!(!brain.patterns.slots().is_empty());
        let p = dir.path().join(format!("s{seed}.ron"));
        brain.save(&p, true).unwrap();
        let back = SparkBrain::load(&p).unwrap_or_else(|e| panic!("seed {seed}: {e}"));
        assert_eq!(back, brain, "seed {seed}");
    }
}

// ---------------------------------------------------------------------------------------------
// Item 8: no parameter that passes validation overflows or never ends.

#[test]
fn sensing_h_1e308_exits_2_naming_the_field() {
    // It passed validation, then U[−h, h] panicked (src/perception/sensing.rs:55, exit 101).
    let mut b = learned_spark(1, 300);
    b.sensing[0].h = 1e308;
    refused(
        Kind::Spark,
        &b.to_ron().unwrap(),
        &["sensing[0].h", "1e308"],
    );
    let mut b = learned_repr(1, 600);
    b.sensing[3].h = 1e308;
    refused(Kind::Repr, &b.to_ron().unwrap(), &["sensing[3].h"]);
}

#[test]
fn cnn_dt_1e_300_exits_2_instead_of_a_settle_that_never_ends() {
    let mut b = learned_spark(1, 300);
    b.params.cnn.dt = 1e-300;
    refused(Kind::Spark, &b.to_ron().unwrap(), &["params.cnn.dt"]);
    // A valid dt with a time cap the settle cannot reach in bounded work.
    let mut b = learned_spark(1, 300);
    b.params.cnn.time_cap = 1e6;
    refused(Kind::Spark, &b.to_ron().unwrap(), &["params.cnn.time_cap"]);
}

/// An edit of a brain.
type Edit<B> = Box<dyn Fn(&mut B)>;

#[test]
fn values_that_overflow_the_arithmetic_exit_2_naming_the_field() {
    let spark = learned_spark(1, 300);
    let cases: Vec<(Edit<SparkBrain>, &str)> = vec![
        (Box::new(|b| b.params.x2_noise = 1e308), "params.x2_noise"),
        (Box::new(|b| b.params.cnn.mu = 1e308), "params.cnn.mu"),
        (
            Box::new(|b| b.params.cnn.gamma = 1e-300),
            "params.cnn.gamma",
        ),
        (
            Box::new(|b| b.params.exploration.sigma = 1e308),
            "params.exploration.sigma",
        ),
        (
            Box::new(|b| b.params.reward.h_a = 1e308),
            "params.reward.h_a",
        ),
        (
            Box::new(|b| b.params.behaviours.avoid_max_rad = 1e30),
            "params.behaviours.avoid_max_rad",
        ),
        (
            Box::new(|b| b.sensing[1].levels[9] = 1e300),
            "sensing[1].levels[9]",
        ),
    ];
    for (edit, field) in cases {
        let mut b = spark.clone();
        edit(&mut b);
        refused(Kind::Spark, &b.to_ron().unwrap(), &[field]);
    }
    let repr = learned_repr(1, 600);
    let cases: Vec<(Edit<RepresentationBrain>, &str)> = vec![
        (Box::new(|b| b.params.gamma = 1e-300), "params.gamma"),
        (
            Box::new(|b| b.params.motor.max_turn_rad = 1e308),
            "params.motor.max_turn_rad",
        ),
        (
            Box::new(|b| b.params.motor.sigma_phase = 1e308),
            "params.motor.sigma_phase",
        ),
        (
            Box::new(|b| b.params.reward.k[2] = 1e308),
            "params.reward.k[2]",
        ),
        (
            Box::new(|b| b.params.sensing_bound = Some(1e308)),
            "params.sensing_bound",
        ),
    ];
    for (edit, field) in cases {
        let mut b = repr.clone();
        edit(&mut b);
        refused(Kind::Repr, &b.to_ron().unwrap(), &[field]);
    }
}

// ---------------------------------------------------------------------------------------------
// Item 14: every error names the file, the field and, for a parse error, the line and column.

#[test]
fn parse_errors_name_the_line_column_and_field() {
    let text = spark_text();
    // A negative count (was: `b.ron: not a SPARK brain: Integer is out of bounds`).
    let t = text.replacen("pattern_capacity: 64", "pattern_capacity: -1", 1);
    let line = line_of(&t, "pattern_capacity: -1");
    refused(
        Kind::Spark,
        &t,
        &[&format!("b.ron:{line}:"), "params.pattern_capacity"],
    );
    // A wrong type.
    let t = replace_after(&text, "x2_noise: ", "0.005", "\"0.005\"");
    let line = line_of(&t, "x2_noise: ");
    refused(
        Kind::Spark,
        &t,
        &[&format!("b.ron:{line}:"), "params.x2_noise"],
    );
    // A wrong array length: a sensing neuron with 11 levels.
    let t = replace_after(&text, "levels: (", "(", "(0.0, ");
    let t = if t.contains("levels: (0.0, ") {
        t
    } else {
        replace_after(&text, "levels: [", "[", "[0.0, ")
    };
    refused(Kind::Spark, &t, &["b.ron:", "sensing[0].levels"]);
    // The representation brain the same way.
    let text = repr_text();
    let t = text.replacen("stm_len: 20", "stm_len: -3", 1);
    let line = line_of(&t, "stm_len: -3");
    refused(
        Kind::Repr,
        &t,
        &[&format!("b.ron:{line}:"), "params.memory.stm_len"],
    );
}

#[test]
fn parameter_errors_name_the_file_and_the_field() {
    // Was: `invalid parameter: SPARK x2_noise = -1`.
    let mut b = learned_spark(1, 300);
    b.params.x2_noise = -1.0;
    refused(
        Kind::Spark,
        &b.to_ron().unwrap(),
        &["b.ron", "params.x2_noise", "-1"],
    );
}

#[test]
fn a_learning_rate_of_5_is_refused_by_both_brains() {
    // One rule for the same quantity: the representation brain accepted η_a = 5.
    let mut b = learned_spark(1, 300);
    b.params.action.eta_a = 5.0;
    refused(
        Kind::Spark,
        &b.to_ron().unwrap(),
        &["b.ron", "params.action.eta_a"],
    );
    let mut b = learned_repr(1, 600);
    b.params.action.eta_a = 5.0;
    refused(
        Kind::Repr,
        &b.to_ron().unwrap(),
        &["b.ron", "params.action.eta_a"],
    );
    // ρ_b of (7.41) is a rate too: SPARK accepted 5.
    let mut b = learned_spark(1, 300);
    b.params.action.rho_b = 5.0;
    refused(Kind::Spark, &b.to_ron().unwrap(), &["params.action.rho_b"]);
    let mut b = learned_repr(1, 600);
    b.params.action.rho_b = 5.0;
    refused(Kind::Repr, &b.to_ron().unwrap(), &["params.action.rho_b"]);
}

// ---------------------------------------------------------------------------------------------
// The mutation loop.

const EXTREMES: [&str; 16] = [
    "1e308",
    "-1e308",
    "-1",
    "0",
    "1e-300",
    "NaN",
    "inf",
    "-inf",
    "5.0",
    "18446744073709551615",
    "1e39",
    "-0.0",
    "\"x\"",
    "()",
    "[]",
    "3.4e38",
];

/// The byte ranges of `text`'s numbers.
fn numbers(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut spans = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let starts = b[i].is_ascii_digit()
            && (i == 0 || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_'));
        if starts {
            let s = if i > 0 && b[i - 1] == b'-' { i - 1 } else { i };
            let mut e = i;
            while e < b.len() && (b[e].is_ascii_digit() || b"+-.eE".contains(&b[e])) {
                e += 1;
            }
            spans.push((s, e));
            i = e;
        } else {
            i += 1;
        }
    }
    spans
}

/// One deterministic mutation of `text`.
fn mutate(text: &str, numbers: &[(usize, usize)], rng: &mut ChaCha8Rng) -> String {
    let lines: Vec<&str> = text.lines().collect();
    match rng.random_range(0..8) {
        0 => {
            let mut b = text.as_bytes().to_vec();
            let i = rng.random_range(0..b.len());
            b[i] ^= 1 << rng.random_range(0..7);
            String::from_utf8_lossy(&b).into_owned()
        }
        1 => {
            let mut b = text.as_bytes().to_vec();
            let i = rng.random_range(0..b.len());
            let set = b"0123456789-.,:()[]e x";
            b[i] = set[rng.random_range(0..set.len())];
            String::from_utf8_lossy(&b).into_owned()
        }
        2..=4 => {
            let (s, e) = numbers[rng.random_range(0..numbers.len())];
            let mut t = text.to_string();
            t.replace_range(s..e, EXTREMES[rng.random_range(0..EXTREMES.len())]);
            t
        }
        5 => {
            let k = rng.random_range(0..lines.len());
            let mut l = lines.clone();
            l.remove(k);
            l.join("\n")
        }
        6 => {
            let k = rng.random_range(0..lines.len());
            let mut l = lines.clone();
            l.insert(k, lines[k]);
            l.join("\n")
        }
        _ => {
            let mut cut = rng.random_range(0..text.len());
            while !text.is_char_boundary(cut) {
                cut -= 1;
            }
            text[..cut].to_string()
        }
    }
}

/// Load `text` as a `kind` brain, drive it for 50 learning ticks in `arena`, save it and load
/// what it saved: `Ok(true)` when it loaded, `Ok(false)` when refused, `Err` when the saved
/// brain did not load back.
fn exercise(kind: Kind, text: &str, arena: &Arena) -> Result<bool, String> {
    let mut world = World::new(arena, 1).unwrap();
    let limits = EpisodeLimits::ticks(50);
    match kind {
        Kind::Spark => {
            let Ok(brain) = SparkBrain::from_ron(text, "m.ron") else {
                return Ok(false);
            };
            let Ok(mut c) = SparkController::from_brain(brain, 1) else {
                return Ok(false);
            };
            Episode::run(&mut world, &mut c, limits, &mut ()).map_err(|e| e.to_string())?;
            let saved = c.into_brain().to_ron().map_err(|e| e.to_string())?;
            SparkBrain::from_ron(&saved, "saved.ron").map_err(|e| e.to_string())?;
        }
        Kind::Repr => {
            let Ok(brain) = RepresentationBrain::from_ron(text, "m.ron") else {
                return Ok(false);
            };
            let Ok(mut c) = RepresentationController::with_brain(brain, ReprMode::Learning, 1)
            else {
                return Ok(false);
            };
            Episode::run(&mut world, &mut c, limits, &mut ()).map_err(|e| e.to_string())?;
            let saved = c.into_brain().to_ron().map_err(|e| e.to_string())?;
            RepresentationBrain::from_ron(&saved, "saved.ron").map_err(|e| e.to_string())?;
        }
    }
    Ok(true)
}

fn mutation_loop(kind: Kind, text: &str, cases: usize, through_binary: usize, seed: u64) {
    let a = Arena::load(kind.arena()).unwrap();
    let spans = numbers(text);
    assert!(spans.len() > 50, "{kind:?}: {} numbers", spans.len());
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (mut loaded, mut slowest) = (0, 0.0f64);
    let mut failures = Vec::new();
    for case in 0..cases {
        let m = mutate(text, &spans, &mut rng);
        let start = Instant::now();
        let outcome = catch_unwind(AssertUnwindSafe(|| exercise(kind, &m, &a)));
        let secs = start.elapsed().as_secs_f64();
        slowest = slowest.max(secs);
        match outcome {
            Ok(Ok(ok)) => loaded += ok as usize,
            Ok(Err(e)) => {
                if let Ok(dir) = std::env::var("FAULT_BRAINS_DUMP") {
                    let _ = std::fs::write(format!("{dir}/{kind:?}-{case}.ron"), &m);
                    let _ = std::fs::write(format!("{dir}/{kind:?}-base.ron"), text);
                }
                failures.push(format!("case {case}: saved brain refused: {e}"))
            }
            Err(_) => failures.push(format!("case {case}: panicked")),
        }
        if secs > 1.0 {
            failures.push(format!("case {case}: {secs:.2} s"));
        }
        if case < through_binary {
            let (code, err, secs) = run_brain(kind, &m, Duration::from_secs(10));
            if !matches!(code, Some(0) | Some(2)) || secs > 5.0 {
                failures.push(format!(
                    "case {case}: binary exit {code:?} in {secs:.2} s: {err}"
                ));
            }
        }
        if failures.len() > 5 {
            break;
        }
    }
    assert!(failures.is_empty(), "{kind:?}: {failures:#?}");
    // The loop exercises both outcomes: some mutants load and run, most are refused.
    assert!(
        loaded > cases / 20 && loaded < cases,
        "{kind:?}: {loaded} of {cases} loaded"
    );
    eprintln!("{kind:?}: {loaded} of {cases} mutants loaded; slowest {slowest:.3} s");
}

#[test]
fn mutated_spark_brains_never_crash_hang_or_save_what_they_cannot_load() {
    mutation_loop(Kind::Spark, &spark_text(), 400, 25, 2501);
}

#[test]
fn mutated_representation_brains_never_crash_hang_or_save_what_they_cannot_load() {
    mutation_loop(Kind::Repr, &repr_text(), 400, 25, 2502);
}
