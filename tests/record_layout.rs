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

use spark_rover::record::layout::{LayoutSpec, Viewer};
use spark_rover::record::{synthetic, topics, McapRecorder};
use spark_rover::sim::Arena;
use viewer::{check, parse_json_schema, ExpectedScene};

const LAYOUT: &str = include_str!("../assets/foxglove-layout.json");

fn layout() -> serde_json::Value {
    serde_json::from_str(LAYOUT).unwrap()
}

/// The layout of each viewer, as `spark-rover layout --viewer V` prints it.
fn layouts() -> Vec<(Viewer, serde_json::Value)> {
    Viewer::ALL
        .map(|v| {
            (
                v,
                serde_json::from_str(&LayoutSpec::default().json(v)).unwrap(),
            )
        })
        .into()
}

/// The layout's panels that do not apply to `controller` (their titles say so). The pattern
/// panel of a controller without a pattern shows the caption saying so (one image).
fn excepted(controller: &str) -> &'static [&'static str] {
    match controller {
        "basic" | "random" => &["3D!arena /perception/grid"],
        "representation" => &["Plot!modulation"],
        "random-motor" => &["3D!arena /perception/grid", "Plot!modulation"],
        _ => &[],
    }
}

/// Runs the check with each viewer's layout and prints its findings; fails listing every
/// problem.
fn assert_viewer_shows_all(path: &Path, expected: &ExpectedScene, controller: &str) {
    for (viewer, layout) in layouts() {
        let report = check(
            path,
            &layout,
            expected,
            excepted(controller),
            controller,
            20,
        );
        if viewer == Viewer::Foxglove {
            for line in &report.lines {
                eprintln!("{line}");
            }
        }
        assert!(
            report.problems.is_empty(),
            "{}: {} would not show everything:\n{}",
            path.display(),
            viewer.as_str(),
            report.problems.join("\n")
        );
    }
}

#[test]
fn the_layout_refers_to_recorded_topics_and_scalars() {
    for (_, layout) in layouts() {
        refers_to_recorded_topics_and_scalars(&layout);
    }
}

fn refers_to_recorded_topics_and_scalars(layout: &serde_json::Value) {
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
    let pattern = panels
        .get("ImageViewPanel!pattern")
        .map(|p| &p["cameraTopic"])
        .or_else(|| {
            panels
                .get("Image!pattern")
                .map(|p| &p["imageMode"]["imageTopic"])
        });
    assert_eq!(pattern.unwrap(), topics::PATTERN);
    assert_eq!(panels["RosOut!events"]["topicToRender"], topics::EVENTS);
    // North up: the view is fixed on the world frame, it does not follow the rover.
    assert_eq!(panels["3D!arena"]["followTf"], "world");
    assert_eq!(panels["3D!arena"]["followMode"], "follow-pose");
    assert_eq!(panels["3D!arena"]["topics"][topics::GRID]["visible"], true);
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

/// The schemas the recorder wrote before issue 15.
const OLD_READINGS_SCHEMA: &str = r#"{"title":"spark_rover.SensorReadings","type":"object","properties":{"tick":{"type":"integer"},"time_s":{"type":"number"},"sensors":{"type":"object","additionalProperties":{"type":"object","properties":{"raw_px":{"type":"number"},"scaled":{"type":"number"}}}}}}"#;
const OLD_SCALARS_SCHEMA: &str = r#"{"title":"spark_rover.ControllerScalars","type":"object","properties":{"tick":{"type":"integer"},"time_s":{"type":"number"}},"additionalProperties":{"type":["number","null"]}}"#;

/// A copy of the MCAP file `src` at `dst`: each channel's schema data replaced where
/// `schema_of(topic)` gives one, each message passed through `edit(topic, index on its topic,
/// data)` (`None` drops it).
fn rewrite(
    src: &Path,
    dst: &Path,
    schema_of: impl Fn(&str) -> Option<&'static str>,
    mut edit: impl FnMut(&str, usize, Vec<u8>) -> Option<Vec<u8>>,
) {
    let data = std::fs::read(src).unwrap();
    let file = std::io::BufWriter::new(std::fs::File::create(dst).unwrap());
    let mut out = mcap::Writer::new(file).unwrap();
    let mut channels = std::collections::BTreeMap::new();
    let mut counts = std::collections::BTreeMap::<String, usize>::new();
    for m in mcap::MessageStream::new(&data).unwrap() {
        let m = m.unwrap();
        let ch = m.channel.clone();
        let id = *channels.entry(ch.id).or_insert_with(|| {
            let s = ch.schema.as_ref().unwrap();
            let bytes = schema_of(&ch.topic).map_or(s.data.to_vec(), |t| t.as_bytes().to_vec());
            let schema = out.add_schema(&s.name, &s.encoding, &bytes).unwrap();
            out.add_channel(schema, &ch.topic, &ch.message_encoding, &ch.metadata)
                .unwrap()
        });
        let n = counts.entry(ch.topic.clone()).or_default();
        let index = *n;
        *n += 1;
        if let Some(bytes) = edit(&ch.topic, index, m.data.into_owned()) {
            let header = mcap::records::MessageHeader {
                channel_id: id,
                sequence: m.sequence,
                log_time: m.log_time,
                publish_time: m.publish_time,
            };
            out.write_to_known_channel(&header, &bytes).unwrap();
        }
    }
    out.finish().unwrap();
}

/// Issue 15's five problems, put back one at a time into a good recording: the check reports
/// each.
#[test]
fn the_check_fails_on_each_of_issue_15s_problems() {
    use foxglove::messages::{RawImage, SceneUpdate};
    use foxglove::{Decode, Encode};

    let dir = tempfile::tempdir().unwrap();
    let good = record_run(dir.path(), "basic.mcap", "basic", &[]);
    let spark = record_run(dir.path(), "spark.mcap", "spark", &[]);
    let arena = Arena::load(common::arena("spark-testing.ron")).unwrap();
    let expected = ExpectedScene::of_arena(&arena);
    let problems = |path: &Path, layout: &serde_json::Value, controller: &str| {
        check(
            path,
            layout,
            &expected,
            excepted(controller),
            controller,
            20,
        )
        .problems
        .join("\n")
    };
    assert_eq!(problems(&good, &layout(), "basic"), "");
    let bad = dir.path().join("bad.mcap");
    let keep = |_: &str, _: usize, d: Vec<u8>| Some(d);

    // 1. The readings' schema without `properties` for the sensors: the viewers drop the topic.
    let old_readings = |t: &str| (t == topics::READINGS).then_some(OLD_READINGS_SCHEMA);
    rewrite(&good, &bad, old_readings, keep);
    let found = problems(&bad, &layout(), "basic");
    assert!(
        found.contains(
            "Error in topic /sensors/readings: Cannot convert undefined or null to object"
        ),
        "{found}"
    );

    // 2. The scalars undeclared, and the layout's old `.RF`, `.DRF`.
    let old_scalars = |t: &str| (t == topics::SCALARS).then_some(OLD_SCALARS_SCHEMA);
    rewrite(&good, &bad, old_scalars, keep);
    let found = problems(&bad, &layout(), "basic");
    assert!(
        found.contains("/controller/scalars.rf is not declared in the topic's schema"),
        "{found}"
    );
    let old_layout: serde_json::Value = serde_json::from_str(
        &LAYOUT
            .replace("/controller/scalars.rf\"", "/controller/scalars.RF\"")
            .replace("/controller/scalars.drf\"", "/controller/scalars.DRF\""),
    )
    .unwrap();
    let found = problems(&good, &old_layout, "basic");
    assert!(
        found.contains("/controller/scalars.RF gives a value in 0 of"),
        "{found}"
    );

    // 3. `/arena` updates holding only the targets: seeks lose the floor, walls and obstacles.
    rewrite(
        &good,
        &bad,
        |_| None,
        |topic, i, d| {
            if topic != topics::ARENA || i == 0 {
                return Some(d);
            }
            let mut update = SceneUpdate::decode(&d[..]).unwrap();
            update.entities.retain(|e| e.id.starts_with("target/"));
            let mut out = Vec::new();
            update.encode(&mut out).unwrap();
            Some(out)
        },
    );
    let found = problems(&bad, &layout(), "basic");
    assert!(
        found.contains("/arena lacks [\"floor\", \"walls\""),
        "{found}"
    );

    // 4. The pattern in a frame of no tree; a one-point first trajectory.
    rewrite(
        &spark,
        &bad,
        |_| None,
        |topic, i, d| {
            let mut out = Vec::new();
            if topic == topics::PATTERN {
                let mut image = RawImage::decode(&d[..]).unwrap();
                image.frame_id = "pattern".into();
                image.encode(&mut out).unwrap();
            } else if topic == topics::TRAJECTORY && i == 0 {
                let mut update = SceneUpdate::decode(&d[..]).unwrap();
                update.entities[0].lines[0].points.truncate(1);
                update.encode(&mut out).unwrap();
            } else {
                return Some(d);
            }
            Some(out)
        },
    );
    let found = problems(&bad, &layout(), "spark");
    assert!(
        found.contains("frame pattern (used by /perception/pattern) is in no transform tree"),
        "{found}"
    );
    assert!(
        found.contains("the first /rover/trajectory has 1 point(s)"),
        "{found}"
    );

    // 5. No modulation in a baseline's scalars.
    rewrite(
        &good,
        &bad,
        |_| None,
        |topic, _, d| {
            if topic != topics::SCALARS {
                return Some(d);
            }
            let mut doc: serde_json::Value = serde_json::from_slice(&d).unwrap();
            doc.as_object_mut().unwrap().remove("k_o");
            Some(serde_json::to_vec(&doc).unwrap())
        },
    );
    let found = problems(&bad, &layout(), "basic");
    assert!(
        found.contains("/controller/scalars.k_o gives a value in 0 of"),
        "{found}"
    );
}

#[test]
fn layout_prints_the_shipped_layout_from_any_folder_and_writes_it_under_the_output_rules() {
    let dir = tempfile::tempdir().unwrap();
    let shipped = std::fs::read(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/assets/foxglove-layout.json"
    ))
    .unwrap();
    // From a folder without the checkout's assets, as after `cargo install`.
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_spark-rover"))
        .arg("layout")
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert!(out.status.success());
    assert_eq!(out.stdout, shipped);
    let file = dir.path().join("l.json");
    let write = |force: bool| {
        let mut cmd = std::process::Command::new(env!("CARGO_BIN_EXE_spark-rover"));
        cmd.arg("layout")
            .arg("--out")
            .arg(&file)
            .current_dir(dir.path());
        if force {
            cmd.arg("--force");
        }
        cmd.output().unwrap()
    };
    assert!(write(false).status.success());
    assert_eq!(std::fs::read(&file).unwrap(), shipped);
    assert_eq!(
        write(false).status.code(),
        Some(2),
        "an existing --out without --force"
    );
    assert!(write(true).status.success());
    // Lichtblick's: its own panel types and title key, from the same definition.
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_spark-rover"))
        .args(["layout", "--viewer", "lichtblick"])
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert!(out.status.success());
    assert_eq!(
        String::from_utf8(out.stdout).unwrap(),
        LayoutSpec::default().json(Viewer::Lichtblick)
    );
}

/// A run that modulates another set of behaviours (`--behaviours`): its recording declares each
/// behaviour's weight series in the schema and names the set in its metadata, and the layout
/// `spark-rover layout --behaviours` prints for that set shows every panel, the modulation
/// plot's series for all four behaviours included, in each viewer.
#[test]
fn a_recording_of_another_behaviour_set_shows_every_series_of_its_layout() {
    let set = "optomotor,avoidance,phonotaxis,anti-phonotaxis";
    let dir = tempfile::tempdir().unwrap();
    let arena = Arena::load(common::arena("spark-testing.ron")).unwrap();
    let expected = ExpectedScene::of_arena(&arena);
    for controller in ["spark", "basic", "random"] {
        let path = record_run(
            dir.path(),
            &format!("{controller}.mcap"),
            controller,
            &["--behaviours", set],
        );
        assert_eq!(
            viewer::metadata(&path)
                .get("param.behaviours")
                .map(String::as_str),
            Some(set),
            "{controller}"
        );
        for viewer in ["foxglove", "lichtblick"] {
            let out = common::succeed(common::bin().args([
                "layout",
                "--viewer",
                viewer,
                "--behaviours",
                set,
            ]));
            let layout: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
            let paths = layout["configById"]["Plot!modulation"]["paths"].to_string();
            assert!(paths.contains("k_anti_phonotaxis"), "{paths}");
            let report = check(
                &path,
                &layout,
                &expected,
                excepted(controller),
                controller,
                20,
            );
            assert!(
                report.problems.is_empty(),
                "{controller} in {viewer}:\n{}",
                report.problems.join("\n")
            );
        }
    }
    // The chapter's set adds no metadata (its recordings' bytes are unchanged).
    let path = record_run(dir.path(), "chapter.mcap", "spark", &[]);
    assert!(!viewer::metadata(&path).contains_key("param.behaviours"));
}
