//! `spark-rover regress`: bless the counts of a user's arena, check them, see a difference.

use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_spark-rover"))
}

#[test]
fn bless_then_check_then_a_changed_count_fails_with_exit_1() {
    let dir = tempfile::tempdir().unwrap();
    let arena = concat!(env!("CARGO_MANIFEST_DIR"), "/arenas/spark-testing.ron");
    let golden = dir.path().join("sub/coll.json");
    let out = bin()
        .args(["regress", "--bless", "--golden"])
        .arg(&golden)
        .args([
            "--arena",
            arena,
            "--controller",
            "basic",
            "--controller",
            "random",
        ])
        .args(["--seeds", "1,2", "--targets", "3"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&golden).unwrap();
    let doc: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(doc["counts"].as_object().unwrap().len(), 4);
    assert_eq!(
        doc["counts"]["spark-testing/basic/seed1"]["targets_found"],
        3
    );

    // Checking from another working directory: the arena path is relative to the file.
    let out = bin()
        .current_dir(dir.path())
        .args(["regress", "--golden", "sub/coll.json"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("all 4 episodes agree"));

    let ticks = doc["counts"]["spark-testing/random/seed2"]["ticks"]
        .as_u64()
        .unwrap();
    let changed = text.replacen(
        &format!("\"ticks\": {ticks}"),
        &format!("\"ticks\": {}", ticks + 1),
        1,
    );
    std::fs::write(&golden, changed).unwrap();
    let out = bin()
        .args(["regress", "--golden"])
        .arg(&golden)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("golden"), "{stdout}");
}

#[test]
fn bad_input_exits_2() {
    let dir = tempfile::tempdir().unwrap();
    let golden = dir.path().join("g.json");
    let g = golden.to_str().unwrap();
    let arena = concat!(env!("CARGO_MANIFEST_DIR"), "/arenas/spark-testing.ron");
    let bless = |extra: &[&'static str]| {
        let mut v = vec!["regress", "--bless", "--golden", g, "--arena", arena];
        v.extend_from_slice(extra);
        v
    };
    for args in [
        vec!["regress", "--golden", "/nonexistent/g.json"],
        vec!["regress", "--bless", "--golden", g],
        bless(&["--controller", "nope"]),
        bless(&["--seeds", "5-1"]),
    ] {
        let out = bin().args(&args).output().unwrap();
        assert_eq!(
            out.status.code(),
            Some(2),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    std::fs::write(&golden, "{\"nonsense\": 1}").unwrap();
    let out = bin()
        .args(["regress", "--golden"])
        .arg(&golden)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
}
