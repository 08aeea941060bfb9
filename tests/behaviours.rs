//! Behaviour sets by name: `experiment spark --behaviours`, a brain that records its set,
//! `run --behaviours`, one modulation series per behaviour in the trace.

mod common;

use common::{bin, run_in_testing, stderr, succeed, tiny_spark};

const FOUR: &str = "optomotor,avoidance,phonotaxis,wander";

fn learned_brain(dir: &std::path::Path, set: &str) -> std::path::PathBuf {
    let brain = dir.join("b.ron");
    succeed(
        bin()
            .args(tiny_spark())
            .args(["--behaviours", set, "--json", "--save-brain"])
            .arg(&brain),
    );
    brain
}

#[test]
fn a_brain_records_its_set_and_refuses_another_naming_both() {
    let dir = tempfile::tempdir().unwrap();
    let brain = learned_brain(dir.path(), FOUR);
    let text = std::fs::read_to_string(&brain).unwrap();
    assert!(
        text.contains("behaviour_set:") && text.contains("\"wander\""),
        "{text}"
    );
    // Run with its own set (implied), and a trace with one series per behaviour.
    let trace = dir.path().join("t.jsonl");
    succeed(
        run_in_testing("spark")
            .args(["--ticks", "20", "--frozen", "--load-brain"])
            .arg(&brain)
            .arg("--trace")
            .arg(&trace),
    );
    let first = std::fs::read_to_string(&trace).unwrap();
    let line: serde_json::Value = serde_json::from_str(first.lines().next().unwrap()).unwrap();
    for k in ["k_o", "k_a", "k_p", "k_wander"] {
        assert!(line.get(k).is_some(), "{k} missing: {line}");
    }
    // Another set: exit 2, naming both.
    for cmd in [
        run_in_testing("spark")
            .args([
                "--ticks",
                "5",
                "--behaviours",
                "optomotor,avoidance,phonotaxis",
            ])
            .arg("--load-brain")
            .arg(&brain)
            .output()
            .unwrap(),
        bin()
            .args(tiny_spark())
            .args(["--behaviours", "optomotor,avoidance,phonotaxis"])
            .arg("--load-brain")
            .arg(&brain)
            .output()
            .unwrap(),
    ] {
        let e = stderr(&cmd);
        assert_eq!(cmd.status.code(), Some(2), "{e}");
        assert!(e.contains(FOUR), "{e}");
        assert!(
            e.contains("cannot run with optomotor,avoidance,phonotaxis"),
            "{e}"
        );
    }
}

#[test]
fn unknown_or_repeated_behaviours_are_bad_input() {
    for set in ["optomotor,swim", "optomotor,optomotor", ""] {
        let out = bin()
            .args(tiny_spark())
            .args(["--behaviours", set])
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{set}: {}", stderr(&out));
    }
    let out = run_in_testing("basic")
        .args(["--ticks", "5", "--behaviours", "optomotor,swim"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains("\"swim\""), "{}", stderr(&out));
    for set in ["optomotor,swim", "optomotor,optomotor", ""] {
        let out = bin()
            .args(["layout", "--behaviours", set])
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "layout {set}: {}", stderr(&out));
        assert!(out.stdout.is_empty(), "layout {set}: no layout printed");
    }
}

#[test]
fn basic_and_random_run_any_set() {
    for c in ["basic", "random"] {
        let dir = tempfile::tempdir().unwrap();
        let trace = dir.path().join("t.jsonl");
        succeed(
            run_in_testing(c)
                .args([
                    "--ticks",
                    "10",
                    "--behaviours",
                    "phonotaxis,anti-phonotaxis",
                ])
                .arg("--trace")
                .arg(&trace),
        );
        let text = std::fs::read_to_string(&trace).unwrap();
        let line: serde_json::Value = serde_json::from_str(text.lines().next().unwrap()).unwrap();
        assert!(line.get("k_p").is_some() && line.get("k_anti_phonotaxis").is_some());
        assert!(line.get("k_o").is_none(), "{line}");
        if c == "basic" {
            assert_eq!(line["k_p"], 0.5);
        }
    }
}

/// A recording of a run with another set names it (`param.behaviours`, the loaded brain's set
/// when none is given), and `inspect` says which layout shows its series; the chapter's set
/// adds nothing.
#[test]
fn a_recording_names_its_set_and_inspect_the_layout_for_it() {
    let dir = tempfile::tempdir().unwrap();
    let brain = learned_brain(dir.path(), FOUR);
    let rec = dir.path().join("r.mcap");
    succeed(
        run_in_testing("spark")
            .args(["--ticks", "20", "--frozen", "--load-brain"])
            .arg(&brain)
            .arg("--record")
            .arg(&rec),
    );
    let out = succeed(bin().arg("inspect").arg(&rec));
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        text.contains(&format!("param.behaviours = {FOUR}")),
        "{text}"
    );
    assert!(
        text.contains(&format!(
            "layout:      spark-rover layout --behaviours {FOUR}"
        )),
        "{text}"
    );
    // experiment spark's recordings too.
    let recs = dir.path().join("recs");
    succeed(
        bin()
            .args(tiny_spark())
            .args(["--behaviours", FOUR, "--json", "--record-dir"])
            .arg(&recs),
    );
    let mut n = 0;
    for e in std::fs::read_dir(&recs).unwrap() {
        let path = e.unwrap().path();
        let v = common::json_of(bin().arg("inspect").arg(&path).arg("--json"));
        assert_eq!(
            v["metadata"]["spark-rover"]["param.behaviours"],
            FOUR,
            "{}",
            path.display()
        );
        n += 1;
    }
    assert!(n >= 2, "{n} recordings");
    // The chapter's set: no such line.
    let chapter = dir.path().join("c.mcap");
    succeed(
        run_in_testing("basic")
            .args(["--ticks", "5", "--record"])
            .arg(&chapter),
    );
    let text = String::from_utf8(succeed(bin().arg("inspect").arg(&chapter)).stdout).unwrap();
    assert!(
        !text.contains("param.behaviours") && !text.contains("layout:"),
        "{text}"
    );
}
