//! `spark-rover turing …`
use crate::error::Result;
use clap::Subcommand;
/// Turing subcommands.
#[derive(Debug, Subcommand)]
pub enum TuringCommand {
    Modes,
}
/// Run.
pub fn run(_c: TuringCommand) -> Result<()> {
    Ok(())
}
