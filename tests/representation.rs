//! The representation layer end to end (§7.4): a short fixed-seed learning run lowers the rate
//! of new patterns; learning is deterministic; the experiment's JSON has its shape (with the
//! paired context comparison and its placebo); the comparison's machinery claims nothing for
//! the placebo and claims an injected effect.

use std::path::PathBuf;
mod common;

use spark_rover::control::{Controller, ReprMode, RepresentationBrain, RepresentationController};
use spark_rover::experiment::representation::{learn, ReprArenas, ReprExperimentParams};
use spark_rover::sim::{Arena, World};

fn arena(name: &str) -> Arena {
    Arena::load(
        PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("arenas")
            .join(name),
    )
    .unwrap()
}

#[test]
fn a_short_learning_run_lowers_pnew_and_is_deterministic() {
    let params = ReprExperimentParams {
        learning_cycles: 100,
        ..Default::default()
    };
    let a = arena("representation-learning.ron");
    let (brain, run) = learn(&a, &params, 7, &|| {}, None).unwrap();
    assert_eq!(run.cycles.len(), 100);
    let pnew = |r: std::ops::Range<usize>| {
        run.cycles[r.clone()]
            .iter()
            .map(|c| c.new_patterns)
            .sum::<u64>() as f64
            / r.len() as f64
    };
    let (first, last) = (pnew(0..20), pnew(80..100));
    assert!(
        last < 0.5 * first,
        "new patterns per cycle: first 20 cycles {first}, last 20 {last}"
    );
    assert!(brain.patterns.insertions > 0);
    assert!(brain
        .sensing
        .iter()
        .any(|s| s.levels.iter().any(|&l| l != 0.0)));
    // Same seed, same brain.
    let (again, _) = learn(&a, &params, 7, &|| {}, None).unwrap();
    assert_eq!(brain, again);
}

#[test]
fn a_frozen_brain_does_not_change_but_still_drives() {
    let params = ReprExperimentParams {
        learning_cycles: 20,
        ..Default::default()
    };
    let a = arena("representation-learning.ron");
    let (brain, _) = learn(&a, &params, 1, &|| {}, None).unwrap();
    let mut c = RepresentationController::with_brain(brain.clone(), ReprMode::Frozen, 2).unwrap();
    c.set_context(false);
    let mut world = World::new(&a, 2).unwrap();
    for _ in 0..500 {
        let obs = world.observation().clone();
        let cmd = world.clamp_command(&c.act(&obs));
        if let Some(n) = world.step(&cmd).target_reached {
            c.on_target_reached(n);
        }
    }
    let after: RepresentationBrain = c.into_brain();
    assert_eq!(after.sensing, brain.sensing, "sensing neurons frozen");
    for s in brain.patterns.slots() {
        if let Some(i) = after.patterns.find(s.code) {
            assert_eq!(after.patterns.slots()[i].data, s.data, "actions frozen");
        }
    }
}

#[test]
fn pinned_steps_are_counted_by_kind_and_the_stop_world_pins_the_search() {
    use spark_rover::experiment::representation::test as test_phase;
    use spark_rover::sim::{ContactResponse, WorldParams};
    let slide = ReprExperimentParams {
        learning_cycles: 50,
        test_cycles: 20,
        ..Default::default()
    };
    assert_eq!(
        slide.world.contact,
        ContactResponse::Slide,
        "the default world"
    );
    let stop = ReprExperimentParams {
        world: WorldParams {
            contact: ContactResponse::Stop,
            ..Default::default()
        },
        ..slide.clone()
    };
    let a = arena("representation-learning.ron");
    let (brain, _) = learn(&a, &stop, 3, &|| {}, None).unwrap();
    let share = |p: &ReprExperimentParams| {
        let r = test_phase(&a, &brain, false, p, 4, 0, &|| {}, None).unwrap();
        assert!(r.pinned_search <= r.search, "{r:?}");
        assert!(r.pinned_driven <= r.patterns_emerged + r.from_memory);
        r.pinned_search as f64 / r.search.max(1) as f64
    };
    let (s_stop, s_slide) = (share(&stop), share(&slide));
    // At 16 seeds × 100 cycles: 54 % against 12 % (docs/table-7-2.md).
    assert!(
        s_stop > 0.3 && s_slide < 0.25,
        "pinned share of the search: stop {s_stop:.3}, slide {s_slide:.3}"
    );
}

#[test]
fn experiment_json_has_the_issue_shape() {
    let dir = tempfile::tempdir().unwrap();
    let brain = dir.path().join("b.ron");
    let v = common::json_of(
        common::bin()
            .args([
                "experiment",
                "representation",
                "--seeds",
                "2",
                "--cycles",
                "10",
                "--test-cycles",
                "3",
                "--basin-res",
                "11",
                "--json",
                "--save-brain",
            ])
            .arg(&brain),
    );
    assert_eq!(v["seeds"], serde_json::json!([1, 2]));
    for phase in ["phase2", "phase3"] {
        for ctx in ["no_context", "context"] {
            let p = &v["table_7_2"][phase][ctx];
            assert!(p["nsteps"]["mean"].is_number() && p["nsteps"]["ci95"].is_number());
            assert!(p["pnew"]["mean"].is_number() && p["pnew"]["ci95"].is_number());
        }
        assert!(v["baseline"][phase]["nsteps"]["mean"].is_number());
    }
    assert_eq!(
        v["learning"]["pnew_per_5_cycles"].as_array().unwrap().len(),
        2
    );
    assert!(v["basins"]["before"].is_number() && v["basins"]["after"].is_number());
    let c = &v["context_effect"];
    assert!(c["paired_context"]["paired_nsteps"]["diff"]["mean"].is_number());
    assert!(c["placebo"]["paired_nsteps"]["diff"]["ci95"].is_number());
    assert!(c["verdict"]["claimed"].is_boolean());
    assert!(v["per_seed"][0]["phase3_placebo"]["nsteps"].is_number());
    // One brain per seed; it loads back and tests without relearning.
    let b0 = dir.path().join("b-seed1.ron");
    assert!(RepresentationBrain::load(&b0).is_ok());
    let v = common::json_of(
        common::bin()
            .args([
                "experiment",
                "representation",
                "--seed",
                "4",
                "--test-cycles",
                "2",
                "--basin-res",
                "11",
                "--json",
                "--load-brain",
            ])
            .arg(&b0),
    );
    assert!(v["learning"].is_null());
    // `run` knows the controller and its brain flags.
    common::succeed(
        common::bin()
            .args([
                "run",
                "--arena",
                "arenas/representation-learning.ron",
                "--controller",
                "representation",
                "--frozen",
                "--ticks",
                "200",
                "--load-brain",
            ])
            .arg(&b0)
            .arg("--save-brain")
            .arg(dir.path().join("again.ron")),
    );
    assert!(RepresentationBrain::load(&dir.path().join("again.ron")).is_ok());
    let out = common::bin()
        .args([
            "run",
            "--arena",
            "arenas/representation-learning.ron",
            "--controller",
            "basic",
            "--frozen",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
}

/// The machinery of the context comparison, on one fixed brain: the placebo arm (random actions
/// where the contextual layer would act) against the run without context gives a paired CI that
/// contains 0, so the placebo claims nothing; a synthetic effect injected into the same runs
/// (every cycle of the arm 30 % shorter) is claimed, with the real placebo as its control.
#[test]
fn the_placebo_claims_nothing_and_an_injected_effect_is_claimed() {
    use spark_rover::experiment::representation::{
        test_arm, ContextComparison, CycleLog, PhaseRun, TestArm,
    };
    let params = ReprExperimentParams {
        learning_cycles: 100,
        test_cycles: 10,
        cycle_cap: 1000,
        ..Default::default()
    };
    let (learning, unknown) = (
        arena("representation-learning.ron"),
        arena("representation-unknown.ron"),
    );
    let (brain, _) = learn(&learning, &params, 1, &|| {}, None).unwrap();
    let arm = |a: TestArm, seed: u64| {
        test_arm(&unknown, &brain, a, &params, seed, 0, &|| {}, None).unwrap()
    };
    let seeds: Vec<u64> = (1..=8).collect();
    let none: Vec<PhaseRun> = seeds.iter().map(|&s| arm(TestArm::NoContext, s)).collect();
    let placebo: Vec<PhaseRun> = seeds.iter().map(|&s| arm(TestArm::Placebo, s)).collect();
    assert!(
        placebo.iter().map(|r| r.from_memory).sum::<u64>() > 0,
        "the placebo never acted"
    );
    let of = |arms: &[PhaseRun]| {
        ContextComparison::of(
            &(0..seeds.len())
                .map(|k| (&none[k], &arms[k], Some(&placebo[k])))
                .collect::<Vec<_>>(),
        )
    };
    let c = of(&placebo);
    let p = &c.placebo.as_ref().unwrap().paired_nsteps;
    eprintln!("placebo − none: {p}");
    assert!(p.contains_zero(), "{p}");
    assert!(
        c.verdict.placebo_ci_contains_zero && !c.verdict.claimed,
        "{c:?}"
    );
    // The same runs with a synthetic effect: every cycle 30 % shorter than without context.
    let shorter: Vec<PhaseRun> = none
        .iter()
        .map(|r| {
            let cycles: Vec<CycleLog> = r
                .cycles
                .iter()
                .map(|c| CycleLog {
                    iterations: c.iterations * 7 / 10,
                    ..*c
                })
                .collect();
            PhaseRun {
                nsteps: cycles.iter().map(|c| c.iterations as f64).sum::<f64>()
                    / cycles.len() as f64,
                cycles,
                ..r.clone()
            }
        })
        .collect();
    let c = of(&shorter);
    eprintln!("injected − none: {}", c.paired_context.paired_nsteps);
    assert!(c.verdict.claimed, "{c:?}");
    assert_eq!(c.paired_context.paired_nsteps.lower, seeds.len());
}

#[test]
fn run_context_on_off_overrides_the_brain_and_no_context_is_context_off() {
    // A brain learned with the contextual layer off keeps it off (its parameters say so);
    // `run --context on` turns it on, `--context off` and `--no-context` are the default then.
    let dir = tempfile::tempdir().unwrap();
    let brain = dir.path().join("off.ron");
    common::succeed(
        common::bin()
            .args(["run", "--controller", "representation", "--seed", "1"])
            .args([
                "--arena",
                "arenas/representation-learning.ron",
                "--targets",
                "30",
            ])
            .args(["--context", "off", "--save-brain"])
            .arg(&brain),
    );
    let saved = RepresentationBrain::load(&brain).unwrap();
    assert!(!saved.params.memory.enabled);
    assert!(!saved.memory.params.enabled);
    let frozen = |extra: &[&str]| {
        let mut c = common::bin();
        c.args([
            "run",
            "--controller",
            "representation",
            "--seed",
            "2",
            "--json",
        ])
        .args([
            "--arena",
            "arenas/representation-unknown.ron",
            "--ticks",
            "3000",
        ])
        .args(["--frozen", "--load-brain"])
        .arg(&brain)
        .args(extra);
        common::json_of(&mut c)
    };
    let default = frozen(&[]);
    assert_eq!(frozen(&["--context", "off"]), default);
    assert_eq!(frozen(&["--no-context"]), default);
    assert_ne!(frozen(&["--context", "on"]), default);
    for args in [
        vec!["--context", "on", "--no-context"],
        vec!["--context", "maybe"],
    ] {
        let out = common::bin()
            .args(["run", "--controller", "representation", "--ticks", "5"])
            .args(["--arena", "arenas/representation-unknown.ron"])
            .args(&args)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
    }
    let out = common::bin()
        .args([
            "run",
            "--controller",
            "basic",
            "--ticks",
            "5",
            "--context",
            "on",
        ])
        .args(["--arena", "arenas/spark-testing.ron"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn per_object_attributes_name_each_obstacle_and_keep_it_across_the_arenas() {
    use spark_rover::experiment::representation::OBJECT_ATTRIBUTE_BASE;
    let a = ReprArenas {
        learning: arena("representation-learning.ron"),
        unknown: arena("representation-unknown.ron"),
        record: None,
    }
    .with_object_attributes();
    let ids = |ar: &Arena| ar.obstacles.iter().map(|o| o.attribute).collect::<Vec<_>>();
    let (l, u) = (ids(&a.learning), ids(&a.unknown));
    assert_eq!(
        l,
        (0..3)
            .map(|i| OBJECT_ATTRIBUTE_BASE + i)
            .collect::<Vec<_>>()
    );
    // The unknown arena holds the learning arena's three obstacles first, then 15 gate pillars.
    assert_eq!(&u[..3], &l[..]);
    let mut rest = u[3..].to_vec();
    rest.sort_unstable();
    rest.dedup();
    assert_eq!(rest.len(), 15);
    assert!(rest.iter().all(|&x| x >= OBJECT_ATTRIBUTE_BASE + 3));
    assert_eq!(a.learning.wall_attribute, 0);
}
