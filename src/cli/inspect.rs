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
  spark-rover inspect recordings/basic.mcap --json
  spark-rover inspect --recover recordings/.basic.mcap.a1B2c3.partial   # a killed run's")]
pub struct InspectArgs {
    /// The MCAP recording to read.
    pub file: PathBuf,
    /// Print one JSON document instead of text.
    #[arg(long)]
    pub json: bool,
    /// Read what a truncated recording holds (a killed run's `.NAME.XXXXXX.partial`, a file
    /// cut by a full disk): every message up to the first cut record.
    #[arg(long)]
    pub recover: bool,
}

/// Runs `inspect`.
pub fn run(args: InspectArgs) -> Result<()> {
    let report = if args.recover {
        crate::record::inspect::recover(&args.file)?
    } else {
        inspect(&args.file)?
    };
    if args.json {
        super::print_json(&report)
    } else {
        out!("{report}");
        Ok(())
    }
}
