//! What `inspect` reports of a recording, and how it prints it.

use std::collections::BTreeMap;
use std::path::PathBuf;

use serde::Serialize;

/// One topic of a recording.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct TopicReport {
    /// The topic name.
    pub topic: String,
    /// The schema name (empty when the channel has none).
    pub schema: String,
    /// The schema encoding (`protobuf`, `jsonschema`, …).
    pub schema_encoding: String,
    /// The message encoding (`protobuf`, `json`, …).
    pub message_encoding: String,
    /// Messages on this topic.
    pub messages: u64,
}

/// A chunk [`recover`](super::recover) did not read.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct SkippedChunk {
    /// Where the chunk record starts in the file, bytes.
    pub offset: u64,
    /// The chunk record's length (opcode, length field and body), bytes.
    pub bytes: u64,
    /// Why: a CRC mismatch, a record that does not fit, …
    pub reason: String,
}

/// What a recording holds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct InspectReport {
    /// The file.
    pub path: PathBuf,
    /// File size, bytes.
    pub bytes: u64,
    /// Log time of the first message, ns.
    pub start_ns: u64,
    /// Log time of the last message, ns.
    pub end_ns: u64,
    /// `end_ns − start_ns`, seconds.
    pub duration_s: f64,
    /// All messages.
    pub messages: u64,
    /// Per topic, sorted by topic name.
    pub topics: Vec<TopicReport>,
    /// Metadata records by name.
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
    /// Chunks listed in the summary's chunk index.
    pub chunks: usize,
    /// Whether the summary lists message indexes for the chunks.
    pub has_message_indexes: bool,
    /// `/events` Log messages per event name.
    pub events: BTreeMap<String, u64>,
    /// `target_reached` events.
    pub targets_reached: u64,
    /// `collision` events.
    pub collisions: u64,
    /// Only from [`recover`](super::recover): how much was read and what was cut or damaged.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub recovered: Option<String>,
    /// Only from [`recover`](super::recover): the damaged chunks it skipped (their messages are
    /// not counted), in file order.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub skipped_chunks: Vec<SkippedChunk>,
    /// Only from [`recover`](super::recover): message records outside chunks that no CRC
    /// vouches for (the data section's CRC mismatched, or the file ends before it): not in
    /// `messages`.
    #[serde(skip_serializing_if = "is_zero")]
    pub unverified_messages: u64,
}

fn is_zero(n: &u64) -> bool {
    *n == 0
}

impl std::fmt::Display for InspectReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(f, "file:        {}", self.path.display())?;
        if let Some(note) = &self.recovered {
            writeln!(f, "RECOVERED:   {note}")?;
        }
        for s in &self.skipped_chunks {
            writeln!(
                f,
                "SKIPPED:     the chunk at offset {} ({} bytes): {}",
                s.offset, s.bytes, s.reason
            )?;
        }
        writeln!(f, "size:        {} bytes", self.bytes)?;
        writeln!(f, "duration:    {:.3} s", self.duration_s)?;
        writeln!(
            f,
            "messages:    {} in {} chunks",
            self.messages, self.chunks
        )?;
        writeln!(f, "topics:")?;
        for t in &self.topics {
            writeln!(
                f,
                "  {:<22} {:>7}  {} ({}/{})",
                t.topic, t.messages, t.schema, t.schema_encoding, t.message_encoding
            )?;
        }
        for (name, map) in &self.metadata {
            writeln!(f, "metadata {name}:")?;
            for (key, value) in map {
                writeln!(f, "  {key} = {value}")?;
            }
        }
        // A set of basic behaviours other than the chapter's: the layout whose modulation plot
        // has its series.
        if let Some(set) = self
            .metadata
            .values()
            .find_map(|m| m.get("param.behaviours"))
        {
            writeln!(f, "layout:      spark-rover layout --behaviours {set}")?;
        }
        writeln!(f, "targets reached: {}", self.targets_reached)?;
        writeln!(f, "collisions:      {}", self.collisions)?;
        if !self.events.is_empty() {
            writeln!(f, "events:")?;
            for (name, n) in &self.events {
                writeln!(f, "  {name:<16} {n}")?;
            }
        }
        Ok(())
    }
}
