//! The flags both experiment commands share: the seeds and their shard ([`SeedArgs`],
//! resolved once into a [`SeedPlan`]) and where their episodes go ([`OutputArgs`]).

use std::path::PathBuf;

use clap::Args;

use crate::error::{Error, Result};
use crate::experiment::sweep::{SeedRange, Shard, ShardOf};

/// The seeds an experiment runs, and the shard of them: the arguments both experiments share.
#[derive(Debug, Clone, Args)]
pub struct SeedArgs {
    /// Run this one seed.
    #[arg(long, value_name = "S", conflicts_with = "seeds")]
    pub seed: Option<u64>,
    /// Run seeds 1..=N (without --seed or --seeds: see below).
    #[arg(long, value_name = "N")]
    pub seeds: Option<u64>,
    /// Run only shard I of N of the seeds (every N-th, from the I-th; N at most the number of
    /// seeds, so that no shard is empty) and write their results as JSON lines to
    /// --shard-out; `spark-rover merge` computes the report from the shards.
    #[arg(long, value_name = "I/N", requires = "shard_out", conflicts_with_all = ["out", "save_brain", "load_brain"])]
    pub shard: Option<Shard>,
    /// Where `--shard` writes its per-seed results (JSON lines).
    #[arg(long, value_name = "FILE.jsonl", requires = "shard")]
    pub shard_out: Option<PathBuf>,
}

/// The first seed of `--seeds N`, for every command that runs seeds (1..=N).
pub const FIRST_SEED: u64 = 1;

/// The most seeds one command runs and the most shards a sweep is split into (each seed is a
/// whole protocol: far more than any sweep needs, and a bound on what `--seeds`, `--shard` and
/// `merge` may allocate): [`crate::experiment::sweep::MAX_SEEDS`].
pub use crate::experiment::sweep::MAX_SEEDS;

impl SeedArgs {
    /// The seeds of the whole sweep: `--seed S` alone, or `--seeds N` (`default_count`
    /// without either), [`FIRST_SEED`]..=N, at most [`MAX_SEEDS`].
    pub fn sweep(&self, default_count: u64) -> Result<SeedRange> {
        match (self.seed, self.seeds) {
            (Some(s), _) => SeedRange::new(s, 1).map_err(Error::InvalidParam),
            (None, Some(0)) => Err(Error::InvalidParam("--seeds must be ≥ 1".into())),
            (None, Some(n)) if n > MAX_SEEDS => Err(Error::InvalidParam(format!(
                "--seeds must be at most {MAX_SEEDS}, got {n}"
            ))),
            (None, n) => {
                SeedRange::new(FIRST_SEED, n.unwrap_or(default_count)).map_err(Error::InvalidParam)
            }
        }
    }

    /// The seeds to run, resolved once: the sweep's ([`Self::sweep`]), then with `--shard` the
    /// part of them it runs (every shard of the sweep must run at least one seed, or the sweep
    /// could never be merged complete).
    pub fn plan(&self, default_count: u64) -> Result<SeedPlan> {
        let sweep = self.sweep(default_count)?;
        let part = self
            .shard
            .map(|shard| {
                ShardOf::new(shard, sweep)
                    .map_err(|e| Error::InvalidParam(format!("--shard {shard} with {sweep}: {e}")))
            })
            .transpose()?;
        Ok(SeedPlan {
            seeds: match part {
                Some(part) => part.seeds(),
                None => sweep.seeds(),
            },
            part,
            shard_out: self.shard_out.clone(),
        })
    }
}

/// The seeds an experiment runs, as [`SeedArgs::plan`] resolved them.
#[derive(Debug, Clone)]
pub struct SeedPlan {
    /// The seeds to run, in order (this shard's, with `--shard`).
    pub seeds: Vec<u64>,
    /// With `--shard`: the part of the sweep they are.
    pub part: Option<ShardOf>,
    /// `--shard-out`: where their results go as JSON lines.
    pub shard_out: Option<PathBuf>,
}

/// Where an experiment's episodes go besides the report (MCAP files, a live stream) and
/// whether outputs may replace files: the arguments both experiments share. Each command's
/// help names its recordings. `--record-every` needs one of the two streams.
#[derive(Debug, Clone, Args)]
#[command(group(clap::ArgGroup::new("streams").multiple(true).args(["record_dir", "live"])))]
pub struct OutputArgs {
    /// Record every seed's episodes to MCAP files in this folder (created if missing), one per
    /// phase or test, at full rate (the learning run: see --record-every); the names are below.
    #[arg(long, value_name = "DIR")]
    pub record_dir: Option<PathBuf>,
    /// With --record-dir or --live: the learning run (representation: phase 1) records (and
    /// streams) the rover, rays, pattern and scalars of every K-th tick (events of every tick).
    #[arg(long, value_name = "K", default_value_t = crate::experiment::recording::DEFAULT_LEARNING_EVERY,
          value_parser = clap::value_parser!(u64).range(1..), requires = "streams")]
    pub record_every: u64,
    #[command(flatten)]
    pub live: crate::cli::live::LiveArgs,
    /// Replace existing output files (--save-brain, --shard-out, the figures in --out, the
    /// recordings in --record-dir).
    #[arg(long)]
    pub force: bool,
}
