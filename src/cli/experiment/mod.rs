//! `spark-rover experiment …`: the chapter's experiments.

use clap::Subcommand;

use crate::error::Result;

pub mod representation;
pub mod spark;

pub use representation::RepresentationArgs;
pub use spark::SparkArgs;

/// The experiments.
#[derive(Debug, Subcommand)]
pub enum ExperimentCommand {
    /// Table 7.2 (§7.4): learning, test in the same arena, test in an unknown arena.
    Representation(Box<RepresentationArgs>),
    /// Table 7.3 (§7.7): fixed, random and learned modulation of the basic behaviours.
    Spark(Box<SparkArgs>),
}

/// Run an experiment.
pub fn run(cmd: ExperimentCommand) -> Result<()> {
    match cmd {
        ExperimentCommand::Representation(args) => representation::run(*args),
        ExperimentCommand::Spark(args) => spark::run(*args),
    }
}
