//! Reading the shard files of one sweep back ([`read_sweep`]) and proving them one sweep:
//! the checks a merge makes before it computes anything.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;

use super::bad;
use super::coverage::Coverage;
use super::line::{empty_file, experiment_of, for_each_line, parse_line, Head, Line, Record};
use crate::error::Result;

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
    one_experiment(paths, experiment)?;
    let mut files: Vec<FileHead> = Vec::new();
    // (file, line number, line)
    let mut lines: Vec<(usize, usize, Line<T>)> = Vec::new();
    for p in paths {
        let p = p.as_ref();
        let file = files.len();
        let mut head: Option<(usize, Record, String)> = None;
        for_each_line(p, |n, text| {
            // The experiment first: a line of another one is refused as that, not as a line
            // that lacks this one's fields.
            let what = format!("{experiment} shard line");
            let named: Head = parse_line(p, n, text, &what)?;
            if named.experiment != experiment {
                return Err(bad(format!(
                    "{}:{n}: a line of experiment {:?}, not {experiment:?} (a merge takes the \
                     shards of one sweep)",
                    p.display(),
                    named.experiment
                )));
            }
            let l: Line<T> = parse_line(p, n, text, &what)?;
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

/// Refuse shard files of another experiment than `experiment`, by name and by what they hold
/// ("R-2.jsonl holds a representation shard; the others are spark shards"), before any is
/// read whole.
fn one_experiment(paths: &[impl AsRef<Path>], experiment: &str) -> Result<()> {
    let mut other: BTreeMap<String, Vec<String>> = BTreeMap::new();
    for p in paths {
        let p = p.as_ref();
        let named = experiment_of(p)?;
        if named != experiment {
            other
                .entry(named)
                .or_default()
                .push(p.display().to_string());
        }
    }
    if other.is_empty() {
        return Ok(());
    }
    let odd: usize = other.values().map(Vec::len).sum();
    let held: Vec<String> = other
        .iter()
        .map(|(named, files)| match files.len() {
            1 => format!("{} holds a {named} shard", files[0]),
            _ => format!(
                "{} hold {named} shards",
                super::coverage::some_of(files, 12)
            ),
        })
        .collect();
    let rest = if odd == paths.len() {
        format!(", not {experiment} shards")
    } else {
        format!("; the others are {experiment} shards")
    };
    Err(bad(format!(
        "{}{rest} (a merge takes the shards of one sweep)",
        held.join(", ")
    )))
}
