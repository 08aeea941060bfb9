//! A chunk's records: decompressed within a bound, CRC-checked and framed.

use std::borrow::Cow;

use mcap::records::op;
use mcap::sans_io::{LinearReadEvent, LinearReader, LinearReaderOptions};
use mcap::McapError;

use super::framing::{check_fields, describe, frame, guard, MAX_CHUNK_BYTES, RECORD_HEADER};

/// What [`chunk_records`] read from a chunk.
pub(super) struct ChunkRead<'a> {
    /// Its records (opcode, body), uncompressed.
    pub(super) records: Vec<(u8, Cow<'a, [u8]>)>,
    /// The first problem: with it, `records` is empty, unless the chunk is cut.
    pub(super) problem: Option<String>,
    /// Whether the chunk's compressed data were all there, so its CRC was checked (when set).
    pub(super) complete: bool,
}

/// The records inside a chunk (`body`: the chunk record's body, `declared`: its length
/// field), decompressed, CRC-checked and framed. A chunk whose compressed data are all in
/// `body` gives its records only when it has no problem; a cut one (the file ends inside its
/// data) gives those before the cut, unchecked (its CRC covers the whole chunk).
pub(super) fn chunk_records(body: &[u8], declared: u64) -> ChunkRead<'_> {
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
