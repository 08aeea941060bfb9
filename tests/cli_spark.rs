//! `experiment spark` and `run --controller spark` end to end: the JSON shape of issue 5, the
//! figures, brains saved by the experiment and loaded by `run`, bad input → exit 2.

mod common;
use common::{bin, json};

#[test]
fn experiment_json_figures_and_brain_round_trip() {
    let dir = tempfile::tempdir().unwrap();
    let brain = dir.path().join("brain.ron");
    let figs = dir.path().join("figs");
    let v = json(&[
        "experiment",
        "spark",
        "--seeds",
        "2",
        "--max-targets",
        "40",
        "--test-every",
        "1000",
        "--json",
        "--out",
        figs.to_str().unwrap(),
        "--save-brain",
        brain.to_str().unwrap(),
    ]);
    assert_eq!(v["seeds"], serde_json::json!([1, 2]));
    for c in ["fixed", "random", "learned"] {
        for m in ["actions", "collisions"] {
            assert!(v["table_7_3"][c][m]["mean"].as_f64().unwrap() >= 0.0);
            assert!(v["table_7_3"][c][m]["ci95"].as_f64().is_some());
        }
    }
    assert_eq!(
        v["learning"]["stopped_by"],
        serde_json::json!(["targets", "targets"])
    );
    let tests = v["tests"].as_array().unwrap();
    assert_eq!(tests[0]["after_actions"], 0);
    assert_eq!(tests[1]["after_actions"], 1000);
    for f in [
        "fig_7_20_modulation.png",
        "fig_7_21_trajectories.png",
        "test_curve.png",
    ] {
        assert!(std::fs::metadata(figs.join(f)).unwrap().len() > 1000, "{f}");
    }
    let r = json(&[
        "run",
        "--arena",
        "arenas/spark-testing.ron",
        "--controller",
        "spark",
        "--load-brain",
        brain.to_str().unwrap(),
        "--frozen",
        "--targets",
        "2",
        "--json",
    ]);
    assert_eq!(r["controller"], "spark");
    assert_eq!(r["targets_found"], 2);
    // The saved brain, tested again by the experiment with no learning, gives seed 1's
    // learned result.
    let again = json(&[
        "experiment",
        "spark",
        "--seed",
        "1",
        "--load-brain",
        brain.to_str().unwrap(),
        "--max-actions",
        "0",
        "--json",
    ]);
    assert_eq!(
        again["learning"]["stopped_by"],
        serde_json::json!(["actions"])
    );
    assert_eq!(
        again["per_seed"][0]["learned"]["targets"],
        v["per_seed"][0]["learned"]["targets"]
    );
}

#[test]
fn bad_input_exits_2() {
    for args in [
        vec!["experiment", "spark", "--seeds", "0"],
        vec!["experiment", "spark", "--failure", "maybe"],
        vec!["experiment", "spark", "--eta-a", "-1"],
        vec![
            "run",
            "--arena",
            "arenas/spark-testing.ron",
            "--controller",
            "spark",
            "--load-brain",
            "no/such/brain.ron",
        ],
        vec!["run", "--arena", "arenas/spark-testing.ron", "--frozen"],
    ] {
        let out = bin().args(&args).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
    }
}

#[test]
fn readme_readings_table_is_the_code_s() {
    let readme =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap();
    let table = spark_rover::experiment::spark::readings_table();
    assert!(
        readme.contains(&table),
        "README's SPARK readings table differs from experiment::spark::READINGS; paste:\n{table}"
    );
}
