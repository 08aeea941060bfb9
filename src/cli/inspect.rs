//! `spark-rover inspect FILE.mcap [--json]`: what a recording holds (see [`crate::record::read`]).

use std::path::PathBuf;

use clap::Args;

use crate::error::Result;
use crate::record::read::inspect;

/// Arguments of `inspect`.
#[derive(Debug, Args)]
#[command(after_help = "\
Examples:
  spark-rover run --arena arenas/spark-testing.ron --controller basic --targets 10 \\
      --record recordings/basic.mcap
  spark-rover inspect recordings/basic.mcap
  spark-rover inspect recordings/basic.mcap --json
  spark-rover inspect --recover recordings/.basic.mcap.a1B2c3.partial   # a killed run's

Checks: every record's length must fit in the file (a chunk may claim at most 256 MiB
uncompressed), and every CRC the file sets must match: each chunk's uncompressed CRC, the data
section's and the summary's. Exit codes: 0 ok; 2 when the file cannot be read or is not a sound
recording: not MCAP, truncated, a CRC mismatch (a damaged byte: the message names the chunk
or the section), a length that does not fit, a record that does not decode. --recover then
reads what is sound (exit 0 unless the file is not MCAP at all): it skips each damaged chunk
and lists it (SKIPPED lines; `skipped_chunks` in the JSON, with offset, bytes and reason) and
says what else is cut or damaged (RECOVERED; `recovered`).")]
pub struct InspectArgs {
    /// The MCAP recording to read.
    pub file: PathBuf,
    /// Print one JSON document instead of text.
    #[arg(long)]
    pub json: bool,
    /// Read what a truncated or damaged recording holds (a killed run's
    /// `.NAME.XXXXXX.partial`, a file cut by a full disk, a flipped byte): every message up to
    /// the first cut record, skipping (and listing) each chunk that fails its CRC.
    #[arg(long)]
    pub recover: bool,
}

/// Runs `inspect`.
pub fn run(args: InspectArgs) -> Result<()> {
    let report = if args.recover {
        crate::record::read::recover(&args.file)?
    } else {
        inspect(&args.file)?
    };
    if args.json {
        super::emit::print_json(&report)
    } else {
        out!("{report}");
        Ok(())
    }
}
