//! Multi-seed sweeps that scale out: seeds run in parallel on this machine (rayon, in the
//! experiments), and `--shard I/N` runs only every N-th seed and writes its per-seed results as
//! JSON lines, so a job-array engine (a Slurm array, a Kubernetes indexed Job) can spread a
//! sweep over machines; `spark-rover merge` reads the lines back and computes the report from
//! them with the same function as the unsharded run, so the statistics are identical.

use std::io::{BufRead, Write};
use std::path::Path;
use std::str::FromStr;

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// Shard `index` (1-based) of `count`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    pub index: u64,
    pub count: u64,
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
        if count == 0 || index == 0 || index > count {
            return Err(format!("a shard I/N needs 1 ≤ I ≤ N (got {s})"));
        }
        Ok(Shard { index, count })
    }
}

impl Shard {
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
    /// What the seed produced.
    pub result: T,
}

/// Write per-seed results as JSON lines (through a uniquely named temporary file renamed at
/// the end, [`crate::output`]; replaces an existing file: the command line checked it first).
pub fn write_lines<T: Serialize>(
    path: &Path,
    experiment: &str,
    config: &str,
    results: &[(u64, &T)],
    force: bool,
) -> Result<()> {
    write_shard_lines(path, experiment, config, None, results, force)
}

/// [`write_lines`] for shard `shard` of a sweep: each line records its I/N.
pub fn write_shard_lines<T: Serialize>(
    path: &Path,
    experiment: &str,
    config: &str,
    shard: Option<Shard>,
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
            shard,
            result: *result,
        })
        .map_err(|e| Error::Io(std::io::Error::other(e)))?;
        writeln!(f, "{line}").map_err(unwritable)?;
    }
    let tmp = f.into_inner().map_err(|e| unwritable(e.into_error()))?;
    tmp.as_file().sync_data().map_err(unwritable)?;
    crate::output::persist(tmp.into_temp_path(), path, force)
}

/// Open a shard file for reading: a regular file (not `/dev/zero`, a folder or a pipe).
fn open_shard_file(path: &Path) -> Result<std::fs::File> {
    let f = std::fs::File::open(path).map_err(|e| Error::Unreadable {
        path: path.to_path_buf(),
        source: e,
    })?;
    match f.metadata() {
        Ok(m) if m.is_file() => Ok(f),
        Ok(_) => Err(Error::InvalidParam(format!(
            "{}: not a shard file (not a regular file)",
            path.display()
        ))),
        Err(e) => Err(Error::Unreadable {
            path: path.to_path_buf(),
            source: e,
        }),
    }
}

/// The shards missing from a set of lines: every line must record its I/N, all with one N;
/// returns the indices I of 1..=N that wrote no line.
pub fn missing_shards<T>(lines: &[Line<T>]) -> Result<Vec<u64>> {
    let mut count = None;
    let mut present = std::collections::BTreeSet::new();
    for l in lines {
        let Some(shard) = l.shard else {
            return Err(Error::InvalidParam(format!(
                "seed {}: its line does not record its shard I/N (written before issue 14), so \
                 the set cannot be checked complete; use --allow-partial",
                l.seed
            )));
        };
        match count {
            None => count = Some(shard.count),
            Some(n) if n != shard.count => {
                return Err(Error::InvalidParam(format!(
                    "shards of different sweeps: {}/{} beside …/{n}",
                    shard.index, shard.count
                )))
            }
            Some(_) => {}
        }
        present.insert(shard.index);
    }
    let n = count.unwrap_or(0);
    Ok((1..=n).filter(|i| !present.contains(i)).collect())
}

/// The experiment named by the first line of `path`.
pub fn experiment_of(path: &Path) -> Result<String> {
    #[derive(Deserialize)]
    struct Head {
        experiment: String,
    }
    let f = open_shard_file(path)?;
    let mut first = String::new();
    std::io::BufReader::new(f)
        .read_line(&mut first)
        .map_err(|e| Error::Unreadable {
            path: path.to_path_buf(),
            source: e,
        })?;
    serde_json::from_str::<Head>(&first)
        .map(|h| h.experiment)
        .map_err(|e| Error::InvalidParam(format!("{}: not a shard file: {e}", path.display())))
}

/// Read the lines of one or more shard files: every line of `experiment` with one `config`,
/// no seed twice, sorted by seed.
pub fn read_lines<T: DeserializeOwned>(
    paths: &[impl AsRef<Path>],
    experiment: &str,
) -> Result<(String, Vec<Line<T>>)> {
    let mut out: Vec<Line<T>> = Vec::new();
    for p in paths {
        let p = p.as_ref();
        let f = open_shard_file(p)?;
        for (n, line) in std::io::BufReader::new(f).lines().enumerate() {
            let line = line.map_err(|e| Error::Unreadable {
                path: p.to_path_buf(),
                source: e,
            })?;
            if line.trim().is_empty() {
                continue;
            }
            let l: Line<T> = serde_json::from_str(&line).map_err(|e| {
                Error::InvalidParam(format!(
                    "{}:{}: not a {experiment} result: {e}",
                    p.display(),
                    n + 1
                ))
            })?;
            out.push(l);
        }
    }
    let first = out
        .first()
        .ok_or_else(|| Error::InvalidParam("the shard files hold no results".into()))?;
    let config = first.config.clone();
    for l in &out {
        if l.experiment != experiment || l.config != config {
            return Err(Error::InvalidParam(format!(
                "seed {} belongs to another sweep ({}, other settings) than the first line",
                l.seed, l.experiment
            )));
        }
    }
    out.sort_by_key(|l| l.seed);
    if let Some(w) = out.windows(2).find(|w| w[0].seed == w[1].seed) {
        return Err(Error::InvalidParam(format!(
            "seed {} appears twice",
            w[0].seed
        )));
    }
    Ok((config, out))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::mean_ci95;

    #[test]
    fn shards_merged_equal_the_unsharded_statistics_exactly() {
        let seeds: Vec<u64> = (1..=10).collect();
        let value = |s: u64| (s as f64 * 1.618).sin() * 1e3;
        let whole = mean_ci95(&seeds.iter().map(|&s| value(s)).collect::<Vec<_>>());
        let dir = tempfile::tempdir().unwrap();
        let mut files = Vec::new();
        for i in 1..=3 {
            let shard: Shard = format!("{i}/3").parse().unwrap();
            let path = dir.path().join(format!("shard{i}.jsonl"));
            let mine: Vec<(u64, f64)> = shard
                .select(&seeds)
                .iter()
                .map(|&s| (s, value(s)))
                .collect();
            let refs: Vec<(u64, &f64)> = mine.iter().map(|(s, v)| (*s, v)).collect();
            write_lines(&path, "fake", "{}", &refs, false).unwrap();
            files.push(path);
        }
        files.reverse();
        assert_eq!(experiment_of(&files[0]).unwrap(), "fake");
        let (_, lines) = read_lines::<f64>(&files, "fake").unwrap();
        let merged = mean_ci95(&lines.iter().map(|l| l.result).collect::<Vec<_>>());
        assert_eq!(merged, whole);
        assert_eq!(lines.iter().map(|l| l.seed).collect::<Vec<_>>(), seeds);
    }

    #[test]
    fn missing_shards_are_named() {
        let dir = tempfile::tempdir().unwrap();
        let mut files = Vec::new();
        for i in [1, 3] {
            let path = dir.path().join(format!("s{i}.jsonl"));
            let shard = Some(Shard { index: i, count: 4 });
            write_shard_lines(&path, "fake", "{}", shard, &[(i, &1.0)], false).unwrap();
            files.push(path);
        }
        let (_, lines) = read_lines::<f64>(&files, "fake").unwrap();
        assert_eq!(missing_shards(&lines).unwrap(), vec![2, 4]);
        let old = dir.path().join("old.jsonl");
        write_lines(&old, "fake", "{}", &[(9, &1.0)], false).unwrap();
        let (_, lines) = read_lines::<f64>(&[&old], "fake").unwrap();
        assert!(missing_shards(&lines).is_err());
        assert!(read_lines::<f64>(&[Path::new("/dev/zero")], "fake").is_err());
    }

    #[test]
    fn shards_partition_the_seeds() {
        let seeds: Vec<u64> = (1..=8).collect();
        let mut all: Vec<u64> = (1..=3)
            .flat_map(|i| Shard { index: i, count: 3 }.select(&seeds))
            .collect();
        all.sort();
        assert_eq!(all, seeds);
        for bad in ["0/3", "4/3", "1/0", "x", "1/2/3", "a/b"] {
            assert!(bad.parse::<Shard>().is_err(), "{bad}");
        }
    }

    #[test]
    fn mixed_or_duplicated_results_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        let (a, b) = (dir.path().join("a.jsonl"), dir.path().join("b.jsonl"));
        write_lines(&a, "fake", "{}", &[(1, &1.0)], false).unwrap();
        write_lines(&b, "fake", "{}", &[(1, &2.0)], false).unwrap();
        assert!(read_lines::<f64>(&[&a, &b], "fake").is_err());
        write_lines(&b, "fake", "{\"other\":1}", &[(2, &2.0)], true).unwrap();
        assert!(read_lines::<f64>(&[&a, &b], "fake").is_err());
        assert!(read_lines::<f64>(&[&a], "spark").is_err());
        std::fs::write(&b, "not json\n").unwrap();
        assert!(read_lines::<f64>(&[&b], "fake").is_err());
    }
}
