//! The shipped Foxglove layout against real recordings, read as the viewers read them (issue
//! 15): every message decoded through the schema embedded in its file, the JSON schemas parsed
//! with the viewers' rules, every panel's topic present and every plot path giving a number in
//! every message, every frame in the transform tree, and 20 seeks each showing the whole
//! arena. See `tests/viewer/mod.rs` for what is checked and how.
//!
//! `cargo test --release --test record_layout -- --nocapture` prints the check's findings.
//! Any recording can be checked the same way:
//! `VIEWER_CHECK='FILE.mcap ARENA.ron CONTROLLER' cargo test --release --test record_layout -- --ignored --nocapture`.

mod common;
mod viewer;

use std::path::Path;

use spark_rover::record::{synthetic, topics, McapRecorder};
use spark_rover::sim::Arena;
use viewer::{check, parse_json_schema, ExpectedScene};

const LAYOUT: &str = include_str!("../assets/foxglove-layout.json");

fn layout() -> serde_json::Value {
    serde_json::from_str(LAYOUT).unwrap()
}

/// The layout's panels that do not apply to `controller` (their titles say so).
fn excepted(controller: &str) -> &'static [&'static str] {
    match controller {
        "basic" | "random" => &["Image!pattern"],
        "representation" => &["Plot!modulation"],
        "random-motor" => &["Image!pattern", "Plot!modulation"],
        _ => &[],
    }
}

/// Runs the check and prints its findings; fails listing every problem.
fn assert_viewer_shows_all(path: &Path, expected: &ExpectedScene, controller: &str) {
    let report = check(
        path,
        &layout(),
        expected,
        excepted(controller),
        controller,
        20,
    );
    for line in &report.lines {
        eprintln!("{line}");
    }
    assert!(
        report.problems.is_empty(),
        "{}: the viewer would not show everything:\n{}",
        path.display(),
        report.problems.join("\n")
    );
}

#[test]
fn the_layout_refers_to_recorded_topics_and_scalars() {
    let layout = layout();
    let panels = layout["configById"].as_object().unwrap();
    let frame = synthetic::frame(1);
    let mut plotted = 0;
    for (id, config) in panels {
        if let Some(t) = config["topics"].as_object() {
            for topic in t.keys() {
                assert!(topics::ALL.contains(&topic.as_str()), "{id}: {topic}");
            }
        }
        if let Some(paths) = config["paths"].as_array() {
            for p in paths {
                let value = p["value"].as_str().unwrap();
                let field = value
                    .strip_prefix(&format!("{}.", topics::SCALARS))
                    .unwrap_or_else(|| panic!("{id}: {value}"));
                assert!(frame.scalars.contains_key(field), "{id}: {field}");
                plotted += 1;
            }
        }
    }
    assert_eq!(plotted, 5);
    assert_eq!(
        panels["Image!pattern"]["imageMode"]["imageTopic"],
        topics::PATTERN
    );
    assert_eq!(panels["RosOut!events"]["topicToRender"], topics::EVENTS);
    assert_eq!(panels["3D!arena"]["followTf"], "rover");
}

#[test]
fn the_viewers_schema_rules_reject_what_they_reject() {
    let parse = |s: &str| parse_json_schema(&serde_json::from_str(s).unwrap(), "T");
    // Issue 15's first problem: an object with only `additionalProperties`.
    let only_additional = r#"{"type":"object","properties":{"sensors":{"type":"object","additionalProperties":{"type":"number"}}}}"#;
    assert_eq!(
        parse(only_additional).unwrap_err(),
        "Cannot convert undefined or null to object"
    );
    assert!(parse(r#"{"type":"object","properties":{"x":{"type":["number","null"]}}}"#).is_err());
    assert!(parse(r#"{"type":"array"}"#).is_err());
    let ok = parse(
        r#"{"type":"object","properties":{"a":{"type":"number"},"b":{"type":"object","properties":{"c":{"type":"integer"}}},"d":{"type":"array","items":{"type":"string"}}}}"#,
    )
    .unwrap();
    assert_eq!(ok["T"].len(), 3);
    assert_eq!(ok["T.b"][0].kind, "float64");
}

fn synthetic_expected() -> ExpectedScene {
    let scene = synthetic::scene();
    ExpectedScene {
        walls: scene.walls.len(),
        obstacles: scene.obstacles.len(),
        targets: scene.targets.iter().map(|t| t.number).collect(),
    }
}

#[test]
fn a_synthetic_recording_shows_every_panel_at_any_seek() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("synthetic.mcap");
    let mut recorder = McapRecorder::create(
        &path,
        false,
        &common::synthetic_metadata(),
        &synthetic::scene(),
    )
    .unwrap();
    for tick in 0..1000 {
        recorder.record(&synthetic::frame(tick)).unwrap();
    }
    recorder.finish().unwrap();
    assert_viewer_shows_all(&path, &synthetic_expected(), "synthetic");
}

/// `run` on the testing arena with `controller`, recorded (extra arguments after).
fn record_run(dir: &Path, name: &str, controller: &str, extra: &[&str]) -> std::path::PathBuf {
    let path = dir.join(name);
    common::succeed(
        common::bin()
            .args([
                "run",
                "--arena",
                &common::arena("spark-testing.ron"),
                "--controller",
                controller,
                "--seed",
                "1",
                "--targets",
                "5",
                "--record",
                path.to_str().unwrap(),
            ])
            .args(extra),
    );
    path
}

#[test]
fn spark_basic_random_and_sampled_recordings_show_every_panel_at_any_seek() {
    let dir = tempfile::tempdir().unwrap();
    let arena = Arena::load(common::arena("spark-testing.ron")).unwrap();
    let expected = ExpectedScene::of_arena(&arena);
    for (name, controller, extra) in [
        ("spark.mcap", "spark", &[][..]),
        ("basic.mcap", "basic", &[][..]),
        ("random.mcap", "random", &[][..]),
        ("spark-every10.mcap", "spark", &["--record-every", "10"][..]),
    ] {
        let path = record_run(dir.path(), name, controller, extra);
        assert_viewer_shows_all(&path, &expected, controller);
    }
}

/// Every recording in `dir`, each checked against the shipped arena its metadata names.
fn assert_every_recording_in_shows_all(dir: &Path) -> usize {
    let mut files: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "mcap"))
        .collect();
    files.sort();
    for path in &files {
        let metadata = viewer::metadata(path);
        let arena = Arena::load(common::arena(&format!("{}.ron", metadata["arena"]))).unwrap();
        assert_viewer_shows_all(
            path,
            &ExpectedScene::of_arena(&arena),
            &metadata["controller"],
        );
    }
    files.len()
}

#[test]
fn experiment_recordings_show_every_panel_at_any_seek() {
    let dir = tempfile::tempdir().unwrap();
    let spark = dir.path().join("spark");
    common::succeed(
        common::bin()
            .args(["experiment", "spark", "--seed", "2", "--json"])
            .args(common::short_spark_protocol())
            .args(["--record-dir", spark.to_str().unwrap()]),
    );
    // The learning run (every 100th tick), the periodic and final tests of spark, basic, random.
    assert!(assert_every_recording_in_shows_all(&spark) >= 4);
    let representation = dir.path().join("representation");
    common::succeed(common::bin().args([
        "experiment",
        "representation",
        "--seed",
        "3",
        "--cycles",
        "20",
        "--test-cycles",
        "3",
        "--basin-res",
        "5",
        "--json",
        "--record-dir",
        representation.to_str().unwrap(),
    ]));
    assert!(assert_every_recording_in_shows_all(&representation) >= 7);
}

#[test]
#[ignore = "checks the files named in VIEWER_CHECK"]
fn the_recordings_named_in_viewer_check_show_every_panel_at_any_seek() {
    let spec = std::env::var("VIEWER_CHECK").expect("VIEWER_CHECK='FILE ARENA CONTROLLER;…'");
    let mut failed = Vec::new();
    for entry in spec.split(';').filter(|e| !e.trim().is_empty()) {
        let [file, arena, controller] = entry.split_whitespace().collect::<Vec<_>>()[..] else {
            panic!("{entry}: want FILE ARENA CONTROLLER");
        };
        let arena = Arena::load(arena).unwrap();
        let report = check(
            Path::new(file),
            &layout(),
            &ExpectedScene::of_arena(&arena),
            excepted(controller),
            controller,
            20,
        );
        for line in report.lines.iter().chain(&report.problems) {
            eprintln!("{line}");
        }
        if !report.problems.is_empty() {
            failed.push(format!("{file}: {} problems", report.problems.len()));
        }
    }
    assert!(failed.is_empty(), "{}", failed.join("\n"));
}
