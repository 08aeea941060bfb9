//! `spark-rover experiment …`: the chapter's experiments.

use clap::Subcommand;

use crate::error::Result;

pub mod args;
pub mod finish;
pub mod representation;
pub mod robustness;
pub mod spark;
pub mod spark_args;

pub use args::{OutputArgs, SeedArgs, SeedPlan, MAX_SEEDS};
pub use finish::Outcome;
pub use representation::RepresentationArgs;
pub use spark_args::SparkArgs;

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
        // The robustness table replaces Table 7.3 (the same arguments, another report).
        ExperimentCommand::Spark(args) if args.noise_sweep => robustness::run(*args),
        ExperimentCommand::Spark(args) => spark::run(*args),
    }
}
