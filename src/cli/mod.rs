//! The `spark-rover` command line: one file per subcommand; `main.rs` only parses, dispatches
//! and maps errors to exit codes.

use clap::{Parser, Subcommand};

use crate::error::Result;

/// `println!` for the commands' results: a failed write to standard output (`> /dev/full`)
/// is kept and returned by [`dispatch`] as [`crate::Error::Stdout`] (exit 1) instead of
/// panicking; later writes are skipped. A closed pipe ends the process quietly (`main`
/// restores SIGPIPE's default).
macro_rules! outln {
    () => {
        $crate::cli::write_stdout(format_args!("\n"))
    };
    ($($arg:tt)*) => {
        $crate::cli::write_stdout(format_args!("{}\n", format_args!($($arg)*)))
    };
}

/// `print!` for the commands' results, as [`outln!`].
macro_rules! out {
    ($($arg:tt)*) => {
        $crate::cli::write_stdout(format_args!($($arg)*))
    };
}

pub mod arena;
pub mod arenas;
pub mod experiment;
pub mod inspect;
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
        Command::Arenas(args) => arenas::run(args),
        Command::Arena(cmd) => arena::run(cmd),
    };
    // The work's own error first; else whether everything it printed reached stdout.
    done.and_then(|()| stdout_result())
}

/// The first failed write to standard output since the start, if any (a closed pipe is not
/// one: it ends the output quietly).
static STDOUT_FAILED: std::sync::Mutex<Option<String>> = std::sync::Mutex::new(None);
static STDOUT_CLOSED: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Write `args` to standard output ([`outln!`], [`out!`]); after a failure nothing more is
/// written.
pub(crate) fn write_stdout(args: std::fmt::Arguments<'_>) {
    use std::io::Write;
    use std::sync::atomic::Ordering;
    if STDOUT_CLOSED.load(Ordering::SeqCst) {
        return;
    }
    let mut out = std::io::stdout().lock();
    if let Err(e) = out.write_fmt(args) {
        STDOUT_CLOSED.store(true, Ordering::SeqCst);
        if e.kind() != std::io::ErrorKind::BrokenPipe {
            if let Ok(mut failed) = STDOUT_FAILED.lock() {
                failed.get_or_insert_with(|| e.to_string());
            }
        }
    }
}

/// Flush standard output and say whether everything written reached it.
fn stdout_result() -> Result<()> {
    use std::io::Write;
    if !STDOUT_CLOSED.load(std::sync::atomic::Ordering::SeqCst) {
        if let Err(e) = std::io::stdout().lock().flush() {
            if e.kind() != std::io::ErrorKind::BrokenPipe {
                return Err(crate::Error::Stdout(e.to_string()));
            }
        }
    }
    match STDOUT_FAILED.lock().ok().and_then(|f| f.clone()) {
        Some(e) => Err(crate::Error::Stdout(e)),
        None => Ok(()),
    }
}

/// Draw one figure to `path` through a staging folder beside it ([`crate::output::Staged`]):
/// an existing file is replaced only if `force`, also one that appeared during the work.
pub(crate) fn write_figure(
    path: &std::path::Path,
    force: bool,
    draw: impl FnOnce(&std::path::Path) -> Result<()>,
) -> Result<()> {
    let name = path.file_name().ok_or_else(|| crate::Error::Unwritable {
        path: path.to_path_buf(),
        reason: "no file name".into(),
    })?;
    let staged = crate::output::Staged::new(&crate::output::parent_of(path), force)?;
    draw(&staged.path().join(name))?;
    staged.commit(&[])?;
    Ok(())
}

/// Save a learned brain to `path` (`save(path, force)`). After an interruption it goes beside
/// it instead, as `NAME.interrupted.EXT` or, when that exists (an input of this run, an
/// earlier interruption's brain), the first free `NAME.interrupted-N.EXT`
/// ([`crate::output::save_interrupted`]): a complete brain, and an input, is never replaced by
/// a part-trained one. Says which on stderr.
pub(crate) fn save_brain(
    path: &std::path::Path,
    force: bool,
    interrupted: bool,
    mut save: impl FnMut(&std::path::Path, bool) -> Result<()>,
) -> Result<()> {
    if !interrupted {
        return save(path, force);
    }
    let beside = crate::output::save_interrupted(path, save)?;
    let first = crate::output::interrupted_name(path);
    let taken = if beside == first {
        String::new()
    } else {
        format!(" ({} exists)", first.display())
    };
    eprintln!(
        "spark-rover: interrupted: the brain learned so far is saved as {}{taken}; {} is not written",
        beside.display(),
        path.display()
    );
    Ok(())
}

pub(crate) use crate::output::prepare_dir;

/// Print `value` as one JSON document on stdout.
pub(crate) fn print_json<T: serde::Serialize>(value: &T) -> Result<()> {
    let text = serde_json::to_string_pretty(value)
        .map_err(|e| crate::Error::Io(std::io::Error::other(e)))?;
    outln!("{text}");
    Ok(())
}
