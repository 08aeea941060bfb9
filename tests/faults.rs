//! Issue 14, "nothing lost, nothing silently wrong": each numbered case of the issue reproduced
//! against the binary — concurrent recordings, a kill during `--save-brain`, bad brains,
//! SIGINT / SIGTERM on every long command, outputs that are inputs, a full disk (a tiny tmpfs,
//! when this process may mount one), a truncated recording, a partial merge, a huge arena.

use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

use spark_rover::control::SparkBrain;
use spark_rover::perception::Simplex;

mod common;
use common::{
    arena, bin, partials, short_spark_protocol, signal, signal_at_line, spawn, stderr, Tmpfs,
};

/// Wait until `cond` holds (polling), at most `timeout`.
fn wait_until(timeout: Duration, cond: impl Fn() -> bool) -> bool {
    let start = Instant::now();
    while start.elapsed() < timeout {
        if cond() {
            return true;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    cond()
}

fn any_partial(dir: &Path) -> bool {
    !partials(dir).is_empty()
}

fn inspect(path: &Path) -> serde_json::Value {
    common::json_of(bin().arg("inspect").arg(path).arg("--json"))
}

/// A long `run` (killed by the tests long before its end).
fn long_run(seed: u64) -> Command {
    let mut c = bin();
    c.args([
        "run",
        "--arena",
        &arena("spark-learning.ron"),
        "--controller",
        "basic",
        "--ticks",
        "2000000",
        "--seed",
        &seed.to_string(),
    ]);
    c
}

// Case 1: two runs recording to the same path.
#[test]
fn concurrent_recordings_to_one_path_one_succeeds_the_other_refuses() {
    let dir = tempfile::tempdir().unwrap();
    let same = dir.path().join("same.mcap");
    let run = |seed: u64| {
        let mut c = bin();
        c.args([
            "run",
            "--arena",
            &arena("spark-testing.ron"),
            "--controller",
            "basic",
            "--ticks",
            "4000",
            "--seed",
            &seed.to_string(),
            "--record",
        ])
        .arg(&same);
        spawn(&mut c)
    };
    let (a, b) = (run(1), run(2));
    let (a, b) = (a.wait_with_output().unwrap(), b.wait_with_output().unwrap());
    let codes = [a.status.code(), b.status.code()];
    assert!(
        codes == [Some(0), Some(2)] || codes == [Some(2), Some(0)],
        "{codes:?}\n{}\n{}",
        stderr(&a),
        stderr(&b)
    );
    let refused = if a.status.success() { &b } else { &a };
    assert!(
        stderr(refused).contains("already exists"),
        "{}",
        stderr(refused)
    );
    let report = inspect(&same);
    assert!(report["messages"].as_u64().unwrap() > 0);
    assert!(!any_partial(dir.path()), "{:?}", partials(dir.path()));
}

// Case 2: `--save-brain` / `--shard-out` no longer empty an existing file when the run starts.
#[test]
fn a_killed_experiment_leaves_the_old_brain_intact() {
    let dir = tempfile::tempdir().unwrap();
    let keep = dir.path().join("keep.ron");
    let old = SparkBrain::new(Default::default())
        .unwrap()
        .to_ron()
        .unwrap();
    std::fs::write(&keep, &old).unwrap();
    // Without --force an existing brain is refused before any work.
    let out = bin()
        .args(["experiment", "spark", "--seed", "1", "--save-brain"])
        .arg(&keep)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains("already exists"), "{}", stderr(&out));
    // With --force, a kill during the run leaves the old brain as it was.
    let mut child = spawn(
        bin()
            // Learning until the safety cap of actions, several seconds: the kill below comes
            // while it learns (5000 targets alone take about 1.4 s on a fast machine).
            .args([
                "experiment",
                "spark",
                "--seed",
                "1",
                "--max-targets",
                "1000000",
                "--force",
                "--save-brain",
            ])
            .arg(&keep),
    );
    std::thread::sleep(Duration::from_millis(700));
    child.kill().unwrap();
    child.wait().unwrap();
    assert_eq!(std::fs::read_to_string(&keep).unwrap(), old);
    assert!(SparkBrain::load(&keep).is_ok());
}

#[test]
fn an_existing_shard_file_is_refused_without_force() {
    let dir = tempfile::tempdir().unwrap();
    let shard = dir.path().join("shard.jsonl");
    std::fs::write(&shard, "precious\n").unwrap();
    let out = bin()
        .args([
            "experiment",
            "spark",
            "--seeds",
            "2",
            "--shard",
            "1/2",
            "--shard-out",
        ])
        .arg(&shard)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert_eq!(std::fs::read_to_string(&shard).unwrap(), "precious\n");
}

// Case 3: brains validated at load, naming the field.
fn spark_brain_with_patterns() -> SparkBrain {
    let dir = tempfile::tempdir().unwrap();
    let b = dir.path().join("b.ron");
    common::succeed(
        bin()
            .args([
                "run",
                "--arena",
                &arena("spark-testing.ron"),
                "--controller",
                "spark",
                "--ticks",
                "300",
                "--save-brain",
            ])
            .arg(&b),
    );
    let brain = SparkBrain::load(&b).unwrap();
    assert!(brain.patterns.slots().len() >= 2, "a brain with patterns");
    brain
}

fn refused_with(text: &str, field: &str) {
    let dir = tempfile::tempdir().unwrap();
    let b = dir.path().join("bad.ron");
    std::fs::write(&b, text).unwrap();
    let out = bin()
        .args([
            "run",
            "--arena",
            &arena("spark-testing.ron"),
            "--controller",
            "spark",
            "--ticks",
            "10",
            "--load-brain",
        ])
        .arg(&b)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2), "{field}: {}", stderr(&out));
    assert!(
        stderr(&out).contains(field),
        "{field} not named: {}",
        stderr(&out)
    );
}

#[test]
fn bad_brains_exit_2_naming_the_field() {
    let good = spark_brain_with_patterns();
    let text = |b: &SparkBrain| b.to_ron().unwrap();
    let mut b = good.clone();
    b.patterns.slot_mut(1).data.a_q = f64::NAN;
    refused_with(&text(&b), "patterns.slots[1].data.a_q");
    let mut b = good.clone();
    b.patterns.slot_mut(0).data.w = Simplex(vec![f64::INFINITY, 0.0, 0.0]);
    refused_with(&text(&b), "patterns.slots[0].data.w");
    let mut b = good.clone();
    b.patterns.slot_mut(0).data.w = Simplex(vec![-0.2, 0.6, 0.6]);
    refused_with(&text(&b), "patterns.slots[0].data.w.0[0]");
    let mut b = good.clone();
    b.patterns.slot_mut(0).data.a_q = -1.0;
    refused_with(&text(&b), "patterns.slots[0].data.a_q");
    let mut b = good.clone();
    b.sensing[2].levels[4] = f64::NAN;
    refused_with(&text(&b), "sensing[2].levels[4]");
    let mut b = good.clone();
    b.sensing[0].levels = [0.0, 0.5, 0.4, 0.6, 0.7, 0.8, 0.9, 1.0, 1.0, 1.0];
    refused_with(&text(&b), "sensing[0].levels[2]");
    let mut b = good.clone();
    b.sensing[1].h = f64::NAN;
    refused_with(&text(&b), "sensing[1].h");
    let mut b = good.clone();
    let code = b.patterns.slots()[0].code;
    b.patterns.slot_mut(1).code = code;
    refused_with(&text(&b), "patterns.slots[1].code");
    let mut b = good.clone();
    b.params.behaviours.step_px = f32::NAN;
    refused_with(&text(&b), "params.behaviours.step_px");
    // Unknown fields are refused like an arena's.
    let t = text(&good).replacen("(", "(\n    bogus_field: 1,", 1);
    refused_with(&t, "bogus_field");
    // The good brain still loads.
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("good.ron");
    std::fs::write(&p, text(&good)).unwrap();
    assert_eq!(SparkBrain::load(&p).unwrap(), good);
}

// Case 4: SIGINT and SIGTERM.
#[test]
fn sigint_on_run_closes_the_files_marked_interrupted_and_exits_130() {
    let dir = tempfile::tempdir().unwrap();
    let (rec, trace) = (dir.path().join("r.mcap"), dir.path().join("t.jsonl"));
    let mut c = long_run(1);
    c.arg("--record").arg(&rec).arg("--trace").arg(&trace);
    c.arg("--json");
    let child = spawn(&mut c);
    assert!(wait_until(Duration::from_secs(20), || any_partial(
        dir.path()
    )));
    std::thread::sleep(Duration::from_millis(300));
    signal(&child, libc::SIGINT);
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(130), "{}", stderr(&out));
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(summary["interrupted"], true);
    let ticks = summary["ticks"].as_u64().unwrap();
    assert!(ticks > 0 && ticks < 2_000_000);
    let report = inspect(&rec);
    assert_eq!(
        report["metadata"]["spark-rover.interrupted"]["interrupted"],
        "true"
    );
    let lines = std::fs::read_to_string(&trace).unwrap();
    assert_eq!(lines.lines().count() as u64, ticks);
    for l in lines.lines() {
        serde_json::from_str::<serde_json::Value>(l).unwrap();
    }
    assert!(!any_partial(dir.path()), "{:?}", partials(dir.path()));
}

#[test]
fn an_uninterrupted_run_says_nothing_of_interruptions() {
    let dir = tempfile::tempdir().unwrap();
    let rec = dir.path().join("r.mcap");
    let out = common::succeed(
        bin()
            .args([
                "run",
                "--arena",
                &arena("spark-testing.ron"),
                "--ticks",
                "50",
                "--json",
                "--record",
            ])
            .arg(&rec),
    );
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(summary.get("interrupted").is_none());
    assert!(inspect(&rec)["metadata"]
        .get("spark-rover.interrupted")
        .is_none());
}

#[test]
fn sigterm_on_run_exits_143_with_a_valid_recording_and_a_second_signal_exits_at_once() {
    let dir = tempfile::tempdir().unwrap();
    let rec = dir.path().join("r.mcap");
    let child = spawn(long_run(2).arg("--record").arg(&rec));
    assert!(wait_until(Duration::from_secs(20), || any_partial(
        dir.path()
    )));
    std::thread::sleep(Duration::from_millis(200));
    signal(&child, libc::SIGTERM);
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(143), "{}", stderr(&out));
    assert!(String::from_utf8_lossy(&out.stdout).contains("interrupted"));
    inspect(&rec);
    assert!(!any_partial(dir.path()));
    // Two Ctrl-C: the second exits at once with 130.
    let rec2 = dir.path().join("r2.mcap");
    let child = spawn(long_run(3).arg("--record").arg(&rec2));
    assert!(wait_until(Duration::from_secs(20), || any_partial(
        dir.path()
    )));
    signal(&child, libc::SIGINT);
    signal(&child, libc::SIGINT);
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(130), "{}", stderr(&out));
}

/// Every `.mcap` under `dir` is a complete recording; returns how many.
fn all_recordings_valid(dir: &Path) -> usize {
    let mut n = 0;
    for e in std::fs::read_dir(dir).unwrap().filter_map(|e| e.ok()) {
        let p = e.path();
        if p.extension().is_some_and(|x| x == "mcap") {
            inspect(&p);
            n += 1;
        }
    }
    n
}

#[test]
fn sigterm_on_experiment_spark_stops_it_with_its_recordings_valid() {
    let dir = tempfile::tempdir().unwrap();
    let rec = dir.path().join("rec");
    let shard = dir.path().join("s.jsonl");
    let child = spawn(
        bin()
            // Learning until the safety cap of actions: the signal comes while it learns
            // (the whole run takes about 2 s on a fast machine otherwise).
            .args(["experiment", "spark", "--seeds", "2", "--json"])
            .args(["--max-targets", "1000000"])
            .args(["--shard", "1/1", "--shard-out"])
            .arg(&shard)
            .arg("--record-dir")
            .arg(&rec),
    );
    assert!(wait_until(Duration::from_secs(20), || rec.is_dir()
        && any_partial(&rec)));
    std::thread::sleep(Duration::from_millis(300));
    signal(&child, libc::SIGTERM);
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(143), "{}", stderr(&out));
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(report["interrupted"], true);
    assert_eq!(
        report["per_seed"][0]["learning"]["stopped_by"],
        "interrupted"
    );
    // The cut-short results are not written as a shard (a merge would take them).
    assert!(!shard.exists());
    assert!(all_recordings_valid(&rec) > 0);
    assert!(!any_partial(&rec), "{:?}", partials(&rec));
}

#[test]
fn sigint_on_experiment_representation_exits_130() {
    let dir = tempfile::tempdir().unwrap();
    let rec = dir.path().join("rec");
    let child = spawn(
        bin()
            .args(["experiment", "representation", "--seed", "0", "--json"])
            .arg("--record-dir")
            .arg(&rec),
    );
    assert!(wait_until(Duration::from_secs(20), || rec.is_dir()
        && any_partial(&rec)));
    std::thread::sleep(Duration::from_millis(300));
    signal(&child, libc::SIGINT);
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(130), "{}", stderr(&out));
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(report["interrupted"], true);
    all_recordings_valid(&rec);
    assert!(!any_partial(&rec), "{:?}", partials(&rec));
}

#[test]
fn sigterm_on_reproduce_exits_143_without_a_report() {
    let dir = tempfile::tempdir().unwrap();
    let child = spawn(
        bin()
            .args(["reproduce", "--quick", "--out"])
            .arg(dir.path()),
    );
    // Mid-run, timed by its progress (a quick reproduction takes under 2 s on a fast machine).
    let out = signal_at_line(child, "Table 7.2", libc::SIGTERM);
    assert_eq!(out.status.code(), Some(143), "{}", stderr(&out));
    assert!(!dir.path().join("REPORT.md").exists());
    all_recordings_valid(dir.path());
    assert!(!any_partial(dir.path()), "{:?}", partials(dir.path()));
}

// Cases 5 and 6: outputs that are inputs, checked before any work.
#[test]
fn an_output_equal_to_an_input_is_refused_and_the_input_kept() {
    let dir = tempfile::tempdir().unwrap();
    let mine = dir.path().join("mine.ron");
    std::fs::copy(arena("spark-testing.ron"), &mine).unwrap();
    let before = std::fs::read(&mine).unwrap();
    for flag in ["--trace", "--record", "--save-brain"] {
        let mut c = bin();
        c.args(["run", "--controller", "spark", "--ticks", "10", "--force"])
            .arg("--arena")
            .arg(&mine)
            .arg(flag)
            .arg(dir.path().join(".").join("mine.ron"));
        let out = c.output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{flag}: {}", stderr(&out));
        assert!(stderr(&out).contains("is the input"), "{}", stderr(&out));
    }
    assert_eq!(std::fs::read(&mine).unwrap(), before);
    // The brain being loaded is an input too.
    let b = dir.path().join("b.ron");
    std::fs::write(
        &b,
        SparkBrain::new(Default::default())
            .unwrap()
            .to_ron()
            .unwrap(),
    )
    .unwrap();
    let out = bin()
        .args(["run", "--controller", "spark", "--ticks", "10", "--force"])
        .args(["--arena", &arena("spark-testing.ron"), "--load-brain"])
        .arg(&b)
        .arg("--trace")
        .arg(&b)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    // An existing trace is kept without --force.
    let t = dir.path().join("t.jsonl");
    std::fs::write(&t, "keep").unwrap();
    let out = bin()
        .args([
            "run",
            "--ticks",
            "10",
            "--arena",
            &arena("spark-testing.ron"),
        ])
        .arg("--trace")
        .arg(&t)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert_eq!(std::fs::read_to_string(&t).unwrap(), "keep");
}

/// Seed counts and protocol parameters a user can mistype: exit 2 with the cause, no panic,
/// and nothing created (the folders of --out and --record-dir are checked after them).
#[test]
fn absurd_seed_counts_and_bad_params_exit_2_before_any_output() {
    let dir = tempfile::tempdir().unwrap();
    for args in [
        &["experiment", "spark", "--seeds", "18446744073709551615"][..],
        &["experiment", "representation", "--seeds", "200000"],
        &["reproduce", "--seeds", "99999999"],
        &[
            "experiment",
            "representation",
            "--seed",
            "1",
            "--test-cycles",
            "0",
        ],
    ] {
        let out = bin()
            .current_dir(dir.path())
            .args(args)
            .args(["--out", "figs"])
            .args(if args[0] == "experiment" {
                &["--record-dir", "rec"][..]
            } else {
                &[]
            })
            .output()
            .unwrap();
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains("invalid parameter"), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        let made: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
        assert!(made.is_empty(), "{args:?} created {made:?}");
    }
}

#[test]
fn save_brain_into_a_missing_folder_fails_before_the_episode() {
    let start = Instant::now();
    let out = long_run(1)
        .args([
            "--controller",
            "spark",
            "--save-brain",
            "/nonexistent-dir/b.ron",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(start.elapsed() < Duration::from_secs(10));
    let out = bin()
        .args(["experiment", "representation", "--seed", "0"])
        .args(["--save-brain", "/nonexistent-dir/b.ron"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(start.elapsed() < Duration::from_secs(20));
}

// Case 7: a full disk, on a tiny tmpfs (common::Tmpfs).
/// Files under `dir` (none of them `.partial`).
fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn a_full_disk_leaves_no_output_under_its_final_name() {
    let Some((_guard, disk)) = Tmpfs::mount("48k") else {
        return;
    };
    let d = &disk.0;
    let run = |extra: &[&str], out: &Path| {
        bin()
            .args(["run", "--arena", &arena("spark-testing.ron")])
            .args(["--controller", "spark", "--ticks", "3000"])
            .args(extra)
            .arg(out)
            .output()
            .unwrap()
    };
    for (flag, name) in [
        ("--record", "r.mcap"),
        ("--trace", "t.jsonl"),
        ("--save-brain", "b.ron"),
    ] {
        // Fill the disk but a little, so the check passes and the write fails.
        let filler = d.join("filler");
        let _ = std::fs::write(&filler, vec![0u8; 40 * 1024]);
        let out = run(&[flag], &d.join(name));
        assert_ne!(out.status.code(), Some(0), "{flag}: {}", stderr(&out));
        assert!(!d.join(name).exists(), "{flag}: a cut {name} remains");
        assert_eq!(names(d), vec!["filler".to_string()], "{flag}");
        std::fs::remove_file(&filler).unwrap();
    }
    // Figures.
    let _ = std::fs::write(d.join("filler"), vec![0u8; 44 * 1024]);
    let out = bin()
        .args(["turing", "dispersion", "--plot"])
        .arg(d.join("f.png"))
        .output()
        .unwrap();
    assert_ne!(out.status.code(), Some(0), "{}", stderr(&out));
    assert_eq!(names(d), vec!["filler".to_string()]);
}

// Case 7: a truncated recording.
#[test]
fn a_truncated_recording_is_called_truncated_and_recovered() {
    let dir = tempfile::tempdir().unwrap();
    let rec = dir.path().join("r.mcap");
    common::succeed(
        bin()
            .args([
                "run",
                "--arena",
                &arena("spark-testing.ron"),
                "--ticks",
                "3000",
            ])
            .arg("--record")
            .arg(&rec),
    );
    let whole = inspect(&rec);
    let bytes = std::fs::read(&rec).unwrap();
    let cut = dir.path().join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() * 2 / 3]).unwrap();
    let out = bin().arg("inspect").arg(&cut).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("truncated"), "{}", stderr(&out));
    assert!(stderr(&out).contains("--recover"), "{}", stderr(&out));
    let got = common::json_of(bin().args(["inspect", "--recover", "--json"]).arg(&cut));
    let n = got["messages"].as_u64().unwrap();
    assert!(n > 0 && n < whole["messages"].as_u64().unwrap(), "{n}");
    assert!(got["recovered"].as_str().unwrap().contains("truncated"));
    assert_eq!(
        got["metadata"]["spark-rover"],
        whole["metadata"]["spark-rover"]
    );
}

// Case 7: an incomplete set of shards.
#[test]
fn a_partial_merge_is_refused_unless_allowed() {
    let dir = tempfile::tempdir().unwrap();
    let mut files = Vec::new();
    for i in [1, 3] {
        let f = dir.path().join(format!("s{i}.jsonl"));
        common::succeed(
            bin()
                .args(["experiment", "spark", "--seeds", "3"])
                .args(short_spark_protocol())
                .args(["--shard", &format!("{i}/3"), "--shard-out"])
                .arg(&f),
        );
        files.push(f);
    }
    let out = bin().arg("merge").args(&files).output().unwrap();
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains("2/3 missing"), "{}", stderr(&out));
    let out = common::succeed(bin().arg("merge").args(&files).arg("--allow-partial"));
    assert!(stderr(&out).contains("2/3"), "{}", stderr(&out));
    let out = bin().args(["merge", "/dev/zero"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
}

// Case 7: an arena beyond f32's precision.
#[test]
fn a_huge_arena_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(arena("spark-testing.ron")).unwrap();
    let big = regex_free_scale(&text);
    let p = dir.path().join("huge.ron");
    std::fs::write(&p, big).unwrap();
    let out = bin()
        .args(["run", "--ticks", "10", "--arena"])
        .arg(&p)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains("f32"), "{}", stderr(&out));
}

/// The arena text with its `size_px` made 1e9 px wide.
fn regex_free_scale(text: &str) -> String {
    let start = text.find("size_px").expect("size_px");
    let open = start + text[start..].find('(').unwrap();
    let close = open + text[open..].find(')').unwrap();
    format!("{}(1e9, 1e9{}", &text[..open], &text[close..])
}
