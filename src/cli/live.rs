//! `--live [ADDR]`, `--speed X` and `--live-wait N`: the options shared by `run`,
//! `experiment spark` and `experiment representation` (see `record::live`).

use std::sync::Arc;
use std::time::Duration;

use clap::Args;

use crate::behaviour::BehaviourSet;
use crate::error::Result;
use crate::record::live::{parse_speed, DEFAULT_ADDR};
use crate::record::LiveServer;

/// How long `--live-wait` waits for a client.
const WAIT: Duration = Duration::from_secs(60);

/// A `--speed` value: `None` as fast as it runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Speed(pub Option<f64>);

fn speed(s: &str) -> std::result::Result<Speed, String> {
    parse_speed(s).map(Speed)
}

/// The live-streaming options.
#[derive(Debug, Clone, Args)]
pub struct LiveArgs {
    /// Stream the episode to Foxglove over WebSocket while it runs: the topics, schemas and
    /// messages of a recording (with `run --record` or `experiment --record-dir` as well, the
    /// same messages go to both). Listens on ADDR (HOST:PORT, default 127.0.0.1:8765, loopback
    /// only; 0.0.0.0:PORT listens on all interfaces; port 0 picks a free one). The address to
    /// connect to is printed on stderr. In Foxglove or Lichtblick: Open connection → Foxglove
    /// WebSocket → ws://127.0.0.1:8765, then import the layout `spark-rover layout` prints
    /// (`--viewer lichtblick` for Lichtblick; assets/FOXGLOVE.md). The run never waits for a client: a slow one loses the oldest
    /// messages, one that reads nothing for 10 s is disconnected, at most 32 are served at
    /// once; with none connected it costs nothing.
    #[arg(long, value_name = "ADDR", num_args = 0..=1, default_missing_value = DEFAULT_ADDR)]
    pub live: Option<String>,
    /// With --live: pace the episode so that simulated time runs at real time × X (a number
    /// from 0.001 to 1000000, or max for as fast as it runs). Default: 1 for `run`, max for
    /// `experiment`.
    #[arg(long, value_name = "X", requires = "live", value_parser = speed)]
    pub speed: Option<Speed>,
    /// With --live: before the first tick, wait (at most 60 s) until clients are subscribed
    /// to N topics, so that a script or a test sees the episode from its first tick.
    #[arg(long, value_name = "N", requires = "live",
          value_parser = clap::value_parser!(u64).range(1..=9))]
    pub live_wait: Option<u64>,
}

impl LiveArgs {
    /// Starts the server when `--live` is given (before any work: a bad or busy address fails
    /// here, exit 2), says where on stderr and waits for `--live-wait`. `default_speed` when
    /// `--speed` is not given; `behaviours`: the controller's basic behaviours, when not the
    /// chapter's three (their weight series are declared, and the layout to import is that
    /// set's).
    pub fn start(
        &self,
        default_speed: Option<f64>,
        behaviours: Option<&BehaviourSet>,
    ) -> Result<Option<Arc<LiveServer>>> {
        let Some(addr) = &self.live else {
            return Ok(None);
        };
        let speed = self.speed.map_or(default_speed, |s| s.0);
        let behaviours = behaviours.filter(|b| !b.is_chapter());
        let server = LiveServer::start(addr, speed, behaviours)?;
        let layout = match behaviours {
            Some(set) => format!("`spark-rover layout --behaviours {set}`"),
            None => "`spark-rover layout`".to_string(),
        };
        let pace = match speed {
            Some(x) => format!("simulated time at {x}× real time"),
            None => "as fast as it runs".to_string(),
        };
        let url = server.url();
        if server.on_all_interfaces() {
            let port = server.local_addr().port();
            let host = crate::record::live::host_name().unwrap_or_else(|| "HOST".to_string());
            eprintln!(
                "spark-rover: live on {url} ({pace}; listening on all interfaces, port {port}); \
                 in Foxglove: Open connection → Foxglove WebSocket → {url} on this machine, \
                 ws://{host}:{port} (or this machine's IP address) from another, layout \
                 from {layout}"
            );
        } else {
            eprintln!(
                "spark-rover: live on {url} ({pace}); in Foxglove: Open connection → Foxglove \
                 WebSocket → {url}, layout from {layout}"
            );
        }
        if let Some(n) = self.live_wait {
            eprintln!(
                "spark-rover: waiting for a client to subscribe to {n} topic(s) (--live-wait)"
            );
            server.wait_for_subscriptions(n as usize, WAIT)?;
        }
        Ok(Some(Arc::new(server)))
    }
}
