//! `spark-rover experiment …`: the chapter's experiments.

use std::path::PathBuf;

use clap::{Args, Subcommand};

use crate::error::{Error, Result};
use crate::experiment::sweep::{SeedRange, Shard, ShardOf};

pub mod representation;
pub mod robustness;
pub mod spark;
pub mod spark_args;

pub use representation::RepresentationArgs;
pub use spark_args::SparkArgs;

/// The experiments.
#[derive(Debug, Subcommand)]
pub enum ExperimentCommand {
    /// Table 7.2 (§7.4): learning, test in the same arena, test in an unknown arena.
    Representation(Box<RepresentationArgs>),
    /// Table 7.3 (§7.7): fixed, random and learned modulation of the basic behaviours.
    Spark(Box<SparkArgs>),
}

/// Run an experiment.
pub fn run(cmd: ExperimentCommand) -> Result<()> {
    match cmd {
        ExperimentCommand::Representation(args) => representation::run(*args),
        // The robustness table replaces Table 7.3 (the same arguments, another report).
        ExperimentCommand::Spark(args) if args.noise_sweep => robustness::run(*args),
        ExperimentCommand::Spark(args) => spark::run(*args),
    }
}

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

    /// With `--shard`: the part of the sweep it runs (every shard of it must run at least one
    /// seed, or the sweep could never be merged complete).
    pub fn part(&self, default_count: u64) -> Result<Option<ShardOf>> {
        let sweep = self.sweep(default_count)?;
        self.shard
            .map(|shard| {
                ShardOf::new(shard, sweep)
                    .map_err(|e| Error::InvalidParam(format!("--shard {shard} with {sweep}: {e}")))
            })
            .transpose()
    }

    /// The seeds to run: the sweep's ([`Self::sweep`]), then this shard's part of them.
    pub fn resolve(&self, default_count: u64) -> Result<Vec<u64>> {
        Ok(match self.part(default_count)? {
            Some(part) => part.seeds(),
            None => self.sweep(default_count)?.seeds(),
        })
    }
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

/// What an experiment's `execute` produced, before anything is printed.
#[derive(Debug)]
pub struct Outcome<R> {
    /// The report (cut short when `interrupted`).
    pub report: R,
    /// Whether SIGINT or SIGTERM stopped the run (figures and shard lines were then not
    /// written).
    pub interrupted: bool,
    /// With `--shard-out`: the line saying what was written.
    pub shard_message: Option<String>,
}

impl<R: serde::Serialize> Outcome<R> {
    /// Print it as the command does: a table, or with `json` the report as JSON (with
    /// `"interrupted": true` when cut short); a shard run without `json` prints only its line.
    pub fn print(&self, json: bool, table: fn(&R)) -> Result<()> {
        if json {
            outln!("{}", self.json_text()?);
            return Ok(());
        }
        if let (false, Some(msg)) = (self.interrupted, &self.shard_message) {
            outln!("{msg}");
            return Ok(());
        }
        table(&self.report);
        if self.interrupted {
            outln!("INTERRUPTED (SIGINT or SIGTERM): the results above are cut short");
        }
        Ok(())
    }

    /// The report as the command's `--json` prints it (`"interrupted": true` added when cut
    /// short, the field exists only then).
    pub fn json_text(&self) -> Result<String> {
        let io = |e: serde_json::Error| crate::Error::Io(std::io::Error::other(e));
        if !self.interrupted {
            return serde_json::to_string_pretty(&self.report).map_err(io);
        }
        // Flattened, not through serde_json::Value: a Value holds f32 settings as f64 and
        // would print 0.1 as 0.10000000149011612.
        #[derive(serde::Serialize)]
        struct Interrupted<'a, R> {
            #[serde(flatten)]
            report: &'a R,
            interrupted: bool,
        }
        serde_json::to_string_pretty(&Interrupted {
            report: &self.report,
            interrupted: true,
        })
        .map_err(io)
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_interrupted_json_keeps_f32_settings_short() {
        #[derive(serde::Serialize)]
        struct Report {
            sigma: f32,
            n: u64,
        }
        let outcome = super::Outcome {
            report: Report { sigma: 0.1, n: 3 },
            interrupted: true,
            shard_message: None,
        };
        let text = outcome.json_text().unwrap();
        assert!(text.contains("\"sigma\": 0.1,"), "{text}");
        assert!(text.contains("\"interrupted\": true"), "{text}");
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert_eq!(v["n"], 3);
    }
}
