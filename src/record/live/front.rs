//! The live server's front door: it listens on the user's address and hands each connection
//! to the `foxglove` SDK's server, which listens on a loopback port of its own, byte for byte,
//! except for one header of the WebSocket handshake.
//!
//! Foxglove's WebSocket protocol v1 was first negotiated under the subprotocol name
//! `foxglove.websocket.v1` and is now negotiated as `foxglove.sdk.v1`; the protocol itself
//! did not change. The SDK 0.30 accepts only the new names (`foxglove.sdk.v1`, `.v1.1`) and
//! answers HTTP 400 to a client that offers only the old one: Foxglove Studio 1.x and the
//! Lichtblick releases before their switch. For such a client the front door offers the SDK
//! `foxglove.sdk.v1` instead, and gives the client back the name it asked for in the
//! handshake's answer; everything after the handshake passes through unchanged. A client
//! that offers a new name (current Foxglove and Lichtblick) is passed on untouched.

use std::io::{self, Read, Write};
use std::net::{Shutdown, SocketAddr, TcpListener, TcpStream};
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, Weak};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// The protocol's former subprotocol name, which older viewers offer.
pub const LEGACY_SUBPROTOCOL: &str = "foxglove.websocket.v1";
/// The names the SDK accepts.
const CURRENT_SUBPROTOCOLS: [&str; 2] = ["foxglove.sdk.v1", "foxglove.sdk.v1.1"];
/// The name a legacy client's offer is renamed to.
const RENAMED_TO: &str = "foxglove.sdk.v1";
/// The longest handshake head read (request or answer); a longer one is passed on as is.
const HEAD_LIMIT: usize = 16 * 1024;
/// How long a connection may take to send its handshake.
const HEAD_TIMEOUT: Duration = Duration::from_secs(10);
/// The most connections served at once; one more is closed as soon as it is accepted (each
/// served connection has two relay threads).
pub const MAX_CONNECTIONS: usize = 32;
/// How long a write to a client may block: a client that reads nothing for this long is
/// disconnected (one that reads slowly only loses the oldest messages, in the SDK's queue).
pub const CLIENT_STALL: Duration = Duration::from_secs(10);

/// The header that carries the subprotocols.
fn is_protocol_header(name: &str) -> bool {
    name.trim().eq_ignore_ascii_case("sec-websocket-protocol")
}

/// A handshake request with its subprotocol offer renamed if it offers the legacy name and
/// none of the current ones; `None` when it is passed on as it is.
pub(crate) fn rename_request(head: &[u8]) -> Option<Vec<u8>> {
    let text = std::str::from_utf8(head).ok()?;
    let offered: Vec<&str> = text
        .split("\r\n")
        .filter_map(|line| line.split_once(':'))
        .filter(|(name, _)| is_protocol_header(name))
        .flat_map(|(_, value)| value.split(','))
        .map(str::trim)
        .collect();
    if !offered.contains(&LEGACY_SUBPROTOCOL)
        || offered.iter().any(|t| CURRENT_SUBPROTOCOLS.contains(t))
    {
        return None;
    }
    let lines: Vec<String> = text
        .split("\r\n")
        .map(|line| match line.split_once(':') {
            Some((name, value)) if is_protocol_header(name) => {
                let tokens: Vec<&str> = value
                    .split(',')
                    .map(str::trim)
                    .map(|t| {
                        if t == LEGACY_SUBPROTOCOL {
                            RENAMED_TO
                        } else {
                            t
                        }
                    })
                    .collect();
                format!("{name}: {}", tokens.join(", "))
            }
            _ => line.to_string(),
        })
        .collect();
    Some(lines.join("\r\n").into_bytes())
}

/// The SDK's handshake answer with the subprotocol it chose named as the legacy client asked.
pub(crate) fn rename_response(head: &[u8]) -> Vec<u8> {
    let Ok(text) = std::str::from_utf8(head) else {
        return head.to_vec();
    };
    text.split("\r\n")
        .map(|line| match line.split_once(':') {
            Some((name, value)) if is_protocol_header(name) && value.trim() == RENAMED_TO => {
                format!("{name}: {LEGACY_SUBPROTOCOL}")
            }
            _ => line.to_string(),
        })
        .collect::<Vec<_>>()
        .join("\r\n")
        .into_bytes()
}

/// Reads up to the end of an HTTP head (`\r\n\r\n`, at most [`HEAD_LIMIT`] bytes): the head
/// and whatever was read after it; `complete` false when the stream ended or the limit was
/// reached first (the bytes are then passed on as they are).
fn read_head(stream: &mut TcpStream) -> io::Result<(Vec<u8>, Vec<u8>, bool)> {
    let mut buf = Vec::with_capacity(1024);
    let mut chunk = [0u8; 2048];
    loop {
        if let Some(end) = buf.windows(4).position(|w| w == b"\r\n\r\n") {
            let rest = buf.split_off(end + 4);
            return Ok((buf, rest, true));
        }
        if buf.len() >= HEAD_LIMIT {
            return Ok((buf, Vec::new(), false));
        }
        let n = stream.read(&mut chunk)?;
        if n == 0 {
            return Ok((buf, Vec::new(), false));
        }
        buf.extend_from_slice(&chunk[..n]);
    }
}

/// Copies `from` to `to` until either ends, then closes both ways of both.
fn pump(mut from: TcpStream, mut to: TcpStream) {
    let _ = io::copy(&mut from, &mut to);
    let _ = from.shutdown(Shutdown::Both);
    let _ = to.shutdown(Shutdown::Both);
}

/// One client connection: the handshake, renamed if need be, then both ways as they are.
fn relay(mut client: TcpStream, backend: SocketAddr, relays: &Relays) -> io::Result<()> {
    client.set_nodelay(true)?;
    client.set_read_timeout(Some(HEAD_TIMEOUT))?;
    client.set_write_timeout(Some(CLIENT_STALL))?;
    let (head, rest, complete) = read_head(&mut client)?;
    let renamed = if complete {
        rename_request(&head)
    } else {
        None
    };
    let mut server = TcpStream::connect(backend)?;
    server.set_nodelay(true)?;
    server.write_all(renamed.as_deref().unwrap_or(&head))?;
    server.write_all(&rest)?;
    if renamed.is_some() {
        server.set_read_timeout(Some(HEAD_TIMEOUT))?;
        let (answer, rest, complete) = read_head(&mut server)?;
        server.set_read_timeout(None)?;
        if complete {
            client.write_all(&rename_response(&answer))?;
        } else {
            client.write_all(&answer)?;
        }
        client.write_all(&rest)?;
    }
    client.set_read_timeout(None)?;
    let (up_from, up_to) = (client.try_clone()?, server.try_clone()?);
    let state = Arc::new(Relay {
        client: client.try_clone()?,
        server: server.try_clone()?,
        writing_since_ms: AtomicU64::new(0),
    });
    relays.add(&state);
    std::thread::Builder::new()
        .name("live-relay".to_string())
        .spawn(move || pump(up_from, up_to))?;
    pump_to_client(server, client, &state);
    Ok(())
}

/// Milliseconds since the first call (never 0, which means "not writing").
fn now_ms() -> u64 {
    static EPOCH: std::sync::OnceLock<Instant> = std::sync::OnceLock::new();
    EPOCH.get_or_init(Instant::now).elapsed().as_millis() as u64 + 1
}

/// A relayed connection as the front door sees it: its two sockets and, while a write to the
/// client is under way, when it started (a client that does not read blocks it).
struct Relay {
    client: TcpStream,
    server: TcpStream,
    writing_since_ms: AtomicU64,
}

impl Relay {
    /// Whether a write to the client has been blocked for at least `stall`.
    fn blocked_for(&self, stall: Duration) -> bool {
        let since = self.writing_since_ms.load(Ordering::Acquire);
        since != 0 && now_ms().saturating_sub(since) >= stall.as_millis() as u64
    }

    fn cut(&self) {
        let _ = self.client.shutdown(Shutdown::Both);
        let _ = self.server.shutdown(Shutdown::Both);
    }
}

/// The relays still running.
#[derive(Default, Clone)]
struct Relays(Arc<Mutex<Vec<Weak<Relay>>>>);

impl Relays {
    fn add(&self, relay: &Arc<Relay>) {
        if let Ok(mut list) = self.0.lock() {
            list.retain(|w| w.strong_count() > 0);
            list.push(Arc::downgrade(relay));
        }
    }

    /// Cuts every relay whose write to its client has been blocked for `stall`: the count cut.
    fn cut_blocked(&self, stall: Duration) -> usize {
        let Ok(list) = self.0.lock() else { return 0 };
        let mut cut = 0;
        for relay in list.iter().filter_map(Weak::upgrade) {
            if relay.blocked_for(stall) {
                relay.cut();
                cut += 1;
            }
        }
        cut
    }
}

/// Copies the server's bytes to the client, marking each write while it is under way, until
/// either ends; then closes both ways of both.
fn pump_to_client(mut from: TcpStream, mut to: TcpStream, state: &Relay) {
    let mut buf = vec![0u8; 64 * 1024];
    loop {
        let n = match from.read(&mut buf) {
            Ok(0) | Err(_) => break,
            Ok(n) => n,
        };
        state.writing_since_ms.store(now_ms(), Ordering::Release);
        let written = to.write_all(&buf[..n]);
        state.writing_since_ms.store(0, Ordering::Release);
        if written.is_err() {
            break;
        }
    }
    let _ = from.shutdown(Shutdown::Both);
    let _ = to.shutdown(Shutdown::Both);
}

/// One served connection in the count of the front door; dropped when its relay ends (also when
/// its thread could not be started).
struct Served(Arc<AtomicUsize>);

impl Drop for Served {
    fn drop(&mut self) {
        self.0.fetch_sub(1, Ordering::AcqRel);
    }
}

/// The front door: a listening socket and the thread that accepts on it.
pub(crate) struct Front {
    addr: SocketAddr,
    relays: Relays,
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
}

impl Front {
    /// Accepts on `listener` (already bound: its errors were the user's address's) and relays
    /// each connection to the SDK's server at `backend`.
    pub(crate) fn start(listener: TcpListener, backend: SocketAddr) -> io::Result<Self> {
        let addr = listener.local_addr()?;
        let stop = Arc::new(AtomicBool::new(false));
        let flag = stop.clone();
        let relays = Relays::default();
        let registry = relays.clone();
        let thread = std::thread::Builder::new()
            .name("live-front".to_string())
            .spawn(move || {
                let served = Arc::new(AtomicUsize::new(0));
                for conn in listener.incoming() {
                    if flag.load(Ordering::Acquire) {
                        break;
                    }
                    let Ok(conn) = conn else { continue };
                    if served.load(Ordering::Acquire) >= MAX_CONNECTIONS {
                        let _ = conn.shutdown(Shutdown::Both);
                        continue;
                    }
                    served.fetch_add(1, Ordering::AcqRel);
                    let count = Served(served.clone());
                    let relays = registry.clone();
                    let _ = std::thread::Builder::new()
                        .name("live-relay".to_string())
                        .spawn(move || {
                            let _count = count;
                            let _ = relay(conn, backend, &relays);
                        });
                }
            })?;
        Ok(Self {
            addr,
            relays,
            stop,
            thread: Some(thread),
        })
    }

    /// The address it listens on.
    pub(crate) fn local_addr(&self) -> SocketAddr {
        self.addr
    }

    /// Cuts the connections of the clients a write to has been blocked for `stall` (clients
    /// that do not read): the count cut.
    pub(crate) fn cut_blocked(&self, stall: Duration) -> usize {
        self.relays.cut_blocked(stall)
    }

    /// Stops accepting (connections already relayed end when the SDK's server closes them).
    pub(crate) fn stop(&mut self) {
        let Some(thread) = self.thread.take() else {
            return;
        };
        self.stop.store(true, Ordering::Release);
        // Wake the accept with a connection of our own.
        let wake = super::address::connectable(self.addr);
        if TcpStream::connect_timeout(&wake, Duration::from_secs(1)).is_ok() {
            let _ = thread.join();
        }
    }
}

impl Drop for Front {
    fn drop(&mut self) {
        self.stop();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const LEGACY_REQUEST: &str = "GET / HTTP/1.1\r\nHost: 127.0.0.1:8765\r\n\
        Upgrade: websocket\r\nSec-WebSocket-Protocol: foxglove.websocket.v1\r\n\r\n";

    #[test]
    fn a_legacy_offer_is_renamed_and_the_answer_renamed_back() {
        let renamed = rename_request(LEGACY_REQUEST.as_bytes()).expect("renamed");
        let text = String::from_utf8(renamed).unwrap();
        assert!(
            text.contains("Sec-WebSocket-Protocol: foxglove.sdk.v1\r\n"),
            "{text}"
        );
        assert!(text.ends_with("\r\n\r\n"));
        assert!(text.contains("Host: 127.0.0.1:8765\r\n"));
        let answer = "HTTP/1.1 101 Switching Protocols\r\nsec-websocket-protocol: \
            foxglove.sdk.v1\r\nupgrade: websocket\r\n\r\n";
        let back = String::from_utf8(rename_response(answer.as_bytes())).unwrap();
        assert_eq!(
            back,
            answer.replace(" foxglove.sdk.v1", " foxglove.websocket.v1")
        );
    }

    #[test]
    fn a_current_offer_is_passed_on_untouched() {
        for offer in [
            "foxglove.sdk.v1",
            "foxglove.sdk.v1.1, foxglove.websocket.v1",
            "foxglove.websocket.v1,foxglove.sdk.v1",
            "other",
        ] {
            let head = format!("GET / HTTP/1.1\r\nsec-websocket-protocol: {offer}\r\n\r\n");
            assert_eq!(rename_request(head.as_bytes()), None, "{offer}");
        }
        // Several header lines count together.
        let two = "GET / HTTP/1.1\r\nSec-WebSocket-Protocol: foxglove.websocket.v1\r\n\
            Sec-WebSocket-Protocol: foxglove.sdk.v1.1\r\n\r\n";
        assert_eq!(rename_request(two.as_bytes()), None);
        assert_eq!(rename_request(b"GET / HTTP/1.1\r\n\r\n"), None);
    }
}
