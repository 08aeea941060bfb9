//! Reading a recording back: what `spark-rover inspect` prints (duration, messages and schema
//! per topic, metadata, targets reached and collisions counted from `/events`).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use foxglove::messages::Log;
use foxglove::Decode;
use serde::Serialize;

use super::{topics, EventKind};
use crate::error::{Error, Result};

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
    /// Only from [`recover`]: where the readable part of a truncated recording ends.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub recovered: Option<String>,
}

/// The first bytes of every MCAP file.
const MAGIC: &[u8] = b"\x89MCAP0\r\n";

fn bad(path: &Path, reason: impl std::fmt::Display) -> Error {
    Error::BadRecording {
        path: path.to_path_buf(),
        reason: reason.to_string(),
    }
}

/// Reads and checks a whole recording. A missing file is [`Error::Unreadable`]; a file that is
/// not a complete MCAP (bad magic, truncated, undecodable events) is [`Error::BadRecording`].
pub fn inspect(path: impl AsRef<Path>) -> Result<InspectReport> {
    let path = path.as_ref();
    let data = std::fs::read(path).map_err(|source| Error::Unreadable {
        path: path.to_path_buf(),
        source,
    })?;
    inspect_bytes(path, &data)
}

/// [`inspect`] on bytes already in memory; `path` is only used in the report and errors.
pub fn inspect_bytes(path: &Path, data: &[u8]) -> Result<InspectReport> {
    if data.starts_with(MAGIC) && !data.ends_with(MAGIC) {
        return Err(bad(
            path,
            "truncated: the file ends before the recording was closed (killed, or the disk \
             full); `spark-rover inspect --recover` reads the messages it holds",
        ));
    }
    let summary = mcap::Summary::read(data)
        .map_err(|e| bad(path, e))?
        .ok_or_else(|| bad(path, "no summary section (the file was not closed)"))?;
    scan(path, data, Some(summary))
}

/// Reads what a truncated recording (a killed run's `.partial`, a full disk) holds: every
/// record up to the first one cut off, without the summary the file never got.
pub fn recover(path: impl AsRef<Path>) -> Result<InspectReport> {
    let path = path.as_ref();
    let data = std::fs::read(path).map_err(|source| Error::Unreadable {
        path: path.to_path_buf(),
        source,
    })?;
    if !data.starts_with(MAGIC) {
        return Err(bad(path, "not an MCAP file (no MCAP magic at its start)"));
    }
    scan(path, &data, None)
}

/// The report of `data`: the whole file with its `summary`, or (without one) every record up
/// to the first that cannot be read, noted in [`InspectReport::recovered`].
fn scan(path: &Path, data: &[u8], summary: Option<mcap::Summary>) -> Result<InspectReport> {
    use mcap::read::Options;
    let lenient = summary.is_none();
    let options = if lenient {
        Options::IgnoreEndMagic.into()
    } else {
        Default::default()
    };
    let mut stop: Option<String> = None;
    let mut metadata = BTreeMap::new();
    for record in
        mcap::read::LinearReader::new_with_options(data, options).map_err(|e| bad(path, e))?
    {
        let record = match record {
            Ok(r) => r,
            Err(e) if lenient => {
                stop = Some(format!("the records end in a cut one ({e})"));
                break;
            }
            Err(e) => return Err(bad(path, e)),
        };
        if let mcap::records::Record::Metadata(m) = record {
            metadata.insert(m.name, m.metadata);
        }
    }

    let mut per_topic: BTreeMap<String, TopicReport> = BTreeMap::new();
    let mut events: BTreeMap<String, u64> = BTreeMap::new();
    let (mut start_ns, mut end_ns, mut messages) = (u64::MAX, 0u64, 0u64);
    for message in mcap::MessageStream::new_with_options(data, options).map_err(|e| bad(path, e))? {
        let message = match message {
            Ok(m) => m,
            Err(e) if lenient => {
                stop.get_or_insert_with(|| format!("the messages end in a cut chunk ({e})"));
                break;
            }
            Err(e) => return Err(bad(path, e)),
        };
        messages += 1;
        start_ns = start_ns.min(message.log_time);
        end_ns = end_ns.max(message.log_time);
        let channel = &message.channel;
        let entry = per_topic
            .entry(channel.topic.clone())
            .or_insert_with(|| TopicReport {
                topic: channel.topic.clone(),
                schema: channel
                    .schema
                    .as_ref()
                    .map(|s| s.name.clone())
                    .unwrap_or_default(),
                schema_encoding: channel
                    .schema
                    .as_ref()
                    .map(|s| s.encoding.clone())
                    .unwrap_or_default(),
                message_encoding: channel.message_encoding.clone(),
                messages: 0,
            });
        entry.messages += 1;
        if channel.topic == topics::EVENTS {
            let log = Log::decode(message.data.as_ref())
                .map_err(|e| bad(path, format!("an /events message does not decode: {e}")))?;
            *events.entry(log.name).or_insert(0) += 1;
        }
    }
    if messages == 0 {
        start_ns = 0;
    }
    let count = |kind: EventKind| events.get(kind.as_str()).copied().unwrap_or(0);
    Ok(InspectReport {
        path: path.to_path_buf(),
        bytes: data.len() as u64,
        start_ns,
        end_ns,
        duration_s: end_ns.saturating_sub(start_ns) as f64 * 1e-9,
        messages,
        topics: per_topic.into_values().collect(),
        metadata,
        chunks: summary.as_ref().map_or(0, |s| s.chunk_indexes.len()),
        has_message_indexes: summary.as_ref().is_some_and(|s| {
            s.chunk_indexes
                .iter()
                .all(|c| !c.message_index_offsets.is_empty())
        }),
        targets_reached: count(EventKind::TargetReached),
        collisions: count(EventKind::Collision),
        events,
        recovered: lenient.then(|| {
            format!(
                "truncated recording: {messages} messages recovered; {}",
                stop.unwrap_or_else(|| "no record is cut (the file only lacks its end)".into())
            )
        }),
    })
}

impl std::fmt::Display for InspectReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(f, "file:        {}", self.path.display())?;
        if let Some(note) = &self.recovered {
            writeln!(f, "RECOVERED:   {note}")?;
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
