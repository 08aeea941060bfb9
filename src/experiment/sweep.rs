//! Multi-seed sweeps that scale out: seeds run in parallel on this machine (rayon, in the
//! experiments), and `--shard I/N` runs only every N-th seed and writes its per-seed results as
//! JSON lines, so a job-array engine (a Slurm array, a Kubernetes indexed Job) can spread a
//! sweep over machines; `spark-rover merge` reads the lines back and computes the report from
//! them with the same function as the unsharded run, so the statistics are identical.
//!
//! Each line records the shard I/N that wrote it and the seeds of the whole sweep
//! ([`SeedRange`]), so that [`read_sweep`] can prove a set of files complete and from one sweep
//! ([`Coverage`]): every file one shard of one sweep, every seed in the shard that runs it,
//! no seed twice, and which seeds and shards are missing.

use std::collections::{BTreeMap, BTreeSet};
use std::fmt;
use std::io::{BufRead, Read, Write};
use std::path::{Path, PathBuf};
use std::str::FromStr;

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// The most seeds one sweep runs (`--seeds N`) and the most shards it is split into
/// (`--shard I/N`, and the I/N a shard file's line may record): each seed is a whole protocol,
/// so far more than any sweep needs, and a bound on what `--seeds`, `--shard` and `merge`
/// allocate.
pub const MAX_SEEDS: u64 = 100_000;

/// The largest shard file `merge` reads, in bytes (1 GiB). A larger file, or one that is not a
/// regular file (a folder, a FIFO, `/dev/zero`), is refused before it is opened.
pub const MAX_SHARD_FILE_BYTES: u64 = 1 << 30;

/// The longest line of a shard file `merge` reads, in bytes (64 MiB; one seed's results).
pub const MAX_LINE_BYTES: usize = 64 << 20;

/// Shard `index` (1-based) of `count`: 1 ≤ index ≤ count ≤ [`MAX_SEEDS`], whether parsed from
/// `--shard I/N` or read from a shard file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(try_from = "RawShard")]
pub struct Shard {
    pub index: u64,
    pub count: u64,
}

/// A shard as a file spells it, before [`Shard::new`] checks it.
#[derive(Deserialize)]
struct RawShard {
    index: u64,
    count: u64,
}

impl TryFrom<RawShard> for Shard {
    type Error = String;
    fn try_from(r: RawShard) -> std::result::Result<Self, String> {
        Shard::new(r.index, r.count)
    }
}

impl FromStr for Shard {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        let (i, n) = s
            .split_once('/')
            .ok_or_else(|| format!("a shard is I/N, e.g. 2/8 (got {s:?})"))?;
        let index: u64 = i
            .trim()
            .parse()
            .map_err(|_| format!("bad shard index {i:?}"))?;
        let count: u64 = n
            .trim()
            .parse()
            .map_err(|_| format!("bad shard count {n:?}"))?;
        Shard::new(index, count)
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl Shard {
    /// Shard `index` of `count`, checked: 1 ≤ index ≤ count ≤ [`MAX_SEEDS`].
    pub fn new(index: u64, count: u64) -> std::result::Result<Shard, String> {
        if count == 0 || index == 0 || index > count {
            return Err(format!("a shard I/N needs 1 ≤ I ≤ N (got {index}/{count})"));
        }
        if count > MAX_SEEDS {
            return Err(format!(
                "a sweep has at most {MAX_SEEDS} shards (got {index}/{count})"
            ));
        }
        Ok(Shard { index, count })
    }

    /// The seeds of `seeds` this shard runs: those at positions ≡ index−1 (mod count).
    pub fn select(&self, seeds: &[u64]) -> Vec<u64> {
        seeds
            .iter()
            .enumerate()
            .filter(|(k, _)| *k as u64 % self.count == self.index - 1)
            .map(|(_, s)| *s)
            .collect()
    }
}

/// The seeds of a whole sweep: `count` consecutive seeds from `first` (`--seeds N` is 1..=N,
/// `--seed S` is S alone), 1 ≤ count ≤ [`MAX_SEEDS`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(try_from = "RawSeedRange")]
pub struct SeedRange {
    pub first: u64,
    pub count: u64,
}

/// A seed range as a file spells it, before [`SeedRange::new`] checks it.
#[derive(Deserialize)]
struct RawSeedRange {
    first: u64,
    count: u64,
}

impl TryFrom<RawSeedRange> for SeedRange {
    type Error = String;
    fn try_from(r: RawSeedRange) -> std::result::Result<Self, String> {
        SeedRange::new(r.first, r.count)
    }
}

impl fmt::Display for SeedRange {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.count {
            1 => write!(f, "seed {}", self.first),
            _ => write!(f, "seeds {}..={}", self.first, self.last()),
        }
    }
}

impl SeedRange {
    /// `count` seeds from `first`, checked: 1 ≤ count ≤ [`MAX_SEEDS`], the last seed a `u64`.
    pub fn new(first: u64, count: u64) -> std::result::Result<SeedRange, String> {
        if count == 0 || count > MAX_SEEDS {
            return Err(format!(
                "a sweep runs 1 to {MAX_SEEDS} seeds (got a seed count of {count})"
            ));
        }
        if first.checked_add(count - 1).is_none() {
            return Err(format!(
                "{count} seeds from {first} go beyond the largest seed"
            ));
        }
        Ok(SeedRange { first, count })
    }

    /// The last seed.
    pub fn last(&self) -> u64 {
        self.first + (self.count - 1)
    }

    /// Every seed, in order.
    pub fn seeds(&self) -> Vec<u64> {
        (0..self.count).map(|k| self.first + k).collect()
    }

    /// The index (1-based) of the shard of `shards` that runs `seed` ([`Shard::select`]), or
    /// `None` when `seed` is not one of these seeds.
    pub fn shard_of(&self, seed: u64, shards: u64) -> Option<u64> {
        (seed >= self.first && seed <= self.last() && shards > 0)
            .then(|| (seed - self.first) % shards + 1)
    }
}

/// Which part of which sweep a shard file holds: shard I/N of the seeds `sweep`, N ≤ the
/// number of seeds (every shard runs at least one).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ShardOf {
    pub shard: Shard,
    pub sweep: SeedRange,
}

impl ShardOf {
    /// Shard `shard` of `sweep`, checked: no more shards than seeds.
    pub fn new(shard: Shard, sweep: SeedRange) -> std::result::Result<ShardOf, String> {
        if shard.count > sweep.count {
            return Err(format!(
                "shard {shard} of {sweep}: more shards than seeds, so shard {}/{} would run \
                 none",
                shard.count, shard.count
            ));
        }
        Ok(ShardOf { shard, sweep })
    }

    /// The seeds this shard runs.
    pub fn seeds(&self) -> Vec<u64> {
        self.shard.select(&self.sweep.seeds())
    }
}

impl fmt::Display for ShardOf {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "shard {} of {}", self.shard, self.sweep)
    }
}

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
    /// The shard I/N that wrote the line (absent in files written before issue 14), so that
    /// `merge` can tell an incomplete set of shards.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shard: Option<Shard>,
    /// The seeds of the whole sweep the shard is part of (absent in files written before
    /// issue 25), so that `merge` can tell which seeds each shard must hold.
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

fn bad(msg: String) -> Error {
    Error::InvalidParam(msg)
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
fn for_each_line(path: &Path, mut each: impl FnMut(usize, &str) -> Result<bool>) -> Result<()> {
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

/// The experiment named by the first line of `path`.
pub fn experiment_of(path: &Path) -> Result<String> {
    #[derive(Deserialize)]
    struct Head {
        experiment: String,
    }
    let mut found = None;
    for_each_line(path, |n, text| {
        let head = serde_json::from_str::<Head>(text)
            .map_err(|e| bad(format!("{}:{n}: not a shard file: {e}", path.display())))?;
        found = Some(head.experiment);
        Ok(false)
    })?;
    found.ok_or_else(|| empty_file(path))
}

fn empty_file(path: &Path) -> Error {
    bad(format!(
        "{}: holds no results (a shard file has one line per seed)",
        path.display()
    ))
}

/// What a line (and so a shard file) records of its sweep.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Record {
    /// Nothing (files written before issue 14).
    Nothing,
    /// Its shard I/N only (files written before issue 25).
    Shard(Shard),
    /// Its shard and the sweep's seeds.
    Part(ShardOf),
}

impl Record {
    fn of<T>(l: &Line<T>) -> std::result::Result<Record, String> {
        match (l.shard, l.sweep) {
            (None, None) => Ok(Record::Nothing),
            (Some(s), None) => Ok(Record::Shard(s)),
            (Some(s), Some(r)) => ShardOf::new(s, r).map(Record::Part),
            (None, Some(r)) => Err(format!("records the sweep's {r} but not its shard I/N")),
        }
    }

    fn shard(&self) -> Option<Shard> {
        match self {
            Record::Nothing => None,
            Record::Shard(s) => Some(*s),
            Record::Part(p) => Some(p.shard),
        }
    }

    fn sweep(&self) -> Option<SeedRange> {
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

/// A sharded sweep read back ([`read_sweep`]): its settings, its lines sorted by seed, and
/// what they cover of the sweep.
#[derive(Debug, Clone)]
pub struct Sweep<T> {
    /// The settings every line records (JSON).
    pub config: String,
    /// Every line, sorted by seed, no seed twice.
    pub lines: Vec<Line<T>>,
    /// What the lines cover of their sweep.
    pub coverage: Coverage,
}

/// What a set of shard files covers of its sweep.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct Coverage {
    /// The sweep's seeds, as the lines record them (`None` for files written before issue 25,
    /// whose completeness cannot be proved).
    pub sweep: Option<SeedRange>,
    /// The sweep's number of shards (`None` for files written before issue 14).
    pub shards: Option<u64>,
    /// The shards (their I of N) that no file holds.
    pub missing_shards: Vec<u64>,
    /// The sweep's seeds that no line holds (`None` when the sweep is not recorded).
    pub missing_seeds: Option<Vec<u64>>,
    /// The file that holds each shard given, by its I.
    #[serde(skip)]
    pub files: BTreeMap<u64, PathBuf>,
}

/// At most `max` of `items`, comma-separated, saying how many more there are.
fn some_of(items: &[String], max: usize) -> String {
    let mut s = items[..items.len().min(max)].join(", ");
    if items.len() > max {
        s.push_str(&format!(", … ({} more)", items.len() - max));
    }
    s
}

/// "seed 3" or "seeds 3, 7, …".
fn seeds_named(seeds: &[u64]) -> String {
    let named: Vec<String> = seeds.iter().map(u64::to_string).collect();
    match seeds.len() {
        1 => format!("seed {}", named[0]),
        _ => format!("seeds {}", some_of(&named, 12)),
    }
}

impl Coverage {
    /// Whether the lines are proved to hold every seed of their sweep.
    pub fn is_complete(&self) -> bool {
        self.incomplete().is_none()
    }

    /// Why the lines are not proved complete (`None` when they are): the seeds missing, by
    /// shard, with the file of each shard given; or that the files do not record their sweep.
    pub fn incomplete(&self) -> Option<String> {
        let (Some(sweep), Some(n), Some(missing)) = (self.sweep, self.shards, &self.missing_seeds)
        else {
            let mut why = "the shard files do not record their sweep's seeds (written by an \
                           older spark-rover), so the set cannot be proved complete"
                .to_string();
            if let Some(n) = self.shards {
                if !self.missing_shards.is_empty() {
                    let named: Vec<String> = self
                        .missing_shards
                        .iter()
                        .map(|i| format!("{i}/{n}"))
                        .collect();
                    why.push_str(&format!("; shards {} missing", some_of(&named, 20)));
                }
            }
            return Some(why);
        };
        if missing.is_empty() {
            return None;
        }
        let mut by_shard: BTreeMap<u64, Vec<u64>> = BTreeMap::new();
        for &s in missing {
            if let Some(i) = sweep.shard_of(s, n) {
                by_shard.entry(i).or_default().push(s);
            }
        }
        let parts: Vec<String> = by_shard
            .iter()
            .map(|(i, seeds)| match self.files.get(i) {
                Some(file) => format!(
                    "{} missing from shard {i}/{n} ({})",
                    seeds_named(seeds),
                    file.display()
                ),
                None => format!(
                    "shard {i}/{n} missing ({}, no file given)",
                    seeds_named(seeds)
                ),
            })
            .collect();
        Some(format!(
            "incomplete sweep of {sweep} in {n} shard(s), {} of {} seed(s) missing: {}",
            missing.len(),
            sweep.count,
            some_of(&parts, 20)
        ))
    }
}

/// One shard file as read: its path, what its lines record, their settings.
struct FileHead {
    path: PathBuf,
    record: Record,
    config: String,
}

/// Read the shard files `paths` of one sweep of `experiment` and check that they are: every
/// line of `experiment`, every file one shard of one sweep (its lines agree on the settings,
/// the shard I/N and the sweep's seeds), all files of the same sweep (settings, seeds, shard
/// count), no shard given twice, every seed in the sweep and in the shard that runs it, no seed
/// twice, and each result of the seed of its line (`seed_of` tells a result's own seed, when it
/// records one). What the lines cover of the sweep (missing seeds and shards) is in
/// [`Sweep::coverage`]; the caller decides whether an incomplete set is an error.
pub fn read_sweep<T: DeserializeOwned>(
    paths: &[impl AsRef<Path>],
    experiment: &str,
    seed_of: impl Fn(&T) -> Option<u64>,
) -> Result<Sweep<T>> {
    if paths.is_empty() {
        return Err(bad("give at least one shard file".into()));
    }
    let mut files: Vec<FileHead> = Vec::new();
    // (file, line number, line)
    let mut lines: Vec<(usize, usize, Line<T>)> = Vec::new();
    for p in paths {
        let p = p.as_ref();
        let file = files.len();
        let mut head: Option<(usize, Record, String)> = None;
        for_each_line(p, |n, text| {
            let l: Line<T> = serde_json::from_str(text).map_err(|e| {
                bad(format!(
                    "{}:{n}: not a {experiment} shard line: {e}",
                    p.display()
                ))
            })?;
            if l.experiment != experiment {
                return Err(bad(format!(
                    "{}:{n}: a line of experiment {:?}, not {experiment:?} (a merge takes the \
                     shards of one sweep)",
                    p.display(),
                    l.experiment
                )));
            }
            if let Some(own) = seed_of(&l.result).filter(|own| *own != l.seed) {
                return Err(bad(format!(
                    "{}:{n}: the line of seed {} holds the result of seed {own}",
                    p.display(),
                    l.seed
                )));
            }
            let record = Record::of(&l).map_err(|e| bad(format!("{}:{n}: {e}", p.display())))?;
            match &head {
                None => head = Some((n, record, l.config.clone())),
                Some((n0, r0, _)) if *r0 != record => {
                    return Err(bad(format!(
                        "{}:{n}: {record}, but line {n0} of the file says {r0} (a shard file \
                         holds one shard of one sweep)",
                        p.display()
                    )))
                }
                Some((n0, _, c0)) if *c0 != l.config => {
                    return Err(bad(format!(
                        "{}:{n}: other settings than line {n0} of the file (a shard file holds \
                         one sweep)",
                        p.display()
                    )))
                }
                Some(_) => {}
            }
            lines.push((file, n, l));
            Ok(true)
        })?;
        let (_, record, config) = head.ok_or_else(|| empty_file(p))?;
        files.push(FileHead {
            path: p.to_path_buf(),
            record,
            config,
        });
    }
    let first = &files[0];
    for f in &files[1..] {
        let (a, b) = (first.record, f.record);
        if f.config != first.config {
            return Err(bad(format!(
                "{} has other settings than {} (a merge takes the shards of one sweep)",
                f.path.display(),
                first.path.display()
            )));
        }
        let same_sweep = match (a, b) {
            (Record::Nothing, Record::Nothing) => true,
            (Record::Shard(x), Record::Shard(y)) => x.count == y.count,
            (Record::Part(x), Record::Part(y)) => {
                x.sweep == y.sweep && x.shard.count == y.shard.count
            }
            _ => {
                return Err(bad(format!(
                    "{} ({b}) and {} ({a}) were written by different versions of spark-rover \
                     (a merge takes the shards of one sweep)",
                    f.path.display(),
                    first.path.display()
                )))
            }
        };
        if !same_sweep {
            return Err(bad(format!(
                "shards of different sweeps: {} holds {b}, {} holds {a}",
                f.path.display(),
                first.path.display()
            )));
        }
    }
    let mut by_shard: BTreeMap<u64, PathBuf> = BTreeMap::new();
    for f in &files {
        if let Some(s) = f.record.shard() {
            if let Some(other) = by_shard.insert(s.index, f.path.clone()) {
                return Err(bad(format!(
                    "shard {s} given twice: {} and {}",
                    other.display(),
                    f.path.display()
                )));
            }
        }
    }
    lines.sort_by_key(|(_, _, l)| l.seed);
    if let Some(w) = lines.windows(2).find(|w| w[0].2.seed == w[1].2.seed) {
        return Err(bad(format!(
            "seed {} appears twice: {}:{} and {}:{}",
            w[0].2.seed,
            files[w[0].0].path.display(),
            w[0].1,
            files[w[1].0].path.display(),
            w[1].1
        )));
    }
    for (file, n, l) in &lines {
        let Record::Part(part) = files[*file].record else {
            break;
        };
        let at = files[*file].path.display();
        match part.sweep.shard_of(l.seed, part.shard.count) {
            None => {
                return Err(bad(format!(
                    "{at}:{n}: seed {} is not one of the sweep's {}",
                    l.seed, part.sweep
                )))
            }
            Some(i) if i != part.shard.index => {
                return Err(bad(format!(
                    "{at}:{n}: seed {} belongs to shard {i}/{}, but the file holds shard {}",
                    l.seed, part.shard.count, part.shard
                )))
            }
            Some(_) => {}
        }
    }
    let present: BTreeSet<u64> = lines.iter().map(|(_, _, l)| l.seed).collect();
    let shards = first.record.shard().map(|s| s.count);
    let sweep = first.record.sweep();
    let coverage = Coverage {
        sweep,
        shards,
        missing_shards: shards.map_or_else(Vec::new, |n| {
            (1..=n).filter(|i| !by_shard.contains_key(i)).collect()
        }),
        missing_seeds: sweep.map(|r| {
            r.seeds()
                .into_iter()
                .filter(|s| !present.contains(s))
                .collect()
        }),
        files: by_shard,
    };
    Ok(Sweep {
        config: first.config.clone(),
        lines: lines.into_iter().map(|(_, _, l)| l).collect(),
        coverage,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::mean_ci95;

    fn part(index: u64, count: u64, seeds: u64) -> ShardOf {
        ShardOf::new(
            Shard::new(index, count).unwrap(),
            SeedRange::new(1, seeds).unwrap(),
        )
        .unwrap()
    }

    /// Shard `index`/`count` of seeds 1..=`seeds` written to `dir/s{index}.jsonl` with the
    /// result 1.0 for each seed.
    fn shard_file(dir: &Path, index: u64, count: u64, seeds: u64) -> PathBuf {
        let p = part(index, count, seeds);
        let path = dir.join(format!("s{index}.jsonl"));
        let lines: Vec<(u64, &f64)> = p.seeds().into_iter().map(|s| (s, &1.0)).collect();
        write_shard_lines(&path, "fake", "{}", Some(p), &lines, true).unwrap();
        path
    }

    fn refused(files: &[impl AsRef<Path>]) -> String {
        match read_sweep::<f64>(files, "fake", |_| None) {
            Err(e @ Error::InvalidParam(_)) => e.to_string(),
            other => panic!("not refused: {other:?}"),
        }
    }

    #[test]
    fn shards_merged_equal_the_unsharded_statistics_exactly() {
        let seeds: Vec<u64> = (1..=10).collect();
        let value = |s: u64| (s as f64 * 1.618).sin() * 1e3;
        let whole = mean_ci95(&seeds.iter().map(|&s| value(s)).collect::<Vec<_>>());
        let dir = tempfile::tempdir().unwrap();
        let mut files = Vec::new();
        for i in 1..=3 {
            let p = part(i, 3, 10);
            let path = dir.path().join(format!("shard{i}.jsonl"));
            let mine: Vec<(u64, f64)> = p.seeds().iter().map(|&s| (s, value(s))).collect();
            let refs: Vec<(u64, &f64)> = mine.iter().map(|(s, v)| (*s, v)).collect();
            write_shard_lines(&path, "fake", "{}", Some(p), &refs, false).unwrap();
            files.push(path);
        }
        files.reverse();
        assert_eq!(experiment_of(&files[0]).unwrap(), "fake");
        let sweep = read_sweep::<f64>(&files, "fake", |_| None).unwrap();
        assert!(sweep.coverage.is_complete(), "{:?}", sweep.coverage);
        let merged = mean_ci95(&sweep.lines.iter().map(|l| l.result).collect::<Vec<_>>());
        assert_eq!(merged, whole);
        assert_eq!(
            sweep.lines.iter().map(|l| l.seed).collect::<Vec<_>>(),
            seeds
        );
    }

    #[test]
    fn missing_shards_and_seeds_are_named() {
        let dir = tempfile::tempdir().unwrap();
        let files = [
            shard_file(dir.path(), 1, 4, 8),
            shard_file(dir.path(), 3, 4, 8),
        ];
        let c = read_sweep::<f64>(&files, "fake", |_| None)
            .unwrap()
            .coverage;
        assert_eq!(c.missing_shards, vec![2, 4]);
        assert_eq!(c.missing_seeds, Some(vec![2, 4, 6, 8]));
        let why = c.incomplete().unwrap();
        assert!(why.contains("shard 2/4 missing (seeds 2, 6"), "{why}");
        assert!(why.contains("shard 4/4 missing (seeds 4, 8"), "{why}");
        // One seed line of a shard deleted: that seed, its shard and its file are named.
        let text = std::fs::read_to_string(&files[0]).unwrap();
        let kept: Vec<&str> = text
            .lines()
            .filter(|l| !l.contains("\"seed\":5,"))
            .collect();
        assert_eq!(kept.len(), 1);
        std::fs::write(&files[0], kept.join("\n")).unwrap();
        let c = read_sweep::<f64>(&files, "fake", |_| None)
            .unwrap()
            .coverage;
        assert_eq!(c.missing_seeds, Some(vec![2, 4, 5, 6, 8]));
        let why = c.incomplete().unwrap();
        assert!(why.contains("seed 5 missing from shard 1/4 ("), "{why}");
        // Files before issue 14 (no shard) and issue 25 (no sweep) cannot be proved complete.
        let old = dir.path().join("old.jsonl");
        write_lines(&old, "fake", "{}", &[(9, &1.0)], false).unwrap();
        let c = read_sweep::<f64>(&[&old], "fake", |_| None)
            .unwrap()
            .coverage;
        assert!(c
            .incomplete()
            .unwrap()
            .contains("cannot be proved complete"));
        std::fs::write(
            &old,
            "{\"experiment\":\"fake\",\"config\":\"{}\",\"seed\":1,\"shard\":{\"index\":1,\"count\":2},\"result\":1.0}\n",
        )
        .unwrap();
        let c = read_sweep::<f64>(&[&old], "fake", |_| None)
            .unwrap()
            .coverage;
        let why = c.incomplete().unwrap();
        assert!(
            why.contains("cannot be proved complete") && why.contains("2/2"),
            "{why}"
        );
    }

    #[test]
    fn shards_of_different_sweeps_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        let a = shard_file(dir.path(), 1, 2, 4);
        let b = shard_file(dir.path(), 2, 2, 6);
        let why = refused(&[&a, &b]);
        assert!(why.contains("different sweeps"), "{why}");
        let b = shard_file(dir.path(), 2, 3, 4);
        assert!(refused(&[&a, &b]).contains("different sweeps"));
        // The same shard twice, and an old file beside a new one.
        assert!(refused(&[&a, &a]).contains("given twice"));
        let old = dir.path().join("old.jsonl");
        write_lines(&old, "fake", "{}", &[(2, &1.0)], false).unwrap();
        assert!(refused(&[&a, &old]).contains("different versions"));
    }

    #[test]
    fn lines_outside_their_shard_or_sweep_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        let a = shard_file(dir.path(), 1, 2, 4);
        let b = dir.path().join("b.jsonl");
        // A seed of shard 1/2 in the file of shard 2/2.
        write_shard_lines(
            &b,
            "fake",
            "{}",
            Some(part(2, 2, 4)),
            &[(2, &1.0), (3, &1.0)],
            true,
        )
        .unwrap();
        assert!(refused(&[&b]).contains("belongs to shard 1/2"));
        // A seed beyond the sweep.
        write_shard_lines(
            &b,
            "fake",
            "{}",
            Some(part(2, 2, 4)),
            &[(2, &1.0), (6, &1.0)],
            true,
        )
        .unwrap();
        assert!(refused(&[&a, &b]).contains("not one of the sweep's seeds 1..=4"));
        // Two shards in one file.
        let text = std::fs::read_to_string(&a).unwrap();
        write_shard_lines(&b, "fake", "{}", Some(part(2, 2, 4)), &[(2, &1.0)], true).unwrap();
        let both = format!("{text}{}", std::fs::read_to_string(&b).unwrap());
        std::fs::write(&b, both).unwrap();
        assert!(refused(&[&b]).contains("one shard of one sweep"));
        // A seed twice (a line duplicated).
        let first = text.lines().next().unwrap();
        std::fs::write(&b, format!("{text}{first}\n")).unwrap();
        assert!(refused(&[&b]).contains("seed 1 appears twice"));
        // Shard 0/0 and a shard count beyond the limit, in a file.
        for bad in [
            "\"index\":0,\"count\":0",
            "\"index\":1,\"count\":1000000000",
        ] {
            std::fs::write(&b, text.replace("\"index\":1,\"count\":2", bad)).unwrap();
            let why = refused(&[&b]);
            assert!(
                why.contains("1 ≤ I ≤ N") || why.contains("at most 100000"),
                "{why}"
            );
        }
        // A seed count of 0 or beyond the limit.
        for bad in ["\"count\":0}", "\"count\":1000000000}"] {
            std::fs::write(&b, text.replace("\"count\":4}", bad)).unwrap();
            assert!(refused(&[&b]).contains("a sweep runs 1 to 100000 seeds"));
        }
        // More shards than seeds.
        std::fs::write(&b, text.replace("\"count\":4}", "\"count\":1}")).unwrap();
        assert!(refused(&[&b]).contains("more shards than seeds"));
    }

    #[test]
    fn shards_partition_the_seeds() {
        let seeds: Vec<u64> = (1..=8).collect();
        let mut all: Vec<u64> = (1..=3)
            .flat_map(|i| Shard { index: i, count: 3 }.select(&seeds))
            .collect();
        all.sort();
        assert_eq!(all, seeds);
        let range = SeedRange::new(1, 8).unwrap();
        for i in 1..=3 {
            for s in (Shard { index: i, count: 3 }).select(&seeds) {
                assert_eq!(range.shard_of(s, 3), Some(i));
            }
        }
        assert_eq!(range.shard_of(0, 3), None);
        assert_eq!(range.shard_of(9, 3), None);
        for bad in [
            "0/3",
            "4/3",
            "1/0",
            "0/0",
            "x",
            "1/2/3",
            "a/b",
            "1/1000000000",
        ] {
            assert!(bad.parse::<Shard>().is_err(), "{bad}");
        }
        assert!(SeedRange::new(u64::MAX, 2).is_err());
        assert!(SeedRange::new(u64::MAX, 1).is_ok());
    }

    #[test]
    fn mixed_or_unreadable_files_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        let (a, b) = (dir.path().join("a.jsonl"), dir.path().join("b.jsonl"));
        write_lines(&a, "fake", "{}", &[(1, &1.0)], false).unwrap();
        write_lines(&b, "fake", "{}", &[(1, &2.0)], false).unwrap();
        assert!(refused(&[&a, &b]).contains("seed 1 appears twice"));
        write_lines(&b, "fake", "{\"other\":1}", &[(2, &2.0)], true).unwrap();
        assert!(refused(&[&a, &b]).contains("other settings"));
        assert!(read_sweep::<f64>(&[&a], "spark", |_| None).is_err());
        std::fs::write(&b, "not json\n").unwrap();
        assert!(refused(&[&b]).contains("b.jsonl:1: not a fake shard line"));
        std::fs::write(&b, "\n\n").unwrap();
        assert!(refused(&[&b]).contains("holds no results"));
        assert!(refused(&[PathBuf::from("/dev/zero")]).contains("not a regular file"));
        assert!(refused(&[dir.path().to_path_buf()]).contains("not a regular file"));
        std::fs::write(&b, [b'{', 0xff, b'\n']).unwrap();
        assert!(refused(&[&b]).contains("not UTF-8"));
    }
}
