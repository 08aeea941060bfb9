//! What `--live` costs an episode (issue 18): `basic` and `spark` on
//! `arenas/spark-testing.ron`, seed 1, [`TICKS`] control ticks, three ways, in interleaved
//! rounds (the shared machine's load drifts; a round runs each variant once):
//!
//! - `without`: [`Episode::run`] with no observer;
//! - `live, no client`: the live observer of a running server nobody is connected to (what
//!   `run --live` costs until Foxglove connects; the issue: "within noise of without");
//! - `live, client subscribed`: a WebSocket client (a thread of this process, protocol v1)
//!   subscribed to all nine topics and reading everything, `--speed` unlimited: the
//!   episode's thread copies the tick and hands it to the writer thread, which builds, encodes
//!   and logs the messages to the server.
//!
//! Printed per variant: the median wall time per tick and its change against `without`, the
//! median of the per-round ratios ("paired"), the best round, and the median CPU time per
//! tick of the episode's thread. No criterion: the figures are the interleaved medians.
//!
//! `cargo bench --bench live` (about a minute on the 2-core build machine).

mod common;

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use common::{cpu_s, median, metadata};
use spark_rover::record::{LiveServer, McapObserver, RecordOptions};
use spark_rover::sim::Arena;
use tungstenite::client::IntoClientRequest;
use tungstenite::stream::MaybeTlsStream;
use tungstenite::Message;

/// Control ticks per episode.
const TICKS: u64 = 10_000;
/// Rounds of the interleaved measurement.
const ROUNDS: usize = 15;

/// A client that subscribes to every advertised channel and reads until `stop`.
fn client(url: String, stop: Arc<AtomicBool>, subscribed: Arc<AtomicBool>) {
    let mut request = url.into_client_request().unwrap();
    request
        .headers_mut()
        .insert("Sec-WebSocket-Protocol", "foxglove.sdk.v1".parse().unwrap());
    let (mut ws, _) = tungstenite::connect(request).expect("connects");
    if let MaybeTlsStream::Plain(s) = ws.get_ref() {
        let _ = s.set_read_timeout(Some(Duration::from_millis(100)));
    }
    let mut next = 1u32;
    while !stop.load(Ordering::Relaxed) {
        match ws.read() {
            Ok(Message::Text(text)) => {
                let v: serde_json::Value = serde_json::from_str(&text).unwrap();
                if v["op"] == "advertise" {
                    let subs: Vec<serde_json::Value> = v["channels"]
                        .as_array()
                        .unwrap()
                        .iter()
                        .map(|c| {
                            next += 1;
                            serde_json::json!({"id": next, "channelId": c["id"]})
                        })
                        .collect();
                    let op = serde_json::json!({"op": "subscribe", "subscriptions": subs});
                    ws.send(Message::Text(op.to_string().into())).unwrap();
                }
            }
            Ok(_) => {}
            Err(tungstenite::Error::Io(_)) => {}
            Err(_) => break,
        }
        if next > 1 {
            subscribed.store(true, Ordering::Relaxed);
        }
    }
}

fn episode(arena: &Arena, controller: &str, live: Option<&Arc<LiveServer>>) -> (f64, f64) {
    let (mut world, mut c) = common::setup(arena, controller);
    let mut observer = live.map(|server| {
        McapObserver::open(
            None,
            Some(server),
            &metadata(controller),
            arena,
            &world,
            RecordOptions::default(),
        )
        .expect("observer")
    });
    let (t0, c0) = (Instant::now(), cpu_s(libc::CLOCK_THREAD_CPUTIME_ID));
    common::run(&mut world, c.as_mut(), TICKS, observer.as_mut());
    let per_tick = |s: f64| s / TICKS as f64 * 1e6;
    (
        per_tick(t0.elapsed().as_secs_f64()),
        per_tick(cpu_s(libc::CLOCK_THREAD_CPUTIME_ID) - c0),
    )
}

fn main() {
    // `cargo bench` passes `--bench`; nothing else is taken.
    let arena = common::arena();
    let idle = Arc::new(LiveServer::start("127.0.0.1:0", None, None).expect("server"));
    let watched = Arc::new(LiveServer::start("127.0.0.1:0", None, None).expect("server"));
    let stop = Arc::new(AtomicBool::new(false));
    let subscribed = Arc::new(AtomicBool::new(false));
    let reader = {
        let (url, stop, subscribed) = (watched.url(), stop.clone(), subscribed.clone());
        std::thread::spawn(move || client(url, stop, subscribed))
    };
    watched
        .wait_for_subscriptions(9, Duration::from_secs(30))
        .expect("the client subscribes");
    assert!(subscribed.load(Ordering::Relaxed));
    println!(
        "live: {TICKS} ticks per episode, {ROUNDS} interleaved rounds; µs per tick (change against without)"
    );
    println!(
        "| controller, variant | wall, median | paired | wall, best round | episode-thread CPU |"
    );
    println!("|---|---|---|---|---|");
    for controller in ["basic", "spark"] {
        let variants: [(&str, Option<&Arc<LiveServer>>); 3] = [
            ("without", None),
            ("live, no client", Some(&idle)),
            ("live, client subscribed (unlimited speed)", Some(&watched)),
        ];
        let mut wall = vec![Vec::new(); 3];
        let mut cpu = vec![Vec::new(); 3];
        episode(&arena, controller, None); // warm-up
        for _ in 0..ROUNDS {
            for (i, (_, live)) in variants.iter().enumerate() {
                let (w, c) = episode(&arena, controller, *live);
                wall[i].push(w);
                cpu[i].push(c);
            }
        }
        assert_eq!(idle.subscriptions(), 0);
        let base = median(&wall[0]);
        let best0 = wall[0].iter().copied().fold(f64::INFINITY, f64::min);
        for (i, (name, _)) in variants.iter().enumerate() {
            let m = median(&wall[i]);
            let best = wall[i].iter().copied().fold(f64::INFINITY, f64::min);
            let paired: Vec<f64> = wall[i]
                .iter()
                .zip(&wall[0])
                .map(|(a, b)| (a - b) / b)
                .collect();
            let pct = |x: f64| format!("{:+.1} %", 100.0 * x);
            if i == 0 {
                println!(
                    "| {controller}, {name} | {m:.2} | — | {best:.2} | {:.2} |",
                    median(&cpu[i])
                );
            } else {
                println!(
                    "| {controller}, {name} | {m:.2} ({}) | {} | {best:.2} ({}) | {:.2} |",
                    pct((m - base) / base),
                    pct(median(&paired)),
                    pct((best - best0) / best0),
                    median(&cpu[i])
                );
            }
        }
    }
    stop.store(true, Ordering::Relaxed);
    let _ = reader.join();
    idle.shutdown();
    watched.shutdown();
}
