//! Helpers shared by the end-to-end tests: the binary, run in the crate's folder, and its JSON.
#![allow(dead_code)]

use std::process::{Command, Output};

/// The `spark-rover` binary, run in the crate's folder (so `arenas/…` resolves).
pub fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_spark-rover"));
    c.current_dir(env!("CARGO_MANIFEST_DIR"));
    c
}

/// Run `cmd`, asserting it succeeded (showing its stderr otherwise).
pub fn succeed(cmd: &mut Command) -> Output {
    let out = cmd.output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// Run `cmd`, asserting it succeeded, and parse its stdout as one JSON document.
pub fn json_of(cmd: &mut Command) -> serde_json::Value {
    serde_json::from_slice(&succeed(cmd).stdout).unwrap()
}

/// `spark-rover ARGS…`'s JSON output.
pub fn json(args: &[&str]) -> serde_json::Value {
    json_of(bin().args(args))
}

/// The absolute path of `arenas/NAME`.
pub fn arena(name: &str) -> String {
    format!("{}/arenas/{name}", env!("CARGO_MANIFEST_DIR"))
}

/// `experiment spark` arguments for a short protocol on the shipped arenas: 20 learning
/// targets at most, a test every 1000 actions, 2000 learning actions at most.
pub fn short_spark_protocol() -> Vec<String> {
    [
        "--learning-arena",
        &arena("spark-learning.ron"),
        "--testing-arena",
        &arena("spark-testing.ron"),
        "--max-targets",
        "20",
        "--test-every",
        "1000",
        "--max-actions",
        "2000",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect()
}

/// Drop wall-clock fields (`seconds`, `elapsed_s`), which differ between any two runs.
pub fn without_timings(v: &mut serde_json::Value) {
    match v {
        serde_json::Value::Object(m) => {
            m.remove("seconds");
            m.remove("elapsed_s");
            m.values_mut().for_each(without_timings);
        }
        serde_json::Value::Array(a) => a.iter_mut().for_each(without_timings),
        _ => {}
    }
}

/// Compare `now` with the golden map in `path`, or, with `SPARK_ROVER_BLESS` set, write `now`
/// there as `text(now)`. Fails listing every key whose entry differs, and says how to
/// regenerate the file (`cargo test --release --test TEST` with the variable set).
pub fn check_golden<E>(
    path: &str,
    test: &str,
    what: &str,
    now: &std::collections::BTreeMap<String, E>,
    text: impl Fn(&std::collections::BTreeMap<String, E>) -> String,
) where
    E: serde::de::DeserializeOwned + PartialEq + std::fmt::Debug,
{
    let regenerate = format!("SPARK_ROVER_BLESS=1 cargo test --release --test {test}");
    if std::env::var_os("SPARK_ROVER_BLESS").is_some() {
        std::fs::write(path, text(now)).unwrap();
        eprintln!("wrote {path}");
        return;
    }
    let golden_text = std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("cannot read {path} ({e}); create it with {regenerate}"));
    let golden: std::collections::BTreeMap<String, E> = serde_json::from_str(&golden_text).unwrap();
    let diffs: Vec<String> = golden
        .keys()
        .chain(now.keys())
        .collect::<std::collections::BTreeSet<_>>()
        .into_iter()
        .filter(|k| golden.get(*k) != now.get(*k))
        .map(|k| format!("{k}: golden {:?}, now {:?}", golden.get(k), now.get(k)))
        .collect();
    assert!(
        diffs.is_empty(),
        "{what} changed; if deliberate, regenerate with {regenerate}\n{}",
        diffs.join("\n")
    );
}

/// The metadata the recorder tests give their synthetic episodes.
pub fn synthetic_metadata() -> spark_rover::record::RunMetadata {
    spark_rover::record::RunMetadata {
        arena: "synthetic".into(),
        controller: "fake".into(),
        ..Default::default()
    }
}

/// A small tmpfs mounted for full-disk cases, unmounted when dropped.
pub struct Tmpfs(pub std::path::PathBuf);

impl Tmpfs {
    /// A `size` tmpfs, or `None` (with a message) where this process may not mount one.
    pub fn mount(size: &str) -> Option<(tempfile::TempDir, Tmpfs)> {
        let dir = tempfile::tempdir().unwrap();
        let point = dir.path().join("disk");
        std::fs::create_dir(&point).unwrap();
        let ok = std::process::Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={size}"), "tmpfs"])
            .arg(&point)
            .stderr(std::process::Stdio::null())
            .status()
            .is_ok_and(|s| s.success());
        if !ok {
            eprintln!("SKIPPED: cannot mount a tmpfs here (needs root); full-disk cases not run");
            return None;
        }
        Some((dir, Tmpfs(point)))
    }
}

impl Drop for Tmpfs {
    fn drop(&mut self) {
        let _ = std::process::Command::new("umount").arg(&self.0).status();
    }
}

/// `out`'s stderr as text.
pub fn stderr(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// `spark-rover run --arena arenas/spark-testing.ron --controller CONTROLLER` (the arena by
/// its path in the crate); each test adds its flags.
pub fn run_in_testing(controller: &str) -> Command {
    let mut cmd = bin();
    cmd.args([
        "run",
        "--arena",
        &arena("spark-testing.ron"),
        "--controller",
        controller,
    ]);
    cmd
}

/// Start `cmd` with its stdout and stderr piped.
pub fn spawn(cmd: &mut std::process::Command) -> std::process::Child {
    cmd.stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap()
}

/// Read `child`'s stderr (piped, as [`spawn`] leaves it) up to the first line that contains
/// `marker`, send it `sig`, and wait for it: its output, with all it wrote on stderr. A
/// signal timed by the child's own progress, not by a sleep, so that a faster machine cannot
/// finish the work first. If the child ends without printing `marker`, no signal is sent.
pub fn signal_at_line(
    mut child: std::process::Child,
    marker: &str,
    sig: i32,
) -> std::process::Output {
    use std::io::{BufRead, Read};
    let mut err = std::io::BufReader::new(child.stderr.take().expect("stderr piped"));
    let mut seen = String::new();
    let mut line = String::new();
    while err.read_line(&mut line).unwrap() > 0 {
        seen.push_str(&line);
        if line.contains(marker) {
            signal(&child, sig);
            break;
        }
        line.clear();
    }
    err.read_to_string(&mut seen).unwrap();
    let mut out = child.wait_with_output().unwrap();
    out.stderr = seen.into_bytes();
    out
}

/// [`spawn`] `cmd`, send it SIGINT after `after`, and wait for it: its output. For a run that
/// works far longer than `after` (a learning run capped at millions of ticks), so the signal
/// falls inside its work.
pub fn interrupt_after(
    cmd: &mut std::process::Command,
    after: std::time::Duration,
) -> std::process::Output {
    let child = spawn(cmd);
    std::thread::sleep(after);
    signal(&child, libc::SIGINT);
    child.wait_with_output().unwrap()
}

/// Send `sig` to `child`.
pub fn signal(child: &std::process::Child, sig: i32) {
    // SAFETY: kill(2) on a child of this process, which has not been waited for yet.
    let r = unsafe { libc::kill(child.id() as libc::pid_t, sig) };
    assert_eq!(r, 0, "kill failed");
}

/// Every entry of `dir` whose name holds `.partial` (temporary files, staging folders).
pub fn partials(dir: &std::path::Path) -> Vec<std::path::PathBuf> {
    std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| p.to_string_lossy().contains(".partial"))
        .collect()
}

/// Run `cmd`, killing it after `timeout`: its output, or `None` when it overran. Its pipes
/// are drained while it runs (a full pipe would stall it).
pub fn run_bounded(
    cmd: &mut std::process::Command,
    timeout: std::time::Duration,
) -> Option<std::process::Output> {
    use std::io::Read;
    let mut child = spawn(cmd);
    let drain = |mut r: Box<dyn Read + Send>| {
        std::thread::spawn(move || {
            let mut buf = Vec::new();
            let _ = r.read_to_end(&mut buf);
            buf
        })
    };
    let out = drain(Box::new(child.stdout.take().unwrap()));
    let err = drain(Box::new(child.stderr.take().unwrap()));
    let start = std::time::Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break Some(status);
        }
        if start.elapsed() > timeout {
            let _ = child.kill();
            let _ = child.wait();
            break None;
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    };
    let (stdout, stderr) = (out.join().unwrap(), err.join().unwrap());
    status.map(|status| std::process::Output {
        status,
        stdout,
        stderr,
    })
}

/// A SPARK protocol of a fraction of a second per seed.
pub fn tiny_spark() -> Vec<String> {
    [
        "experiment",
        "spark",
        "--learning-arena",
        &arena("spark-learning.ron"),
        "--testing-arena",
        &arena("spark-testing.ron"),
        "--max-targets",
        "2",
        "--test-every",
        "100",
        "--max-actions",
        "200",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect()
}

/// Reads the run's stderr until it says where it listens; the rest is passed on to `rest`.
pub fn live_url(
    child: &mut std::process::Child,
    deadline: std::time::Duration,
) -> (String, std::sync::mpsc::Receiver<String>) {
    use std::io::BufRead;
    use std::time::{Duration, Instant};
    let stderr = child.stderr.take().unwrap();
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        for line in std::io::BufReader::new(stderr).lines() {
            let Ok(line) = line else { break };
            if tx.send(line).is_err() {
                break;
            }
        }
    });
    let start = Instant::now();
    let mut seen = String::new();
    while start.elapsed() < deadline {
        match rx.recv_timeout(Duration::from_millis(200)) {
            Ok(line) => {
                if let Some(at) = line.find("ws://") {
                    let url: String = line[at..]
                        .chars()
                        .take_while(|c| !c.is_whitespace())
                        .collect();
                    return (url, rx);
                }
                seen.push_str(&line);
                seen.push('\n');
            }
            Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {}
            Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => break,
        }
    }
    let _ = child.kill();
    panic!("the run never said where it listens; stderr:\n{seen}");
}
