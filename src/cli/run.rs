//! `spark-rover run`: one headless episode of a controller in an arena (issue 3; §7.7.3).

use std::path::PathBuf;

use clap::Args;
use serde::Serialize;

use crate::control::{
    controller_by_name, Controller, Episode, EpisodeLimits, ReprMode, RepresentationBrain,
    RepresentationController, TraceWriter, CONTROLLERS,
};
use crate::error::{Error, Result};
use crate::sim::{Arena, World};

/// Arguments of `spark-rover run`.
#[derive(Debug, Args)]
#[command(after_help = "\
Examples:
  spark-rover run --arena arenas/spark-testing.ron --controller basic --targets 10
  spark-rover run --arena arenas/spark-learning.ron --controller random --seed 7 \\
      --ticks 5000 --trace out.jsonl --json

Without --ticks or --targets the episode runs 10000 ticks. With --targets the episode is capped
at 1000000 ticks. The trace has one JSON object per tick (pandas: read_json(path, lines=True)).
Exit codes: 0 ok, 1 failure while running, 2 bad input (arena, controller, paths).")]
pub struct RunArgs {
    /// Arena file (RON), e.g. arenas/spark-testing.ron.
    #[arg(long, value_name = "FILE")]
    pub arena: PathBuf,
    /// Controller name: basic | random | representation.
    #[arg(long, value_name = "NAME", default_value = "basic")]
    pub controller: String,
    /// Seed of every random stream (targets, controller).
    #[arg(long, value_name = "S", default_value_t = 0)]
    pub seed: u64,
    /// Stop after N control ticks.
    #[arg(long, value_name = "N", conflicts_with = "targets")]
    pub ticks: Option<u64>,
    /// Stop after K targets are reached.
    #[arg(long, value_name = "K")]
    pub targets: Option<u64>,
    /// Write one JSON line per tick to this file.
    #[arg(long, value_name = "FILE.jsonl")]
    pub trace: Option<PathBuf>,
    /// Print the summary as JSON.
    #[arg(long)]
    pub json: bool,
    /// `representation` only: start from this learned brain (RON) instead of a newborn one.
    #[arg(long, value_name = "FILE.ron")]
    pub load_brain: Option<PathBuf>,
    /// `representation` only: write the brain (RON) after the episode.
    #[arg(long, value_name = "FILE.ron")]
    pub save_brain: Option<PathBuf>,
    /// `representation` only: no exploration, no learning (the test phases of §7.4).
    #[arg(long)]
    pub frozen: bool,
    /// `representation` only: switch the contextual layer (memory block, §7.3.5) off.
    #[arg(long)]
    pub no_context: bool,
}

/// The `--json` summary.
#[derive(Debug, Serialize)]
struct RunSummary<'a> {
    arena: &'a str,
    controller: &'a str,
    seed: u64,
    ticks: u64,
    targets_found: u64,
    collisions: u64,
    actions_per_target: Option<f64>,
    collisions_per_target: Option<f64>,
}

/// Run one episode.
pub fn run(args: RunArgs) -> Result<()> {
    let limits = match (args.ticks, args.targets) {
        (_, Some(0)) => return Err(Error::InvalidParam("--targets must be ≥ 1".into())),
        (Some(n), _) => EpisodeLimits::ticks(n),
        (None, Some(k)) => EpisodeLimits::targets(k),
        (None, None) => EpisodeLimits::ticks(10_000),
    };
    let repr_flags =
        args.load_brain.is_some() || args.save_brain.is_some() || args.frozen || args.no_context;
    if repr_flags && args.controller != "representation" {
        return Err(Error::InvalidParam(
            "--load-brain, --save-brain, --frozen and --no-context need --controller representation"
                .into(),
        ));
    }
    let mut repr: Option<RepresentationController> = None;
    let mut other: Option<Box<dyn Controller>> = None;
    if args.controller == "representation" {
        let brain = match &args.load_brain {
            Some(p) => RepresentationBrain::load(p)?,
            None => RepresentationBrain::new(Default::default()),
        };
        let mode = if args.frozen {
            ReprMode::Frozen
        } else {
            ReprMode::Learning
        };
        let mut c = RepresentationController::with_brain(brain, mode, args.seed)?;
        if args.no_context {
            c.set_context(false);
        }
        repr = Some(c);
    } else {
        other = Some(controller_by_name(&args.controller, args.seed)?);
    }
    let controller: &mut dyn Controller = match (&mut repr, &mut other) {
        (Some(c), _) => c,
        (None, Some(c)) => c.as_mut(),
        (None, None) => return Err(Error::InvalidParam("no controller".into())),
    };
    debug_assert!(CONTROLLERS.contains(&controller.name()));
    let arena = Arena::load(&args.arena)?;
    let mut world = World::new(&arena, args.seed)?;
    let summary = match &args.trace {
        Some(path) => {
            let mut trace = TraceWriter::create(path)?;
            Episode::run(&mut world, &mut *controller, limits, &mut trace)?
        }
        None => Episode::run(&mut world, &mut *controller, limits, &mut ())?,
    };
    let name = controller.name().to_string();
    if let Some(path) = &args.save_brain {
        if let Some(c) = &repr {
            c.brain().save(path)?;
        }
    }
    if args.json {
        return super::print_json(&RunSummary {
            arena: &arena.name,
            controller: &name,
            seed: args.seed,
            ticks: summary.ticks,
            targets_found: summary.targets_found,
            collisions: summary.collisions,
            actions_per_target: summary.actions_per_target,
            collisions_per_target: summary.collisions_per_target,
        });
    }
    let opt = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.1}"));
    println!(
        "arena {} ({}), controller {}, seed {}",
        arena.name,
        args.arena.display(),
        name,
        args.seed
    );
    println!(
        "ticks {}  targets found {}  collisions {}",
        summary.ticks, summary.targets_found, summary.collisions
    );
    println!(
        "mean actions per target {}  mean collisions per target {}",
        opt(summary.actions_per_target),
        opt(summary.collisions_per_target)
    );
    if !summary.per_target.is_empty() {
        const SHOWN: usize = 10;
        let mut list: Vec<String> = summary
            .per_target
            .iter()
            .take(SHOWN)
            .map(|t| {
                format!(
                    "#{}: {} actions, {} collisions",
                    t.number, t.actions, t.collisions
                )
            })
            .collect();
        if summary.per_target.len() > SHOWN {
            list.push(format!("… {} more", summary.per_target.len() - SHOWN));
        }
        println!("per target: {}", list.join("; "));
    }
    if summary.hit_tick_cap {
        println!(
            "stopped by the tick cap before {} targets",
            limits.targets.unwrap_or(0)
        );
    }
    Ok(())
}
