//! Sweeps that scale out: shards 1/3, 2/3, 3/3 merged give exactly the unsharded report (every
//! number but wall-clock timings), for both experiments.

use std::process::Command;

mod common;
use common::{arena, bin, json_of, short_spark_protocol, without_timings};

fn json(cmd: &mut Command) -> serde_json::Value {
    let mut v = json_of(cmd);
    without_timings(&mut v);
    v
}

fn check(experiment: &str, args: &[String]) {
    let whole = json(
        bin()
            .args(["experiment", experiment])
            .args(args)
            .arg("--json"),
    );
    let dir = tempfile::tempdir().unwrap();
    let mut files = Vec::new();
    for i in [3, 1, 2] {
        let f = dir.path().join(format!("shard{i}.jsonl"));
        common::succeed(
            bin()
                .args(["experiment", experiment])
                .args(args)
                .args(["--shard", &format!("{i}/3"), "--shard-out"])
                .arg(&f),
        );
        files.push(f);
    }
    let merged = json(bin().arg("merge").args(&files).arg("--json"));
    assert_eq!(merged, whole, "{experiment}");
    // Without shard 2/3 (seed 2 of 1..=4) the merge is refused, naming it.
    let out = bin().arg("merge").args(&files[..2]).output().unwrap();
    assert_eq!(out.status.code(), Some(2), "{experiment}");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("shard 2/3 missing (seed 2,"),
        "{experiment}: {err}"
    );
}

#[test]
fn spark_shards_merge_to_the_unsharded_report() {
    let mut args = short_spark_protocol();
    args.extend(["--seeds".to_string(), "4".to_string()]);
    check("spark", &args);
}

#[test]
fn representation_shards_merge_to_the_unsharded_report() {
    let args: Vec<String> = [
        "--learning-arena",
        &arena("representation-learning.ron"),
        "--unknown-arena",
        &arena("representation-unknown.ron"),
        "--seeds",
        "4",
        "--cycles",
        "15",
        "--test-cycles",
        "4",
        "--basin-res",
        "9",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    check("representation", &args);
}

#[test]
fn bad_shards_and_mixed_files_exit_2() {
    let out = bin()
        .args([
            "experiment",
            "spark",
            "--shard",
            "4/3",
            "--shard-out",
            "/tmp/x.jsonl",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("junk.jsonl");
    std::fs::write(&f, "{\"experiment\": \"nope\"}\n").unwrap();
    let out = bin().arg("merge").arg(&f).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let out = bin()
        .args(["merge", "/nonexistent.jsonl"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
}
