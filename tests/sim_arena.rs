//! Arena parsing and validation errors; the shipped arenas load; CLI bad input exits 2.

use spark_rover::sim::{Arena, ArenaError};
use spark_rover::Error;

const GOOD: &str = r#"(
    size_px: (300.0, 300.0),
    obstacles: [
        (shape: Circle(center_px: (150.0, 150.0), radius_px: 20.0), attribute: 1),
    ],
    targets: [(number: 1, position_px: (250.0, 250.0))],
    rover: (position_px: (40.0, 40.0)),
    target_rule: NumberedSequence,
)"#;

#[test]
fn a_good_arena_parses() {
    let a = Arena::from_ron_str(GOOD, "good").unwrap();
    assert_eq!(a.name, "good");
    assert_eq!(a.sensors.preset, "spark");
}

#[test]
fn unknown_field_is_a_located_parse_error() {
    let text = GOOD.replace("attribute: 1)", "attribute: 1, colour: 3)");
    let err = Arena::from_ron_str(&text, "bad.ron").unwrap_err();
    match &err {
        ArenaError::Parse {
            file,
            line,
            column,
            message,
        } => {
            assert_eq!(file, "bad.ron");
            assert_eq!(*line, 4, "{err}");
            assert!(*column > 1);
            assert!(message.contains("colour"), "{message}");
        }
        other => panic!("expected a parse error, got {other:?}"),
    }
    let shown = err.to_string();
    assert!(shown.starts_with("bad.ron:4:"), "{shown}");
    assert_eq!(Error::from(err).exit_code(), 2);
}

#[test]
fn bad_value_type_is_a_located_parse_error() {
    let text = GOOD.replace("radius_px: 20.0", "radius_px: \"big\"");
    let err = Arena::from_ron_str(&text, "bad.ron").unwrap_err();
    assert!(matches!(err, ArenaError::Parse { line: 4, .. }), "{err}");
    let text = GOOD.replace("NumberedSequence", "Sometimes");
    let err = Arena::from_ron_str(&text, "bad.ron").unwrap_err();
    assert!(matches!(err, ArenaError::Parse { line: 8, .. }), "{err}");
    assert!(err.to_string().contains("Sometimes"), "{err}");
}

#[test]
fn malformed_ron_is_a_located_parse_error() {
    let text = GOOD.replace("(number: 1,", "(number: 1");
    let err = Arena::from_ron_str(&text, "bad.ron").unwrap_err();
    assert!(matches!(err, ArenaError::Parse { line: 6, .. }), "{err}");
}

#[test]
fn every_problem_is_listed() {
    let text = r#"(
        size_px: (300.0, -300.0),
        obstacles: [
            (shape: Circle(center_px: (150.0, 150.0), radius_px: 20.0), attribute: 1),
            (shape: Rect(center_px: (50.0, 50.0), half_extents_px: (-1.0, 5.0)), attribute: 2),
            (shape: Polygon(points_px: [(0.0, 0.0), (10.0, 10.0), (10.0, 0.0), (0.0, 10.0)]), attribute: 3),
        ],
        targets: [
            (number: 1, position_px: (150.0, 150.0)),
            (number: 1, position_px: (400.0, 100.0)),
            (number: 2, position_px: (NaN, 100.0), reach_radius_px: -2.0),
        ],
        rover: (position_px: (150.0, 160.0), radius_px: 5.0),
        target_rule: NumberedSequence,
        sensors: (preset: "sparky"),
    )"#;
    let err = Arena::from_ron_str(text, "bad.ron").unwrap_err();
    let ArenaError::Invalid { problems, .. } = &err else {
        panic!("expected Invalid, got {err:?}");
    };
    let all = problems.join("\n");
    for needle in [
        "size_px",
        "half_extents_px",
        "convex",
        "duplicate target number 1",
        "position_px must be finite",
        "reach_radius_px",
        "sparky",
    ] {
        assert!(all.contains(needle), "missing {needle:?} in:\n{all}");
    }
    // With a negative size, "outside the arena" cannot be judged; fix the size and the
    // placement problems show up.
    let text = text.replace("(300.0, -300.0)", "(300.0, 300.0)");
    let err = Arena::from_ron_str(&text, "bad.ron").unwrap_err();
    let all = err.to_string();
    for needle in [
        "targets[0] (number 1): position_px (150.0, 150.0) is inside a wall or obstacle",
        "targets[1] (number 1): position_px (400.0, 100.0) is outside the arena",
        "rover.position_px (150.0, 160.0) (radius 5) overlaps a wall or obstacle",
    ] {
        assert!(all.contains(needle), "missing {needle:?} in:\n{all}");
    }
    assert_eq!(Error::from(err).exit_code(), 2);
}

#[test]
fn missing_file_is_an_error() {
    let err = Arena::load("/nonexistent/arena.ron").unwrap_err();
    assert!(matches!(err, ArenaError::Read { .. }));
    assert_eq!(Error::from(err).exit_code(), 2);
}

#[test]
fn shipped_arenas_load() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/arenas");
    for name in [
        "representation-learning",
        "representation-unknown",
        "spark-learning",
        "spark-testing",
    ] {
        let a = Arena::load(format!("{dir}/{name}.ron")).unwrap();
        assert_eq!(a.name, name);
        assert_eq!(a.size_px, (300.0, 300.0));
    }
    let t = Arena::load(format!("{dir}/spark-testing.ron")).unwrap();
    assert!(t.targets.len() >= 10);
}

mod cli {
    use std::process::Command;

    fn bin() -> Command {
        Command::new(env!("CARGO_BIN_EXE_spark-rover"))
    }
    const TESTING: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/arenas/spark-testing.ron");

    #[test]
    fn bad_input_exits_2() {
        let out = bin()
            .args(["run", "--arena", TESTING, "--controller", "nope"])
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2));
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("basic") && err.contains("random"), "{err}");

        let out = bin()
            .args(["run", "--arena", "/nonexistent.ron"])
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2));

        let out = bin()
            .args([
                "run",
                "--arena",
                TESTING,
                "--trace",
                "/nonexistent/dir/t.jsonl",
            ])
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2));
    }

    #[test]
    fn basic_finds_ten_targets_and_repeats_itself() {
        let run = || {
            bin()
                .args([
                    "run",
                    "--arena",
                    TESTING,
                    "--controller",
                    "basic",
                    "--targets",
                    "10",
                    "--seed",
                    "3",
                    "--json",
                ])
                .output()
                .unwrap()
        };
        let a = run();
        assert!(a.status.success());
        let v: serde_json::Value = serde_json::from_slice(&a.stdout).unwrap();
        assert_eq!(v["targets_found"], 10);
        for key in [
            "arena",
            "controller",
            "seed",
            "ticks",
            "collisions",
            "actions_per_target",
            "collisions_per_target",
        ] {
            assert!(v.get(key).is_some(), "missing {key}");
        }
        assert_eq!(a.stdout, run().stdout);
    }
}

/// docs/trace.md names every field of every controller's `--trace` rows (its schema): a
/// field added to the trace or the telemetry without a line there fails here.
#[test]
fn the_trace_schema_doc_names_every_trace_field() {
    use spark_rover::control::{controller_by_name, Episode, EpisodeLimits, TraceWriter};
    use spark_rover::sim::World;
    let doc =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/trace.md")).unwrap();
    let dir = tempfile::tempdir().unwrap();
    for (arena, controllers) in [
        ("spark-testing", &["basic", "random", "spark"][..]),
        ("representation-learning", &["representation"][..]),
    ] {
        let arena =
            Arena::load(format!("{}/arenas/{arena}.ron", env!("CARGO_MANIFEST_DIR"))).unwrap();
        for name in controllers {
            let path = dir.path().join(format!("{name}.jsonl"));
            let mut trace = TraceWriter::create(&path).unwrap();
            let mut world = World::new(&arena, 1).unwrap();
            let mut c = controller_by_name(name, 1).unwrap();
            Episode::run(
                &mut world,
                c.as_mut(),
                EpisodeLimits::targets(3),
                &mut trace,
            )
            .unwrap();
            let mut fields = std::collections::BTreeSet::new();
            for line in std::fs::read_to_string(&path).unwrap().lines() {
                let row: serde_json::Map<String, serde_json::Value> =
                    serde_json::from_str(line).unwrap();
                fields.extend(row.keys().cloned());
            }
            assert!(fields.contains("tick") && fields.contains("collisions_total"));
            if *name != "basic" && *name != "random" {
                assert!(
                    fields.contains("pattern_code") && fields.contains("rf"),
                    "{name}"
                );
            }
            for f in fields {
                let role = ["front", "left", "right", "back"]
                    .iter()
                    .find_map(|r| f.strip_prefix(&format!("{r}_")).map(|rest| (*r, rest)));
                let named = match role {
                    Some((r, rest)) => {
                        doc.contains(&format!("`<role>_{rest}`")) && doc.contains(&format!("`{r}`"))
                    }
                    None => doc.contains(&format!("`{f}`")),
                };
                assert!(
                    named,
                    "docs/trace.md does not name {name}'s trace field {f}"
                );
            }
        }
    }
}
