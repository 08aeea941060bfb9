//! `spark-rover merge FILES…`: the statistics of a sharded sweep from its shards' JSON lines.

use std::path::PathBuf;

use clap::Args;

use crate::error::{Error, Result};
use crate::experiment::sweep;

/// Arguments of `spark-rover merge`.
#[derive(Debug, Args)]
#[command(after_help = "\
Example (a Slurm array of 4 shards, then one merge):
  spark-rover experiment spark --seeds 32 --shard ${SLURM_ARRAY_TASK_ID}/4 --out shard-${SLURM_ARRAY_TASK_ID}
  spark-rover merge shard-*/seeds.jsonl --json")]
pub struct MergeArgs {
    /// JSON-lines files written by `--shard I/N` runs.
    #[arg(required = true, value_name = "FILES")]
    pub files: Vec<PathBuf>,
    /// Print one JSON document instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// Merge the shards.
pub fn run(args: MergeArgs) -> Result<()> {
    if args.files.is_empty() {
        return Err(Error::InvalidParam("give at least one file".into()));
    }
    let stats = sweep::merge(&args.files)?;
    if args.json {
        return super::print_json(&stats);
    }
    println!(
        "{} ({}) over {} seeds: {:?}",
        stats.experiment,
        stats.config,
        stats.seeds.len(),
        stats.seeds
    );
    for (k, m) in &stats.metrics {
        println!("  {k:<40} {m:.3}");
    }
    Ok(())
}
