//! A live run never waits for a viewer: subscribers that never read lose messages, the run ends
//! in about the time it takes without them, and one SIGINT ends it with 130 at any moment. The
//! server also bounds its connections.

mod common;

use std::net::TcpStream;
use std::process::{Child, Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use serde_json::{json, Value};
use tungstenite::client::IntoClientRequest;
use tungstenite::stream::MaybeTlsStream;
use tungstenite::{Message, WebSocket};

use common::{arena, bin};

/// Long enough for any step on a loaded machine; the run's own stalls were minutes.
const DEADLINE: Duration = Duration::from_secs(60);

/// Spawns `run --ticks N --live 127.0.0.1:0 --speed max` (waiting for `wait` subscriptions
/// first, if any): the child, its URL and its stderr lines.
fn spawn_live(ticks: &str, wait: Option<&str>) -> (Child, String, mpsc::Receiver<String>) {
    spawn_live_at(ticks, "max", wait)
}

/// [`spawn_live`] at `--speed speed`.
fn spawn_live_at(
    ticks: &str,
    speed: &str,
    wait: Option<&str>,
) -> (Child, String, mpsc::Receiver<String>) {
    let mut cmd: Command = common::run_in_testing("spark");
    cmd.args(["--ticks", ticks, "--live", "127.0.0.1:0", "--speed", speed]);
    if let Some(n) = wait {
        cmd.args(["--live-wait", n]);
    }
    let mut child = cmd
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let (url, stderr) = common::live_url(&mut child, DEADLINE);
    (child, url, stderr)
}

/// A viewer that subscribes to every channel and then never reads again.
fn stuck_subscriber(url: &str) -> WebSocket<MaybeTlsStream<TcpStream>> {
    let mut request = url.into_client_request().unwrap();
    request
        .headers_mut()
        .insert("Sec-WebSocket-Protocol", "foxglove.sdk.v1".parse().unwrap());
    let (mut ws, _) = tungstenite::connect(request).expect("connects");
    if let MaybeTlsStream::Plain(s) = ws.get_ref() {
        s.set_read_timeout(Some(Duration::from_millis(500)))
            .unwrap();
    }
    let start = Instant::now();
    while start.elapsed() < DEADLINE {
        let Ok(Message::Text(text)) = ws.read() else {
            continue;
        };
        let v: Value = serde_json::from_str(&text).unwrap();
        if v["op"] != "advertise" {
            continue;
        }
        let subscribe: Vec<Value> = v["channels"]
            .as_array()
            .unwrap()
            .iter()
            .enumerate()
            .map(|(i, c)| json!({"id": i + 1, "channelId": c["id"]}))
            .collect();
        let op = json!({"op": "subscribe", "subscriptions": subscribe});
        ws.send(Message::Text(op.to_string().into())).unwrap();
        return ws;
    }
    panic!("no advertisement");
}

/// Waits for the child to exit: its status and how long it took from `since`.
fn wait_exit(child: &mut Child, since: Instant) -> (std::process::ExitStatus, Duration) {
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            return (status, since.elapsed());
        }
        if since.elapsed() > Duration::from_secs(300) {
            let _ = child.kill();
            let _ = child.wait();
            panic!("the run did not end in 300 s");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// How long `run --ticks TICKS --live --speed SPEED` takes with `viewers` stuck subscribers,
/// from the moment it says where it listens (the viewers' handshakes included).
fn run_with_stuck_viewers(ticks: &str, speed: &str, viewers: usize) -> Duration {
    // The first viewer's subscriptions start the run (--live-wait counts up to 9); the others
    // join within its first moments.
    let (mut child, url, _stderr) = spawn_live_at(ticks, speed, (viewers > 0).then_some("9"));
    let start = Instant::now();
    let clients: Vec<_> = (0..viewers).map(|_| stuck_subscriber(&url)).collect();
    let (status, took) = wait_exit(&mut child, start);
    drop(clients);
    assert!(status.success(), "{status:?}");
    took
}

#[test]
fn subscribers_that_never_read_do_not_slow_the_run() {
    // At --speed 100, 4000 ticks take 4 s; unpaced, 40 000 take about a second here (4000
    // would take less than the viewers' handshakes).
    for (ticks, speed) in [("40000", "max"), ("4000", "100")] {
        let alone = run_with_stuck_viewers(ticks, speed, 0);
        let stuck = run_with_stuck_viewers(ticks, speed, 3);
        eprintln!(
            "{ticks} ticks at --speed {speed}: {alone:?} without viewers, {stuck:?} with 3 stuck ones"
        );
        // The stall this guards against took minutes; the slack absorbs a loaded machine.
        assert!(
            stuck <= alone * 2 + Duration::from_secs(2),
            "--speed {speed}: with 3 stuck viewers {stuck:?}, without {alone:?}"
        );
    }
}

#[test]
fn one_sigint_ends_a_run_whose_viewers_are_stuck() {
    let (mut child, url, _stderr) = spawn_live("100000000", Some("9"));
    let clients: Vec<_> = (0..3).map(|_| stuck_subscriber(&url)).collect();
    // Long enough for every socket buffer between the server and the viewers to fill.
    std::thread::sleep(Duration::from_secs(3));
    assert!(child.try_wait().unwrap().is_none(), "the run ended early");
    common::signal(&child, libc::SIGINT);
    let (status, took) = wait_exit(&mut child, Instant::now());
    drop(clients);
    assert_eq!(status.code(), Some(130), "{status:?}");
    assert!(
        took < Duration::from_secs(2),
        "SIGINT took {took:?} to end the run"
    );
}

#[test]
fn connections_beyond_the_bound_are_closed_not_given_a_thread_each() {
    let (mut child, url, _stderr) = spawn_live("100000000", None);
    let addr = url
        .trim_start_matches("ws://")
        .trim_end_matches('/')
        .to_string();
    // Half-open connections: they connect and never send a handshake.
    let idle: Vec<TcpStream> = (0..300)
        .filter_map(|_| TcpStream::connect(&addr).ok())
        .collect();
    std::thread::sleep(Duration::from_millis(500));
    let threads = std::fs::read_dir(format!("/proc/{}/task", child.id()))
        .unwrap()
        .count();
    common::signal(&child, libc::SIGINT);
    let (status, _) = wait_exit(&mut child, Instant::now());
    drop(idle);
    assert_eq!(status.code(), Some(130), "{status:?}");
    assert!(
        threads < 100,
        "{threads} threads with 300 idle connections: each got one"
    );
}

#[test]
fn a_speed_that_would_never_end_is_refused() {
    for speed in ["1e-300", "0.0001", "1e7"] {
        let out = bin()
            .args([
                "run",
                "--arena",
                &arena("spark-testing.ron"),
                "--ticks",
                "10",
            ])
            .args(["--live", "127.0.0.1:0", "--speed", speed])
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "--speed {speed}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("0.001") && err.contains(speed), "{err}");
    }
}
