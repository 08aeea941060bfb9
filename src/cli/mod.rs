//! The `spark-rover` command line: one file per subcommand; `main.rs` only parses, dispatches
//! and maps errors to exit codes.

use clap::{Parser, Subcommand};

use crate::error::Result;

pub mod experiment;
pub mod inspect;
pub mod live;
pub mod merge;
pub mod regress;
pub mod reproduce;
pub mod run;
pub mod turing;

/// spark-rover: action-oriented perception with Turing patterns (Arena, Lombardo, Patanè, ch. 7).
#[derive(Debug, Parser)]
#[command(
    name = "spark-rover",
    version,
    about,
    long_about = None,
    after_help = "\
Start here:
  spark-rover reproduce                 every result of the chapter → reproduction/REPORT.md
  spark-rover turing table              Table 7.1
  spark-rover run --arena arenas/spark-testing.ron --controller basic --targets 10
Each subcommand's --help has examples. Exit codes: 0 ok, 1 failure, 2 bad input, 130 / 143
after SIGINT / SIGTERM (run, experiment and reproduce stop at the next tick and close their
files, marked interrupted; a second signal exits at once)."
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// The RD-CNN's Turing analysis and pattern statistics (§7.2, Appendix I).
    #[command(subcommand)]
    Turing(turing::TuringCommand),
    /// What an MCAP recording holds: duration, topics, metadata, targets and collisions.
    Inspect(inspect::InspectArgs),
    /// Run one headless episode in an arena.
    Run(run::RunArgs),
    /// Every result of the chapter, with a side-by-side report (REPORT.md) and figures.
    Reproduce(reproduce::ReproduceArgs),
    /// Merge the JSON-lines results of sharded sweeps into their statistics.
    Merge(merge::MergeArgs),
    /// Collision regressions: bless the counts of fixed-seed episodes on your arenas, check later.
    Regress(regress::RegressArgs),
    /// The chapter's experiments (Tables 7.2 and 7.3).
    #[command(subcommand)]
    Experiment(experiment::ExperimentCommand),
}

/// Run the parsed command line.
pub fn dispatch(cli: Cli) -> Result<()> {
    if matches!(
        cli.command,
        Command::Run(_) | Command::Experiment(_) | Command::Reproduce(_)
    ) {
        // These poll the flag at every tick; the others keep the default (die at once).
        crate::interrupt::install()?;
    }
    match cli.command {
        Command::Turing(cmd) => turing::run(cmd),
        Command::Inspect(args) => inspect::run(args),
        Command::Run(args) => run::run(args),
        Command::Experiment(cmd) => experiment::run(cmd),
        Command::Reproduce(args) => reproduce::run(args),
        Command::Merge(args) => merge::run(args),
        Command::Regress(args) => regress::run(args),
    }
}

pub(crate) use crate::output::prepare_dir;

/// Print `value` as one JSON document on stdout.
pub(crate) fn print_json<T: serde::Serialize>(value: &T) -> Result<()> {
    let text = serde_json::to_string_pretty(value)
        .map_err(|e| crate::Error::Io(std::io::Error::other(e)))?;
    println!("{text}");
    Ok(())
}
