//! Writing a recording: [`McapRecorder`] (one MCAP file, and the live server's channels when
//! one is linked), its hand-off of ticks to a writer thread, the writer that builds, encodes
//! and logs each tick's messages, and the encoders of the scene and the JSON topics.
//!
//! Uses `schema` only: never the live server, the reader or the observer.

mod channels;
mod events;
mod frame_builder;
mod handoff;
mod json;
mod note;
mod options;
mod recorder;
mod scene;
mod watched;
mod writeback;
mod writer;

pub(crate) use channels::{ChannelSet, LiveLink};
pub(crate) use frame_builder::{FrameBuilder, RawTick};
pub use options::RecordOptions;
pub use recorder::{partial_paths, McapRecorder, RecordingSummary};
