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

use std::borrow::Cow;
use std::cell::Cell;
use std::collections::{BTreeMap, HashMap};
use std::panic::AssertUnwindSafe;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use foxglove::messages::Log;
use foxglove::Decode;
use mcap::records::{op, Record};
use mcap::sans_io::{LinearReadEvent, LinearReader, LinearReaderOptions};
use mcap::McapError;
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

/// A chunk [`recover`] did not read.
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
    /// Only from [`recover`]: how much was read and what was cut or damaged.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub recovered: Option<String>,
    /// Only from [`recover`]: the damaged chunks it skipped (their messages are not counted),
    /// in file order.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub skipped_chunks: Vec<SkippedChunk>,
}

/// The first bytes of every MCAP file.
const MAGIC: &[u8] = b"\x89MCAP0\r\n";

/// Opcode (u8) and length (u64) before every record's body.
const RECORD_HEADER: usize = 9;

/// The largest uncompressed size a chunk may claim, bytes: a chunk that claims more is damaged
/// and is not decompressed. spark-rover's recordings have chunks of about 1 MiB (the `mcap`
/// writer's default); the bound keeps a corrupt size field from allocating gigabytes.
pub const MAX_CHUNK_BYTES: u64 = 256 << 20;

fn bad(path: &Path, reason: impl std::fmt::Display) -> Error {
    Error::BadRecording {
        path: path.to_path_buf(),
        reason: reason.to_string(),
    }
}

/// The largest recording `inspect` reads (it reads the file whole): 16 GiB.
pub const MAX_RECORDING_BYTES: u64 = 16 << 30;

fn read(path: &Path) -> Result<Vec<u8>> {
    // A regular file of bounded size: a FIFO or /dev/zero is refused, never read.
    crate::input::read_bytes(path, MAX_RECORDING_BYTES).map_err(|source| Error::Unreadable {
        path: path.to_path_buf(),
        source,
    })
}

/// Reads and checks a whole recording. A missing file is [`Error::Unreadable`]; a file that is
/// not a sound MCAP (bad magic, truncated, a CRC mismatch, a length that does not fit, an
/// undecodable event) is [`Error::BadRecording`].
pub fn inspect(path: impl AsRef<Path>) -> Result<InspectReport> {
    let path = path.as_ref();
    inspect_bytes(path, &read(path)?)
}

/// [`inspect`] on bytes already in memory; `path` is only used in the report and errors.
pub fn inspect_bytes(path: &Path, data: &[u8]) -> Result<InspectReport> {
    if !data.starts_with(MAGIC) {
        return Err(bad(path, "not an MCAP file (no MCAP magic at its start)"));
    }
    if data.len() < 2 * MAGIC.len() || !data.ends_with(MAGIC) {
        return Err(bad(
            path,
            "truncated: the file ends before the recording was closed (killed, or the disk \
             full); `spark-rover inspect --recover` reads the messages it holds",
        ));
    }
    Scan::new(path, data, true).run()
}

/// Reads what a truncated or damaged recording (a killed run's `.partial`, a full disk, a
/// flipped byte) holds: every record up to the first one cut off, without the summary the file
/// may lack; a chunk that fails its CRC or does not decode is skipped and listed in
/// [`InspectReport::skipped_chunks`], and whatever else is damaged is noted in
/// [`InspectReport::recovered`].
pub fn recover(path: impl AsRef<Path>) -> Result<InspectReport> {
    let path = path.as_ref();
    recover_bytes(path, &read(path)?)
}

/// [`recover`] on bytes already in memory; `path` is only used in the report and errors.
pub fn recover_bytes(path: &Path, data: &[u8]) -> Result<InspectReport> {
    if !data.starts_with(MAGIC) {
        return Err(bad(path, "not an MCAP file (no MCAP magic at its start)"));
    }
    Scan::new(path, data, false).run()
}

/// Why a record cannot be framed: its header or its body does not fit in what remains.
struct Cut {
    /// The record's opcode, when its header fits.
    opcode: Option<u8>,
    /// Its declared body length, when its header fits.
    len: u64,
    why: String,
}

/// The record at `pos` of `data[..end]`: its opcode and body, each length checked against the
/// bytes that remain.
fn frame(data: &[u8], pos: usize, end: usize) -> std::result::Result<(u8, &[u8]), Cut> {
    let rest = &data[pos..end];
    let Some((head, after)) = rest.split_first_chunk::<RECORD_HEADER>() else {
        return Err(Cut {
            opcode: None,
            len: 0,
            why: format!(
                "a record header needs {RECORD_HEADER} bytes, {} remain",
                rest.len()
            ),
        });
    };
    let opcode = head[0];
    let mut len_bytes = [0u8; 8];
    len_bytes.copy_from_slice(&head[1..]);
    let len = u64::from_le_bytes(len_bytes);
    if len > after.len() as u64 {
        return Err(Cut {
            opcode: Some(opcode),
            len,
            why: format!("its length field says {len} bytes, {} remain", after.len()),
        });
    }
    Ok((opcode, &after[..len as usize]))
}

/// The name of a record type, for messages.
fn kind(opcode: u8) -> Cow<'static, str> {
    Cow::Borrowed(match opcode {
        op::HEADER => "header",
        op::FOOTER => "footer",
        op::SCHEMA => "schema",
        op::CHANNEL => "channel",
        op::MESSAGE => "message",
        op::CHUNK => "chunk",
        op::MESSAGE_INDEX => "message index",
        op::CHUNK_INDEX => "chunk index",
        op::ATTACHMENT => "attachment",
        op::ATTACHMENT_INDEX => "attachment index",
        op::STATISTICS => "statistics",
        op::METADATA => "metadata",
        op::METADATA_INDEX => "metadata index",
        op::SUMMARY_OFFSET => "summary offset",
        op::DATA_END => "data end",
        other => return Cow::Owned(format!("opcode 0x{other:02x}")),
    })
}

/// A field of a record body whose length the body gives (or a fixed run of bytes).
#[derive(Clone, Copy)]
enum Field {
    /// So many bytes.
    Fixed(usize),
    /// u32 length, then the bytes (a string, or a schema's data).
    Bytes32,
    /// u64 length, then the bytes (an attachment's data).
    Bytes64,
    /// u32 byte length, then string → string pairs (each a u32 length and bytes).
    StrMap,
    /// u32 byte length, then entries of this many bytes.
    Entries(usize),
}

/// The fields of each record body, as the `mcap` crate parses them (MCAP spec, "Records").
fn layout(opcode: u8) -> &'static [Field] {
    use Field::*;
    const STR: Field = Bytes32;
    match opcode {
        op::HEADER => &[STR, STR],
        op::FOOTER => &[Fixed(20)],
        op::SCHEMA => &[Fixed(2), STR, STR, Bytes32],
        op::CHANNEL => &[Fixed(4), STR, STR, StrMap],
        op::MESSAGE => &[Fixed(22)],
        op::CHUNK => &[Fixed(28), STR, Fixed(8)],
        op::MESSAGE_INDEX => &[Fixed(2), Entries(16)],
        op::CHUNK_INDEX => &[Fixed(32), Entries(10), Fixed(8), STR, Fixed(16)],
        op::ATTACHMENT => &[Fixed(16), STR, STR, Bytes64, Fixed(4)],
        op::ATTACHMENT_INDEX => &[Fixed(40), STR, STR],
        op::STATISTICS => &[Fixed(42), Entries(10)],
        op::METADATA => &[STR, StrMap],
        op::METADATA_INDEX => &[Fixed(16), STR],
        op::SUMMARY_OFFSET => &[Fixed(17)],
        op::DATA_END => &[Fixed(4)],
        _ => &[],
    }
}

/// Checks that every length prefix in a record body fits in the body, field by field as the
/// `mcap` crate reads them, so that its parser never allocates what a length field claims
/// before it knows the bytes are there. Returns the offset after the last field.
fn check_fields(opcode: u8, body: &[u8]) -> std::result::Result<usize, String> {
    let mut at = 0usize;
    let short = |what: &str, need: u64, at: usize| {
        format!(
            "its {what} needs {need} bytes at byte {at}, the record has {} left",
            body.len() - at
        )
    };
    let take = |at: &mut usize, n: u64, what: &str| -> std::result::Result<(), String> {
        if n > (body.len() - *at) as u64 {
            return Err(short(what, n, *at));
        }
        *at += n as usize;
        Ok(())
    };
    let length = |at: &mut usize, width: usize| -> std::result::Result<u64, String> {
        let bytes = body
            .get(*at..*at + width)
            .ok_or_else(|| short("length field", width as u64, *at))?;
        let mut buf = [0u8; 8];
        buf[..width].copy_from_slice(bytes);
        *at += width;
        Ok(u64::from_le_bytes(buf))
    };
    for field in layout(opcode) {
        match *field {
            Field::Fixed(n) => take(&mut at, n as u64, "fixed fields")?,
            Field::Bytes32 => {
                let n = length(&mut at, 4)?;
                take(&mut at, n, "string or data")?;
            }
            Field::Bytes64 => {
                let n = length(&mut at, 8)?;
                take(&mut at, n, "data")?;
            }
            Field::StrMap => {
                let n = length(&mut at, 4)?;
                let start = at;
                while ((at - start) as u64) < n {
                    for _ in 0..2 {
                        let s = length(&mut at, 4)?;
                        take(&mut at, s, "map entry")?;
                    }
                }
            }
            Field::Entries(size) => {
                let n = length(&mut at, 4)?;
                let start = at;
                while ((at - start) as u64) < n {
                    take(&mut at, size as u64, "map or array entry")?;
                }
            }
        }
    }
    Ok(at)
}

thread_local! {
    /// Set while [`guard`] runs: the panic hook stays quiet on this thread.
    static QUIET: Cell<bool> = const { Cell::new(false) };
}

/// Runs `f` and turns a panic inside it into an error, without the panic message on stderr:
/// the last safety net under the checks above, for whatever the `mcap` crate does not bound.
fn guard<T>(f: impl FnOnce() -> std::result::Result<T, String>) -> std::result::Result<T, String> {
    static HOOK: std::sync::Once = std::sync::Once::new();
    HOOK.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if !QUIET.with(Cell::get) {
                previous(info);
            }
        }));
    });
    let was = QUIET.with(|q| q.replace(true));
    let result = std::panic::catch_unwind(AssertUnwindSafe(f));
    QUIET.with(|q| q.set(was));
    result.unwrap_or_else(|payload| {
        let what = payload
            .downcast_ref::<&str>()
            .map(|s| (*s).to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_default();
        Err(format!("the MCAP reader panicked on it ({what})"))
    })
}

/// A record parsed by the `mcap` crate after [`check_fields`], inside [`guard`].
fn parse(opcode: u8, body: &[u8]) -> std::result::Result<Record<'_>, String> {
    check_fields(opcode, body)?;
    guard(|| mcap::parse_record(opcode, body).map_err(|e| e.to_string()))
}

fn describe(e: McapError) -> String {
    match e {
        McapError::BadChunkCrc { saved, calculated } => format!(
            "CRC mismatch: the chunk's uncompressed_crc is 0x{saved:08x}, its records hash to \
             0x{calculated:08x}"
        ),
        other => other.to_string(),
    }
}

/// What [`chunk_records`] read from a chunk.
struct ChunkRead<'a> {
    /// Its records (opcode, body), uncompressed.
    records: Vec<(u8, Cow<'a, [u8]>)>,
    /// The first problem: with it, `records` is empty, unless the chunk is cut.
    problem: Option<String>,
    /// Whether the chunk's compressed data were all there, so its CRC was checked (when set).
    complete: bool,
}

/// The records inside a chunk (`body`: the chunk record's body, `declared`: its length
/// field), decompressed, CRC-checked and framed. A chunk whose compressed data are all in
/// `body` gives its records only when it has no problem; a cut one (the file ends inside its
/// data) gives those before the cut, unchecked (its CRC covers the whole chunk).
fn chunk_records(body: &[u8], declared: u64) -> ChunkRead<'_> {
    let fail = |why: String, complete: bool| ChunkRead {
        records: Vec::new(),
        problem: Some(why),
        complete,
    };
    // The header: start and end times, uncompressed size and CRC, compression, compressed size.
    let header_len = match check_fields(op::CHUNK, body) {
        Ok(n) => n,
        Err(why) => return fail(format!("its header does not fit: {why}"), false),
    };
    let u64_at = |at: usize| {
        let mut b = [0u8; 8];
        b.copy_from_slice(&body[at..at + 8]);
        u64::from_le_bytes(b)
    };
    let uncompressed_size = u64_at(16);
    let crc = u32::from_le_bytes([body[24], body[25], body[26], body[27]]);
    let compression = &body[32..header_len - 8];
    let compressed_size = u64_at(header_len - 8);
    let available = (body.len() - header_len) as u64;
    let whole = declared == body.len() as u64;
    let complete = compressed_size <= available;
    if whole && !complete {
        return fail(
            format!(
                "its compressed size says {compressed_size} bytes, the chunk holds {available}"
            ),
            false,
        );
    }
    if uncompressed_size > MAX_CHUNK_BYTES {
        return fail(
            format!(
                "it claims {uncompressed_size} bytes uncompressed, more than the \
                 {MAX_CHUNK_BYTES} a chunk may hold"
            ),
            complete,
        );
    }
    let records = &body[header_len..header_len + compressed_size.min(available) as usize];
    let (records, problem) = if compression.is_empty() {
        if complete && uncompressed_size != compressed_size {
            return fail(
                format!(
                    "uncompressed, yet its sizes differ ({uncompressed_size} and \
                     {compressed_size})"
                ),
                complete,
            );
        }
        if complete && crc != 0 {
            let calculated = crc32fast::hash(records);
            if calculated != crc {
                let why = describe(McapError::BadChunkCrc {
                    saved: crc,
                    calculated,
                });
                return fail(why, complete);
            }
        }
        let mut out = Vec::new();
        let mut pos = 0;
        let mut problem = None;
        while pos < records.len() {
            match frame(records, pos, records.len()) {
                Ok((opcode, data)) => {
                    out.push((opcode, Cow::Borrowed(data)));
                    pos += RECORD_HEADER + data.len();
                }
                Err(cut) => {
                    problem = Some(format!(
                        "a record at byte {pos} of its data does not fit: {}",
                        cut.why
                    ));
                    break;
                }
            }
        }
        (out, problem)
    } else {
        // Compressed: the `mcap` crate's streaming reader decompresses it, fed this chunk
        // alone (without any padding after its data), with every record and the chunk's
        // uncompressed size bounded by `limit`, and (when complete) the CRC checked before any
        // record is given out.
        let limit = uncompressed_size.max(body.len() as u64) as usize;
        let own_len = header_len as u64 + compressed_size;
        let fed_len = if complete {
            own_len
        } else {
            declared.min(own_len)
        };
        let mut input = Vec::with_capacity(RECORD_HEADER + body.len());
        input.push(op::CHUNK);
        input.extend_from_slice(&fed_len.to_le_bytes());
        input.extend_from_slice(&body[..(fed_len.min(body.len() as u64)) as usize]);
        let decoded = guard(|| {
            let mut reader = LinearReader::new_with_options(
                LinearReaderOptions::default()
                    .with_skip_start_magic(true)
                    .with_skip_end_magic(true)
                    .with_prevalidate_chunk_crcs(complete)
                    .with_record_length_limit(limit),
            );
            let mut fed = 0;
            let mut out: Vec<(u8, Cow<'_, [u8]>)> = Vec::new();
            while let Some(event) = reader.next_event() {
                match event {
                    Ok(LinearReadEvent::ReadRequest(need)) => {
                        let n = need.min(input.len() - fed);
                        reader.insert(n).copy_from_slice(&input[fed..fed + n]);
                        reader.notify_read(n);
                        fed += n;
                    }
                    Ok(LinearReadEvent::Record { data, opcode }) => {
                        out.push((opcode, Cow::Owned(data.to_vec())));
                    }
                    Err(e) => return Ok((out, Some(describe(e)))),
                }
            }
            Ok((out, None))
        });
        match decoded {
            Ok(read) => read,
            Err(why) => (Vec::new(), Some(why)),
        }
    };
    match problem {
        Some(why) if complete => fail(why, complete),
        problem => ChunkRead {
            records,
            problem,
            complete,
        },
    }
}

/// A schema as first defined.
#[derive(Clone, PartialEq)]
struct SchemaDef {
    name: String,
    encoding: String,
    data: Arc<[u8]>,
}

/// A channel as first defined.
#[derive(Clone)]
struct ChannelDef {
    schema_id: u16,
    topic: String,
    message_encoding: String,
    metadata: BTreeMap<String, String>,
}

/// What the messages read so far add up to. Cloned for each chunk, so that a chunk that
/// turns out damaged halfway adds nothing.
#[derive(Clone, Default)]
struct Tally {
    schemas: HashMap<u16, SchemaDef>,
    channels: HashMap<u16, ChannelDef>,
    per_topic: BTreeMap<String, TopicReport>,
    events: BTreeMap<String, u64>,
    start_ns: u64,
    end_ns: u64,
    messages: u64,
}

impl Tally {
    /// Adds one data record (a schema, channel or message; others are only checked), with
    /// the checks of the `mcap` crate's message stream: schema ID 0 is invalid, a redefinition
    /// must match the first, a channel's schema and a message's channel must be known.
    fn add(&mut self, opcode: u8, body: &[u8]) -> std::result::Result<(), String> {
        match parse(opcode, body)? {
            Record::Schema { header, data } => {
                if header.id == 0 {
                    return Err(format!("schema {:?} has the invalid ID 0", header.name));
                }
                let def = SchemaDef {
                    name: header.name,
                    encoding: header.encoding,
                    data: Arc::from(data.as_ref()),
                };
                match self.schemas.get(&header.id) {
                    Some(first) if *first != def => {
                        return Err(format!(
                            "schema {} ({:?}) is defined twice, differently",
                            header.id, def.name
                        ))
                    }
                    Some(_) => {}
                    None => {
                        self.schemas.insert(header.id, def);
                    }
                }
            }
            Record::Channel(c) => {
                if c.schema_id != 0 && !self.schemas.contains_key(&c.schema_id) {
                    return Err(format!(
                        "channel {:?} names schema {}, which is not defined before it",
                        c.topic, c.schema_id
                    ));
                }
                let def = ChannelDef {
                    schema_id: c.schema_id,
                    topic: c.topic,
                    message_encoding: c.message_encoding,
                    metadata: c.metadata,
                };
                match self.channels.get(&c.id) {
                    Some(first)
                        if (
                            first.schema_id,
                            &first.topic,
                            &first.message_encoding,
                            &first.metadata,
                        ) != (
                            def.schema_id,
                            &def.topic,
                            &def.message_encoding,
                            &def.metadata,
                        ) =>
                    {
                        return Err(format!(
                            "channel {} ({:?}) is defined twice, differently",
                            c.id, def.topic
                        ))
                    }
                    Some(_) => {}
                    None => {
                        self.channels.insert(c.id, def);
                    }
                }
            }
            Record::Message { header, data } => {
                let channel = self.channels.get(&header.channel_id).ok_or_else(|| {
                    format!(
                        "message {} names channel {}, which is not defined before it",
                        header.sequence, header.channel_id
                    )
                })?;
                if channel.topic == topics::EVENTS {
                    let log = Log::decode(data.as_ref())
                        .map_err(|e| format!("an /events message does not decode: {e}"))?;
                    *self.events.entry(log.name).or_insert(0) += 1;
                }
                let schema = self.schemas.get(&channel.schema_id);
                let entry = self
                    .per_topic
                    .entry(channel.topic.clone())
                    .or_insert_with(|| TopicReport {
                        topic: channel.topic.clone(),
                        schema: schema.map(|s| s.name.clone()).unwrap_or_default(),
                        schema_encoding: schema.map(|s| s.encoding.clone()).unwrap_or_default(),
                        message_encoding: channel.message_encoding.clone(),
                        messages: 0,
                    });
                entry.messages += 1;
                if self.messages == 0 {
                    self.start_ns = header.log_time;
                }
                self.messages += 1;
                self.start_ns = self.start_ns.min(header.log_time);
                self.end_ns = self.end_ns.max(header.log_time);
            }
            _ => {}
        }
        Ok(())
    }
}

/// The schemas and channels of a recording's summary, when it has a sound one (whole, and its
/// CRC matches or is not set): `recover` starts from them, so that the chunks after a skipped
/// one still find the channels it defined.
fn summary_definitions(data: &[u8]) -> Option<Tally> {
    let mut pos = MAGIC.len();
    let mut summary_at = None;
    let mut tally = Tally::default();
    while pos < data.len() {
        let (opcode, body) = frame(data, pos, data.len()).ok()?;
        match (opcode, summary_at) {
            (op::DATA_END, None) => summary_at = Some(pos + RECORD_HEADER + body.len()),
            (op::FOOTER, Some(start)) => {
                let saved = u32::from_le_bytes(body.get(16..20)?.try_into().ok()?);
                let calculated = crc32fast::hash(data.get(start..pos + RECORD_HEADER + 16)?);
                return (saved == 0 || saved == calculated).then_some(tally);
            }
            (op::SCHEMA | op::CHANNEL, Some(_)) => tally.add(opcode, body).ok()?,
            _ => {}
        }
        pos += RECORD_HEADER + body.len();
    }
    None
}

/// One pass over a recording's records, in file order.
struct Scan<'a> {
    path: &'a Path,
    data: &'a [u8],
    /// `inspect`: every problem is an error. `recover` (false): problems are noted, damaged
    /// chunks skipped, and the first cut record ends the pass.
    strict: bool,
    tally: Tally,
    metadata: BTreeMap<String, BTreeMap<String, String>>,
    /// Where the data end record ends (the summary section starts), once read.
    summary_at: Option<usize>,
    /// Chunk records in the data section.
    chunks_read: u64,
    /// The summary's chunk indexes, and how many of them list message indexes.
    chunk_indexes: usize,
    indexed_chunks: usize,
    /// The summary's statistics: messages and chunks.
    statistics: Option<(u64, u32)>,
    /// Whether the summary's CRC was checked.
    summary_crc_checked: bool,
    /// `recover`: what was damaged or cut, in file order.
    notes: Vec<String>,
    skipped: Vec<SkippedChunk>,
}

impl<'a> Scan<'a> {
    fn new(path: &'a Path, data: &'a [u8], strict: bool) -> Self {
        Scan {
            path,
            data,
            strict,
            tally: if strict {
                Tally::default()
            } else {
                summary_definitions(data).unwrap_or_default()
            },
            metadata: BTreeMap::new(),
            summary_at: None,
            chunks_read: 0,
            chunk_indexes: 0,
            indexed_chunks: 0,
            statistics: None,
            summary_crc_checked: false,
            notes: Vec::new(),
            skipped: Vec::new(),
        }
    }

    /// A problem: the error of `inspect`, a note of `recover`.
    fn damaged(&mut self, what: String) -> Result<()> {
        if self.strict {
            Err(bad(self.path, what))
        } else {
            self.notes.push(what);
            Ok(())
        }
    }

    fn run(mut self) -> Result<InspectReport> {
        let data = self.data;
        // `inspect` has checked the end magic; the footer must end where it starts.
        let end = if self.strict {
            data.len() - MAGIC.len()
        } else {
            data.len()
        };
        let mut pos = MAGIC.len();
        let mut footer = false;
        while pos < end {
            let (opcode, body) = match frame(data, pos, end) {
                Ok(record) => record,
                Err(cut) => {
                    self.cut(pos, end, cut)?;
                    break;
                }
            };
            let next = pos + RECORD_HEADER + body.len();
            if opcode == op::FOOTER {
                self.footer(pos, body)?;
                footer = true;
                if self.strict && next != end {
                    return Err(bad(
                        self.path,
                        format!(
                            "the footer at offset {pos} ends at {next}, {} bytes before the end \
                             magic",
                            end - next
                        ),
                    ));
                }
                if !self.strict && &data[next..] != MAGIC {
                    self.notes.push(format!(
                        "the footer is not followed by the end magic alone ({} bytes after it)",
                        data.len() - next
                    ));
                }
                break;
            }
            match self.summary_at {
                None => self.data_record(pos, opcode, body)?,
                Some(_) => self.summary_record(pos, opcode, body)?,
            }
            pos = next;
        }
        if self.strict {
            if !footer {
                return Err(bad(self.path, "no footer record before the end magic"));
            }
            if let Some((messages, chunks)) = self.statistics {
                if messages != self.tally.messages || u64::from(chunks) != self.chunks_read {
                    return Err(bad(
                        self.path,
                        format!(
                            "the summary counts {messages} messages in {chunks} chunks, the \
                             data section holds {} in {}",
                            self.tally.messages, self.chunks_read
                        ),
                    ));
                }
            }
        }
        Ok(self.report(footer))
    }

    /// The record at `pos` does not fit: `inspect` fails; `recover` stops there, after reading
    /// what a cut chunk holds before the cut.
    fn cut(&mut self, pos: usize, end: usize, cut: Cut) -> Result<()> {
        let what = match cut.opcode {
            Some(opcode) => format!("the {} record at offset {pos}", kind(opcode)),
            None => format!("the record at offset {pos}"),
        };
        if self.strict {
            return Err(bad(self.path, format!("{what} does not fit: {}", cut.why)));
        }
        if cut.opcode == Some(op::CHUNK) && self.summary_at.is_none() {
            let body = &self.data[pos + RECORD_HEADER..end];
            let read = chunk_records(body, cut.len);
            let before = self.tally.messages;
            let mut problem = read.problem;
            if read.complete && problem.is_none() {
                // Its data are whole and (when set) their CRC matched: all or nothing.
                let mut tally = self.tally.clone();
                problem = read
                    .records
                    .iter()
                    .find_map(|(opcode, record)| tally.add(*opcode, record).err());
                if problem.is_none() {
                    self.tally = tally;
                }
            } else {
                for (opcode, record) in &read.records {
                    if let Err(why) = self.tally.add(*opcode, record) {
                        problem.get_or_insert(why);
                        break;
                    }
                }
            }
            let messages = self.tally.messages - before;
            let checked = if read.complete {
                "its data whole"
            } else {
                "unchecked: its CRC covers the whole chunk"
            };
            self.notes.push(format!(
                "the records end in a cut one: {what} ({}); {messages} messages read from it \
                 ({checked}){}",
                cut.why,
                problem.map_or(String::new(), |p| format!(", then: {p}"))
            ));
        } else {
            self.notes.push(format!(
                "the records end in a cut one: {what} ({})",
                cut.why
            ));
        }
        Ok(())
    }

    /// A record of the data section.
    fn data_record(&mut self, pos: usize, opcode: u8, body: &[u8]) -> Result<()> {
        match opcode {
            op::CHUNK => {
                self.chunks_read += 1;
                let read = chunk_records(body, body.len() as u64);
                let mut tally = self.tally.clone();
                let problem = read.problem.or_else(|| {
                    read.records
                        .iter()
                        .find_map(|(opcode, record)| tally.add(*opcode, record).err())
                });
                match problem {
                    None => self.tally = tally,
                    Some(why) if self.strict => {
                        return Err(bad(self.path, format!("the chunk at offset {pos}: {why}")))
                    }
                    Some(why) => self.skipped.push(SkippedChunk {
                        offset: pos as u64,
                        bytes: (RECORD_HEADER + body.len()) as u64,
                        reason: why,
                    }),
                }
            }
            op::DATA_END => {
                if body.len() < 4 {
                    return self.damaged(format!(
                        "the data end record at offset {pos} has {} bytes, not 4",
                        body.len()
                    ));
                }
                let saved = u32::from_le_bytes([body[0], body[1], body[2], body[3]]);
                if saved != 0 {
                    let calculated = crc32fast::hash(&self.data[..pos]);
                    if calculated != saved {
                        self.damaged(format!(
                            "data section CRC mismatch: the data end record says 0x{saved:08x}, \
                             the {pos} bytes before it hash to 0x{calculated:08x} (a byte in \
                             them is damaged)"
                        ))?;
                    }
                }
                let summary_at = pos + RECORD_HEADER + body.len();
                self.summary_at = Some(summary_at);
                // `inspect` knows where the footer is (just before the end magic): the
                // summary's CRC is checked before its records are read, so that a damaged
                // byte there is called what it is.
                let footer_len = RECORD_HEADER + 20;
                let footer_pos = self.data.len().saturating_sub(MAGIC.len() + footer_len);
                if self.strict && footer_pos >= summary_at {
                    let footer = &self.data[footer_pos..footer_pos + footer_len];
                    if footer[0] == op::FOOTER && footer[1..RECORD_HEADER] == 20u64.to_le_bytes() {
                        let saved =
                            u32::from_le_bytes([footer[25], footer[26], footer[27], footer[28]]);
                        self.summary_crc(summary_at, footer_pos, saved)?;
                    }
                }
            }
            op::METADATA => match parse(opcode, body) {
                Ok(Record::Metadata(m)) => {
                    self.metadata.insert(m.name, m.metadata);
                }
                Ok(_) => {}
                Err(why) => self.damaged(format!("the metadata record at offset {pos}: {why}"))?,
            },
            // One record changes the tally only when it is sound (`Tally::add` checks first).
            op::SCHEMA | op::CHANNEL | op::MESSAGE => {
                if let Err(why) = self.tally.add(opcode, body) {
                    self.damaged(format!(
                        "the {} record at offset {pos}: {why}",
                        kind(opcode)
                    ))?;
                }
            }
            op::HEADER
            | op::MESSAGE_INDEX
            | op::ATTACHMENT
            | op::CHUNK_INDEX
            | op::ATTACHMENT_INDEX
            | op::STATISTICS
            | op::METADATA_INDEX
            | op::SUMMARY_OFFSET => {
                if let Err(why) = parse(opcode, body) {
                    self.damaged(format!(
                        "the {} record at offset {pos}: {why}",
                        kind(opcode)
                    ))?;
                }
            }
            // An unknown opcode is legal (readers skip it), but the data section's CRC says
            // whether the file was written so; `recover` names it.
            other if !self.strict => self.notes.push(format!(
                "a record of unknown opcode 0x{other:02x} at offset {pos} ({} bytes) was skipped",
                RECORD_HEADER + body.len()
            )),
            _ => {}
        }
        Ok(())
    }

    /// A record of the summary section: checked and parsed; chunk indexes and statistics kept.
    fn summary_record(&mut self, pos: usize, opcode: u8, body: &[u8]) -> Result<()> {
        match parse(opcode, body) {
            Ok(Record::ChunkIndex(index)) => {
                self.chunk_indexes += 1;
                if !index.message_index_offsets.is_empty() {
                    self.indexed_chunks += 1;
                }
            }
            Ok(Record::Statistics(s)) => self.statistics = Some((s.message_count, s.chunk_count)),
            Ok(_) => {}
            Err(why) => self.damaged(format!(
                "the {} record at offset {pos}: {why}",
                kind(opcode)
            ))?,
        }
        Ok(())
    }

    /// The summary's CRC (`saved`, from the footer at `footer_pos`), over the summary from
    /// `summary_at` through the footer's first 16 bytes.
    fn summary_crc(&mut self, summary_at: usize, footer_pos: usize, saved: u32) -> Result<()> {
        self.summary_crc_checked = true;
        let upto = footer_pos + RECORD_HEADER + 16;
        if saved == 0 || summary_at > upto {
            return Ok(());
        }
        let calculated = crc32fast::hash(&self.data[summary_at..upto]);
        if calculated == saved {
            return Ok(());
        }
        self.damaged(format!(
            "summary section CRC mismatch: the footer says 0x{saved:08x}, the summary (offsets \
             {summary_at} to {upto}) hashes to 0x{calculated:08x} (a byte in it is damaged)"
        ))
    }

    /// The footer: the summary's CRC and where the summary starts.
    fn footer(&mut self, pos: usize, body: &[u8]) -> Result<()> {
        if body.len() != 20 {
            return self.damaged(format!(
                "the footer at offset {pos} has {} bytes, not 20",
                body.len()
            ));
        }
        let summary_start = u64::from_le_bytes(body[..8].try_into().unwrap_or_default());
        let saved = u32::from_le_bytes([body[16], body[17], body[18], body[19]]);
        let Some(summary_at) = self.summary_at else {
            return self.damaged(format!(
                "no data end record before the footer at offset {pos}"
            ));
        };
        if !self.summary_crc_checked {
            self.summary_crc(summary_at, pos, saved)?;
        }
        if summary_start == 0 {
            if self.strict {
                return Err(bad(
                    self.path,
                    "no summary section (the file was not closed)",
                ));
            }
        } else if summary_start != summary_at as u64 {
            self.damaged(format!(
                "the footer puts the summary at offset {summary_start}, it starts at {summary_at}"
            ))?;
        }
        Ok(())
    }

    fn report(self, footer: bool) -> InspectReport {
        let tally = self.tally;
        let count = |kind: EventKind| tally.events.get(kind.as_str()).copied().unwrap_or(0);
        let recovered = (!self.strict).then(|| {
            let mut parts = Vec::new();
            if !self.skipped.is_empty() {
                parts.push(format!(
                    "{} damaged chunk(s) skipped, their messages not counted ({})",
                    self.skipped.len(),
                    self.skipped
                        .iter()
                        .map(|s| format!("offset {}: {}", s.offset, s.reason))
                        .collect::<Vec<_>>()
                        .join("; ")
                ));
            }
            parts.extend(self.notes.iter().cloned());
            let state = if !footer {
                if parts.is_empty() {
                    parts.push("no record is cut (the file only lacks its end)".into());
                }
                "truncated recording"
            } else if parts.is_empty() {
                parts.push("nothing is damaged".into());
                "complete recording"
            } else {
                "damaged recording"
            };
            format!(
                "{state}: {} messages recovered; {}",
                tally.messages,
                parts.join("; ")
            )
        });
        InspectReport {
            path: self.path.to_path_buf(),
            bytes: self.data.len() as u64,
            start_ns: tally.start_ns,
            end_ns: tally.end_ns,
            duration_s: tally.end_ns.saturating_sub(tally.start_ns) as f64 * 1e-9,
            messages: tally.messages,
            topics: tally.per_topic.values().cloned().collect(),
            metadata: self.metadata,
            chunks: if self.strict { self.chunk_indexes } else { 0 },
            has_message_indexes: self.strict && self.indexed_chunks == self.chunk_indexes,
            targets_reached: count(EventKind::TargetReached),
            collisions: count(EventKind::Collision),
            events: tally.events.clone(),
            recovered,
            skipped_chunks: self.skipped,
        }
    }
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
