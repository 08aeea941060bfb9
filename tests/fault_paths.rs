//! Output paths that must not be replaced, against the binary. `--force` replaces only a
//! regular file: a character device or a FIFO is written into (its node stays), a folder, a
//! socket or a block device is refused with exit 2 naming it and its kind; every node is made
//! by the test in its own temporary folder, never a system one. The brain an interrupted run
//! saves beside `--save-brain` never lands on an existing file, the run's input above all.

use std::ffi::CString;
use std::os::unix::ffi::OsStrExt;
use std::os::unix::fs::FileTypeExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::Duration;

mod common;
use common::{arena, bin, partials, run_bounded, short_spark_protocol, spawn, stderr};

fn c_path(p: &Path) -> CString {
    CString::new(p.as_os_str().as_bytes()).unwrap()
}

fn mkfifo(p: &Path) {
    // SAFETY: mkfifo(3) on a path in the test's own temporary folder.
    assert_eq!(unsafe { libc::mkfifo(c_path(p).as_ptr(), 0o600) }, 0);
}

/// A device node at `p` (in the test's folder); `false` where this process may not make one.
fn mknod(p: &Path, kind: libc::mode_t, major: u32, minor: u32) -> bool {
    let dev = libc::makedev(major, minor);
    // SAFETY: mknod(2) on a path in the test's own temporary folder.
    unsafe { libc::mknod(c_path(p).as_ptr(), kind | 0o666, dev) == 0 }
}

/// What is at `p`: "file", "fifo", "char", "block", "socket", "dir" or "missing".
fn kind(p: &Path) -> &'static str {
    let Ok(m) = std::fs::symlink_metadata(p) else {
        return "missing";
    };
    let t = m.file_type();
    if t.is_file() {
        "file"
    } else if t.is_fifo() {
        "fifo"
    } else if t.is_char_device() {
        "char"
    } else if t.is_block_device() {
        "block"
    } else if t.is_socket() {
        "socket"
    } else if t.is_dir() {
        "dir"
    } else {
        "other"
    }
}

/// One kind of output: its name, the file name it is given and its command line with the
/// path appended (and `--force`, but for `regress --bless`, which is the explicit overwrite).
struct Case {
    what: &'static str,
    name: &'static str,
    args: Vec<String>,
}

fn strings(a: &[&str]) -> Vec<String> {
    a.iter().map(|s| s.to_string()).collect()
}

/// Every kind of output the fault probe named, each on a short command.
fn cases() -> Vec<Case> {
    let testing = arena("spark-testing.ron");
    let run = |flag: &str, controller: &str| {
        strings(&[
            "run",
            "--arena",
            &testing,
            "--controller",
            controller,
            "--ticks",
            "300",
            "--force",
            flag,
        ])
    };
    let mut shard = strings(&["experiment", "spark"]);
    shard.extend(short_spark_protocol());
    shard.extend(strings(&[
        "--seeds",
        "1",
        "--shard",
        "1/1",
        "--force",
        "--shard-out",
    ]));
    vec![
        Case {
            what: "run --trace",
            name: "t.jsonl",
            args: run("--trace", "basic"),
        },
        Case {
            what: "run --record",
            name: "r.mcap",
            args: run("--record", "basic"),
        },
        Case {
            what: "run --save-brain",
            name: "b.ron",
            args: run("--save-brain", "spark"),
        },
        Case {
            what: "arena generate --out",
            name: "a.ron",
            args: strings(&["arena", "generate", "--seed", "1", "--force", "--out"]),
        },
        Case {
            what: "a figure (turing --plot)",
            name: "f.png",
            args: strings(&["turing", "dispersion", "--force", "--plot"]),
        },
        Case {
            what: "experiment spark --shard-out",
            name: "s.jsonl",
            args: shard,
        },
        Case {
            what: "regress --bless --golden",
            name: "g.json",
            args: strings(&[
                "regress",
                "--bless",
                "--arena",
                &testing,
                "--controller",
                "basic",
                "--seeds",
                "1",
                "--targets",
                "1",
                "--golden",
            ]),
        },
    ]
}

fn command(case: &Case, path: &Path) -> Command {
    let mut c = bin();
    c.args(&case.args).arg(path);
    c
}

fn output_within(cmd: &mut Command, limit: Duration) -> Output {
    run_bounded(cmd, limit).unwrap_or_else(|| panic!("still running after {limit:?}: {cmd:?}"))
}

const LIMIT: Duration = Duration::from_secs(60);

/// A thread that opens the FIFO `p` for reading (waiting for a writer) and reads all.
fn reader(p: &Path) -> std::thread::JoinHandle<Vec<u8>> {
    let p = p.to_path_buf();
    std::thread::spawn(move || {
        use std::io::Read;
        let mut buf = Vec::new();
        std::fs::File::open(&p)
            .unwrap()
            .read_to_end(&mut buf)
            .unwrap();
        buf
    })
}

/// Nothing but the node itself is left in `dir`: no temporary file, no staging folder.
fn only(dir: &Path, node: &Path, what: &str) {
    let names: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    assert_eq!(names, vec![node.to_path_buf()], "{what}");
    assert!(partials(dir).is_empty(), "{what}");
}

#[test]
fn force_writes_into_a_fifo_and_leaves_it_a_fifo() {
    for case in cases() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join(case.name);
        mkfifo(&p);
        let read = reader(&p);
        let out = output_within(&mut command(&case, &p), LIMIT);
        // Checked before joining the reader: a FIFO renamed over leaves it waiting for ever.
        assert_eq!(kind(&p), "fifo", "{}: {}", case.what, stderr(&out));
        assert_eq!(
            out.status.code(),
            Some(0),
            "{}: {}",
            case.what,
            stderr(&out)
        );
        let bytes = read.join().unwrap();
        assert!(
            !bytes.is_empty(),
            "{}: nothing came through the FIFO",
            case.what
        );
        only(dir.path(), &p, case.what);
    }
}

#[test]
fn a_fifo_is_kept_without_force_and_a_reader_that_leaves_is_exit_1() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("t.jsonl");
    mkfifo(&p);
    let mut c = bin();
    c.args([
        "run",
        "--arena",
        &arena("spark-testing.ron"),
        "--ticks",
        "10",
    ])
    .arg("--trace")
    .arg(&p);
    let out = output_within(&mut c, LIMIT);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains("already exists"), "{}", stderr(&out));
    assert_eq!(kind(&p), "fifo");
    // A reader that takes one byte and goes: the rest of a recording (far more than a pipe
    // holds) fails with EPIPE, a failure while working named on stderr, not a silent death.
    let r = p.with_file_name("r.mcap");
    mkfifo(&r);
    let rp = r.clone();
    let early = std::thread::spawn(move || {
        use std::io::Read;
        let mut one = [0u8; 1];
        let mut f = std::fs::File::open(&rp).unwrap();
        f.read_exact(&mut one).unwrap();
    });
    let mut c = bin();
    c.args([
        "run",
        "--arena",
        &arena("spark-testing.ron"),
        "--ticks",
        "3000",
    ])
    .args(["--force", "--record"])
    .arg(&r);
    let out = output_within(&mut c, LIMIT);
    assert_eq!(kind(&r), "fifo", "{}", stderr(&out));
    early.join().unwrap();
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    assert!(stderr(&out).contains("r.mcap"), "{}", stderr(&out));
}

#[test]
fn force_writes_into_a_character_device_and_leaves_it_one() {
    for case in cases() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join(case.name);
        // A null device (1, 3) of the test's own.
        if !mknod(&p, libc::S_IFCHR, 1, 3) {
            eprintln!("SKIPPED: mknod needs CAP_MKNOD (root); device cases not run");
            return;
        }
        let out = output_within(&mut command(&case, &p), LIMIT);
        assert_eq!(kind(&p), "char", "{}: {}", case.what, stderr(&out));
        assert_eq!(
            out.status.code(),
            Some(0),
            "{}: {}",
            case.what,
            stderr(&out)
        );
        only(dir.path(), &p, case.what);
        // A full device (1, 7): the write fails, exit 1, and the node stays.
        let full = dir.path().join("full").join(case.name);
        std::fs::create_dir(full.parent().unwrap()).unwrap();
        assert!(mknod(&full, libc::S_IFCHR, 1, 7));
        let out = output_within(&mut command(&case, &full), LIMIT);
        assert_eq!(kind(&full), "char", "{}: {}", case.what, stderr(&out));
        assert_eq!(
            out.status.code(),
            Some(1),
            "{}: {}",
            case.what,
            stderr(&out)
        );
    }
}

/// `case` onto the node at `p`, which it must refuse naming it and `kind_name`, before any
/// work, the node left as it was.
fn refused(case: &Case, p: &Path, kind_name: &str, node: &str) {
    let out = output_within(&mut command(case, p), LIMIT);
    let err = stderr(&out);
    assert_eq!(kind(p), node, "{}: {err}", case.what);
    assert_eq!(out.status.code(), Some(2), "{}: {err}", case.what);
    // A figure's own check names a folder "a folder".
    let named = err.contains(kind_name) || (kind_name == "a directory" && err.contains("a folder"));
    assert!(
        err.contains(&p.display().to_string()) && named,
        "{}: {err}",
        case.what
    );
}

#[test]
fn a_socket_is_refused_with_or_without_force() {
    for case in cases() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join(case.name);
        let _listener = std::os::unix::net::UnixListener::bind(&p).unwrap();
        refused(&case, &p, "a socket", "socket");
        let mut plain = Case {
            what: case.what,
            name: case.name,
            args: case.args.clone(),
        };
        plain.args.retain(|a| a != "--force");
        refused(&plain, &p, "a socket", "socket");
        only(dir.path(), &p, case.what);
    }
}

#[test]
fn a_block_device_is_refused() {
    for case in cases() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join(case.name);
        // A loop device node (7, 250) of the test's own: never opened.
        if !mknod(&p, libc::S_IFBLK, 7, 250) {
            eprintln!("SKIPPED: mknod needs CAP_MKNOD (root); device cases not run");
            return;
        }
        refused(&case, &p, "a block device", "block");
        only(dir.path(), &p, case.what);
    }
}

#[test]
fn a_folder_is_refused_also_in_a_folder_of_outputs() {
    for case in cases() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join(case.name);
        std::fs::create_dir(&p).unwrap();
        refused(&case, &p, "a directory", "dir");
    }
    // A reproduction whose REPORT.md is a folder is refused before any work, --force or not,
    // instead of failing at the end with the figures moved in.
    let dir = tempfile::tempdir().unwrap();
    let report = dir.path().join("REPORT.md");
    std::fs::create_dir(&report).unwrap();
    let mut c = bin();
    c.args(["reproduce", "--quick", "--force", "--out"])
        .arg(dir.path());
    let out = output_within(&mut c, Duration::from_secs(10));
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("REPORT.md") && err.contains("a directory"),
        "{err}"
    );
    only(dir.path(), &report, "reproduce");
}

#[test]
fn an_interrupted_save_never_overwrites_the_brain_it_loaded() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // A brain to start from, named as an earlier interruption would have named it.
    let input = d.join("x.interrupted.ron");
    let mut c = bin();
    c.args([
        "run",
        "--arena",
        &arena("spark-testing.ron"),
        "--controller",
        "spark",
    ])
    .args(["--ticks", "300", "--save-brain"])
    .arg(&input);
    let made = c.output().unwrap();
    assert!(made.status.success(), "{}", stderr(&made));
    let brain = std::fs::read(&input).unwrap();
    // The next name is taken too (another file of the user's).
    let other = d.join("x.interrupted-2.ron");
    let fresh = d.join("x.interrupted-3.ron");
    for (what, mut cmd) in [
        ("run", {
            let mut c = bin();
            c.args([
                "run",
                "--arena",
                &arena("spark-testing.ron"),
                "--controller",
                "spark",
            ])
            .args(["--ticks", "50000000"]);
            c
        }),
        ("experiment spark", {
            let mut c = bin();
            // Learning until the safety cap of actions, several seconds: the signal comes
            // while it learns.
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
    ] {
        std::fs::write(&other, "another file").unwrap();
        let _ = std::fs::remove_file(&fresh);
        cmd.arg("--load-brain")
            .arg(&input)
            .arg("--save-brain")
            .arg(d.join("x.ron"))
            .arg("--force");
        let out = common::interrupt_after(&mut cmd, Duration::from_millis(1500));
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(130), "{what}: {err}");
        assert!(
            std::fs::read(&input).unwrap() == brain,
            "{what}: the interrupted save replaced the brain it loaded"
        );
        assert_eq!(std::fs::read_to_string(&other).unwrap(), "another file");
        assert!(!d.join("x.ron").exists(), "{what}");
        assert!(
            err.contains(&fresh.display().to_string()),
            "{what}: stderr does not name {}: {err}",
            fresh.display()
        );
        // What was learned so far is a brain that loads.
        assert_brain_loads(&fresh, what);
    }
}

/// `brain` loads into a short SPARK run (exit 0); `what` names the case in the failure.
fn assert_brain_loads(brain: &Path, what: &str) {
    let mut load = bin();
    load.args([
        "run",
        "--arena",
        &arena("spark-testing.ron"),
        "--controller",
        "spark",
    ])
    .args(["--ticks", "10", "--load-brain"])
    .arg(brain);
    let load = load.output().unwrap();
    assert!(load.status.success(), "{what}: {}", stderr(&load));
}

/// The staging folders in `dir` (`.spark-rover-staging.*`).
fn staging_folders(dir: &Path) -> Vec<PathBuf> {
    let mut found: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| {
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            name.starts_with(".spark-rover-staging.")
        })
        .collect();
    found.sort();
    found
}

#[test]
fn a_killed_reproductions_staging_folder_is_removed_by_the_next_and_a_live_one_kept() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("R");
    let reproduce = || {
        let mut c = bin();
        c.args(["reproduce", "--quick", "--out"]).arg(&out);
        c
    };
    // SIGKILL once Table 7.2's section starts: the first sections' figures are in the staging
    // folder, which nothing deletes now.
    let o = common::signal_at_line(spawn(&mut reproduce()), "Table 7.2", libc::SIGKILL);
    assert_eq!(o.status.code(), None, "{}", stderr(&o));
    let stale = staging_folders(&out);
    assert_eq!(stale.len(), 1, "{stale:?}");
    assert!(std::fs::read_dir(&stale[0]).unwrap().next().is_some());
    // A staging folder a live run holds (this test, by its lock) is not removed.
    let live = out.join(".spark-rover-staging.Live00.partial");
    std::fs::create_dir(&live).unwrap();
    let held = std::fs::File::open(&live).unwrap();
    use std::os::unix::io::AsRawFd;
    // SAFETY: flock(2) on a descriptor this test owns.
    assert_eq!(unsafe { libc::flock(held.as_raw_fd(), libc::LOCK_EX) }, 0);
    let o = output_within(&mut reproduce(), LIMIT);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(0), "{err}");
    assert!(!stale[0].exists(), "the killed run's staging folder stayed");
    assert!(
        err.contains(&stale[0].display().to_string()) && err.contains("removed"),
        "stderr does not say it: {err}"
    );
    assert!(!err.contains("Live00"), "{err}");
    assert_eq!(staging_folders(&out), vec![live.clone()]);
    assert!(out.join("REPORT.md").exists());
}

#[test]
fn an_interrupted_save_into_a_fifo_writes_into_it_and_nothing_beside_it() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let fifo = d.join("brain.ron");
    mkfifo(&fifo);
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read(&fifo).unwrap())
    };
    let mut cmd = common::run_in_testing("spark");
    cmd.args(["--ticks", "50000000", "--save-brain"])
        .arg(&fifo)
        .arg("--force");
    let out = common::interrupt_after(&mut cmd, Duration::from_millis(1500));
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(130), "{err}");
    // Nothing was saved beside the FIFO: the folder holds only it (checked before the reader
    // is joined, which waits for ever if nothing was written into the FIFO).
    let names: Vec<String> = std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, ["brain.ron"], "{err}");
    assert_eq!(kind(&fifo), "fifo", "{err}");
    assert!(err.contains("written into"), "{err}");
    let got = reader.join().unwrap();
    // The reader got a brain that loads.
    let copy = d.join("copy.ron");
    std::fs::write(&copy, &got).unwrap();
    assert_brain_loads(&copy, "the FIFO's brain");
}

#[test]
fn a_figure_into_a_fifo_is_staged_outside_the_fifos_folder() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("fig.png");
    mkfifo(&fifo);
    let mut cmd = bin();
    cmd.args(["turing", "dispersion", "--force", "--plot"])
        .arg(&fifo);
    let child = spawn(&mut cmd);
    // The figure is drawn in well under this; the writer then waits for the FIFO's reader.
    std::thread::sleep(Duration::from_millis(2500));
    let names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    let got = std::fs::read(&fifo).unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(names, ["fig.png"], "staged beside the FIFO");
    assert!(got.starts_with(b"\x89PNG"), "{} bytes", got.len());
    assert_eq!(kind(&fifo), "fifo");
}
