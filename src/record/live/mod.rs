//! `--live`: the episode streamed to Foxglove over WebSocket ([`LiveServer`]), through a front
//! door that accepts the protocol's former subprotocol name (`front`), paced to `--speed`
//! (`pace`), at addresses `address` parses and names.
//!
//! Uses `write`'s channels (a live server's messages are a recording's) and `schema`.

mod address;
mod front;
mod pace;
mod server;

pub use address::{connectable, host_name, parse_speed, DEFAULT_ADDR, MAX_SPEED, MIN_SPEED};
pub use front::{CLIENT_STALL, MAX_CONNECTIONS};
pub(crate) use pace::Pacer;
pub use server::{LiveServer, BACKLOG, SHUTDOWN_GRACE, UNPACED_FRAME};
