//! `run --record` end to end: a real episode recorded, read back by `inspect`, counting the same
//! targets and collisions as the run; same seed → byte-identical files; bad paths exit 2.

mod common;
use common::{arena, bin, json_of as json, short_spark_protocol};

fn record(path: &std::path::Path, controller: &str, seed: &str) -> serde_json::Value {
    json(bin().args([
        "run",
        "--arena",
        &arena("spark-testing.ron"),
        "--controller",
        controller,
        "--seed",
        seed,
        "--targets",
        "10",
        "--json",
        "--record",
        path.to_str().unwrap(),
    ]))
}

#[test]
fn a_recorded_episode_inspects_to_the_same_counts_and_is_reproducible() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a.mcap"), dir.path().join("b.mcap"));
    let run = record(&a, "random", "3");
    record(&b, "random", "3");
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    let report = json(bin().args(["inspect", a.to_str().unwrap(), "--json"]));
    let text = report.to_string();
    assert!(
        text.contains("/sensors/rays") && text.contains("/tf"),
        "{text}"
    );
    let find = |v: &serde_json::Value, key: &str| -> u64 {
        fn walk(v: &serde_json::Value, key: &str) -> Option<u64> {
            match v {
                serde_json::Value::Object(m) => m
                    .get(key)
                    .and_then(|x| x.as_u64())
                    .or_else(|| m.values().find_map(|x| walk(x, key))),
                _ => None,
            }
        }
        walk(v, key).unwrap_or_else(|| panic!("no {key} in {v}"))
    };
    assert_eq!(
        find(&report, "targets_reached"),
        run["targets_found"].as_u64().unwrap()
    );
    assert_eq!(
        find(&report, "collisions"),
        run["collisions"].as_u64().unwrap()
    );
    let size = std::fs::metadata(&a).unwrap().len();
    let ticks = run["ticks"].as_u64().unwrap();
    assert!(size / ticks <= 1024, "{} bytes per tick", size / ticks);
}

#[test]
fn an_existing_file_or_an_unwritable_folder_fails_before_the_episode() {
    let dir = tempfile::tempdir().unwrap();
    let a = dir.path().join("a.mcap");
    std::fs::write(&a, b"keep me").unwrap();
    let arena = arena("spark-testing.ron");
    let arena = arena.as_str();
    let out = bin()
        .args([
            "run",
            "--arena",
            arena,
            "--ticks",
            "10",
            "--record",
            a.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(std::fs::read(&a).unwrap(), b"keep me");
    let out = bin()
        .args([
            "run",
            "--arena",
            arena,
            "--ticks",
            "10",
            "--record",
            "/nonexistent/x.mcap",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn experiment_spark_records_its_final_test_episodes() {
    let dir = tempfile::tempdir().unwrap();
    let rec = dir.path().join("rec");
    let report = json(
        bin()
            .args(["experiment", "spark", "--seed", "2", "--json"])
            .args(short_spark_protocol())
            .args(["--record-dir", rec.to_str().unwrap()]),
    );
    let seed = &report["per_seed"][0];
    for (name, key) in [
        ("basic", "fixed"),
        ("random", "random"),
        ("spark", "learned"),
    ] {
        let file = rec.join(format!("spark-test-{name}-seed2.mcap"));
        let inspected = json(bin().args(["inspect", file.to_str().unwrap(), "--json"]));
        let found = seed[key]["targets"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|t| t["found"] == true)
            .count() as u64;
        assert_eq!(
            inspected["targets_reached"].as_u64().unwrap(),
            found,
            "{name}: {inspected}"
        );
    }
    // The learning run, sampled every 100th tick by default, still counts every target.
    let learning = rec.join("spark-learning-spark-seed2.mcap");
    let inspected = json(bin().args(["inspect", learning.to_str().unwrap(), "--json"]));
    assert_eq!(
        inspected["targets_reached"], seed["learning"]["targets"],
        "{inspected}"
    );
    assert_eq!(
        inspected["metadata"]["spark-rover"]["param.record_every"],
        "100"
    );
    // One file per periodic test of the learned brain.
    for t in seed["tests"].as_array().unwrap() {
        let after = t["after_actions"].as_u64().unwrap();
        let file = rec.join(format!("spark-test-after{after}-spark-seed2.mcap"));
        // The last entry is the final test, recorded as spark-test-spark-seed2.mcap.
        if after != seed["learning"]["actions"].as_u64().unwrap() {
            assert!(file.exists(), "{} missing", file.display());
        }
    }
}

#[test]
fn experiment_representation_records_each_phase_without_changing_its_results() {
    let dir = tempfile::tempdir().unwrap();
    let rec = dir.path().join("rec");
    let args = [
        "experiment",
        "representation",
        "--seed",
        "3",
        "--cycles",
        "60",
        "--test-cycles",
        "5",
        "--basin-res",
        "11",
        // Short enough that some cycles are cut and restart in a fresh world: the recording's
        // clock must carry on across it.
        "--cycle-cap",
        "120",
        "--json",
    ];
    let plain = json(bin().args(args));
    let recorded =
        json(
            bin()
                .args(args)
                .args(["--record-dir", rec.to_str().unwrap(), "--record-every", "7"]),
        );
    let strip = |mut v: serde_json::Value| {
        common::without_timings(&mut v);
        v
    };
    let seed = recorded["per_seed"][0].clone();
    assert_eq!(strip(plain), strip(recorded));
    let restarts: u64 = ["learning", "phase2_no_context", "baseline_phase2"]
        .iter()
        .map(|k| seed[k]["failures"].as_u64().unwrap())
        .sum();
    assert!(
        restarts > 0,
        "no cycle was cut: the test does not cover restarts"
    );
    for (phase, key, controller) in [
        ("learning", "learning", "representation"),
        ("phase2", "phase2_no_context", "representation"),
        ("phase2-context", "phase2_context", "representation"),
        ("phase3", "phase3_no_context", "representation"),
        ("phase3-context", "phase3_context", "representation"),
        ("baseline-phase2", "baseline_phase2", "random-motor"),
        ("baseline-phase3", "baseline_phase3", "random-motor"),
    ] {
        let file = rec.join(format!("representation-{phase}-{controller}-seed3.mcap"));
        let inspected = json(bin().args(["inspect", file.to_str().unwrap(), "--json"]));
        let run = &seed[key];
        let cycles = run["cycles"].as_array().unwrap().len() as u64;
        let found = cycles - run["failures"].as_u64().unwrap();
        assert_eq!(
            inspected["targets_reached"].as_u64(),
            Some(found),
            "{phase}"
        );
        assert_eq!(inspected["collisions"], run["collisions"], "{phase}");
        let every = if phase == "learning" { "7" } else { "1" };
        assert_eq!(
            inspected["metadata"]["spark-rover"]["param.record_every"], every,
            "{phase}"
        );
    }
}

#[test]
fn a_recording_says_whether_its_world_was_noisy_and_which_generated_arena_it_was() {
    let dir = tempfile::tempdir().unwrap();
    let arena = dir.path().join("g.ron");
    common::succeed(
        common::bin()
            .args(["arena", "generate", "--seed", "5", "--out"])
            .arg(&arena),
    );
    let text = std::fs::read_to_string(&arena).unwrap();
    let noisy = text.replacen(
        "(\n",
        "(\n    noise: (range_sigma: 0.05, dropout: 0.01),\n",
        1,
    );
    std::fs::write(&arena, noisy).unwrap();
    let rec = dir.path().join("n.mcap");
    common::succeed(
        common::bin()
            .args(["run", "--controller", "spark", "--ticks", "50", "--arena"])
            .arg(&arena)
            .arg("--record")
            .arg(&rec),
    );
    let report = common::json_of(common::bin().args(["inspect", "--json"]).arg(&rec));
    let meta = &report["metadata"]["spark-rover"];
    assert_eq!(meta["param.noise.range_sigma"], "0.05", "{meta}");
    assert_eq!(meta["param.noise.dropout"], "0.01", "{meta}");
    assert_eq!(meta["arena"], "generated-spark-seed5", "{meta}");
    // A shipped arena without noise says nothing of noise.
    let plain = dir.path().join("p.mcap");
    common::succeed(
        common::bin()
            .args([
                "run",
                "--arena",
                &common::arena("spark-testing.ron"),
                "--ticks",
                "20",
            ])
            .arg("--record")
            .arg(&plain),
    );
    let report = common::json_of(common::bin().args(["inspect", "--json"]).arg(&plain));
    let meta = report["metadata"]["spark-rover"].as_object().unwrap();
    assert!(!meta.keys().any(|k| k.contains("noise")), "{meta:?}");
}
