//! `spark-rover merge FILES…`: the report of a sharded sweep from its shards' JSON lines, with
//! the same statistics as the unsharded run.

use std::path::PathBuf;

use clap::Args;

use super::experiment::{representation, spark};
use crate::error::{Error, Result};
use crate::experiment::sweep;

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
    let first = args
        .files
        .first()
        .ok_or_else(|| Error::InvalidParam("give at least one file".into()))?;
    let experiment = sweep::experiment_of(first)?;
    let (_, lines) = sweep::read_lines::<serde::de::IgnoredAny>(&args.files, &experiment)?;
    match (sweep::missing_shards(&lines), args.allow_partial) {
        (Ok(missing), _) if missing.is_empty() => {}
        (Ok(missing), allow) => {
            let n = lines.first().and_then(|l| l.shard).map_or(0, |s| s.count);
            let named = missing
                .iter()
                .map(|i| format!("{i}/{n}"))
                .collect::<Vec<_>>()
                .join(", ");
            if !allow {
                return Err(Error::InvalidParam(format!(
                    "incomplete set of shards: {named} missing (merge them too, or pass \
                     --allow-partial for the statistics of the shards given)"
                )));
            }
            eprintln!("spark-rover: --allow-partial: shards {named} missing; the statistics cover the others");
        }
        (Err(e), false) => return Err(e),
        (Err(e), true) => eprintln!("spark-rover: --allow-partial: {e}"),
    }
    match experiment.as_str() {
        spark::SHARD_EXPERIMENT => {
            let report = spark::merge(&args.files)?;
            if args.json {
                return super::print_json(&report);
            }
            spark::print_report(&report);
        }
        representation::SHARD_EXPERIMENT => {
            let report = representation::merge(&args.files)?;
            if args.json {
                return super::print_json(&report);
            }
            representation::print_report(&report);
        }
        other => {
            return Err(Error::InvalidParam(format!(
                "{}: unknown experiment {other:?}",
                first.display()
            )))
        }
    }
    Ok(())
}
