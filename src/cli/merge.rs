//! `spark-rover merge FILES…`: the report of a sharded sweep from its shards' JSON lines, with
//! the same statistics as the unsharded run.

use std::path::PathBuf;

use clap::Args;

use super::experiment::{representation, spark};
use crate::error::Result;
use crate::experiment::shards::{self, Merged};

/// Arguments of `spark-rover merge`.
#[derive(Debug, Args)]
#[command(after_help = "\
Example (a Slurm array of 4 shards over 32 seeds, then one merge):
  #SBATCH --array=1-4
  spark-rover experiment spark --seeds 32 --shard ${SLURM_ARRAY_TASK_ID}/4 \\
      --shard-out shard-${SLURM_ARRAY_TASK_ID}.jsonl
  # after the array:
  spark-rover merge shard-*.jsonl --json > table73.json")]
pub struct MergeArgs {
    /// JSON-lines files written by `experiment … --shard I/N --shard-out FILE`.
    #[arg(required = true, value_name = "FILES")]
    pub files: Vec<PathBuf>,
    /// Print one JSON document (as the experiment's --json) instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Merge an incomplete set of shards (each line records its I/N): the missing shards are
    /// named on stderr. Without it an incomplete set is an error.
    #[arg(long)]
    pub allow_partial: bool,
}

/// Merge the shards.
pub fn run(args: MergeArgs) -> Result<()> {
    let set = shards::check(&args.files, args.allow_partial)?;
    if let Some(why) = &set.incomplete {
        eprintln!("spark-rover: --allow-partial: {why}");
    }
    match shards::merge(&args.files, &set)? {
        Merged::Spark(report) => {
            if args.json {
                return super::print_json(&report);
            }
            spark::print_report(&report);
        }
        Merged::Representation(report) => {
            if args.json {
                return super::print_json(&report);
            }
            representation::print_report(&report);
        }
    }
    Ok(())
}
