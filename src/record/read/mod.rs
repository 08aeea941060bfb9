//! Reading a recording back: what `spark-rover inspect` prints (duration, messages and schema
//! per topic, metadata, targets reached and collisions counted from `/events`).
//!
//! A recording's bytes are untrusted: a flipped byte or a crafted file must give
//! [`Error::BadRecording`], never a panic, an abort or a wrong count. So this module walks the
//! record framing itself (opcode, u64 length: every length must fit in the bytes that remain),
//! checks the length prefixes inside each record before the `mcap` crate parses it, bounds a
//! chunk's uncompressed size ([`MAX_CHUNK_BYTES`]) before it is decompressed, and checks every
//! CRC the file carries: each chunk's `uncompressed_crc`, the data end's `data_section_crc` and
//! the footer's `summary_crc` (0 means "not set"). The `mcap` crate only decompresses and
//! parses; a panic inside it is caught as a last resort and reported as a bad recording.
//!
//! [`Error::BadRecording`]: crate::Error::BadRecording

mod chunks;
mod framing;
mod inspect;
mod report;
mod scan;
mod tallies;

pub use framing::MAX_CHUNK_BYTES;
pub use inspect::{inspect, inspect_bytes, recover, recover_bytes, MAX_RECORDING_BYTES};
pub use report::{InspectReport, SkippedChunk, TopicReport};
