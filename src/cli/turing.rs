//! `spark-rover turing …`
use clap::Subcommand;
use crate::error::Result;
/// Turing subcommands.
#[derive(Debug, Subcommand)]
pub enum TuringCommand { Modes }
/// Run.
pub fn run(_c: TuringCommand) -> Result<()> { Ok(()) }
