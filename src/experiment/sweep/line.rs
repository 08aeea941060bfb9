//! The line format of a shard file: one JSON [`Line`] per seed, written through a temporary
//! file ([`write_shard_lines`]) and read back line by line with the file's limits.

use std::fmt;
use std::io::{BufRead, Read, Write};
use std::path::Path;

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use super::seeds::{SeedRange, Shard, ShardOf};
use super::{bad, MAX_LINE_BYTES, MAX_SHARD_FILE_BYTES};
use crate::error::{Error, Result};

/// One line of a shard file: a seed's result, tagged with its experiment and settings so that
/// lines of different sweeps are never merged together.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Line<T> {
    /// The experiment's name (`spark`, `representation`).
    pub experiment: String,
    /// Every setting that changes the result except the seed, as JSON (checked equal on merge).
    pub config: String,
    /// The seed.
    pub seed: u64,
    /// The shard I/N that wrote the line (absent in files of older versions, which wrote no
    /// shard), so that `merge` can tell an incomplete set of shards.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shard: Option<Shard>,
    /// The seeds of the whole sweep the shard is part of (absent in files of older versions,
    /// which wrote only the shard), so that `merge` can tell which seeds each shard must hold.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sweep: Option<SeedRange>,
    /// What the seed produced.
    pub result: T,
}

/// Write per-seed results as JSON lines that record no shard (through a uniquely named
/// temporary file renamed at the end, [`crate::output`]; replaces an existing file: the
/// command line checked it first). `merge` cannot prove such a file complete.
pub fn write_lines<T: Serialize>(
    path: &Path,
    experiment: &str,
    config: &str,
    results: &[(u64, &T)],
    force: bool,
) -> Result<()> {
    write_shard_lines(path, experiment, config, None, results, force)
}

/// [`write_lines`] for shard `part` of a sweep: each line records its I/N and the sweep's
/// seeds.
pub fn write_shard_lines<T: Serialize>(
    path: &Path,
    experiment: &str,
    config: &str,
    part: Option<ShardOf>,
    results: &[(u64, &T)],
    force: bool,
) -> Result<()> {
    let unwritable = |e: std::io::Error| crate::output::write_failed(path, e);
    let mut f = std::io::BufWriter::new(crate::output::temp_file(path)?);
    for (seed, result) in results {
        let line = serde_json::to_string(&Line {
            experiment: experiment.to_string(),
            config: config.to_string(),
            seed: *seed,
            shard: part.map(|p| p.shard),
            sweep: part.map(|p| p.sweep),
            result: *result,
        })
        .map_err(|e| Error::Io(std::io::Error::other(e)))?;
        writeln!(f, "{line}").map_err(unwritable)?;
    }
    let tmp = f.into_inner().map_err(|e| unwritable(e.into_error()))?;
    tmp.as_file().sync_data().map_err(unwritable)?;
    crate::output::persist(tmp.into_temp_path(), path, force)
}

/// Open a shard file for reading: a regular file of at most [`MAX_SHARD_FILE_BYTES`]
/// ([`crate::input::open_regular`]: a FIFO, a folder or `/dev/zero` is refused unopened).
fn open_shard_file(path: &Path) -> Result<std::fs::File> {
    match crate::input::open_regular(path, MAX_SHARD_FILE_BYTES) {
        Ok((file, _)) => Ok(file),
        Err(e) if e.kind() == std::io::ErrorKind::InvalidInput => {
            Err(bad(format!("{}: not a shard file ({e})", path.display())))
        }
        Err(e) => Err(Error::Unreadable {
            path: path.to_path_buf(),
            source: e,
        }),
    }
}

/// Call `each` with every non-blank line of the shard file `path` (its 1-based number and its
/// text without the newline) until it returns `false`. Lines are UTF-8 and at most
/// [`MAX_LINE_BYTES`] long; the file is read to at most [`MAX_SHARD_FILE_BYTES`] (should it
/// grow while read).
pub(super) fn for_each_line(
    path: &Path,
    mut each: impl FnMut(usize, &str) -> Result<bool>,
) -> Result<()> {
    let f = open_shard_file(path)?;
    let mut reader = std::io::BufReader::new(f.take(MAX_SHARD_FILE_BYTES + 1));
    let mut buf = Vec::new();
    let mut total: u64 = 0;
    for n in 1.. {
        buf.clear();
        let got = (&mut reader)
            .take(MAX_LINE_BYTES as u64 + 1)
            .read_until(b'\n', &mut buf)
            .map_err(|e| Error::Unreadable {
                path: path.to_path_buf(),
                source: e,
            })?;
        if got == 0 {
            break;
        }
        total += got as u64;
        if total > MAX_SHARD_FILE_BYTES {
            return Err(bad(format!(
                "{}: more than a shard file's limit of {MAX_SHARD_FILE_BYTES} bytes",
                path.display()
            )));
        }
        if buf.last() == Some(&b'\n') {
            buf.pop();
        }
        if buf.len() > MAX_LINE_BYTES {
            return Err(bad(format!(
                "{}:{n}: a line longer than a shard line's limit of {MAX_LINE_BYTES} bytes",
                path.display()
            )));
        }
        let text = std::str::from_utf8(&buf)
            .map_err(|e| bad(format!("{}:{n}: not UTF-8 text: {e}", path.display())))?;
        if text.trim().is_empty() {
            continue;
        }
        if !each(n, text)? {
            break;
        }
    }
    Ok(())
}

/// The experiment a line names, read before the rest of the line.
#[derive(Deserialize)]
pub(super) struct Head {
    pub(super) experiment: String,
}

/// Parse line `n` of the shard file `path` (its `text`) as a `T`, or refuse it as not a
/// `what`, naming the file, the line and column and the field where parsing stopped
/// (`path:3:1370: not a spark shard line: result: invalid type: …`).
pub(super) fn parse_line<T: DeserializeOwned>(
    path: &Path,
    n: usize,
    text: &str,
    what: &str,
) -> Result<T> {
    let refused = |field: String, e: serde_json::Error| {
        let why = e.to_string();
        let why = why
            .strip_suffix(&format!(" at line {} column {}", e.line(), e.column()))
            .unwrap_or(&why);
        let field = match field.as_str() {
            "" | "." | "?" => String::new(),
            f => format!("{f}: "),
        };
        let at = match e.line() {
            0 => String::new(),
            _ => format!(":{}", e.column()),
        };
        bad(format!(
            "{}:{n}{at}: not a {what}: {field}{why}",
            path.display()
        ))
    };
    let mut de = serde_json::Deserializer::from_str(text);
    let value = serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let field = e.path().to_string();
        refused(field, e.into_inner())
    })?;
    de.end().map_err(|e| refused(String::new(), e))?;
    Ok(value)
}

/// The experiment named by the first line of `path`.
pub fn experiment_of(path: &Path) -> Result<String> {
    let mut found = None;
    for_each_line(path, |n, text| {
        let head: Head = parse_line(path, n, text, "shard file")?;
        found = Some(head.experiment);
        Ok(false)
    })?;
    found.ok_or_else(|| empty_file(path))
}

/// The refusal of a shard file that holds no line.
pub(super) fn empty_file(path: &Path) -> Error {
    bad(format!(
        "{}: holds no results (a shard file has one line per seed)",
        path.display()
    ))
}

/// What a line (and so a shard file) records of its sweep.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Record {
    /// Nothing (files of versions that wrote no shard).
    Nothing,
    /// Its shard I/N only (files of versions that wrote no sweep seeds).
    Shard(Shard),
    /// Its shard and the sweep's seeds.
    Part(ShardOf),
}

impl Record {
    pub(super) fn of<T>(l: &Line<T>) -> std::result::Result<Record, String> {
        match (l.shard, l.sweep) {
            (None, None) => Ok(Record::Nothing),
            (Some(s), None) => Ok(Record::Shard(s)),
            (Some(s), Some(r)) => ShardOf::new(s, r).map(Record::Part),
            (None, Some(r)) => Err(format!("records the sweep's {r} but not its shard I/N")),
        }
    }

    pub(super) fn shard(&self) -> Option<Shard> {
        match self {
            Record::Nothing => None,
            Record::Shard(s) => Some(*s),
            Record::Part(p) => Some(p.shard),
        }
    }

    pub(super) fn sweep(&self) -> Option<SeedRange> {
        match self {
            Record::Part(p) => Some(p.sweep),
            _ => None,
        }
    }
}

impl fmt::Display for Record {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Record::Nothing => write!(f, "no shard I/N (written by an older spark-rover)"),
            Record::Shard(s) => write!(
                f,
                "shard {s}, no sweep seeds (written by an older spark-rover)"
            ),
            Record::Part(p) => write!(f, "{p}"),
        }
    }
}
