//! The recording's channels: the JSON schemas of its two JSON topics, the ten channels of a
//! context ([`ChannelSet`]), and the outputs a writer logs each message to (the file's channel
//! and the live server's, [`Channels`]).

use std::marker::PhantomData;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use foxglove::messages::{FrameTransform, Log, RawImage, SceneUpdate};
use foxglove::{Context, Encode, PartialMetadata, RawChannel, Schema};

use crate::behaviour::BehaviourSet;
use crate::error::{Error, Result};
use crate::record::schema::{record_error, topics};

/// The scalars of `/controller/scalars` that the JSON schema declares: name, JSON type and
/// what it is. Foxglove's and Lichtblick's schema parser only reads `properties` (never
/// `additionalProperties`), so a scalar a plot or the path editor is to find must be here;
/// `tests/record_layout.rs` fails on a recorded scalar missing from this list.
const SCALAR_FIELDS: [(&str, &str, &str); 17] = [
    ("tick", "integer", "control tick"),
    ("time_s", "number", "simulated time, s"),
    ("rf", "number", "reward RF: SPARK's (7.17), the representation experiment's (7.8); for controllers that compute none, SPARK's (7.17) computed by the recorder from the same readings"),
    ("drf", "number", "DRF(t) = RF(t) - RF(t-1); 0 on the first tick"),
    ("a_q", "number", "SPARK: the action element's a_q"),
    ("k_o", "number", "modulation of the optomotor reflex"),
    ("k_a", "number", "modulation of obstacle avoidance"),
    ("k_p", "number", "modulation of phonotaxis"),
    ("pattern_code", "integer", "the Turing pattern's code (7.6)"),
    ("new_pattern", "integer", "1 when the pattern is new to the pattern vector"),
    ("from_memory", "integer", "representation: 1 when the action came from memory"),
    ("action_module", "number", "representation: the motor action's module"),
    ("action_phase_rad", "number", "representation: the motor action's phase, rad"),
    ("turn_rad", "number", "the command's turn, rad"),
    ("step_px", "number", "the command's step, px"),
    ("collisions", "integer", "collisions so far"),
    ("targets", "integer", "targets reached so far"),
];

/// The sensor names of `/sensors/readings`: the distance sensors' roles and the target phase.
const SENSOR_NAMES: [&str; 6] = ["front", "left", "right", "back", "other", "phase"];

/// The JSON schema of `/controller/scalars`: every [`SCALAR_FIELDS`] entry under
/// `properties`, with the weight series of `behaviours`' set; other names a caller of [`McapRecorder::record`](crate::record::McapRecorder::record) adds are allowed
/// (`additionalProperties`) but not offered by the viewers. Non-finite values are written as
/// `null`.
fn scalars_schema(behaviours: Option<&BehaviourSet>) -> String {
    let mut properties: serde_json::Map<String, serde_json::Value> = SCALAR_FIELDS
        .iter()
        .map(|&(name, kind, what)| {
            (
                name.to_string(),
                serde_json::json!({"type": kind, "description": what}),
            )
        })
        .collect();
    // A set other than the chapter's: its other behaviours' weight series too.
    for (name, series) in behaviours
        .into_iter()
        .flat_map(|set| set.names().iter().zip(set.series()))
    {
        properties.entry(series).or_insert_with(|| {
            serde_json::json!({"type": "number", "description": format!("modulation of {name}")})
        });
    }
    serde_json::json!({
        "title": "spark_rover.ControllerScalars",
        "type": "object",
        "properties": properties,
        "additionalProperties": {"type": "number"},
    })
    .to_string()
}

/// The JSON schema of `/sensors/readings`: `sensors` declares each of [`SENSOR_NAMES`] with
/// its `raw_px` and `scaled`.
fn readings_schema() -> String {
    let reading = serde_json::json!({
        "type": "object",
        "properties": {
            "raw_px": {"type": "number", "description": "raw distance, px (phase: angle to the target, rad)"},
            "scaled": {"type": "number", "description": "the value the controller sees, in [-1, 1]"},
        },
    });
    let sensors: serde_json::Map<String, serde_json::Value> = SENSOR_NAMES
        .iter()
        .map(|&name| (name.to_string(), reading.clone()))
        .collect();
    serde_json::json!({
        "title": "spark_rover.SensorReadings",
        "type": "object",
        "properties": {
            "tick": {"type": "integer", "description": "control tick"},
            "time_s": {"type": "number", "description": "simulated time, s"},
            "sensors": {"type": "object", "properties": sensors, "additionalProperties": reading},
        },
    })
    .to_string()
}

/// The ten channels of one context: a recording's own, or the live server's (which keeps
/// them for the whole run, so that a client's subscriptions outlive the episodes). Created in
/// the order of [`topics::ALL`]'s first writes, as they always were (the file's channel ids).
#[derive(Clone)]
pub(crate) struct ChannelSet {
    arena: Arc<RawChannel>,
    rover: Arc<RawChannel>,
    tf: Arc<RawChannel>,
    trajectory: Arc<RawChannel>,
    rays: Arc<RawChannel>,
    readings: Arc<RawChannel>,
    pattern: Arc<RawChannel>,
    scalars: Arc<RawChannel>,
    events: Arc<RawChannel>,
    grid: Arc<RawChannel>,
}

impl ChannelSet {
    /// The channels in `context`, `/controller/scalars` declaring the weight series of
    /// `behaviours` (the chapter's three when `None`).
    pub(crate) fn new(context: &Arc<Context>, behaviours: Option<&BehaviourSet>) -> Result<Self> {
        fn proto<T: Encode>(context: &Arc<Context>, topic: &str) -> Arc<RawChannel> {
            context.channel_builder(topic).build::<T>().into_inner()
        }
        let json = |topic: &str, name: &str, schema: String| {
            context
                .channel_builder(topic)
                .message_encoding("json")
                .schema(Schema::new(name, "jsonschema", schema.into_bytes()))
                .build_raw()
                .map_err(|e| Error::Record(e.to_string()))
        };
        Ok(Self {
            arena: proto::<SceneUpdate>(context, topics::ARENA),
            rover: proto::<SceneUpdate>(context, topics::ROVER),
            tf: proto::<FrameTransform>(context, topics::TF),
            trajectory: proto::<SceneUpdate>(context, topics::TRAJECTORY),
            rays: proto::<SceneUpdate>(context, topics::RAYS),
            readings: json(
                topics::READINGS,
                "spark_rover.SensorReadings",
                readings_schema(),
            )?,
            pattern: proto::<RawImage>(context, topics::PATTERN),
            scalars: json(
                topics::SCALARS,
                "spark_rover.ControllerScalars",
                scalars_schema(behaviours),
            )?,
            events: proto::<Log>(context, topics::EVENTS),
            grid: proto::<SceneUpdate>(context, topics::GRID),
        })
    }

    /// Every channel, in creation order.
    pub(crate) fn all(&self) -> [&Arc<RawChannel>; 10] {
        [
            &self.arena,
            &self.rover,
            &self.tf,
            &self.trajectory,
            &self.rays,
            &self.readings,
            &self.pattern,
            &self.scalars,
            &self.events,
            &self.grid,
        ]
    }
}

/// What a writer needs of the live server ([`super::live::LiveServer`]): its channels, and
/// the flag a newly subscribed client raises so that the scene is sent again at once.
#[derive(Clone)]
pub(crate) struct LiveLink {
    pub(crate) channels: ChannelSet,
    /// Set when a client subscribed to a channel; the writer then republishes `/arena`,
    /// `/rover` and `/rover/trajectory` to the live channels only (never to the file).
    pub(crate) resync: Arc<AtomicBool>,
    /// Publishes the simulated time of the tick just sent to the clients (the protocol's
    /// `time` message), so that the viewer's clock shows it.
    pub(crate) clock: Arc<dyn Fn(u64) + Send + Sync>,
    /// For a stream not paced to real time (`--speed max`): the least real time between two
    /// ticks whose per-tick topics are sent, so that a viewer is sent no more frames than
    /// it can draw. `None`: every tick (a paced stream, whose rate the user chose).
    pub(crate) frame_every: Option<std::time::Duration>,
    /// The episode's line for the live `/events` (`episode: learning spark seed 1 in …`),
    /// logged on the writer's first live tick.
    pub(crate) episode: Option<String>,
}

/// One topic's outputs: the file's channel and the live server's, each when present. A message
/// is encoded once and logged to both, with the same log time.
pub(super) struct Out {
    file: Option<Arc<RawChannel>>,
    live: Option<Arc<RawChannel>>,
    /// Whether this tick's messages go to the live channel (shared by a writer's channels;
    /// see [`Channels::open_live`]).
    gate: Arc<AtomicBool>,
}

impl Out {
    fn new(
        file: Option<&ChannelSet>,
        live: Option<&ChannelSet>,
        pick: fn(&ChannelSet) -> &Arc<RawChannel>,
        gate: &Arc<AtomicBool>,
    ) -> Self {
        Self {
            file: file.map(|c| pick(c).clone()),
            live: live.map(|c| pick(c).clone()),
            gate: gate.clone(),
        }
    }

    pub(super) fn log(&self, bytes: &[u8], ns: u64) {
        if let Some(raw) = &self.file {
            log_raw(raw, bytes, ns);
        }
        // Without a subscribed client the SDK returns at once (no sink).
        if self.gate.load(Ordering::Relaxed) {
            self.log_live(bytes, ns);
        }
    }

    fn log_live(&self, bytes: &[u8], ns: u64) {
        if let Some(raw) = &self.live {
            log_raw(raw, bytes, ns);
        }
    }
}

/// A channel of one of the SDK's message types (its schema, its encoding), logged through its
/// raw channels after encoding into a buffer the writer reuses: the typed `Channel::log_*`
/// encodes into a fresh stack buffer whose `BufMut` costs a capacity check per byte, which
/// made prost's varints the largest part of a tick's encoding. Same bytes either way.
pub(super) struct Proto<T> {
    out: Out,
    _message: PhantomData<fn(&T)>,
}

impl<T: Encode> Proto<T> {
    fn new(
        file: Option<&ChannelSet>,
        live: Option<&ChannelSet>,
        pick: fn(&ChannelSet) -> &Arc<RawChannel>,
        gate: &Arc<AtomicBool>,
    ) -> Self {
        Self {
            out: Out::new(file, live, pick, gate),
            _message: PhantomData,
        }
    }

    fn encode(msg: &T, buf: &mut Vec<u8>) -> Result<()> {
        buf.clear();
        msg.encode(buf).map_err(record_error)
    }

    pub(super) fn log(&self, msg: &T, ns: u64, buf: &mut Vec<u8>) -> Result<()> {
        Self::encode(msg, buf)?;
        self.out.log(buf, ns);
        Ok(())
    }

    /// To the live channel only (a late client's scene; the file never sees it).
    pub(super) fn log_live(&self, msg: &T, ns: u64, buf: &mut Vec<u8>) -> Result<()> {
        if self.out.live.is_some() {
            Self::encode(msg, buf)?;
            self.out.log_live(buf, ns);
        }
        Ok(())
    }
}

pub(super) struct Channels {
    pub(super) arena: Proto<SceneUpdate>,
    pub(super) rover: Proto<SceneUpdate>,
    pub(super) tf: Proto<FrameTransform>,
    pub(super) trajectory: Proto<SceneUpdate>,
    pub(super) rays: Proto<SceneUpdate>,
    pub(super) readings: Out,
    pub(super) pattern: Proto<RawImage>,
    pub(super) scalars: Out,
    pub(super) events: Proto<Log>,
    pub(super) grid: Proto<SceneUpdate>,
    gate: Arc<AtomicBool>,
}

impl Channels {
    /// The outputs of a recording (`file`), of the live stream (`live`) or of both.
    pub(super) fn new(file: Option<&ChannelSet>, live: Option<&ChannelSet>) -> Self {
        let gate = Arc::new(AtomicBool::new(true));
        let g = &gate;
        Self {
            arena: Proto::new(file, live, |c| &c.arena, g),
            rover: Proto::new(file, live, |c| &c.rover, g),
            tf: Proto::new(file, live, |c| &c.tf, g),
            trajectory: Proto::new(file, live, |c| &c.trajectory, g),
            rays: Proto::new(file, live, |c| &c.rays, g),
            readings: Out::new(file, live, |c| &c.readings, g),
            pattern: Proto::new(file, live, |c| &c.pattern, g),
            scalars: Out::new(file, live, |c| &c.scalars, g),
            events: Proto::new(file, live, |c| &c.events, g),
            grid: Proto::new(file, live, |c| &c.grid, g),
            gate,
        }
    }

    /// Whether the messages logged from now on go to the live channels too (always to the
    /// file): closed on the ticks a stream not paced to real time skips.
    pub(super) fn open_live(&self, open: bool) {
        self.gate.store(open, Ordering::Relaxed);
    }
}

fn log_raw(channel: &RawChannel, bytes: &[u8], ns: u64) {
    channel.log_with_meta(bytes, PartialMetadata { log_time: Some(ns) });
}
