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
A merge proves its seeds complete and from one sweep, or refuses (exit 2, naming the missing
seeds, shards and files): each line records its shard I/N and the sweep's seeds, each file must
hold one shard, all files the same sweep and settings, every seed of every shard once and no
other. Files of at most 1 GiB (lines of at most 64 MiB), regular files only.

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
    /// Merge an incomplete set of shards: the missing seeds and shards are named on stderr,
    /// after the table, and in the JSON's "incomplete" (files written before the lines
    /// recorded their sweep's seeds can be merged only so). Without it an incomplete set is an
    /// error.
    #[arg(long)]
    pub allow_partial: bool,
}

/// Merge the shards.
pub fn run(args: MergeArgs) -> Result<()> {
    let (merged, coverage) = shards::merge(&args.files, args.allow_partial)?;
    let incomplete = coverage.incomplete();
    if let Some(why) = &incomplete {
        eprintln!("spark-rover: --allow-partial: {why}; the statistics cover the seeds given");
    }
    if args.json {
        let Some(why) = incomplete else {
            return match &merged {
                Merged::Spark(report) => super::emit::print_json(report),
                Merged::Representation(report) => super::emit::print_json(report),
            };
        };
        let text = match &merged {
            Merged::Spark(report) => serde_json::to_string(report),
            Merged::Representation(report) => serde_json::to_string(report),
        };
        // Through the text, not serde_json::to_value, which widens f32 fields (0.1 →
        // 0.10000000149011612).
        let io = |e: serde_json::Error| crate::Error::Io(std::io::Error::other(e));
        let mut value: serde_json::Value = serde_json::from_str(&text.map_err(io)?).map_err(io)?;
        let mut what = serde_json::to_value(&coverage).map_err(io)?;
        if let (Some(map), Some(w)) = (value.as_object_mut(), what.as_object_mut()) {
            w.insert("reason".into(), why.into());
            map.insert("incomplete".into(), what);
        }
        return super::emit::print_json(&value);
    }
    match &merged {
        Merged::Spark(report) => spark::print_report(report),
        Merged::Representation(report) => representation::print_report(report),
    }
    if let Some(why) = incomplete {
        println!("INCOMPLETE (--allow-partial): {why}");
    }
    Ok(())
}
