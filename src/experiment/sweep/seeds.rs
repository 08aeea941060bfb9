//! The seeds of a sweep and its shards: [`Shard`] (`--shard I/N`), [`SeedRange`] (the
//! seeds of the whole sweep) and [`ShardOf`] (which part of which sweep a shard file holds).

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use super::MAX_SEEDS;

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
