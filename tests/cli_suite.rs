//! `spark-rover regress bless|check --suite`: a user's suite of two arenas of their own × three
//! controllers × two seeds; bless, check passes, a moved obstacle fails naming the episodes of
//! that arena only, and bad suites exit 2 naming the file and the field.

mod common;

use std::path::Path;

use common::bin;

/// A copy of the shipped arena `from` under the name `name`, in `dir/arenas/`.
fn own_arena(dir: &Path, from: &str, name: &str) -> String {
    let text = std::fs::read_to_string(common::arena(&format!("{from}.ron"))).unwrap();
    let renamed = text.replacen(
        &format!("name: \"{from}\""),
        &format!("name: \"{name}\""),
        1,
    );
    assert_ne!(renamed, text, "{from} has a name field");
    std::fs::create_dir_all(dir.join("arenas")).unwrap();
    std::fs::write(dir.join(format!("arenas/{name}.ron")), &renamed).unwrap();
    renamed
}

const SUITE: &str = r#"// two arenas × three controllers × two seeds
(
    arenas: ["arenas/yard.ron", "arenas/court.ron"],
    controllers: [
        (controller: "basic"),
        (controller: "random"),
        (controller: "spark", label: "spark-newborn"),
    ],
    seeds: [1, 2],
    targets: 4,
    max_ticks: 5000,
)
"#;

#[test]
fn bless_check_and_a_moved_obstacle_fails_naming_its_episodes() {
    let dir = tempfile::tempdir().unwrap();
    own_arena(dir.path(), "spark-testing", "yard");
    let court = own_arena(dir.path(), "spark-testing-b", "court");
    let suite = dir.path().join("suite.ron");
    std::fs::write(&suite, SUITE).unwrap();

    let out = common::succeed(bin().args(["regress", "bless", "--suite"]).arg(&suite));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("blessed 12 episodes"), "{stdout}");
    let golden = dir.path().join("suite.golden.json");
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&golden).unwrap()).unwrap();
    let episodes = doc["episodes"].as_object().unwrap();
    assert_eq!(episodes.len(), 12);
    assert!(episodes.contains_key("court/spark-newborn/seed2"));
    assert!(episodes
        .keys()
        .all(|k| k.starts_with("yard/") || k.starts_with("court/")));

    // Checked from another folder: paths are relative to the suite file.
    let out = common::succeed(bin().current_dir(dir.path()).args([
        "regress",
        "check",
        "--suite",
        "suite.ron",
    ]));
    assert_eq!(
        String::from_utf8_lossy(&out.stdout).trim(),
        "12 episodes match"
    );
    let json = common::json_of(
        bin()
            .args(["regress", "check", "--json", "--suite"])
            .arg(&suite),
    );
    assert_eq!(json["episodes"], 12);
    assert_eq!(json["matching"], 12);
    assert_eq!(json["differences"].as_array().unwrap().len(), 0);

    // Move one obstacle of court: its episodes change, yard's do not.
    let moved = court.replacen(
        "Circle(center_px: (150.0, 150.0), radius_px: 14.0)",
        "Circle(center_px: (150.0, 150.0), radius_px: 24.0)",
        1,
    );
    assert_ne!(moved, court);
    std::fs::write(dir.path().join("arenas/court.ron"), moved).unwrap();
    let out = bin()
        .args(["regress", "check", "--suite"])
        .arg(&suite)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let stdout = String::from_utf8_lossy(&out.stdout);
    let header = stdout.lines().next().unwrap();
    assert_eq!(
        header.split_whitespace().collect::<Vec<_>>(),
        ["episode", "field", "expected", "got"]
    );
    assert!(!stdout.contains("yard/"), "{stdout}");
    assert!(stdout.contains("court/spark-newborn/seed1"), "{stdout}");
    // The count of differing episodes once: in the error line, not also under the table.
    assert!(!stdout.contains("episodes differ from"), "{stdout}");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("regression: "), "{stderr}");
    assert_eq!(
        stderr.matches("episodes differ from").count(),
        1,
        "{stderr}"
    );

    let out = bin()
        .args(["regress", "check", "--json", "--suite"])
        .arg(&suite)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let diffs = json["differences"].as_array().unwrap();
    assert!(!diffs.is_empty());
    assert!(diffs
        .iter()
        .all(|d| d["episode"].as_str().unwrap().starts_with("court/")));
    let failed: std::collections::BTreeSet<&str> = diffs
        .iter()
        .map(|d| d["episode"].as_str().unwrap())
        .collect();
    assert_eq!(
        json["matching"].as_u64().unwrap() as usize + failed.len(),
        12
    );
    // Each difference row says what it was and is.
    let row = diffs
        .iter()
        .find(|d| d["episode"] == "court/spark-newborn/seed1" && d["field"] == "ticks");
    let row = row.expect("court/spark-newborn/seed1's ticks changed");
    assert_ne!(row["expected"], row["got"]);
    assert_eq!(
        row["expected"],
        doc["episodes"]["court/spark-newborn/seed1"]["ticks"].to_string()
    );
}

#[test]
fn the_suite_runs_the_crates_own_golden_episodes() {
    // The same library code as tests/sim_golden.rs: a suite of those episodes gives its counts.
    let dir = tempfile::tempdir().unwrap();
    let suite = dir.path().join("own.ron");
    std::fs::write(
        &suite,
        format!(
            "(arenas: [{:?}], controllers: [(controller: \"basic\"), (controller: \"random\")], \
             seeds: [1, 2, 3], golden: \"out/own.json\")",
            common::arena("spark-testing.ron")
        ),
    )
    .unwrap();
    // bless makes the golden file's folder.
    common::succeed(bin().args(["regress", "bless", "--suite"]).arg(&suite));
    let blessed: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("out/own.json")).unwrap())
            .unwrap();
    let crate_golden: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/golden/collisions.json"
        ))
        .unwrap(),
    )
    .unwrap();
    let episodes = blessed["episodes"].as_object().unwrap();
    assert_eq!(episodes.len(), 6);
    for (key, counts) in episodes {
        assert_eq!(&crate_golden[key], counts, "{key}");
    }
}

#[test]
fn bad_suites_exit_2_naming_the_file_and_the_field() {
    let dir = tempfile::tempdir().unwrap();
    own_arena(dir.path(), "spark-testing", "yard");
    let suite = dir.path().join("bad.ron");
    let ok = r#"arenas: ["arenas/yard.ron"], controllers: [(controller: "basic")], seeds: [1]"#;
    for (body, field) in [
        (format!("({ok}, targets: 0)"), "targets"),
        (
            r#"(arenas: ["arenas/yard.ron"], controllers: [(controller: "basic")], seeds: [1, "2"])"#
                .to_string(),
            "seeds[1]",
        ),
        (
            r#"(arenas: ["arenas/none.ron"], controllers: [(controller: "basic")], seeds: [1])"#
                .to_string(),
            "arenas[0]",
        ),
        (
            r#"(arenas: ["arenas/yard.ron"], controllers: [(controller: "basic"), (controller: "nope")], seeds: [1])"#
                .to_string(),
            "controllers[1].controller",
        ),
        (
            r#"(arenas: ["arenas/yard.ron"], controllers: [(controller: "spark", brain: "missing.ron")], seeds: [1])"#
                .to_string(),
            "controllers[0].brain",
        ),
        (
            r#"(arenas: ["arenas/yard.ron"], controllers: [(controller: "random", context: false)], seeds: [1])"#
                .to_string(),
            "controllers[0].context",
        ),
        (
            r#"(arenas: ["arenas/yard.ron", "arenas/yard.ron"], controllers: [(controller: "basic")], seeds: [1])"#
                .to_string(),
            "arenas[1]",
        ),
        (
            r#"(arenas: ["arenas/yard.ron"], controllers: [(controller: "basic", brian: "b.ron")], seeds: [1])"#
                .to_string(),
            "controllers[0].brian",
        ),
        (format!("({ok})"), "golden"), // check before bless: no golden file yet
    ] {
        std::fs::write(&suite, &body).unwrap();
        let out = bin()
            .args(["regress", "check", "--suite"])
            .arg(&suite)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{body}: {stderr}");
        assert!(
            stderr.contains(&format!("bad.ron: {field}: ")),
            "{body}: {stderr}"
        );
    }
    // A suite file that cannot be read: "cannot read FILE: why", as for any other input.
    let none = dir.path().join("none.ron");
    for verb in ["bless", "check"] {
        let out = bin()
            .args(["regress", verb, "--suite"])
            .arg(&none)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2));
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(
            stderr.contains(&format!("cannot read {}: ", none.display())),
            "{stderr}"
        );
        assert!(!stderr.contains("(file)"), "{stderr}");
    }
}

/// Several differing entries of `collisions_per_target` make one row, its field saying in
/// words which entry it shows and how many differ.
#[test]
fn a_per_target_difference_says_how_many_entries_differ() {
    use spark_rover::experiment::suite::{differences, Counts};
    let counts = |per_target: Vec<u64>| Counts {
        ticks: 10,
        targets_found: 6,
        collisions: 3,
        contact_starts: 1,
        collisions_per_target: per_target,
    };
    let key = "court/basic/seed1".to_string();
    let golden = [(key.clone(), counts(vec![0, 0, 0, 0, 0, 0]))].into();
    let now = [(key.clone(), counts(vec![0, 0, 0, 0, 1, 2]))].into();
    let d = differences(&golden, &now);
    assert_eq!(d.len(), 1);
    assert_eq!(
        d[0].field,
        "collisions_per_target[4] (first of 2 entries that differ)"
    );
    let now = [(key, counts(vec![0, 0, 0, 0, 1, 0]))].into();
    assert_eq!(
        differences(&golden, &now)[0].field,
        "collisions_per_target[4]"
    );
}

#[test]
fn brains_and_params_through_the_library() {
    use spark_rover::control::{RepresentationParams, SparkParams};
    use spark_rover::experiment::suite::{bless_suite, check_suite, Suite};

    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(
        d.join("spark-params.ron"),
        spark_rover::ronfile::to_string(&SparkParams::default()).unwrap(),
    )
    .unwrap();
    std::fs::write(
        d.join("repr-params.ron"),
        spark_rover::ronfile::to_string(&RepresentationParams::default()).unwrap(),
    )
    .unwrap();
    // A learned SPARK brain, as a user saves one.
    common::succeed(
        bin()
            .args([
                "run",
                "--controller",
                "spark",
                "--targets",
                "5",
                "--seed",
                "3",
            ])
            .args([
                "--arena",
                &common::arena("spark-learning.ron"),
                "--save-brain",
            ])
            .arg(d.join("spark.ron")),
    );
    let suite = d.join("s.ron");
    std::fs::write(
        &suite,
        r#"(
            arenas: ["arenas/spark-testing.ron"],
            controllers: [
                (controller: "spark"),
                (controller: "spark", label: "spark-params", params: "spark-params.ron"),
                (controller: "spark", label: "spark-learned", brain: "spark.ron"),
                (controller: "spark", label: "spark-learned-learning", brain: "spark.ron", frozen: false),
                (controller: "representation", params: "repr-params.ron", context: false),
            ],
            seeds: [1, 2],
            targets: 3,
            max_ticks: 3000,
        )"#,
    )
    .unwrap();
    let blessed = bless_suite(&suite).unwrap();
    assert_eq!(blessed.episodes, 10);
    let check = check_suite(&suite).unwrap();
    assert!(check.passed(), "{check}");
    assert_eq!(check.to_string(), "10 episodes match");

    let s = Suite::load(&suite).unwrap();
    let counts = s.run(&suite, d).unwrap();
    // The default constants written out are the defaults.
    for seed in [1, 2] {
        assert_eq!(
            counts[&format!("spark-testing/spark/seed{seed}")],
            counts[&format!("spark-testing/spark-params/seed{seed}")]
        );
    }
    // A learned brain drives differently from a newborn one, and learning on differs from frozen
    // somewhere.
    assert!(
        (1..=2).any(|seed| counts[&format!("spark-testing/spark/seed{seed}")]
            != counts[&format!("spark-testing/spark-learned/seed{seed}")])
    );
    assert!((1..=2).any(
        |seed| counts[&format!("spark-testing/spark-learned/seed{seed}")]
            != counts[&format!("spark-testing/spark-learned-learning/seed{seed}")]
    ));

    // A changed golden count is a difference with both values.
    let golden = d.join("s.golden.json");
    let mut doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&golden).unwrap()).unwrap();
    let key = "spark-testing/representation/seed2";
    let ticks = doc["episodes"][key]["ticks"].as_u64().unwrap();
    doc["episodes"][key]["ticks"] = (ticks + 7).into();
    std::fs::write(&golden, doc.to_string()).unwrap();
    let check = check_suite(&suite).unwrap();
    assert!(!check.passed());
    assert_eq!(check.failed_episodes(), [key]);
    assert_eq!(check.matching, 9);
    assert_eq!(check.differences.len(), 1);
    let d0 = &check.differences[0];
    assert_eq!(
        (d0.field.as_str(), d0.expected.clone(), d0.got.clone()),
        ("ticks", (ticks + 7).to_string(), ticks.to_string())
    );
    // The table, then (once, as the CLI's error line) the count.
    let text = check.to_string();
    assert!(text.starts_with("episode"), "{text}");
    assert!(!text.contains("episodes differ"), "{text}");
    assert_eq!(
        check.summary(),
        format!("1 of 10 episodes differ from {}", golden.display())
    );
}
