//! `spark-rover regress`: collision regressions on the user's own arenas, controllers and
//! brains.

use std::path::{Path, PathBuf};

use clap::{Args, Subcommand};

use crate::error::{Error, Result};
use crate::experiment::regress::{compute, differences, relative_to, Golden, RegressSpec};
use crate::experiment::suite::{bless_suite, check_suite};

/// Arguments of `spark-rover regress`.
#[derive(Debug, Args)]
#[command(
    args_conflicts_with_subcommands = true,
    subcommand_negates_reqs = true,
    after_help = "\
Examples:
  # a suite (RON: arenas, controllers with brains or params, seeds, limits; docs/usage.md)
  spark-rover regress bless --suite my-suite.ron    # writes my-suite.golden.json
  spark-rover regress check --suite my-suite.ron    # exit 0 \"N episodes match\", 1 a diff table
  # the same from the command line, one golden file holding the settings:
  # bless: run basic and random on two arenas for seeds 1-3 and keep the counts
  spark-rover regress --golden my-collisions.json --bless \\
      --arena arenas/spark-testing.ron --arena my-arena.ron \\
      --controller basic --controller random --seeds 1-3 --targets 10
  # check later (same settings, read from the file): exit 0 if every count is the same
  spark-rover regress --golden my-collisions.json

The golden file (JSON) holds the settings (arena and brain paths relative to its folder) and,
per arena/controller/seed, the ticks, targets reached, collisions (actions in contact) and
contact starts. Blessing is the explicit overwrite: `bless` and `--bless` replace an existing
golden file without --force (that is what they are for; keep the golden file under version
control to see what changed). It is written under a temporary name and renamed when complete.
Exit codes: 0 the counts agree (or blessed), 1 they differ (each difference is printed) or a
write failed, 2 bad input (a bad suite names its file and field)."
)]
pub struct RegressArgs {
    /// bless | check a suite file.
    #[command(subcommand)]
    pub suite: Option<SuiteCommand>,
    /// The golden file to check against, or to write with --bless.
    #[arg(long, value_name = "FILE.json", required = true)]
    pub golden: Option<PathBuf>,
    /// Run the settings given here and write their counts to --golden (replacing it).
    #[arg(long)]
    pub bless: bool,
    /// With --bless: an arena file (repeat for several).
    #[arg(long = "arena", value_name = "FILE.ron", requires = "bless")]
    pub arenas: Vec<PathBuf>,
    /// With --bless: a controller, basic | random | spark | representation (repeat for several).
    #[arg(long = "controller", value_name = "NAME", requires = "bless")]
    pub controllers: Vec<String>,
    /// With --bless: the seeds, as A-B or a comma list [default: 1-3].
    #[arg(long, value_name = "LIST", requires = "bless")]
    pub seeds: Option<String>,
    /// With --bless: stop each episode after this many targets [default: 10].
    #[arg(long, value_name = "K", requires = "bless")]
    pub targets: Option<u64>,
    /// With --bless: … or after this many ticks [default: 50000].
    #[arg(long, value_name = "N", requires = "bless")]
    pub max_ticks: Option<u64>,
    /// With --bless: the `spark` controller runs this brain (RON), frozen.
    #[arg(long, value_name = "FILE.ron", requires = "bless")]
    pub spark_brain: Option<PathBuf>,
    /// Print the result as JSON.
    #[arg(long)]
    pub json: bool,
}

/// `regress bless|check --suite FILE.ron`.
#[derive(Debug, Subcommand)]
pub enum SuiteCommand {
    /// Run every episode of a suite and write their counts to its golden file (replacing it:
    /// blessing is the explicit overwrite, no --force needed).
    #[command(
        after_help = "Blessing is the explicit overwrite: an existing golden file is \
replaced, without --force. Keep it under version control to see what a bless changed."
    )]
    Bless(SuiteArgs),
    /// Run every episode of a suite again, in parallel, and compare with its golden file:
    /// exit 0 and "N episodes match", or a table of the changed counts and exit 1.
    Check(SuiteArgs),
}

/// Arguments of `regress bless` and `regress check`.
#[derive(Debug, Args)]
pub struct SuiteArgs {
    /// The suite file (RON).
    #[arg(long, value_name = "FILE.ron")]
    pub suite: PathBuf,
    /// Print the result as JSON (for CI).
    #[arg(long)]
    pub json: bool,
}

/// Run `regress bless|check`.
fn run_suite(cmd: SuiteCommand) -> Result<()> {
    match cmd {
        SuiteCommand::Bless(args) => {
            let blessed = bless_suite(&args.suite)?;
            if args.json {
                return crate::cli::emit::print_json(&blessed);
            }
            outln!(
                "blessed {} episodes of {} into {}",
                blessed.episodes,
                args.suite.display(),
                blessed.golden.display()
            );
            Ok(())
        }
        SuiteCommand::Check(args) => {
            let check = check_suite(&args.suite)?;
            if args.json {
                crate::cli::emit::print_json(&check)?;
            } else {
                outln!("{check}");
            }
            if check.passed() {
                Ok(())
            } else {
                Err(Error::Regression(check.summary()))
            }
        }
    }
}

/// Seeds from `A-B` or `a,b,c`.
fn parse_seeds(text: &str) -> Result<Vec<u64>> {
    let bad = || Error::InvalidParam(format!("--seeds {text:?}: expected A-B or a,b,c"));
    if let Some((a, b)) = text.split_once('-') {
        let (a, b): (u64, u64) = (
            a.trim().parse().map_err(|_| bad())?,
            b.trim().parse().map_err(|_| bad())?,
        );
        if a > b || b - a >= 100_000 {
            return Err(bad());
        }
        return Ok((a..=b).collect());
    }
    text.split(',')
        .map(|s| s.trim().parse().map_err(|_| bad()))
        .collect()
}

fn folder_of(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// Run the command.
pub fn run(args: RegressArgs) -> Result<()> {
    if let Some(cmd) = args.suite {
        return run_suite(cmd);
    }
    let golden_path = args.golden.clone().ok_or_else(|| {
        Error::InvalidParam("regress: give --golden, or bless|check --suite".into())
    })?;
    let base = folder_of(&golden_path);
    if args.bless {
        if args.arenas.is_empty() {
            return Err(Error::InvalidParam(
                "regress --bless: give at least one --arena".into(),
            ));
        }
        let controllers = if args.controllers.is_empty() {
            vec!["basic".to_string()]
        } else {
            args.controllers.clone()
        };
        crate::cli::emit::prepare_dir(&base)?;
        // The output policy (crate::output): --bless means replacing the golden file, so an
        // existing one is no refusal, but it may not be one of the inputs.
        let mut outputs = crate::output::Outputs::new(true)
            .input(args.spark_brain.as_deref())
            .file(Some(&golden_path));
        for a in &args.arenas {
            outputs = outputs.input(Some(a));
        }
        outputs.check()?;
        let spec = RegressSpec {
            arenas: args.arenas.iter().map(|a| relative_to(&base, a)).collect(),
            controllers,
            seeds: parse_seeds(args.seeds.as_deref().unwrap_or("1-3"))?,
            targets: args.targets.unwrap_or(10),
            max_ticks: args.max_ticks.unwrap_or(50_000),
            spark_brain: args.spark_brain.as_ref().map(|b| relative_to(&base, b)),
        };
        let counts = compute(&spec, &base)?;
        let golden = Golden { spec, counts };
        let text = serde_json::to_string_pretty(&golden)
            .map_err(|e| Error::Io(std::io::Error::other(e)))?;
        crate::output::write_atomic(&golden_path, true, (text + "\n").as_bytes())?;
        if args.json {
            return crate::cli::emit::print_json(&golden);
        }
        outln!(
            "blessed {} episodes into {}",
            golden.counts.len(),
            golden_path.display()
        );
        return Ok(());
    }
    let text = crate::input::read_text(&golden_path).map_err(|source| Error::Unreadable {
        path: golden_path.clone(),
        source,
    })?;
    let golden: Golden = serde_json::from_str(&text).map_err(|e| {
        Error::InvalidParam(format!(
            "{}: not a regress golden file: {e}",
            golden_path.display()
        ))
    })?;
    let now = compute(&golden.spec, &base)?;
    let diffs = differences(&golden.counts, &now);
    if args.json {
        crate::cli::emit::print_json(&serde_json::json!({
            "golden": golden_path,
            "episodes": now.len(),
            "differences": diffs,
        }))?;
    } else if diffs.is_empty() {
        outln!(
            "{}: all {} episodes agree",
            golden_path.display(),
            now.len()
        );
    } else {
        for d in &diffs {
            outln!("{d}");
        }
    }
    if diffs.is_empty() {
        Ok(())
    } else {
        Err(Error::Regression(format!(
            "{} of {} episodes differ from {}",
            diffs.len(),
            now.len().max(golden.counts.len()),
            golden_path.display()
        )))
    }
}
