//! What the messages read so far add up to: schemas, channels and per-topic counts.

use std::collections::{BTreeMap, HashMap};
use std::sync::Arc;

use foxglove::messages::Log;
use foxglove::Decode;
use mcap::records::{op, Record};

use super::framing::{frame, parse, MAGIC, RECORD_HEADER};
use super::report::TopicReport;
use crate::record::schema::topics;

/// A schema as first defined.
#[derive(Clone, PartialEq)]
pub(super) struct SchemaDef {
    pub(super) name: String,
    pub(super) encoding: String,
    pub(super) data: Arc<[u8]>,
}

/// A channel as first defined.
#[derive(Clone)]
pub(super) struct ChannelDef {
    pub(super) schema_id: u16,
    pub(super) topic: String,
    pub(super) message_encoding: String,
    pub(super) metadata: BTreeMap<String, String>,
}

/// What the messages read so far add up to. Cloned for each chunk, so that a chunk that
/// turns out damaged halfway adds nothing.
#[derive(Clone, Default)]
pub(super) struct Tally {
    pub(super) schemas: HashMap<u16, SchemaDef>,
    pub(super) channels: HashMap<u16, ChannelDef>,
    pub(super) per_topic: BTreeMap<String, TopicReport>,
    pub(super) events: BTreeMap<String, u64>,
    pub(super) start_ns: u64,
    pub(super) end_ns: u64,
    pub(super) messages: u64,
}

impl Tally {
    /// Adds one data record (a schema, channel or message; others are only checked), with
    /// the checks of the `mcap` crate's message stream: schema ID 0 is invalid, a redefinition
    /// must match the first, a channel's schema and a message's channel must be known.
    pub(super) fn add(&mut self, opcode: u8, body: &[u8]) -> std::result::Result<(), String> {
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
pub(super) fn summary_definitions(data: &[u8]) -> Option<Tally> {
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
