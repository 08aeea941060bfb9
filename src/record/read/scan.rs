//! One pass over a recording's records, in file order, adding up what `inspect` reports.

use std::collections::BTreeMap;
use std::path::Path;

use mcap::records::{op, Record};

use super::chunks::chunk_records;
use super::framing::{bad, frame, kind, parse, Cut, MAGIC, RECORD_HEADER};
use super::report::{InspectReport, SkippedChunk};
use super::tallies::{summary_definitions, Tally};
use crate::error::Result;
use crate::record::schema::EventKind;

/// One pass over a recording's records, in file order.
pub(super) struct Scan<'a> {
    pub(super) path: &'a Path,
    pub(super) data: &'a [u8],
    /// `inspect`: every problem is an error. `recover` (false): problems are noted, damaged
    /// chunks skipped, and the first cut record ends the pass.
    pub(super) strict: bool,
    pub(super) tally: Tally,
    pub(super) metadata: BTreeMap<String, BTreeMap<String, String>>,
    /// Where the data end record ends (the summary section starts), once read.
    pub(super) summary_at: Option<usize>,
    /// Chunk records in the data section.
    pub(super) chunks_read: u64,
    /// The summary's chunk indexes, and how many of them list message indexes.
    pub(super) chunk_indexes: usize,
    pub(super) indexed_chunks: usize,
    /// The summary's statistics: messages and chunks.
    pub(super) statistics: Option<(u64, u32)>,
    /// Whether the summary's CRC was checked.
    pub(super) summary_crc_checked: bool,
    /// `recover`: what was damaged or cut, in file order.
    pub(super) notes: Vec<String>,
    pub(super) skipped: Vec<SkippedChunk>,
    /// `recover`: the message records outside chunks (offset, body range), held until the
    /// data end record's CRC vouches for them: no chunk CRC covers them.
    pub(super) loose: Vec<(usize, std::ops::Range<usize>)>,
    /// `recover`: loose messages no CRC vouches for (the data section's mismatched, or the
    /// file ends before it), reported apart and not counted.
    pub(super) unverified: u64,
}

impl<'a> Scan<'a> {
    pub(super) fn new(path: &'a Path, data: &'a [u8], strict: bool) -> Self {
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
            loose: Vec::new(),
            unverified: 0,
        }
    }

    /// The loose messages held so far: counted when `vouched`, else reported apart.
    pub(super) fn settle_loose(&mut self, vouched: bool) {
        let loose = std::mem::take(&mut self.loose);
        if loose.is_empty() {
            return;
        }
        if !vouched {
            self.unverified += loose.len() as u64;
            self.notes.push(format!(
                "{} message record(s) outside chunks not counted: no CRC vouches for them \
                 (first at offset {})",
                loose.len(),
                loose[0].0
            ));
            return;
        }
        for (pos, range) in loose {
            if let Err(why) = self.tally.add(op::MESSAGE, &self.data[range]) {
                self.notes
                    .push(format!("the message record at offset {pos}: {why}"));
            }
        }
    }

    /// A problem: the error of `inspect`, a note of `recover`.
    pub(super) fn damaged(&mut self, what: String) -> Result<()> {
        if self.strict {
            Err(bad(self.path, what))
        } else {
            self.notes.push(what);
            Ok(())
        }
    }

    pub(super) fn run(mut self) -> Result<InspectReport> {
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
    pub(super) fn cut(&mut self, pos: usize, end: usize, cut: Cut) -> Result<()> {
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
    pub(super) fn data_record(&mut self, pos: usize, opcode: u8, body: &[u8]) -> Result<()> {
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
                // The data section's CRC, hashed once (0: not set, nothing to compare).
                let calculated = (saved != 0).then(|| crc32fast::hash(&self.data[..pos]));
                if !self.strict {
                    self.settle_loose(calculated.is_none_or(|c| c == saved));
                }
                if let Some(calculated) = calculated.filter(|&c| c != saved) {
                    self.damaged(format!(
                        "data section CRC mismatch: the data end record says 0x{saved:08x}, \
                         the {pos} bytes before it hash to 0x{calculated:08x} (a byte in \
                         them is damaged)"
                    ))?;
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
            // Outside a chunk, a message's bytes are vouched for only by the data section's
            // CRC, at its end: `recover` holds them until then.
            op::MESSAGE if !self.strict => {
                let start = body.as_ptr() as usize - self.data.as_ptr() as usize;
                self.loose.push((pos, start..start + body.len()));
            }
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
    pub(super) fn summary_record(&mut self, pos: usize, opcode: u8, body: &[u8]) -> Result<()> {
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
    pub(super) fn summary_crc(
        &mut self,
        summary_at: usize,
        footer_pos: usize,
        saved: u32,
    ) -> Result<()> {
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
    pub(super) fn footer(&mut self, pos: usize, body: &[u8]) -> Result<()> {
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

    pub(super) fn report(mut self, footer: bool) -> InspectReport {
        // A pass that ended before the data end record: nothing vouches for loose messages.
        self.settle_loose(false);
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
            unverified_messages: self.unverified,
        }
    }
}
