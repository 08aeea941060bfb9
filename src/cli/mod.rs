//! The `spark-rover` command line: one file per subcommand; `main.rs` only parses, dispatches
//! and maps errors to exit codes.

use clap::{Parser, Subcommand};

use crate::error::Result;

#[macro_use]
pub(crate) mod emit;
pub mod arena;
pub mod arenas;
pub mod experiment;
pub mod inspect;
pub mod layout;
pub mod live;
pub mod merge;
pub mod progress;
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
    after_help = concat!("\
Start here:
  spark-rover reproduce                 every result of the chapter → reproduction/REPORT.md
  spark-rover turing table              Table 7.1
  spark-rover run --arena arenas/spark-testing.ron --controller basic --targets 10
  spark-rover arenas                    the built-in arenas; `arenas show NAME` prints one
Each subcommand's --help has examples. Run, experiment and reproduce stop at the next tick
after SIGINT / SIGTERM and close their files, marked interrupted; a second signal exits at once.

", crate::error::exit_codes_help!())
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
    /// The built-in arenas: what each is for and which experiment uses it; `show NAME` prints
    /// one's RON to copy and edit.
    Arenas(arenas::ArenasArgs),
    /// Generated arenas: `arena generate --seed S --out FILE.ron` writes a seeded arena with
    /// every target reachable.
    #[command(subcommand)]
    Arena(arena::ArenaCommand),
    /// The viewer layout for the recordings and `--live` (`--viewer foxglove|lichtblick`, `--out FILE`).
    Layout(layout::LayoutArgs),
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
    let done = match cli.command {
        Command::Turing(cmd) => turing::run(cmd),
        Command::Inspect(args) => inspect::run(args),
        Command::Run(args) => run::run(args),
        Command::Experiment(cmd) => experiment::run(cmd),
        Command::Reproduce(args) => reproduce::run(args),
        Command::Merge(args) => merge::run(args),
        Command::Regress(args) => regress::run(args),
        Command::Arenas(args) => arenas::run(args, &<Cli as clap::CommandFactory>::command()),
        Command::Arena(cmd) => arena::run(cmd),
        Command::Layout(args) => layout::run(args),
    };
    // The work's own error first; else whether everything it printed reached stdout.
    done.and_then(|()| emit::stdout_result())
}
