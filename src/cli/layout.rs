//! `spark-rover layout`: the Foxglove layout for the recordings and the live stream, built into
//! the binary, so that an installed `spark-rover` gives it from any folder.

use std::path::PathBuf;

use clap::Args;

use crate::error::Result;

/// The layout shipped as `assets/foxglove-layout.json`.
pub const FOXGLOVE_LAYOUT: &str = include_str!("../../assets/foxglove-layout.json");

/// Arguments of `spark-rover layout`.
#[derive(Debug, Args)]
#[command(after_help = "\
Examples:
  spark-rover layout > spark-rover-layout.json
  spark-rover layout --out spark-rover-layout.json

Import it in Foxglove: Layouts → Import from file (assets/FOXGLOVE.md says what each panel
shows). Exit codes: 0 ok; 2 bad input (--out exists without --force, an unwritable folder).")]
pub struct LayoutArgs {
    /// Write the layout to this file (under the output rules) instead of standard output.
    #[arg(long, value_name = "FILE.json")]
    pub out: Option<PathBuf>,
    /// Replace --out if it exists.
    #[arg(long, requires = "out")]
    pub force: bool,
}

/// Runs `layout`.
pub fn run(args: LayoutArgs) -> Result<()> {
    match &args.out {
        None => {
            out!("{FOXGLOVE_LAYOUT}");
            Ok(())
        }
        Some(path) => {
            crate::output::Outputs::new(args.force)
                .file(Some(path))
                .check()?;
            crate::output::write_atomic(path, args.force, FOXGLOVE_LAYOUT.as_bytes())?;
            eprintln!("wrote the Foxglove layout to {}", path.display());
            Ok(())
        }
    }
}
