//! Episode recording to MCAP for replay in Foxglove.
//!
//! The recorder is an observer: it takes plain data ([`ArenaScene`] once, one [`TickFrame`] per
//! control tick) and writes it with Foxglove's own message schemas (the `foxglove` SDK's
//! `messages`, a per-file `Context`, `log_with_time`). Log time is the simulated time, never the
//! wall clock, and zstd runs single-threaded, so the same frames always give the same bytes.
//! The building, encoding, compression and writing run on a writer thread of each recording
//! (in tick order, so the bytes are the same as without it); the episode's thread only copies
//! the tick and hands it off.
//!
//! Topics:
//! - `/arena` (`foxglove.SceneUpdate`, frame `world`): floor, walls, obstacles coloured by
//!   attribute, targets coloured by state with their number; always whole (a seek in Foxglove
//!   shows the last message of each topic alone): on the first tick, whenever a target
//!   changes, and every [`RecordOptions::arena_every_s`] of simulated time.
//! - `/tf` (`foxglove.FrameTransform`): `world` → `rover` each tick.
//! - `/rover` (`foxglove.SceneUpdate`, frame `rover`): body disc and heading arrow.
//! - `/rover/trajectory` (`foxglove.SceneUpdate`, frame `world`): the path so far as a line
//!   strip, from the first tick with two points on, at gaps doubling up to
//!   [`RecordOptions::trajectory_every_ticks`].
//! - `/sensors/rays` (`foxglove.SceneUpdate`, frame `rover`): rays coloured red (near) to green (far).
//! - `/sensors/readings` (JSON): `{tick, time_s, sensors: {NAME: {raw_px, scaled}}}`.
//! - `/perception/pattern` (`foxglove.RawImage`, mono8, frame `rover`): the first-layer
//!   output, scaled up.
//! - `/perception/grid` (`foxglove.SceneUpdate`, frame `world`): the same pattern as a grid of
//!   cubes beside the arena, for any 3D panel (white where y1 > 0, as the pattern code reads
//!   it); written when the pattern code changes.
//! - `/controller/scalars` (JSON): `{tick, time_s, rf, drf, k_o, …}` for Plot panels; every
//!   recorded scalar is declared in the channel's JSON schema (`properties`), which is what
//!   the viewers read.
//! - `/events` (`foxglove.Log`): `name` is the event kind ([`EventKind::as_str`]).
//! - a metadata record named [`METADATA_NAME`].
//!
//! Files are written under a temporary name beside the final one and renamed by
//! [`McapRecorder::finish`]; see [`McapRecorder::create`].

//! The module is laid out by the way data flows, and each part uses only those above it:
//!
//! - [`schema`]: the plain data (topics, frames, the tick frame, the arena scene, the marks);
//!   it uses no other part.
//! - `write`: the recorder, its hand-off to the writer thread, the writer, the frame builder,
//!   the JSON and scene encoders; it uses `schema` only.
//! - [`live`]: the WebSocket server, its front door and its address rules; it uses `write`'s
//!   channels and `schema`.
//! - [`read`]: reading a recording back (`inspect`); it uses `schema` only.
//! - [`layout`]: the viewers' layouts (one definition, a layout per viewer); it uses `schema`
//!   only.
//! - `observer`: the episode observer, the one file that knows the control loop's and the
//!   world's tick types; it uses `write`, `live` and `schema`.

pub mod layout;
pub mod live;
mod observer;
pub mod read;
pub mod schema;
pub mod synthetic;
mod write;

pub use live::LiveServer;
pub use observer::{arena_scene, McapObserver};
pub use schema::{
    frames, topics, ArenaScene, Event, EventKind, PatternFrame, Pose2, Ray, RunMetadata,
    SensorReading, Shape, ShapeKind, TargetMark, TargetMarkState, TickFrame, WallMark,
    INTERRUPTED_METADATA, METADATA_NAME,
};
pub use write::{partial_paths, McapRecorder, RecordOptions, RecordingSummary};
