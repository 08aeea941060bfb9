//! Damaged recordings (issue 25, items 6 and 7). In-process, every single-byte flip (xor 0xFF,
//! and xor 0x01 but for the largest file) and every truncation of four small recordings (two
//! from the recorder, zstd and plain; two of 8 small chunks from the `mcap` writer, zstd and
//! plain) goes through `inspect` and
//! `inspect --recover`: nothing panics, `inspect` refuses every damaged file (each byte of an
//! MCAP file is under a CRC or is framing), and `--recover` skips a chunk whose data are
//! damaged, keeps the others and says what it skipped. Through the binary: a flipped byte is a
//! CRC mismatch (exit 2), `--recover` lists the skipped chunk, and crafted length fields (one
//! that would allocate 6.9 EB, one that wraps `9 + len` to 0) give exit 2, not 134 / 101.

use std::borrow::Cow;
use std::collections::BTreeMap;
use std::io::Cursor;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::process::Output;
use std::sync::Arc;
use std::time::Instant;

use foxglove::messages::Log;
use foxglove::Encode;
use spark_rover::record::read::{inspect_bytes, recover_bytes, InspectReport};
use spark_rover::record::{synthetic, McapRecorder, RecordOptions};
use spark_rover::Error;

mod common;
use common::bin;

const MAGIC: &[u8] = b"\x89MCAP0\r\n";

/// A synthetic episode of `ticks` ticks written by the recorder (its schemas, metadata and
/// `/events`), zstd-compressed or not.
fn synthetic_recording(ticks: u64, compressed: bool) -> Vec<u8> {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("r.mcap");
    let options = RecordOptions {
        compressed,
        ..Default::default()
    };
    let mut rec = McapRecorder::create_with_options(
        &path,
        false,
        &common::synthetic_metadata(),
        &synthetic::scene(),
        options,
    )
    .unwrap();
    for tick in 0..ticks {
        rec.record(&synthetic::frame(tick)).unwrap();
    }
    rec.finish().unwrap();
    std::fs::read(&path).unwrap()
}

/// A recording of many small chunks (written by the `mcap` crate, 300-byte chunks): 60
/// messages on `/chatter` and `/events`, each chunk defining the channels it uses first.
fn chunked_recording(compression: Option<mcap::Compression>) -> Vec<u8> {
    let mut buf = Cursor::new(Vec::new());
    {
        let mut writer = mcap::WriteOptions::new()
            .compression(compression)
            .chunk_size(Some(300))
            .create(&mut buf)
            .unwrap();
        let log = Arc::new(mcap::Schema {
            id: 1,
            name: "foxglove.Log".into(),
            encoding: "protobuf".into(),
            data: Cow::Borrowed(b"not a real descriptor"),
        });
        let channel = |id, topic: &str, schema, encoding: &str| {
            Arc::new(mcap::Channel {
                id,
                topic: topic.into(),
                schema,
                message_encoding: encoding.into(),
                metadata: BTreeMap::new(),
            })
        };
        let chatter = channel(1, "/chatter", None, "json");
        let events = channel(2, "/events", Some(log), "protobuf");
        for n in 0..60u32 {
            let (channel, data) = if n % 4 == 3 {
                let mut data = Vec::new();
                let name = if n % 8 == 3 {
                    "collision"
                } else {
                    "target_reached"
                };
                Log {
                    name: name.into(),
                    message: format!("event {n}"),
                    ..Default::default()
                }
                .encode(&mut data)
                .unwrap();
                (events.clone(), data)
            } else {
                (chatter.clone(), format!("{{\"n\": {n}}}").into_bytes())
            };
            writer
                .write(&mcap::Message {
                    channel,
                    sequence: n,
                    log_time: 1_000_000 * u64::from(n),
                    publish_time: 1_000_000 * u64::from(n),
                    data: Cow::Owned(data),
                })
                .unwrap();
        }
        writer.finish().unwrap();
    }
    buf.into_inner()
}

/// A chunk as the summary's chunk index places it, read with the `mcap` crate.
struct Span {
    /// The chunk record, `start..end` in the file.
    start: usize,
    end: usize,
    /// Where its (compressed) records start.
    data_start: usize,
    compressed: bool,
    messages: u64,
}

/// The chunks of a sound recording, in file order, and all its messages.
fn chunks_of(data: &[u8]) -> (Vec<Span>, u64) {
    let summary = mcap::Summary::read(data).unwrap().unwrap();
    let mut spans: Vec<Span> = summary
        .chunk_indexes
        .iter()
        .map(|index| {
            let start = index.chunk_start_offset as usize;
            // Opcode and length, then times, size, CRC, compression string, compressed size.
            let header = 9 + 8 + 8 + 8 + 4 + 4 + index.compression.len() + 8;
            Span {
                start,
                end: start + index.chunk_length as usize,
                data_start: start + header,
                compressed: !index.compression.is_empty(),
                messages: summary.stream_chunk(data, index).unwrap().count() as u64,
            }
        })
        .collect();
    spans.sort_by_key(|s| s.start);
    let total = spans.iter().map(|s| s.messages).sum();
    (spans, total)
}

/// Runs `f`, failing the test with `what` (which names the case) if it panics.
fn no_panic<T>(what: &str, f: impl FnOnce() -> T) -> T {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or_else(|_| panic!("{what}: panicked"))
}

/// What a recovered report says: its note and the reasons of the chunks it skipped.
fn said(r: &InspectReport) -> String {
    let mut s = r.recovered.clone().unwrap_or_default();
    for c in &r.skipped_chunks {
        s.push_str(&format!(" | skipped {}: {}", c.offset, c.reason));
    }
    s
}

/// `inspect` on damaged bytes: a bad recording, whose reason does not come from the last
/// safety net (a panic caught inside the reader) but from a check.
fn assert_refused(what: &str, result: Result<InspectReport, Error>) {
    match result {
        Err(Error::BadRecording { reason, .. }) => {
            assert!(!reason.contains("panicked"), "{what}: {reason}");
        }
        other => panic!("{what}: inspect gave {other:?}, not a bad recording"),
    }
}

/// Every flip (each byte xor each of `patterns`) and every truncation of `original` through
/// `inspect_bytes` and `recover_bytes`; returns the cases run.
fn exhaust(name: &str, original: &[u8], patterns: &[u8]) -> usize {
    let t0 = Instant::now();
    let path = Path::new(name);
    let (chunks, total) = chunks_of(original);
    assert!(!chunks.is_empty(), "{name}: no chunk");
    let whole = inspect_bytes(path, original).unwrap();
    assert_eq!(whole.messages, total, "{name}");
    let clean = recover_bytes(path, original).unwrap();
    assert_eq!(clean.messages, total, "{name}");
    assert!(clean.skipped_chunks.is_empty(), "{name}: {}", said(&clean));
    assert!(said(&clean).contains("nothing is damaged"), "{name}");

    let mut cases = 0;
    let mut bytes = original.to_vec();
    let mut harmless = 0;
    for &pattern in patterns {
        for at in 0..original.len() {
            bytes[at] ^= pattern;
            let what = format!("{name}: byte {at} xor 0x{pattern:02x}");
            assert_refused(&what, no_panic(&what, || inspect_bytes(path, &bytes)));
            match no_panic(&what, || recover_bytes(path, &bytes)) {
                Err(Error::BadRecording { .. }) if at < MAGIC.len() => {}
                Ok(r) => {
                    let note = said(&r);
                    assert!(!note.contains("panicked"), "{what}: {note}");
                    assert!(
                        !note.contains("nothing is damaged"),
                        "{what}: recover did not notice: {note}"
                    );
                    assert!(r.messages <= total, "{what}: {} > {total}", r.messages);
                    if let Some(c) = chunks.iter().find(|c| (c.data_start..c.end).contains(&at)) {
                        let skipped = r.skipped_chunks.iter().any(|s| s.offset == c.start as u64);
                        if skipped {
                            assert_eq!(r.messages, total - c.messages, "{what}: {note}");
                        } else {
                            // Only a zstd byte that decodes to the same records (a window
                            // size, say) leaves the chunk's CRC right; the data section's
                            // CRC still tells.
                            assert!(c.compressed, "{what}: the chunk at {} is kept", c.start);
                            assert_eq!(r.messages, total, "{what}: {note}");
                            assert!(note.contains("data section CRC mismatch"), "{what}");
                            harmless += 1;
                        }
                    }
                }
                other => panic!("{what}: recover gave {other:?}"),
            }
            bytes[at] ^= pattern;
            cases += 1;
        }
    }
    let mut last = 0;
    for len in 0..original.len() {
        let cut = &original[..len];
        let what = format!("{name}: cut to {len} bytes");
        assert_refused(&what, no_panic(&what, || inspect_bytes(path, cut)));
        match no_panic(&what, || recover_bytes(path, cut)) {
            Err(Error::BadRecording { .. }) if len < MAGIC.len() => {}
            Ok(r) => {
                let note = said(&r);
                assert!(!note.contains("panicked"), "{what}: {note}");
                assert!(!note.contains("nothing is damaged"), "{what}: {note}");
                // Every whole chunk before the cut, and part of the one it cuts at most.
                let before: u64 = chunks
                    .iter()
                    .filter(|c| c.end <= len)
                    .map(|c| c.messages)
                    .sum();
                let inside = chunks
                    .iter()
                    .find(|c| c.start < len && len < c.end)
                    .map_or(0, |c| c.messages);
                assert!(
                    (before..=before + inside).contains(&r.messages),
                    "{what}: {} messages, not in {before}..={}: {note}",
                    r.messages,
                    before + inside
                );
                assert!(
                    r.messages >= last,
                    "{what}: fewer messages than a shorter cut"
                );
                last = r.messages;
            }
            other => panic!("{what}: recover gave {other:?}"),
        }
        cases += 1;
    }
    eprintln!(
        "{name}: {} bytes, {} chunks, {total} messages: {cases} cases ({} flips, {} cuts; \
         {harmless} zstd flips decode to the same records) in {:.1} s",
        original.len(),
        chunks.len(),
        patterns.len() * original.len(),
        original.len(),
        t0.elapsed().as_secs_f64()
    );
    cases
}

#[test]
fn every_flip_and_cut_of_a_recorder_file_is_refused_or_recovered_without_a_panic() {
    exhaust(
        "synthetic-zstd.mcap",
        &synthetic_recording(3, true),
        &[0xFF, 0x01],
    );
}

#[test]
fn every_flip_and_cut_of_an_uncompressed_recorder_file_is_refused_or_recovered() {
    exhaust(
        "synthetic-plain.mcap",
        &synthetic_recording(1, false),
        &[0xFF],
    );
}

#[test]
fn every_flip_and_cut_of_a_many_chunk_file_skips_exactly_the_damaged_chunk() {
    for (name, compression) in [
        ("chunked-zstd.mcap", Some(mcap::Compression::Zstd)),
        ("chunked-plain.mcap", None),
    ] {
        let data = chunked_recording(compression);
        assert!(chunks_of(&data).0.len() >= 4, "{name}: too few chunks");
        exhaust(name, &data, &[0xFF, 0x01]);
    }
}

// Through the binary.

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// `spark-rover inspect [--recover] FILE`'s output.
fn inspect(file: &Path, recover: bool) -> Output {
    let mut cmd = bin();
    cmd.arg("inspect");
    if recover {
        cmd.arg("--recover");
    }
    cmd.arg(file).output().unwrap()
}

/// Asserts `out` is exit 2 with one line on stderr (no panic message) containing `needle`.
fn assert_one_clean_error(out: &Output, needle: &str) {
    let err = stderr(out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert_eq!(err.lines().count(), 1, "not one line: {err}");
    assert!(err.starts_with("error: bad recording"), "{err}");
    assert!(err.contains(needle), "no {needle:?} in: {err}");
}

fn write(dir: &Path, name: &str, bytes: &[u8]) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, bytes).unwrap();
    path
}

#[test]
fn a_flipped_byte_in_a_run_recording_is_a_crc_mismatch() {
    let dir = tempfile::tempdir().unwrap();
    let rec = dir.path().join("r.mcap");
    common::succeed(
        bin()
            .args(["run", "--arena", &common::arena("spark-testing.ron")])
            .args(["--controller", "basic", "--ticks", "200", "--record"])
            .arg(&rec),
    );
    let original = std::fs::read(&rec).unwrap();
    let (chunks, _) = chunks_of(&original);
    let summary_start = mcap::read::footer(&original).unwrap().summary_start as usize;
    let flipped = |at: usize| {
        let mut b = original.clone();
        b[at] ^= 0xFF;
        b
    };
    // The chunk's end time (outside its uncompressed CRC), a byte of its zstd data, a byte of
    // the summary.
    let cases = [
        (
            chunks[0].start + 9 + 8,
            "data section CRC mismatch".to_string(),
        ),
        (
            (chunks[0].data_start + chunks[0].end) / 2,
            format!("the chunk at offset {}", chunks[0].start),
        ),
        (
            summary_start + 40,
            "summary section CRC mismatch".to_string(),
        ),
    ];
    for (at, needle) in cases {
        let file = write(dir.path(), &format!("flip{at}.mcap"), &flipped(at));
        assert_one_clean_error(&inspect(&file, false), &needle);
        let out = inspect(&file, true);
        assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(text.contains("RECOVERED:   damaged recording"), "{text}");
    }
}

#[test]
fn recover_skips_the_chunk_that_fails_its_crc_and_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let original = synthetic_recording(2000, false);
    let (chunks, total) = chunks_of(&original);
    assert!(chunks.len() >= 3, "{} chunks", chunks.len());
    let bad = &chunks[1];
    let mut bytes = original.clone();
    bytes[(bad.data_start + bad.end) / 2] ^= 0xFF;
    let file = write(dir.path(), "flipped.mcap", &bytes);

    assert_one_clean_error(
        &inspect(&file, false),
        &format!("the chunk at offset {}: CRC mismatch", bad.start),
    );

    let out = inspect(&file, true);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains(&format!("SKIPPED:     the chunk at offset {} (", bad.start)),
        "{text}"
    );
    assert!(text.contains("1 damaged chunk(s) skipped"), "{text}");

    let json = common::json_of(bin().args(["inspect", "--recover", "--json"]).arg(&file));
    assert_eq!(
        json["messages"].as_u64(),
        Some(total - bad.messages),
        "{json}"
    );
    let skipped = json["skipped_chunks"].as_array().unwrap();
    assert_eq!(skipped.len(), 1, "{json}");
    assert_eq!(skipped[0]["offset"].as_u64(), Some(bad.start as u64));
    assert_eq!(
        skipped[0]["bytes"].as_u64(),
        Some((bad.end - bad.start) as u64)
    );
    assert!(skipped[0]["reason"]
        .as_str()
        .unwrap()
        .contains("CRC mismatch"));
    assert!(json["recovered"]
        .as_str()
        .unwrap()
        .contains("damaged recording"));
}

// Crafted files, byte by byte (MCAP spec, "Records").

fn record(opcode: u8, body: &[u8]) -> Vec<u8> {
    let mut r = vec![opcode];
    r.extend_from_slice(&(body.len() as u64).to_le_bytes());
    r.extend_from_slice(body);
    r
}

fn string(s: &str) -> Vec<u8> {
    let mut v = (s.len() as u32).to_le_bytes().to_vec();
    v.extend_from_slice(s.as_bytes());
    v
}

/// Channel 1, `/t`, JSON, without a schema.
fn channel() -> Vec<u8> {
    let mut body = vec![1, 0, 0, 0];
    body.extend(string("/t"));
    body.extend(string("json"));
    body.extend(0u32.to_le_bytes());
    record(0x04, &body)
}

/// A chunk record with its CRC not set (0), holding `records` (`uncompressed` bytes when
/// decompressed).
fn chunk(compression: &str, uncompressed: usize, records: &[u8]) -> Vec<u8> {
    let mut body = Vec::new();
    body.extend(0u64.to_le_bytes()); // message start time
    body.extend(0u64.to_le_bytes()); // message end time
    body.extend((uncompressed as u64).to_le_bytes());
    body.extend(0u32.to_le_bytes()); // uncompressed CRC: not set
    body.extend(string(compression));
    body.extend((records.len() as u64).to_le_bytes());
    body.extend_from_slice(records);
    record(0x06, &body)
}

/// `content` as one zstd frame of one raw (stored) block.
fn zstd_stored(content: &[u8]) -> Vec<u8> {
    // Magic; frame header: single segment, 4-byte content size; block header: last, raw.
    let mut frame = vec![0x28, 0xB5, 0x2F, 0xFD, 0xA0];
    frame.extend((content.len() as u32).to_le_bytes());
    frame.extend_from_slice(&(((content.len() as u32) << 3) | 1).to_le_bytes()[..3]);
    frame.extend_from_slice(content);
    frame
}

/// An MCAP file: header, channel 1, `data` (raw bytes), data end, a summary repeating the
/// channel, footer; no CRC set anywhere.
fn mcap_file(data: &[u8]) -> (Vec<u8>, usize) {
    let mut file = MAGIC.to_vec();
    let mut header = string("");
    header.extend(string("crafted"));
    file.extend(record(0x01, &header));
    file.extend(channel());
    let data_at = file.len();
    file.extend_from_slice(data);
    file.extend(record(0x0F, &0u32.to_le_bytes()));
    let summary_start = file.len() as u64;
    file.extend(channel());
    let mut footer = summary_start.to_le_bytes().to_vec();
    footer.extend(0u64.to_le_bytes());
    footer.extend(0u32.to_le_bytes());
    file.extend(record(0x02, &footer));
    file.extend_from_slice(MAGIC);
    (file, data_at)
}

/// A message record header (opcode 5) claiming `len` bytes, and a few bytes after it.
fn message_claiming(len: u64) -> Vec<u8> {
    let mut r = vec![0x05];
    r.extend(len.to_le_bytes());
    r.extend([0u8; 8]);
    r
}

#[test]
fn a_huge_record_length_inside_a_zstd_chunk_is_refused_not_allocated() {
    let dir = tempfile::tempdir().unwrap();
    // The length the fault probe saw: `memory allocation of 6879074098664389163 bytes failed`.
    let inner = message_claiming(6_879_074_098_664_389_163 - 9);
    let (bytes, at) = mcap_file(&chunk("zstd", inner.len(), &zstd_stored(&inner)));
    let file = write(dir.path(), "huge.mcap", &bytes);
    assert_one_clean_error(
        &inspect(&file, false),
        &format!("the chunk at offset {at}: record with opcode 05 length exceeds limit"),
    );
    let out = inspect(&file, true);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains(&format!("SKIPPED:     the chunk at offset {at} (")),
        "{text}"
    );
    // A claimed uncompressed size beyond the bound is refused before decompressing.
    let (bytes, at) = mcap_file(&chunk("zstd", 1 << 40, &zstd_stored(&inner)));
    let file = write(dir.path(), "huge-size.mcap", &bytes);
    assert_one_clean_error(
        &inspect(&file, false),
        &format!("the chunk at offset {at}: it claims 1099511627776 bytes uncompressed"),
    );
}

#[test]
fn a_record_length_that_wraps_is_refused_not_a_panic() {
    let dir = tempfile::tempdir().unwrap();
    // `9 + len` wraps to 0: the mcap crate then slices `[9..]` of an empty buffer.
    let inner = message_claiming(u64::MAX - 8);
    let (bytes, at) = mcap_file(&chunk("", inner.len(), &inner));
    let file = write(dir.path(), "wrap-in-chunk.mcap", &bytes);
    assert_one_clean_error(
        &inspect(&file, false),
        &format!(
            "the chunk at offset {at}: a record at byte 0 of its data does not fit: its length \
             field says 18446744073709551607 bytes"
        ),
    );
    let out = inspect(&file, true);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(String::from_utf8_lossy(&out.stdout).contains("SKIPPED:"));

    // The same header outside any chunk: `--recover` reads up to it.
    let (bytes, at) = mcap_file(&inner);
    let file = write(dir.path(), "wrap.mcap", &bytes);
    assert_one_clean_error(
        &inspect(&file, false),
        &format!("the message record at offset {at} does not fit"),
    );
    let out = inspect(&file, true);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains(&format!(
            "the records end in a cut one: the message record at offset {at}"
        )),
        "{text}"
    );
}

/// The data section's top-level records before the data end: (offset, opcode).
fn top_level_records(data: &[u8]) -> Vec<(usize, u8)> {
    let mut out = Vec::new();
    let mut pos = MAGIC.len();
    while pos + 9 <= data.len() {
        let opcode = data[pos];
        let len = u64::from_le_bytes(data[pos + 1..pos + 9].try_into().unwrap()) as usize;
        if opcode == 0x0F {
            break; // the data end
        }
        out.push((pos, opcode));
        pos += 9 + len;
    }
    out
}

#[test]
fn recover_never_counts_a_record_rewritten_as_a_message_outside_a_chunk() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("run.mcap");
    let out = common::bin()
        .args(["run", "--arena", &common::arena("spark-testing.ron")])
        .args(["--controller", "spark", "--ticks", "1500", "--record"])
        .arg(&file)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    let intact = std::fs::read(&file).unwrap();
    let recover_json = |bytes: &[u8]| {
        let path = write(dir.path(), "m.mcap", bytes);
        let out = common::bin()
            .args(["inspect", "--recover", "--json"])
            .arg(&path)
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", stderr(&out));
        serde_json::from_slice::<serde_json::Value>(&out.stdout).unwrap()
    };
    let total = recover_json(&intact)["messages"].as_u64().unwrap();
    let records = top_level_records(&intact);
    let indexes: Vec<usize> = records
        .iter()
        .filter(|&&(_, op)| op == 0x07)
        .map(|&(pos, _)| pos)
        .collect();
    assert!(!indexes.is_empty(), "no message index in {records:?}");
    let mut unverified = 0;
    for pos in indexes {
        let mut bytes = intact.clone();
        bytes[pos] = 0x05; // MessageIndex → Message
        let r = recover_json(&bytes);
        let messages = r["messages"].as_u64().unwrap();
        assert!(
            messages <= total,
            "the message index at {pos} rewritten as a message: {messages} counted, {total} in the intact file"
        );
        unverified += r["unverified_messages"].as_u64().unwrap_or(0);
    }
    assert!(unverified > 0, "no rewritten record reported apart");
}
