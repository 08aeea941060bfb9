//! The representation layer end to end (§7.4): a short fixed-seed learning run lowers the rate
//! of new patterns; learning is deterministic; the experiment's JSON has the issue's shape.

use std::path::PathBuf;
mod common;

use spark_rover::control::{Controller, ReprMode, RepresentationBrain, RepresentationController};
use spark_rover::experiment::representation::{learn, ReprExperimentParams};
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
    let (brain, run) = learn(&a, &params, 7, None, None).unwrap();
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
    let (again, _) = learn(&a, &params, 7, None, None).unwrap();
    assert_eq!(brain, again);
}

#[test]
fn a_frozen_brain_does_not_change_but_still_drives() {
    let params = ReprExperimentParams {
        learning_cycles: 20,
        ..Default::default()
    };
    let a = arena("representation-learning.ron");
    let (brain, _) = learn(&a, &params, 1, None, None).unwrap();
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
    assert_eq!(v["seeds"], serde_json::json!([0, 1]));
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
    // One brain per seed; it loads back and tests without relearning.
    let b0 = dir.path().join("b-seed0.ron");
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
