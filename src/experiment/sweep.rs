//! Multi-seed sweeps that scale out: seeds run in parallel on this machine (rayon), and
//! `--shard I/N` runs only every N-th seed, writing one JSON line per seed, so a job-array
//! engine (a Slurm array, a Kubernetes indexed Job) can spread a sweep over machines;
//! [`merge`] turns the lines back into exactly the statistics of the unsharded run.

use std::collections::BTreeMap;
use std::io::{BufRead, Write};
use std::path::Path;
use std::str::FromStr;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::stats::{mean_ci95, MeanCi};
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

/// The result of one seed: named scalar metrics (and named series), tagged with the sweep it
/// belongs to so that lines of different sweeps are never merged together.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SeedResult {
    /// The experiment's name.
    pub experiment: String,
    /// Every setting that changes the result except the seed (checked equal on merge).
    pub config: String,
    /// The seed.
    pub seed: u64,
    /// Scalar metrics, averaged over seeds with a 95 % CI.
    pub metrics: BTreeMap<String, f64>,
    /// Series (curves), averaged point by point over seeds.
    #[serde(default)]
    pub series: BTreeMap<String, Vec<f64>>,
}

/// The statistics of a sweep: every metric's mean ± 95 % CI and every series' pointwise mean.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepStats {
    pub experiment: String,
    pub config: String,
    pub seeds: Vec<u64>,
    pub metrics: BTreeMap<String, MeanCi>,
    pub series: BTreeMap<String, Vec<f64>>,
}

/// Run `f` for every seed in parallel; results come back in seed order.
pub fn run_seeds<F>(seeds: &[u64], f: F) -> Result<Vec<SeedResult>>
where
    F: Fn(u64) -> Result<SeedResult> + Sync,
{
    seeds.par_iter().map(|&s| f(s)).collect()
}

/// Aggregate per-seed results (in any order) into the sweep's statistics.
pub fn aggregate(results: &[SeedResult]) -> Result<SweepStats> {
    let first = results
        .first()
        .ok_or_else(|| Error::InvalidParam("no seed results to aggregate".into()))?;
    let mut sorted: Vec<&SeedResult> = results.iter().collect();
    sorted.sort_by_key(|r| r.seed);
    for w in sorted.windows(2) {
        if w[0].seed == w[1].seed {
            return Err(Error::InvalidParam(format!(
                "seed {} appears twice",
                w[0].seed
            )));
        }
    }
    for r in &sorted {
        if r.experiment != first.experiment || r.config != first.config {
            return Err(Error::InvalidParam(format!(
                "seed {} belongs to another sweep ({} / {}) than seed {} ({} / {})",
                r.seed, r.experiment, r.config, first.seed, first.experiment, first.config
            )));
        }
    }
    let mut metrics = BTreeMap::new();
    for key in first.metrics.keys() {
        let xs: Vec<f64> = sorted
            .iter()
            .map(|r| {
                r.metrics.get(key).copied().ok_or_else(|| {
                    Error::InvalidParam(format!("seed {} has no metric {key}", r.seed))
                })
            })
            .collect::<Result<_>>()?;
        metrics.insert(key.clone(), mean_ci95(&xs));
    }
    let mut series = BTreeMap::new();
    for (key, s0) in &first.series {
        let len = sorted
            .iter()
            .map(|r| r.series.get(key).map_or(0, Vec::len))
            .min()
            .unwrap_or(0)
            .min(s0.len());
        let mean = (0..len)
            .map(|i| sorted.iter().map(|r| r.series[key][i]).sum::<f64>() / sorted.len() as f64)
            .collect();
        series.insert(key.clone(), mean);
    }
    Ok(SweepStats {
        experiment: first.experiment.clone(),
        config: first.config.clone(),
        seeds: sorted.iter().map(|r| r.seed).collect(),
        metrics,
        series,
    })
}

/// Write per-seed results as JSON lines (through a temporary file renamed at the end).
pub fn write_lines(path: &Path, results: &[SeedResult]) -> Result<()> {
    let tmp = path.with_extension("jsonl.partial");
    let unwritable = |e: std::io::Error| Error::Unwritable {
        path: path.to_path_buf(),
        reason: e.to_string(),
    };
    let mut f = std::io::BufWriter::new(std::fs::File::create(&tmp).map_err(unwritable)?);
    for r in results {
        let line = serde_json::to_string(r).map_err(|e| Error::Io(std::io::Error::other(e)))?;
        writeln!(f, "{line}").map_err(unwritable)?;
    }
    f.flush().map_err(unwritable)?;
    drop(f);
    std::fs::rename(&tmp, path).map_err(unwritable)
}

/// Read the JSON-lines results of one or more shards.
pub fn read_lines(paths: &[impl AsRef<Path>]) -> Result<Vec<SeedResult>> {
    let mut out = Vec::new();
    for p in paths {
        let p = p.as_ref();
        let f = std::fs::File::open(p).map_err(|e| Error::Unreadable {
            path: p.to_path_buf(),
            source: e,
        })?;
        for (n, line) in std::io::BufReader::new(f).lines().enumerate() {
            let line = line.map_err(|e| Error::Unreadable {
                path: p.to_path_buf(),
                source: e,
            })?;
            if line.trim().is_empty() {
                continue;
            }
            let r: SeedResult = serde_json::from_str(&line).map_err(|e| {
                Error::InvalidParam(format!("{}:{}: not a seed result: {e}", p.display(), n + 1))
            })?;
            out.push(r);
        }
    }
    Ok(out)
}

/// Merge shard files into the sweep's statistics.
pub fn merge(paths: &[impl AsRef<Path>]) -> Result<SweepStats> {
    aggregate(&read_lines(paths)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fake(seed: u64) -> Result<SeedResult> {
        let x = (seed as f64 * 1.618).sin();
        Ok(SeedResult {
            experiment: "fake".into(),
            config: "c".into(),
            seed,
            metrics: [("a".to_string(), x), ("b".to_string(), x * x)].into(),
            series: [("curve".to_string(), vec![x, 2.0 * x, 3.0])].into(),
        })
    }

    #[test]
    fn shards_merged_equal_the_unsharded_statistics_exactly() {
        let seeds: Vec<u64> = (1..=10).collect();
        let whole = aggregate(&run_seeds(&seeds, fake).unwrap()).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let mut files = Vec::new();
        for i in 1..=3 {
            let shard: Shard = format!("{i}/3").parse().unwrap();
            let path = dir.path().join(format!("shard{i}.jsonl"));
            write_lines(&path, &run_seeds(&shard.select(&seeds), fake).unwrap()).unwrap();
            files.push(path);
        }
        // Any order of files.
        files.reverse();
        assert_eq!(merge(&files).unwrap(), whole);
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
        let mut a = fake(1).unwrap();
        let b = fake(1).unwrap();
        assert!(aggregate(&[a.clone(), b]).is_err());
        let mut c = fake(2).unwrap();
        c.config = "other".into();
        assert!(aggregate(&[a.clone(), c]).is_err());
        a.metrics.clear();
        assert!(aggregate(&[fake(3).unwrap(), a]).is_err());
        assert!(aggregate(&[]).is_err());
    }
}
