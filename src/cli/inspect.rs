//! `spark-rover inspect FILE.mcap [--json]`: what a recording holds (see [`crate::record::inspect`]).

use std::path::PathBuf;

use clap::Args;

use crate::error::Result;
use crate::record::inspect::inspect;

/// Arguments of `inspect`.
#[derive(Debug, Args)]
#[command(after_help = "\
Examples:
  spark-rover run --arena arenas/spark-testing.ron --controller basic --targets 10 \\
      --record recordings/basic.mcap
  spark-rover inspect recordings/basic.mcap
  spark-rover inspect recordings/basic.mcap --json")]
pub struct InspectArgs {
    /// The MCAP recording to read.
    pub file: PathBuf,
    /// Print one JSON document instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Runs `inspect`.
pub fn run(args: InspectArgs) -> Result<()> {
    let report = inspect(&args.file)?;
    if args.json {
        super::print_json(&report)
    } else {
        print!("{report}");
        Ok(())
    }
}
