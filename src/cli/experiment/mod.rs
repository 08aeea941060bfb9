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

/// What an experiment's `execute` produced, before anything is printed.
#[derive(Debug)]
pub struct Outcome<R> {
    /// The report (cut short when `interrupted`).
    pub report: R,
    /// Whether SIGINT or SIGTERM stopped the run (figures and shard lines were then not
    /// written).
    pub interrupted: bool,
    /// With `--shard-out`: the line saying what was written.
    pub shard_message: Option<String>,
}

impl<R: serde::Serialize> Outcome<R> {
    /// Print it as the command does: a table, or with `json` the report as JSON (with
    /// `"interrupted": true` when cut short); a shard run without `json` prints only its line.
    pub fn print(&self, json: bool, table: fn(&R)) -> Result<()> {
        if json {
            println!("{}", self.json_text()?);
            return Ok(());
        }
        if let (false, Some(msg)) = (self.interrupted, &self.shard_message) {
            println!("{msg}");
            return Ok(());
        }
        table(&self.report);
        if self.interrupted {
            println!("INTERRUPTED (SIGINT or SIGTERM): the results above are cut short");
        }
        Ok(())
    }

    /// The report as the command's `--json` prints it (`"interrupted": true` added when cut
    /// short, the field exists only then).
    pub fn json_text(&self) -> Result<String> {
        let io = |e: serde_json::Error| crate::Error::Io(std::io::Error::other(e));
        if !self.interrupted {
            return serde_json::to_string_pretty(&self.report).map_err(io);
        }
        let mut value = serde_json::to_value(&self.report).map_err(io)?;
        if let Some(map) = value.as_object_mut() {
            map.insert("interrupted".into(), serde_json::Value::Bool(true));
        }
        serde_json::to_string_pretty(&value).map_err(io)
    }
}
