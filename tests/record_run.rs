//! `run --record` end to end: a real episode recorded, read back by `inspect`, counting the same
//! targets and collisions as the run; same seed → byte-identical files; bad paths exit 2.

mod common;
use common::{arena, bin, json_of as json};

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
    let report = json(bin().args([
        "experiment",
        "spark",
        "--seed",
        "2",
        "--max-targets",
        "20",
        "--test-every",
        "1000",
        "--max-actions",
        "2000",
        "--json",
        "--learning-arena",
        &arena("spark-learning.ron"),
        "--testing-arena",
        &arena("spark-testing.ron"),
        "--record-dir",
        rec.to_str().unwrap(),
    ]));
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
}
