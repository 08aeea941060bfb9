//! The record framing of MCAP files, checked before the `mcap` crate parses a record: every
//! length must fit in the bytes that remain.

use std::borrow::Cow;
use std::cell::Cell;
use std::panic::AssertUnwindSafe;
use std::path::Path;

use mcap::records::{op, Record};
use mcap::McapError;

use crate::error::Error;

/// The first bytes of every MCAP file.
pub(super) const MAGIC: &[u8] = b"\x89MCAP0\r\n";

/// Opcode (u8) and length (u64) before every record's body.
pub(super) const RECORD_HEADER: usize = 9;

/// The largest uncompressed size a chunk may claim, bytes: a chunk that claims more is damaged
/// and is not decompressed. spark-rover's recordings have chunks of about 1 MiB (the `mcap`
/// writer's default); the bound keeps a corrupt size field from allocating gigabytes.
pub const MAX_CHUNK_BYTES: u64 = 256 << 20;

pub(super) fn bad(path: &Path, reason: impl std::fmt::Display) -> Error {
    Error::BadRecording {
        path: path.to_path_buf(),
        reason: reason.to_string(),
    }
}

/// Why a record cannot be framed: its header or its body does not fit in what remains.
pub(super) struct Cut {
    /// The record's opcode, when its header fits.
    pub(super) opcode: Option<u8>,
    /// Its declared body length, when its header fits.
    pub(super) len: u64,
    pub(super) why: String,
}

/// The record at `pos` of `data[..end]`: its opcode and body, each length checked against the
/// bytes that remain.
pub(super) fn frame(data: &[u8], pos: usize, end: usize) -> std::result::Result<(u8, &[u8]), Cut> {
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
pub(super) fn kind(opcode: u8) -> Cow<'static, str> {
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
pub(super) enum Field {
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
pub(super) fn layout(opcode: u8) -> &'static [Field] {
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
pub(super) fn check_fields(opcode: u8, body: &[u8]) -> std::result::Result<usize, String> {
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
pub(super) fn guard<T>(
    f: impl FnOnce() -> std::result::Result<T, String>,
) -> std::result::Result<T, String> {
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
pub(super) fn parse(opcode: u8, body: &[u8]) -> std::result::Result<Record<'_>, String> {
    check_fields(opcode, body)?;
    guard(|| mcap::parse_record(opcode, body).map_err(|e| e.to_string()))
}

pub(super) fn describe(e: McapError) -> String {
    match e {
        McapError::BadChunkCrc { saved, calculated } => format!(
            "CRC mismatch: the chunk's uncompressed_crc is 0x{saved:08x}, its records hash to \
             0x{calculated:08x}"
        ),
        other => other.to_string(),
    }
}
