//! `run --live` end to end (issue 18): a WebSocket client speaking Foxglove's WebSocket
//! protocol v1 (written here from the protocol's spec: JSON text frames, binary message
//! frames; the `foxglove` SDK 0.30's server negotiates it under its current name
//! `foxglove.sdk.v1`, formerly `foxglove.websocket.v1`, which it accepts through the run's
//! front door that renames it) connects
//! to a running episode, subscribes to `/tf`, `/perception/pattern` and `/controller/scalars`,
//! decodes what it receives with the advertised schemas, and finds the messages of a recording
//! of the same seed, in the same order, with the same log times. `--live-wait 3` makes the run
//! wait for the three subscriptions before its first tick (the flag exists for this: scripts
//! and tests), `--speed 40` paces it (0.1 s ticks at 40×: 150 ticks in under half a second).
//! A client joining `experiment spark --live` mid-run (no `--live-wait`: the run starts before
//! any client) is advertised the recording's channels and gets the rest of the learning run,
//! the recording's messages from the middle on, then the later episodes whole; the report is
//! the same as without `--live`.
//! Also: a busy address exits 2 naming it, before any work.

mod common;

use std::collections::BTreeMap;
use std::io::Read;
use std::net::TcpStream;
use std::process::{Child, Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use base64::Engine as _;
use common::{arena, bin};

/// [`common::live_url`] with this file's deadline.
fn live_url(child: &mut Child) -> (String, mpsc::Receiver<String>) {
    common::live_url(child, DEADLINE)
}
use prost_reflect::{DescriptorPool, DynamicMessage, MessageDescriptor};
use serde_json::{json, Value};
use tungstenite::client::IntoClientRequest;
use tungstenite::stream::MaybeTlsStream;
use tungstenite::{Message, WebSocket};

const TOPICS: [&str; 3] = ["/tf", "/perception/pattern", "/controller/scalars"];
const TICKS: &str = "150";
const SEED: &str = "4";
/// Every wait of the test ends by this.
const DEADLINE: Duration = Duration::from_secs(20);

/// A message as both sides give it: topic, log time (ns), payload.
type Logged = (String, u64, Vec<u8>);

/// A message of one topic: log time (ns), payload.
type Stamped = (u64, Vec<u8>);

/// The decoder of one topic: protobuf with its descriptor, or JSON.
#[derive(Clone)]
enum Decoder {
    Proto(MessageDescriptor),
    Json,
}

/// The payload decoded: the protobuf message as JSON (prost-reflect's mapping) or the JSON.
fn decode(decoder: &Decoder, data: &[u8]) -> Value {
    match decoder {
        Decoder::Proto(desc) => {
            let msg = DynamicMessage::decode(desc.clone(), data).expect("decodes with its schema");
            serde_json::to_value(&msg).expect("as JSON")
        }
        Decoder::Json => serde_json::from_slice(data).expect("JSON"),
    }
}

fn proto_decoder(schema: &[u8], name: &str) -> Decoder {
    let pool = DescriptorPool::decode(schema).expect("a FileDescriptorSet");
    Decoder::Proto(
        pool.get_message_by_name(name)
            .expect("the schema's message"),
    )
}

/// The recording's messages on [`TOPICS`] and their decoders.
fn recorded(path: &std::path::Path) -> (Vec<Logged>, BTreeMap<String, Decoder>) {
    let data = std::fs::read(path).unwrap();
    let mut out = Vec::new();
    let mut decoders = BTreeMap::new();
    for m in mcap::MessageStream::new(&data).unwrap() {
        let m = m.unwrap();
        let topic = m.channel.topic.clone();
        if !TOPICS.contains(&topic.as_str()) {
            continue;
        }
        decoders.entry(topic.clone()).or_insert_with(|| {
            let schema = m.channel.schema.as_ref().expect("a schema");
            match schema.encoding.as_str() {
                "protobuf" => proto_decoder(&schema.data, &schema.name),
                _ => Decoder::Json,
            }
        });
        out.push((topic, m.log_time, m.data.to_vec()));
    }
    (out, decoders)
}

fn connect(url: &str) -> WebSocket<MaybeTlsStream<TcpStream>> {
    connect_as(url, "foxglove.sdk.v1")
}

/// Connects offering only `subprotocol`, and checks that the server chose it.
fn connect_as(url: &str, subprotocol: &str) -> WebSocket<MaybeTlsStream<TcpStream>> {
    let mut request = url.into_client_request().unwrap();
    request
        .headers_mut()
        .insert("Sec-WebSocket-Protocol", subprotocol.parse().unwrap());
    let (ws, response) = tungstenite::connect(request).expect("connects");
    assert_eq!(
        response
            .headers()
            .get("Sec-WebSocket-Protocol")
            .and_then(|v| v.to_str().ok()),
        Some(subprotocol)
    );
    if let MaybeTlsStream::Plain(s) = ws.get_ref() {
        s.set_read_timeout(Some(Duration::from_millis(500)))
            .unwrap();
    }
    ws
}

/// Spawns `run` streaming live on a free loopback port, waiting for 3 subscribed topics before
/// its first tick, at 40× real time: the child, the URL it printed and its stderr lines.
fn spawn_live_waiting(run: &mut Command) -> (Child, String, mpsc::Receiver<String>) {
    let mut child = run
        .args(["--live", "127.0.0.1:0", "--live-wait", "3", "--speed", "40"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let (url, stderr) = live_url(&mut child);
    (child, url, stderr)
}

/// `spark-rover run --arena arenas/spark-testing.ron --ticks N`: each test adds its flags.
fn run_ticks(ticks: &str) -> Command {
    let mut run = bin();
    run.args([
        "run",
        "--arena",
        &arena("spark-testing.ron"),
        "--ticks",
        ticks,
    ]);
    run
}

#[test]
fn a_live_episode_streams_the_recording_s_messages() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("ref.mcap");
    let episode = ["--controller", "spark", "--seed", SEED, "--json"];
    common::succeed(
        run_ticks(TICKS)
            .args(episode)
            .args(["--record", path.to_str().unwrap()]),
    );
    let (want, decoders) = recorded(&path);
    assert_eq!(want.len(), 3 * 150, "the reference recording");

    let (mut child, url, stderr) = spawn_live_waiting(run_ticks(TICKS).args(episode));
    let mut ws = connect(&url);

    let session = listen(&mut ws, &TOPICS);
    let waited = wait(&mut child);
    let rest: Vec<String> = stderr.try_iter().collect();
    assert!(waited.success(), "the run failed: {}", rest.join("\n"));
    assert!(
        session.closed,
        "the server did not close the connection at the end"
    );
    assert_eq!(
        session.subscribed,
        3,
        "advertised: {:?}",
        session.advertised.keys()
    );
    let got = &session.order;

    // Per topic, the same messages in the same order (the three topics interleave the same
    // way too, but the test does not depend on the server's send order across topics).
    for topic in TOPICS {
        let mine: Vec<&Logged> = got.iter().filter(|m| m.0 == topic).collect();
        let theirs: Vec<&Logged> = want.iter().filter(|m| m.0 == topic).collect();
        assert_eq!(mine.len(), theirs.len(), "{topic}: messages received");
        let live_decoder = session.advertised[topic].2.clone();
        for (m, r) in mine.iter().zip(&theirs) {
            assert_eq!(m.1, r.1, "{topic}: log time");
            let (a, b) = (decode(&live_decoder, &m.2), decode(&decoders[topic], &r.2));
            assert_eq!(a, b, "{topic} at {} ns", m.1);
            assert_eq!(m.2, r.2, "{topic} at {} ns: bytes", m.1);
        }
        // The decoded messages say something: the transform moves, the scalars have values.
        let first = decode(&live_decoder, &mine[0].2);
        let last = decode(&live_decoder, &mine[mine.len() - 1].2);
        assert_ne!(first, last, "{topic}");
    }
    // Log time = simulated time: the last of 150 ticks of 0.1 s at 15 s (dt is an f32).
    let last = got.iter().map(|m| m.1).max().unwrap();
    assert_eq!(Some(last), want.iter().map(|m| m.1).max());
    assert!((last as f64 * 1e-9 - 15.0).abs() < 1e-3, "{last} ns");
    // The viewer's clock: the server has the `time` capability and broadcasts the simulated
    // time of the ticks it sends, never going back and never past the last message.
    assert!(
        session.capabilities.iter().any(|c| c == "time"),
        "{:?}",
        session.capabilities
    );
    assert!(!session.times.is_empty(), "no time broadcast");
    assert!(session.times.windows(2).all(|w| w[0] <= w[1]));
    assert!(*session.times.last().unwrap() <= last);
}

/// What a client received from the live server, until the server closed the connection or
/// [`DEADLINE`].
struct Session {
    /// Every advertised channel: topic → (channel id, schema name, decoder).
    advertised: BTreeMap<String, (u64, String, Decoder)>,
    /// How many of the asked topics were subscribed.
    subscribed: usize,
    /// Every message in arrival order across topics.
    order: Vec<Logged>,
    /// The server closed the connection (the run ended).
    closed: bool,
    /// The capabilities the server advertised in its `serverInfo`.
    capabilities: Vec<String>,
    /// The times the server broadcast (opcode 2), in arrival order.
    times: Vec<u64>,
    /// Every advertised channel's schema text: topic → schema.
    schemas: BTreeMap<String, String>,
    /// How many `serverInfo` messages came (each a session).
    server_infos: usize,
}

/// Read the server's messages, subscribing to `topics` as they are advertised.
fn listen(ws: &mut WebSocket<MaybeTlsStream<TcpStream>>, topics: &[&str]) -> Session {
    let start = Instant::now();
    let mut session = Session {
        advertised: BTreeMap::new(),
        subscribed: 0,
        order: Vec::new(),
        closed: false,
        capabilities: Vec::new(),
        times: Vec::new(),
        schemas: BTreeMap::new(),
        server_infos: 0,
    };
    let mut subscriptions: BTreeMap<u32, String> = BTreeMap::new();
    while start.elapsed() < DEADLINE {
        let msg = match ws.read() {
            Ok(m) => m,
            Err(tungstenite::Error::Io(e))
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                ) =>
            {
                continue
            }
            // The server stopped at the end of the run.
            Err(_) => {
                session.closed = true;
                break;
            }
        };
        match msg {
            Message::Text(text) => {
                let v: Value = serde_json::from_str(&text).unwrap();
                if v["op"] == "serverInfo" {
                    session.server_infos += 1;
                    session.capabilities = v["capabilities"]
                        .as_array()
                        .into_iter()
                        .flatten()
                        .filter_map(|c| c.as_str().map(str::to_string))
                        .collect();
                }
                if v["op"] != "advertise" {
                    continue;
                }
                let mut subscribe = Vec::new();
                for c in v["channels"].as_array().unwrap() {
                    let topic = c["topic"].as_str().unwrap().to_string();
                    let id = c["id"].as_u64().unwrap();
                    let schema_name = c["schemaName"].as_str().unwrap().to_string();
                    if topics.contains(&topic.as_str()) {
                        let sub = subscriptions.len() as u32 + 1;
                        subscriptions.insert(sub, topic.clone());
                        subscribe.push(json!({"id": sub, "channelId": id}));
                    }
                    let schema = c["schema"].as_str().unwrap_or_default().to_string();
                    session.schemas.insert(topic.clone(), schema);
                    session
                        .advertised
                        .insert(topic, (id, schema_name, channel_decoder(c)));
                }
                if !subscribe.is_empty() {
                    let op = json!({"op": "subscribe", "subscriptions": subscribe});
                    ws.send(Message::Text(op.to_string().into())).unwrap();
                }
            }
            Message::Binary(bytes) => {
                // opcode 2: time = u64 ns.
                if bytes.first() == Some(&2) && bytes.len() >= 9 {
                    session
                        .times
                        .push(u64::from_le_bytes(bytes[1..9].try_into().unwrap()));
                    continue;
                }
                // opcode 1: message data = u32 subscription id, u64 log time, payload.
                if bytes.first() != Some(&1) {
                    continue;
                }
                let sub = u32::from_le_bytes(bytes[1..5].try_into().unwrap());
                let log_time = u64::from_le_bytes(bytes[5..13].try_into().unwrap());
                let topic = subscriptions[&sub].clone();
                session.order.push((topic, log_time, bytes[13..].to_vec()));
            }
            Message::Close(_) => {
                session.closed = true;
                break;
            }
            _ => {}
        }
    }
    session.subscribed = subscriptions.len();
    session
}

impl Session {
    /// Each subscribed topic's messages, in arrival order: (log time ns, payload).
    fn by_topic(&self) -> BTreeMap<String, Vec<Stamped>> {
        let mut got: BTreeMap<String, Vec<Stamped>> = BTreeMap::new();
        for (topic, ns, payload) in &self.order {
            got.entry(topic.clone())
                .or_default()
                .push((*ns, payload.clone()));
        }
        got
    }
}

/// The child's exit status, killing it after the deadline.
fn wait(child: &mut Child) -> std::process::ExitStatus {
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            let mut out = String::new();
            if let Some(mut s) = child.stdout.take() {
                let _ = s.read_to_string(&mut out);
            }
            return status;
        }
        if start.elapsed() > DEADLINE {
            let _ = child.kill();
            panic!("the run did not end");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Foxglove Studio 1.x and Lichtblick before its rename offer only the protocol's former name,
/// `foxglove.websocket.v1`: they are answered under that name and get the same messages.
#[test]
fn a_client_offering_the_former_subprotocol_name_gets_the_episode() {
    let (mut child, url, stderr) =
        spawn_live_waiting(run_ticks(TICKS).args(["--controller", "spark", "--seed", SEED]));
    let mut ws = connect_as(&url, "foxglove.websocket.v1");
    let session = listen(&mut ws, &TOPICS);
    let waited = wait(&mut child);
    let rest: Vec<String> = stderr.try_iter().collect();
    assert!(waited.success(), "the run failed: {}", rest.join("\n"));
    assert!(session.closed, "the server did not close the connection");
    assert_eq!(session.subscribed, 3);
    let got = session.by_topic();
    for topic in TOPICS {
        assert_eq!(got[topic].len(), 150, "{topic}: messages received");
        let decoder = &session.advertised[topic].2;
        // Every message decodes with the advertised schema.
        for (_, payload) in &got[topic] {
            let _ = decode(decoder, payload);
        }
    }
}

#[test]
fn a_busy_address_exits_2_naming_it_before_any_work() {
    let taken = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = taken.local_addr().unwrap().to_string();
    let dir = tempfile::tempdir().unwrap();
    let record = dir.path().join("never.mcap");
    let out = run_ticks("10")
        .args(["--live", &addr, "--record", record.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains(&addr), "{stderr}");
    assert!(
        out.stdout.is_empty(),
        "no work: {}",
        String::from_utf8_lossy(&out.stdout)
    );
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        0,
        "no file written"
    );
}

#[test]
fn a_server_on_all_interfaces_names_an_address_a_client_can_connect_to() {
    let mut child = run_ticks("100000")
        .args(["--live", "0.0.0.0:0", "--speed", "1"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let (url, rx) = live_url(&mut child);
    let line = rx.try_recv().unwrap_or_default();
    assert!(!url.contains("0.0.0.0"), "{url} {line}");
    assert!(url.starts_with("ws://127.0.0.1:"), "{url}");
    // The address it names accepts the viewer's handshake.
    let ws = connect(&url);
    drop(ws);
    let _ = child.kill();
    let _ = child.wait();
}

#[test]
fn speed_and_live_wait_need_live() {
    for extra in [["--speed", "2"], ["--live-wait", "1"]] {
        let out = run_ticks("5").args(extra).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{extra:?}");
    }
    let out = run_ticks("5")
        .args(["--live", "127.0.0.1:0", "--speed", "0"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2), "--speed 0");
}

/// `experiment spark` of [`JOIN_SEED`] learning up to [`JOIN_TARGETS`] targets: its episodes
/// [`EPISODES`], 573 ticks of 0.1 s for the first test, 5547 learning ticks (554.7 s
/// simulated), then 5357 for the final tests; at `--speed 150` the learning run is from about
/// 0.4 s to 4.1 s of the run's 7.7 s.
fn experiment_spark() -> Command {
    let mut run = bin();
    run.args([
        "experiment",
        "spark",
        "--seed",
        JOIN_SEED,
        "--max-targets",
        JOIN_TARGETS,
        "--json",
    ]);
    run
}

const JOIN_SEED: &str = "1";
const JOIN_TARGETS: &str = "200";
/// The episodes of [`experiment_spark`], in the order they run, as `--record-dir` names them:
/// the test after 0 actions, learning, the final tests of learned, fixed and random.
const EPISODES: [&str; 5] = [
    "spark-test-after0-spark-seed1",
    "spark-learning-spark-seed1",
    "spark-test-spark-seed1",
    "spark-test-basic-seed1",
    "spark-test-random-seed1",
];
/// The topics the joining client subscribes to.
const JOIN_TOPICS: [&str; 3] = ["/tf", "/controller/scalars", "/arena"];

/// A recording's topics with their schema names, and its messages on `topic` (log time,
/// payload).
fn recording(path: &std::path::Path, topic: &str) -> (BTreeMap<String, String>, Vec<Stamped>) {
    let data = std::fs::read(path).unwrap();
    let mut topics = BTreeMap::new();
    let mut out = Vec::new();
    for m in mcap::MessageStream::new(&data).unwrap() {
        let m = m.unwrap();
        let schema = m
            .channel
            .schema
            .as_ref()
            .map_or(String::new(), |s| s.name.clone());
        topics.insert(m.channel.topic.clone(), schema);
        if m.channel.topic == topic {
            out.push((m.log_time, m.data.to_vec()));
        }
    }
    (topics, out)
}

/// Split one topic's messages, as received, into the episodes: log time goes back at each new
/// episode (its clock starts again), and never goes back within one (a tick's messages on one
/// topic share its time: the live clearing of the last episode's arena and the new arena).
fn by_episode(got: &[Stamped]) -> Vec<Vec<Stamped>> {
    let mut episodes: Vec<Vec<Stamped>> = Vec::new();
    for m in got {
        match episodes.last_mut() {
            Some(e) if e.last().is_some_and(|last| last.0 <= m.0) => e.push(m.clone()),
            _ => episodes.push(vec![m.clone()]),
        }
    }
    episodes
}

/// The gap "a client joining `experiment --live` mid-run": the experiment runs without
/// `--live-wait` (it starts before any client), a client connects while the learning run is
/// under way, is advertised the recording's channels, subscribes, and gets the rest of the
/// learning run (the same `/tf` messages as a recording of that seed, from the middle on,
/// log times increasing), then each later episode from its first tick; the run still ends
/// normally with the same report as without `--live`.
#[test]
fn a_client_joining_an_experiment_mid_run_gets_the_rest_of_it() {
    let dir = tempfile::tempdir().unwrap();
    let reference =
        common::succeed(experiment_spark().args(["--record-dir", dir.path().to_str().unwrap()]));
    let mut want_report: Value = serde_json::from_slice(&reference.stdout).unwrap();
    common::without_timings(&mut want_report);
    let file = |episode: &str| dir.path().join(format!("{episode}.mcap"));
    let (want_topics, _) = recording(&file(EPISODES[1]), "");
    let want: BTreeMap<&str, Vec<Vec<Stamped>>> = JOIN_TOPICS
        .iter()
        .map(|&t| {
            (
                t,
                EPISODES.iter().map(|e| recording(&file(e), t).1).collect(),
            )
        })
        .collect();
    assert!(want["/tf"][1].len() > 40, "the reference learning run");

    let mut child = experiment_spark()
        .args(["--live", "127.0.0.1:0", "--speed", "150"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdout = child.stdout.take().unwrap();
    let report = std::thread::spawn(move || {
        let mut out = String::new();
        stdout.read_to_string(&mut out).map(|_| out)
    });
    let (url, stderr) = live_url(&mut child);
    // The learning run is under way (its 3.7 s started when the server did), nobody watching.
    std::thread::sleep(Duration::from_millis(1500));
    let mut ws = connect(&url);

    let session = listen(&mut ws, &JOIN_TOPICS);
    let got = session.by_topic();
    let Session {
        advertised, closed, ..
    } = session;
    let waited = wait(&mut child);
    let rest: Vec<String> = stderr.try_iter().collect();
    assert!(waited.success(), "the run failed: {}", rest.join("\n"));
    assert!(closed, "the server did not close the connection at the end");

    // The late client was advertised the recording's channels, with its schemas.
    let names: BTreeMap<String, String> = advertised
        .iter()
        .map(|(t, (_, schema, _))| (t.clone(), schema.clone()))
        .collect();
    assert_eq!(names, want_topics, "advertised channels");

    // Per topic: nothing of the first test (over before the client came), the learning run
    // joined in the middle, then each final test whole, from its first tick.
    for topic in JOIN_TOPICS {
        let mine = by_episode(got.get(topic).map_or(&[][..], |v| v));
        let theirs = &want[topic][1..];
        let times = |e: &[Stamped]| e.iter().map(|m| m.0).collect::<Vec<_>>();
        assert_eq!(
            mine.len(),
            theirs.len(),
            "{topic}: episodes received (first log times {:?})",
            mine.iter().map(|e| e[0].0).collect::<Vec<_>>()
        );
        let (late, whole) = (&mine[0], &theirs[0]);
        assert!(
            late[0].0 > whole[0].0,
            "{topic}: the late client got the learning run from its start ({} ns)",
            late[0].0
        );
        assert!(
            late.len() >= 2 && late.len() < whole.len(),
            "{topic}: {} learning messages of {}",
            late.len(),
            whole.len()
        );
        for (e, (m, r)) in EPISODES[2..].iter().zip(mine[1..].iter().zip(&theirs[1..])) {
            assert_eq!(m[0].0, r[0].0, "{topic}: {e} from its first tick");
            assert_eq!(
                m[m.len() - 1].0,
                r[r.len() - 1].0,
                "{topic}: {e} to its end"
            );
        }
        if topic == "/arena" {
            // The scene at once when the client came: its walls and targets, not a delta
            // (after the live clearing of what an earlier episode drew, at the same time).
            let (_, _, decoder) = &advertised[topic];
            let mut scene = decode(decoder, &late[0].1);
            if scene["deletions"][0]["type"] == "ALL" && scene.get("entities").is_none() {
                assert_eq!(
                    late[1].0, late[0].0,
                    "{topic}: the arena after the clearing"
                );
                scene = decode(decoder, &late[1].1);
            }
            let entities = scene["entities"].as_array().cloned().unwrap_or_default();
            assert!(
                entities.len() > 1 && entities.iter().any(|e| e["id"] == "floor"),
                "{topic} at {} ns: {scene}",
                late[0].0
            );
            continue;
        }
        // The rest of the learning run: the recording's messages from the middle to its end,
        // at the same log times (and, on /tf, the same bytes).
        let tail = &whole[whole.len() - late.len()..];
        assert_eq!(times(late), times(tail), "{topic}: learning log times");
        if topic == "/tf" {
            assert!(
                late == tail,
                "{topic}: learning messages differ from the recording's"
            );
        }
    }

    let report = report.join().unwrap().unwrap();
    let mut report: Value = serde_json::from_str(&report).expect("a JSON report");
    assert!(report.get("interrupted").is_none(), "{report}");
    common::without_timings(&mut report);
    assert_eq!(report, want_report, "the report, with --live as without");
}

/// The decoder of an advertised channel: protobuf with its schema, or JSON.
fn channel_decoder(c: &Value) -> Decoder {
    let topic = &c["topic"];
    match (c["encoding"].as_str(), c["schemaEncoding"].as_str()) {
        (Some("protobuf"), Some("protobuf")) => {
            let schema = base64::engine::general_purpose::STANDARD
                .decode(c["schema"].as_str().unwrap())
                .unwrap();
            proto_decoder(&schema, c["schemaName"].as_str().unwrap())
        }
        (Some("json"), _) => {
            // The advertised JSON schema is the recording's.
            let schema: Value = serde_json::from_str(c["schema"].as_str().unwrap()).unwrap();
            assert_eq!(schema["type"], "object", "{topic}");
            Decoder::Json
        }
        other => panic!("{topic}: unexpected encodings {other:?}"),
    }
}

/// A live run that modulates another set of behaviours: the stream's scalars schema declares
/// each behaviour's weight series (so a viewer's plot finds it), the stream carries it, and
/// stderr names the layout of that set.
#[test]
fn a_live_run_of_another_behaviour_set_declares_its_weight_series() {
    let set = "optomotor,avoidance,phonotaxis,anti-phonotaxis";
    let (mut child, url, stderr) = spawn_live_waiting(run_ticks("60").args([
        "--controller",
        "spark",
        "--seed",
        SEED,
        "--behaviours",
        set,
    ]));
    let mut ws = connect(&url);
    let session = listen(&mut ws, &TOPICS);
    let waited = wait(&mut child);
    let lines: Vec<String> = stderr.try_iter().collect();
    assert!(waited.success(), "the run failed: {}", lines.join("\n"));
    let schema: Value = serde_json::from_str(&session.schemas["/controller/scalars"]).unwrap();
    assert_eq!(
        schema["properties"]["k_anti_phonotaxis"]["type"], "number",
        "{schema}"
    );
    let decoder = &session.advertised["/controller/scalars"].2;
    let scalars: Vec<Value> = session
        .order
        .iter()
        .filter(|m| m.0 == "/controller/scalars")
        .map(|m| decode(decoder, &m.2))
        .collect();
    assert!(!scalars.is_empty());
    assert!(scalars.iter().any(|v| v["k_anti_phonotaxis"].is_number()));
    // Without a client, the run says which layout to import.
    let out = run_ticks("5")
        .args([
            "--live",
            "127.0.0.1:0",
            "--speed",
            "max",
            "--behaviours",
            set,
        ])
        .output()
        .unwrap();
    assert!(out.status.success());
    let err = common::stderr(&out);
    assert!(
        err.contains(&format!("`spark-rover layout --behaviours {set}`")),
        "{err}"
    );
}

/// `experiment spark --live` as fast as it runs (the heavy case), watched from the first tick:
/// one session for the whole run (a new one per episode made the viewers drop the JSON
/// topics' datatypes, so their plots stayed empty), each streamed episode named on `/events`,
/// the periodic tests that interrupt the learning run not streamed (the viewer follows one
/// clock at a time), and the events of the ticks the stream skipped counted, so that the live
/// Log's counts per kind add up to the recordings' of the streamed episodes.
#[test]
fn an_unpaced_experiment_streams_one_session_its_episodes_named_and_every_event_counted() {
    let dir = tempfile::tempdir().unwrap();
    let mut run = experiment_spark();
    run.args([
        "--test-every",
        "1000",
        "--record-dir",
        dir.path().to_str().unwrap(),
    ])
    .args(["--live", "127.0.0.1:0", "--live-wait", "2"])
    .stdout(Stdio::null())
    .stderr(Stdio::piped());
    let mut child = run.spawn().unwrap();
    let (url, stderr) = live_url(&mut child);
    let mut ws = connect(&url);
    let session = listen(&mut ws, &["/tf", "/events"]);
    let waited = wait(&mut child);
    let rest: Vec<String> = stderr.try_iter().collect();
    assert!(waited.success(), "the run failed: {}", rest.join("\n"));
    assert_eq!(session.server_infos, 1, "one session for the whole run");
    let decoder = session.advertised["/events"].2.clone();
    let logs: Vec<Value> = session
        .order
        .iter()
        .filter(|m| m.0 == "/events")
        .map(|m| decode(&decoder, &m.2))
        .collect();
    let episodes: Vec<String> = logs
        .iter()
        .filter_map(|l| l["message"].as_str()?.strip_prefix("episode: "))
        .map(|e| e.split(" seed").next().unwrap().to_string())
        .collect();
    assert_eq!(
        episodes,
        [
            "test-after0 spark",
            "learning spark",
            "test spark",
            "test basic",
            "test random"
        ],
        "the streamed episodes, in order"
    );
    // The recordings of those episodes (the periodic tests were recorded, not streamed).
    let recorded = std::fs::read_dir(dir.path()).unwrap().count();
    assert!(
        recorded > EPISODES.len(),
        "{recorded} recordings: no periodic test ran"
    );
    let mut want: BTreeMap<String, u64> = BTreeMap::new();
    for e in EPISODES {
        let v = common::json_of(
            bin()
                .arg("inspect")
                .arg(dir.path().join(format!("{e}.mcap")))
                .arg("--json"),
        );
        for (kind, n) in v["events"].as_object().unwrap() {
            *want.entry(kind.clone()).or_default() += n.as_u64().unwrap();
        }
    }
    let mut got: BTreeMap<String, u64> = BTreeMap::new();
    let mut summaries = 0;
    for l in &logs {
        let (name, message) = (l["name"].as_str().unwrap(), l["message"].as_str().unwrap());
        if message.starts_with("episode: ") {
            continue;
        }
        let n = match message
            .strip_prefix('+')
            .and_then(|m| m.strip_suffix(" on skipped ticks"))
        {
            Some(n) => {
                summaries += 1;
                n.parse::<u64>().unwrap()
            }
            None => 1,
        };
        *got.entry(name.to_string()).or_default() += n;
    }
    assert_eq!(
        got, want,
        "the live events per kind against the recordings'"
    );
    assert!(summaries > 0, "no skipped tick: the stream was not capped");
    assert!(
        logs.len() * 5 < want.values().sum::<u64>() as usize,
        "{} live event messages for {:?}",
        logs.len(),
        want
    );
}
