//! Issue 25, "nothing lost II": the output and input cases of the fault probe, each against the
//! binary — a reproduction interrupted under `--force` (item 2), two runs saving one brain or
//! one shard file (3), an interrupted `--save-brain B --force` (5), standard output on a full
//! device (9), limits on what an arena may hold (10), inputs that are FIFOs or devices (11),
//! output modes under the umask (12), exit 1 for a full disk on every kind of output (13) and
//! `regress bless` as the explicit overwrite (15).

use std::os::unix::fs::PermissionsExt;
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::Duration;

mod common;
use common::{
    arena, bin, partials, run_bounded, short_spark_protocol, signal_at_line, spawn, stderr, Tmpfs,
};

/// `cmd`'s output, failing if it runs longer than `limit` (it is killed then).
fn output_within(cmd: &mut Command, limit: Duration) -> Output {
    run_bounded(cmd, limit).unwrap_or_else(|| panic!("still running after {limit:?}: {cmd:?}"))
}

/// A `run` of the spark controller for `ticks` ticks.
fn spark_run(ticks: u64) -> Command {
    let mut c = bin();
    c.args(["run", "--arena", &arena("spark-testing.ron")])
        .args(["--controller", "spark", "--ticks", &ticks.to_string()]);
    c
}

// Item 2: an interrupted `reproduce --force` leaves the earlier reproduction as it was.
#[test]
fn an_interrupted_reproduce_force_replaces_no_earlier_file() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("R");
    std::fs::create_dir(&out).unwrap();
    let earlier = [
        "REPORT.md",
        "fig_7_3_modes.png",
        "fig_7_13_new_patterns.png",
        "fig_7_21_trajectories.png",
        "spark.mcap",
    ];
    for name in earlier {
        std::fs::write(out.join(name), format!("earlier {name}")).unwrap();
    }
    let mut c = bin();
    c.args(["reproduce", "--quick", "--force", "--out"])
        .arg(&out);
    // Once Table 7.2's section starts, the first sections' figures are drawn (into the staging
    // folder), far from the end of a quick reproduction.
    let o = signal_at_line(spawn(&mut c), "Table 7.2", libc::SIGINT);
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    for name in earlier {
        assert_eq!(
            std::fs::read_to_string(out.join(name)).unwrap(),
            format!("earlier {name}"),
            "{name} was replaced by an interrupted reproduction"
        );
    }
    let names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names.len(), earlier.len(), "new files appeared: {names:?}");
    assert!(partials(&out).is_empty(), "{:?}", partials(&out));
}

/// Two commands writing one output, started together: one succeeds, the other refuses at the
/// rename (both passed the check at the start) with exit 2 and "already exists".
fn one_of_two_refuses(a: Output, b: Output, what: &str) -> Output {
    let codes = [a.status.code(), b.status.code()];
    assert!(
        codes == [Some(0), Some(2)] || codes == [Some(2), Some(0)],
        "{what}: {codes:?}\n{}\n{}",
        stderr(&a),
        stderr(&b)
    );
    let (won, lost) = if a.status.success() { (a, b) } else { (b, a) };
    assert!(
        stderr(&lost).contains("already exists"),
        "{}",
        stderr(&lost)
    );
    won
}

// Item 3: `run --save-brain` twice onto one path.
#[test]
fn two_runs_saving_one_brain_one_refuses() {
    let dir = tempfile::tempdir().unwrap();
    let brain = dir.path().join("b.ron");
    let start = |seed: &str| {
        let mut c = spark_run(40_000);
        c.args(["--seed", seed, "--save-brain"]).arg(&brain);
        spawn(&mut c)
    };
    let (a, b) = (start("1"), start("2"));
    let (a, b) = (a.wait_with_output().unwrap(), b.wait_with_output().unwrap());
    one_of_two_refuses(a, b, "run --save-brain");
    // The brain that stands is a whole one that loads.
    let out = spark_run(10)
        .arg("--load-brain")
        .arg(&brain)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(
        partials(dir.path()).is_empty(),
        "{:?}",
        partials(dir.path())
    );
}

fn experiment_spark() -> Command {
    let mut c = bin();
    c.args(["experiment", "spark"]).args(short_spark_protocol());
    c
}

// Item 3: `experiment --save-brain` and `--shard-out` twice onto one path.
#[test]
fn two_experiments_writing_one_brain_or_one_shard_one_refuses() {
    let dir = tempfile::tempdir().unwrap();
    let brain = dir.path().join("b.ron");
    let start = |seed: &str| {
        let mut c = experiment_spark();
        c.args(["--seed", seed, "--save-brain"]).arg(&brain);
        spawn(&mut c)
    };
    let (a, b) = (start("1"), start("2"));
    let (a, b) = (a.wait_with_output().unwrap(), b.wait_with_output().unwrap());
    one_of_two_refuses(a, b, "experiment --save-brain");

    let shard = dir.path().join("s.jsonl");
    let start = || {
        let mut c = experiment_spark();
        c.args(["--seeds", "2", "--shard", "1/2", "--shard-out"])
            .arg(&shard);
        spawn(&mut c)
    };
    let (a, b) = (start(), start());
    let (a, b) = (a.wait_with_output().unwrap(), b.wait_with_output().unwrap());
    one_of_two_refuses(a, b, "experiment --shard-out");
    assert!(
        partials(dir.path()).is_empty(),
        "{:?}",
        partials(dir.path())
    );
}

// Item 5: an interrupted `experiment --save-brain B --force` keeps B and saves beside it.
#[test]
fn an_interrupted_save_brain_force_keeps_the_old_brain_and_saves_beside_it() {
    let dir = tempfile::tempdir().unwrap();
    let brain = dir.path().join("b.ron");
    for (what, mut cmd) in [
        ("experiment spark", {
            let mut c = bin();
            // Learning until the safety cap of actions, several seconds: the signal below
            // comes while it learns (5000 targets alone take about 1.4 s on a fast machine).
            c.args([
                "experiment",
                "spark",
                "--seed",
                "1",
                "--max-targets",
                "1000000",
            ]);
            c
        }),
        ("run", spark_run(50_000_000)),
    ] {
        std::fs::write(&brain, "the complete brain").unwrap();
        let beside = dir.path().join("b.interrupted.ron");
        let _ = std::fs::remove_file(&beside);
        cmd.arg("--force").arg("--save-brain").arg(&brain);
        let out = common::interrupt_after(&mut cmd, Duration::from_millis(1500));
        assert_eq!(out.status.code(), Some(130), "{what}: {}", stderr(&out));
        assert_eq!(
            std::fs::read_to_string(&brain).unwrap(),
            "the complete brain",
            "{what}: an interrupted run replaced the brain"
        );
        assert!(
            stderr(&out).contains("b.interrupted.ron"),
            "{what}: {}",
            stderr(&out)
        );
        // What was learned so far is a brain that loads.
        let load = spark_run(10)
            .arg("--load-brain")
            .arg(&beside)
            .output()
            .unwrap();
        assert!(load.status.success(), "{what}: {}", stderr(&load));
    }
}

fn dev_full() -> Stdio {
    Stdio::from(
        std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap(),
    )
}

// Item 9: standard output on a full device, and a closed pipe.
#[test]
fn a_full_stdout_exits_1_with_one_line_and_a_closed_pipe_ends_quietly() {
    for args in [
        vec!["turing", "modes", "--json"],
        vec!["turing", "modes"],
        vec![
            "run",
            "--arena",
            "arenas/spark-testing.ron",
            "--ticks",
            "20",
            "--json",
        ],
    ] {
        let out = bin().args(&args).stdout(dev_full()).output().unwrap();
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert!(err.contains("standard output"), "{args:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{args:?}: {err}");
    }
    // A reader that goes away after the first line (`| head -1`).
    let mut child = spawn(bin().args(["turing", "modes", "--json"]));
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    assert!(!stderr(&out).contains("panicked"), "{}", stderr(&out));
    assert_ne!(out.status.code(), Some(101));
}

// Item 10: an arena of 50,000 stacked circles is refused before the world is built.
#[test]
fn an_arena_above_the_limits_is_refused_at_once() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(arena("spark-testing.ron")).unwrap();
    let circle = "(shape: Circle(center_px: (150.0, 150.0), radius_px: 5.0), attribute: 1),";
    let at = text
        .find("obstacles: [")
        .expect("the arena lists obstacles")
        + "obstacles: [".len();
    let many = format!("{}{}{}", &text[..at], circle.repeat(50_000), &text[at..]);
    let p = dir.path().join("stacked.ron");
    std::fs::write(&p, many).unwrap();
    let out = output_within(
        bin().args(["run", "--ticks", "10", "--arena"]).arg(&p),
        Duration::from_secs(20),
    );
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("above the limit of 1000"),
        "{}",
        stderr(&out)
    );
}

// Item 11: inputs that are FIFOs, devices or folders are refused, never read.
#[test]
fn an_input_that_is_a_fifo_or_a_device_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("arena.ron");
    let c = std::ffi::CString::new(fifo.to_string_lossy().as_bytes()).unwrap();
    // SAFETY: mkfifo(3) on a path in our own temporary folder.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
    for input in [fifo.as_path(), Path::new("/dev/zero"), dir.path()] {
        for args in [
            vec!["run", "--ticks", "10", "--arena"],
            vec![
                "run",
                "--arena",
                "arenas/spark-testing.ron",
                "--controller",
                "spark",
                "--ticks",
                "10",
                "--load-brain",
            ],
            vec!["regress", "check", "--suite"],
            vec!["inspect"],
            vec!["inspect", "--recover"],
            vec!["merge"],
        ] {
            let out = output_within(bin().args(&args).arg(input), Duration::from_secs(10));
            assert_eq!(
                out.status.code(),
                Some(2),
                "{args:?} {input:?}: {}",
                stderr(&out)
            );
        }
    }
    let out = output_within(
        bin().args(["run", "--ticks", "10", "--arena", "/dev/zero"]),
        Duration::from_secs(10),
    );
    assert!(
        stderr(&out).contains("not a regular file"),
        "{}",
        stderr(&out)
    );
}

/// `cmd` run under umask `mask`.
fn with_umask(cmd: &mut Command, mask: libc::mode_t) -> &mut Command {
    // SAFETY: umask(2) is async-signal-safe; it runs in the child between fork and exec.
    unsafe {
        cmd.pre_exec(move || {
            libc::umask(mask);
            Ok(())
        })
    }
}

fn mode(path: &Path) -> u32 {
    std::fs::metadata(path).unwrap().permissions().mode() & 0o777
}

// Item 12: outputs follow the umask, also when --force replaces a file.
#[test]
fn outputs_follow_the_umask() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for (mask, want) in [(0o022, 0o644), (0o077, 0o600), (0o002, 0o664)] {
        let (rec, trace, brain, fig) = (
            d.join("r.mcap"),
            d.join("t.jsonl"),
            d.join("b.ron"),
            d.join("f.png"),
        );
        for p in [&rec, &trace, &brain, &fig] {
            // An existing file of another mode, replaced under --force.
            std::fs::write(p, "old").unwrap();
            std::fs::set_permissions(p, std::fs::Permissions::from_mode(0o640)).unwrap();
        }
        let mut run = spark_run(300);
        run.arg("--force")
            .arg("--record")
            .arg(&rec)
            .arg("--trace")
            .arg(&trace)
            .arg("--save-brain")
            .arg(&brain);
        let out = with_umask(&mut run, mask).output().unwrap();
        assert!(out.status.success(), "{}", stderr(&out));
        let mut plot = bin();
        plot.args(["turing", "dispersion", "--force", "--plot"])
            .arg(&fig);
        let out = with_umask(&mut plot, mask).output().unwrap();
        assert!(out.status.success(), "{}", stderr(&out));
        for p in [&rec, &trace, &brain, &fig] {
            assert_eq!(mode(p), want, "{} under umask {mask:o}", p.display());
        }
    }
}

// Item 13: a full disk is a failure while working (exit 1) for every output kind.
#[test]
fn a_full_disk_exits_1_for_every_output_kind() {
    let Some((_guard, disk)) = Tmpfs::mount("64k") else {
        return;
    };
    let d = disk.0.clone();
    let run = |extra: &[&str], out: &Path| {
        let mut c = spark_run(3000);
        c.args(extra).arg(out);
        c
    };
    let mut cases: Vec<(&str, Command, PathBuf)> = Vec::new();
    for (flag, name) in [
        ("--record", "r.mcap"),
        ("--trace", "t.jsonl"),
        ("--save-brain", "b.ron"),
    ] {
        cases.push((flag, run(&[flag], &d.join(name)), d.join(name)));
    }
    let mut shard = experiment_spark();
    shard
        .args(["--seeds", "1", "--shard", "1/1", "--shard-out"])
        .arg(d.join("s.jsonl"));
    cases.push(("--shard-out", shard, d.join("s.jsonl")));
    let mut golden = bin();
    golden
        .args(["regress", "--bless", "--arena", &arena("spark-testing.ron")])
        .args(["--controller", "basic", "--seeds", "1", "--targets", "1"])
        .arg("--golden")
        .arg(d.join("g.json"));
    cases.push(("regress --bless", golden, d.join("g.json")));
    let mut fig = bin();
    fig.args(["turing", "dispersion", "--plot"])
        .arg(d.join("f.png"));
    cases.push(("a figure", fig, d.join("f.png")));
    for (what, mut cmd, out) in cases {
        // Fill the disk: the checks (an empty probe file) pass, every write fails.
        let filler = d.join("filler");
        let _ = std::fs::write(&filler, vec![0u8; 128 * 1024]);
        let o = cmd.output().unwrap();
        assert_eq!(o.status.code(), Some(1), "{what}: {}", stderr(&o));
        assert!(!out.exists(), "{what}: a cut file remains");
        assert!(partials(&d).is_empty(), "{what}: {:?}", partials(&d));
        std::fs::remove_file(&filler).unwrap();
    }
}

// Item 15: `regress bless` is the explicit overwrite, and says so.
#[test]
fn regress_bless_is_documented_as_the_explicit_overwrite() {
    for args in [
        vec!["regress", "bless", "--help"],
        vec!["regress", "--help"],
    ] {
        let out = bin().args(&args).output().unwrap();
        let help = String::from_utf8_lossy(&out.stdout);
        assert!(
            help.contains("explicit overwrite"),
            "{args:?} does not say that bless replaces the golden file:\n{help}"
        );
    }
    let readme =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md")).unwrap();
    assert!(
        readme.contains("`regress bless` is the explicit overwrite"),
        "README.md does not say that bless replaces the golden file"
    );
}

// Item 13: the exit codes are a table in --help.
#[test]
fn the_exit_codes_are_listed_in_help() {
    let out = bin().arg("--help").output().unwrap();
    let help = String::from_utf8_lossy(&out.stdout);
    for line in [
        "Exit codes:",
        "  1    failure while working",
        "  2    bad input",
    ] {
        assert!(help.contains(line), "no {line:?} in --help:\n{help}");
    }
}
