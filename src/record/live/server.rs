//! `--live`: the episode streamed to Foxglove over WebSocket, with the topics,
//! schemas and messages of a recording ([module docs](crate::record)), through the `foxglove` SDK's
//! WebSocket server (Foxglove's WebSocket protocol v1, negotiated as `foxglove.sdk.v1` or
//! `.v1.1`, and under its former name `foxglove.websocket.v1` through the front door of
//! `super::front`, which renames it for the SDK).
//!
//! One [`LiveServer`] per command: its own [`Context`] and channels, kept for the whole run, so
//! a client's subscriptions outlive the episodes of an experiment. The episode's
//! [`McapObserver`](crate::record::McapObserver) writes to it: alone (`--live`) or together with a file (`--live
//! --record`), when the same writer logs each message, encoded once, to both.
//!
//! Costs: the run never waits for a client. A slow client loses the oldest messages
//! ([`BACKLOG`]); one that reads nothing for [`CLIENT_STALL`](super::CLIENT_STALL) is
//! disconnected; at the end the server waits at most [`SHUTDOWN_GRACE`] for the clients'
//! connections to close; at most [`MAX_CONNECTIONS`](super::MAX_CONNECTIONS) connections are
//! served at once. With no client subscribed, the observer of a
//! live-only episode only counts the tick (one atomic load tells it nobody watches); when a
//! client subscribes, it starts a writer (on its own thread, as a recording's) from the world
//! as it is then.
//!
//! Log time is the simulated time, as in a recording. Each new episode (an experiment's next
//! phase, [`LiveServer::new_episode`]) keeps the session: its writer first broadcasts its
//! first tick's time, which the viewer takes as a seek back (its panels reset, as at a seek in
//! a file), then logs the episode's name on `/events`. A new session instead (the SDK's
//! `clear_session`) makes Foxglove 1.48 and Lichtblick drop every channel's datatypes, which
//! they rebuild only from a new advertisement: the Plot panels then read no field of the
//! JSON topics for the rest of the run (in Foxglove Studio 1.48's
//! `FoxgloveWebSocketPlayer`, the `serverInfo` handler resets `_datatypes` and only the
//! `advertise` handler fills it).

use std::net::{IpAddr, Ipv4Addr, SocketAddr, TcpListener, ToSocketAddrs};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use foxglove::websocket::{Capability, ChannelView, Client, ServerListener};
use foxglove::{Context, WebSocketServer, WebSocketServerHandle};

use super::address::connectable;
use super::front::Front;
use crate::error::{Error, Result};
use crate::record::write::{ChannelSet, LiveLink};

/// Messages queued per client before the oldest are dropped (a slow client never slows the
/// run): about 400 ticks of all the per-tick topics at full rate.
pub const BACKLOG: usize = 4096;

/// A stream not paced to real time (`--speed max`) sends the per-tick topics of at most one
/// tick per this much real time (25 frames a second, every event still): as fast as it runs,
/// an experiment makes thousands of ticks a second, more than a viewer can draw.
pub const UNPACED_FRAME: Duration = Duration::from_millis(40);

/// How long [`LiveServer::shutdown`] waits at most for the clients' connections to close.
pub const SHUTDOWN_GRACE: Duration = Duration::from_secs(2);

/// At shutdown, how long a client still subscribed is given to be sent the messages queued
/// for it before the connections close.
const FINAL_DRAIN: Duration = Duration::from_millis(200);

/// At shutdown, a client a write to has been blocked this long is taken not to read, and its
/// connection is cut rather than waited for.
const STUCK_WRITE: Duration = Duration::from_millis(20);

/// Counts the channel subscriptions of all clients, and raises the resync flag on each new one.
#[derive(Default)]
struct Watchers {
    subscriptions: AtomicUsize,
    resync: Arc<AtomicBool>,
}

impl ServerListener for Watchers {
    fn on_subscribe(&self, _client: Client, _channel: ChannelView) {
        self.subscriptions.fetch_add(1, Ordering::AcqRel);
        self.resync.store(true, Ordering::Release);
    }

    fn on_unsubscribe(&self, _client: Client, _channel: ChannelView) {
        // Called for each subscription of a client that disconnects, too.
        let _ = self
            .subscriptions
            .fetch_update(Ordering::AcqRel, Ordering::Acquire, |n| n.checked_sub(1));
    }
}

/// The WebSocket server of a `--live` run. Dropping it stops the server (closing the clients'
/// connections); [`shutdown`](Self::shutdown) also waits for its tasks to end.
pub struct LiveServer {
    addr: SocketAddr,
    /// The front door on `addr` (renames the legacy subprotocol; see `front`).
    front: Mutex<Option<Front>>,
    /// Shared with the writers' clock (`link`), which broadcasts the simulated time.
    handle: Arc<Mutex<Option<WebSocketServerHandle>>>,
    _context: Arc<Context>,
    channels: ChannelSet,
    watchers: Arc<Watchers>,
    /// The episode being streamed, as its writers log it ([`LiveServer::new_episode`]).
    episode: Mutex<Option<String>>,
    /// Simulated seconds per real second; `None`: as fast as it runs.
    speed: Option<f64>,
}

impl std::fmt::Debug for LiveServer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LiveServer")
            .field("addr", &self.addr)
            .field("speed", &self.speed)
            .finish_non_exhaustive()
    }
}

impl LiveServer {
    /// Binds `addr` (`HOST:PORT`; port 0 picks a free one) and starts the server, before any
    /// work. An address that does not parse or resolve, or cannot be bound (in use, not
    /// local, no permission), fails with [`Error::LiveAddress`] naming it (exit 2).
    ///
    /// `/controller/scalars` declares the weight series of `behaviours` (the chapter's three
    /// when `None`) for the whole run: every episode it streams modulates that set.
    pub fn start(
        addr: &str,
        speed: Option<f64>,
        behaviours: Option<&crate::behaviour::BehaviourSet>,
    ) -> Result<Self> {
        let bad = |reason: String| Error::LiveAddress {
            addr: addr.to_string(),
            reason,
        };
        if let Some(s) = speed {
            if !(s.is_finite() && s > 0.0) {
                return Err(Error::InvalidParam(format!(
                    "--speed must be a number > 0 or max, not {s}"
                )));
            }
        }
        let resolved = addr
            .to_socket_addrs()
            .map_err(|e| bad(format!("not a HOST:PORT address ({e})")))?
            .next()
            .ok_or_else(|| bad("resolves to no address".to_string()))?;
        // The user's address is the front door's (see `front`); the SDK's server listens on
        // a loopback port of its own behind it.
        let listener = TcpListener::bind(resolved).map_err(|e| bad(e.to_string()))?;
        let context = Context::new();
        let channels = ChannelSet::new(&context, behaviours)?;
        let watchers = Arc::new(Watchers::default());
        let server = WebSocketServer::new()
            .name(format!("spark-rover {}", env!("CARGO_PKG_VERSION")))
            .context(&context)
            .bind(Ipv4Addr::LOCALHOST.to_string(), 0)
            .message_backlog_size(BACKLOG)
            // The simulated time is broadcast with each tick, so that the viewer's clock
            // shows it (without, Foxglove's playback time reads nothing).
            .capabilities([Capability::Time])
            .listener(watchers.clone());
        let handle = server.start_blocking().map_err(|e| match e {
            foxglove::FoxgloveError::Bind(io) => bad(format!("the server behind it: {io}")),
            other => bad(other.to_string()),
        })?;
        let backend = SocketAddr::new(IpAddr::V4(Ipv4Addr::LOCALHOST), handle.port());
        let front = Front::start(listener, backend).map_err(|e| bad(e.to_string()))?;
        Ok(Self {
            addr: front.local_addr(),
            front: Mutex::new(Some(front)),
            handle: Arc::new(Mutex::new(Some(handle))),
            _context: context,
            channels,
            watchers,
            episode: Mutex::new(None),
            speed,
        })
    }

    /// The bound address (with the port chosen when 0 was asked).
    pub fn local_addr(&self) -> SocketAddr {
        self.addr
    }

    /// The URL to give Foxglove's "Open connection" → "Foxglove WebSocket" on this machine:
    /// the bound address, or loopback for a server bound to all interfaces (`0.0.0.0`, `::`),
    /// which is no address a client can connect to.
    pub fn url(&self) -> String {
        format!("ws://{}", connectable(self.addr))
    }

    /// Whether the server listens on all interfaces (`0.0.0.0` or `::`), so that other
    /// machines can connect too.
    pub fn on_all_interfaces(&self) -> bool {
        self.addr.ip().is_unspecified()
    }

    /// The pacing: simulated seconds per real second, `None` for as fast as it runs.
    pub fn speed(&self) -> Option<f64> {
        self.speed
    }

    /// Channel subscriptions held by the connected clients now (one atomic load).
    pub fn subscriptions(&self) -> usize {
        self.watchers.subscriptions.load(Ordering::Acquire)
    }

    /// Whether any client is subscribed to any topic.
    pub fn watched(&self) -> bool {
        self.subscriptions() > 0
    }

    pub(crate) fn link(&self) -> LiveLink {
        let handle = self.handle.clone();
        LiveLink {
            channels: self.channels.clone(),
            resync: self.watchers.resync.clone(),
            clock: Arc::new(move |ns| {
                if let Ok(guard) = handle.lock() {
                    if let Some(handle) = guard.as_ref() {
                        handle.broadcast_time(ns);
                    }
                }
            }),
            frame_every: self.speed.is_none().then_some(UNPACED_FRAME),
            episode: self.episode.lock().ok().and_then(|e| e.clone()),
        }
    }

    /// Waits (at most `timeout`) until the clients are subscribed to at least `n` of the
    /// topics, so that a script or a test sees an episode from its first tick; `--live-wait`.
    /// Fails with [`Error::Interrupted`] on Ctrl-C and [`Error::Record`] on the timeout.
    pub fn wait_for_subscriptions(&self, n: usize, timeout: Duration) -> Result<()> {
        let start = Instant::now();
        loop {
            // The SDK's own view of the subscriptions (the sinks of each channel), which is
            // what decides whether a message is sent.
            let subscribed = self.channels.all().iter().filter(|c| c.has_sinks()).count();
            if subscribed >= n {
                return Ok(());
            }
            if crate::interrupt::interrupted() {
                return Err(Error::Interrupted(
                    "while waiting for a live client".to_string(),
                ));
            }
            if start.elapsed() >= timeout {
                return Err(Error::Record(format!(
                    "no client subscribed to {n} topics at {} within {} s (--live-wait)",
                    self.url(),
                    timeout.as_secs()
                )));
            }
            std::thread::sleep(Duration::from_millis(5));
        }
    }

    /// The next episode is `name`: the writers linked from now on log it on `/events` (live
    /// only) on their first tick, after broadcasting that tick's time (see the module doc).
    pub fn new_episode(&self, name: &str) {
        if let Ok(mut episode) = self.episode.lock() {
            *episode = Some(format!("episode: {name}"));
        }
    }

    /// Stops the server: closes the clients' connections and waits for its tasks to end, at
    /// most [`SHUTDOWN_GRACE`]: a client that does not read cannot be sent its close, and the
    /// run does not wait for it (its connection ends with the process). Called at the end of
    /// the run and after Ctrl-C; dropping the server does the same.
    pub fn shutdown(&self) {
        let mut front = self.front.lock().ok().and_then(|mut g| g.take());
        if let Some(front) = front.as_mut() {
            front.stop();
        }
        let handle = self.handle.lock().ok().and_then(|mut g| g.take());
        if let Some(handle) = handle {
            // The SDK closes a connection without sending what is still queued for it: give
            // the clients a moment to be sent the run's last messages.
            if self.watched() && !crate::interrupt::interrupted() {
                std::thread::sleep(FINAL_DRAIN);
            }
            let stopping = handle.stop();
            let (done_tx, done_rx) = std::sync::mpsc::channel();
            let waiter = std::thread::Builder::new()
                .name("live-shutdown".to_string())
                .spawn(move || {
                    stopping.wait_blocking();
                    let _ = done_tx.send(());
                });
            if waiter.is_err() {
                return;
            }
            // Clients that read close at once; the connection of one a write to has been
            // blocked for a moment (it reads nothing) is cut, so that its task ends too.
            let start = Instant::now();
            while start.elapsed() < SHUTDOWN_GRACE {
                if done_rx.recv_timeout(Duration::from_millis(10)).is_ok() {
                    break;
                }
                if let Some(front) = &front {
                    front.cut_blocked(STUCK_WRITE);
                }
            }
        }
    }
}

impl Drop for LiveServer {
    fn drop(&mut self) {
        self.shutdown();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_address_in_use_is_a_typed_error_naming_it() {
        let first = LiveServer::start("127.0.0.1:0", None, None).unwrap();
        let addr = first.local_addr().to_string();
        let err = LiveServer::start(&addr, None, None).unwrap_err();
        assert!(matches!(err, Error::LiveAddress { .. }), "{err:?}");
        assert!(err.to_string().contains(&addr), "{err}");
        assert_eq!(err.exit_code(), 2);
        let err = LiveServer::start("not an address", None, None).unwrap_err();
        assert!(err.to_string().contains("not an address"), "{err}");
        assert_eq!(err.exit_code(), 2);
        first.shutdown();
        // Stopped: the port is free again (the SDK drops its listening socket on its runtime
        // just after the shutdown returns, so allow it a moment).
        let start = Instant::now();
        loop {
            match LiveServer::start(&addr, None, None) {
                Ok(again) => break again.shutdown(),
                Err(e) if start.elapsed() > Duration::from_secs(5) => panic!("{e}"),
                Err(_) => std::thread::sleep(Duration::from_millis(10)),
            }
        }
    }
}
