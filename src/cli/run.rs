//! `spark-rover run`: one headless episode of a controller in an arena (§7.7.3).

use std::path::PathBuf;

use clap::Args;
use serde::Serialize;

use crate::control::{
    controller_with, BrainOptions, Episode, EpisodeLimits, Observers, TraceWriter, CONTROLLERS,
};
use crate::error::{Error, Result};
use crate::record::{McapObserver, RecordOptions, RunMetadata};
use crate::sim::{Arena, World};

/// Arguments of `spark-rover run`.
#[derive(Debug, Args)]
#[command(group(clap::ArgGroup::new("streams").multiple(true).args(["record", "live"])))]
#[command(after_help = concat!("\
Examples:
  spark-rover run --arena arenas/spark-testing.ron --controller basic --targets 10
  spark-rover run --arena arenas/spark-learning.ron --controller random --seed 7 \\
      --ticks 5000 --trace out.jsonl --json
  spark-rover run --arena arenas/spark-testing.ron --controller basic --targets 10 \\
      --record recordings/basic.mcap      # open in Foxglove, layout: spark-rover layout
  spark-rover run --arena arenas/spark-learning.ron --controller spark --ticks 100000 \\
      --live --speed 5                    # watch it learn: Foxglove → Open connection →
                                          # ws://127.0.0.1:8765 (assets/FOXGLOVE.md)
  spark-rover run --arena arenas/representation-unknown.ron --controller representation \\
      --load-brain brain.ron --frozen --context off   # a learned brain without its memory
  spark-rover run --arena arenas/spark-testing.ron --controller basic --targets 10 \\
      --sensor-noise 0.05 --actuation-noise 0.05      # noisy rays, slipping wheels

Without --ticks or --targets the episode runs 10000 ticks. With --targets the episode is capped
at 1000000 ticks. The trace has one JSON object per tick (pandas: read_json(path, lines=True)).
Exit codes: 0 ok, 1 failure while running, 2 bad input (arena, controller, paths).
", crate::output::policy_help!()))]
pub struct RunArgs {
    /// Arena file (RON), e.g. arenas/spark-testing.ron.
    #[arg(long, value_name = "FILE")]
    pub arena: PathBuf,
    /// Controller name: basic | random | representation | spark (a fresh, learning brain
    /// unless --load-brain).
    #[arg(long, value_name = "NAME", default_value = "basic")]
    pub controller: String,
    /// Seed of every random stream (targets, controller).
    #[arg(long, value_name = "S", default_value_t = 1)]
    pub seed: u64,
    /// Stop after N control ticks (N ≥ 1).
    #[arg(long, value_name = "N", conflicts_with = "targets",
          value_parser = clap::value_parser!(u64).range(1..))]
    pub ticks: Option<u64>,
    /// Stop after K targets are reached.
    #[arg(long, value_name = "K")]
    pub targets: Option<u64>,
    /// Write one JSON line per tick to this file.
    #[arg(long, value_name = "FILE.jsonl")]
    pub trace: Option<PathBuf>,
    /// Record the episode to this MCAP file, for replay in Foxglove (assets/FOXGLOVE.md).
    #[arg(long, value_name = "FILE.mcap")]
    pub record: Option<PathBuf>,
    /// Record (and stream, with --live) the per-tick topics every K ticks only (events are
    /// always recorded).
    #[arg(long, value_name = "K", default_value_t = 1, requires = "streams")]
    pub record_every: u64,
    #[command(flatten)]
    pub live: super::live::LiveArgs,
    /// Replace existing output files (--record, --trace, --save-brain).
    #[arg(long)]
    pub force: bool,
    /// Print the summary as JSON.
    #[arg(long)]
    pub json: bool,
    /// representation | spark: start from this learned brain (RON, e.g. from `experiment …
    /// --save-brain`) instead of a newborn one.
    #[arg(long, value_name = "FILE.ron")]
    pub load_brain: Option<PathBuf>,
    /// representation | spark: write the brain (RON) after the episode.
    #[arg(long, value_name = "FILE.ron")]
    pub save_brain: Option<PathBuf>,
    /// representation | spark: no exploration, no learning (the test phases).
    #[arg(long)]
    pub frozen: bool,
    /// representation only: the contextual layer (memory block, §7.3.5) on or off [default: as
    /// the brain's parameters say: on for a newborn brain and for brains that `experiment
    /// representation --save-brain` writes].
    #[arg(long, value_name = "on|off", conflicts_with = "no_context")]
    pub context: Option<OnOff>,
    /// representation only: switch the contextual layer (memory block, §7.3.5) off.
    #[arg(long)]
    pub no_context: bool,
    /// basic | random | spark: the basic behaviours to modulate, comma-separated, from
    /// optomotor, avoidance, phonotaxis, wander, anti-phonotaxis [default: the first three;
    /// with --load-brain the set the brain learned with, and another set is refused].
    #[arg(long, value_name = "LIST", value_parser = crate::behaviour::parse_behaviour_list)]
    pub behaviours: Option<crate::behaviour::BehaviourSet>,
    #[command(flatten)]
    pub noise: super::arena::NoiseArgs,
}

/// `--context on|off`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum OnOff {
    /// On.
    On,
    /// Off.
    Off,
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
    /// Present (true) only when SIGINT or SIGTERM stopped the episode: an uninterrupted run's
    /// JSON is unchanged.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    interrupted: bool,
}

/// `run` as one plan, validated before any file is touched: when the episode stops and how
/// its controller is built.
struct RunPlan {
    limits: EpisodeLimits,
    brain: BrainOptions,
}

impl RunPlan {
    fn new(args: &RunArgs) -> Result<Self> {
        let limits = match (args.ticks, args.targets) {
            (_, Some(0)) => return Err(Error::InvalidParam("--targets must be ≥ 1".into())),
            (Some(n), _) => EpisodeLimits::ticks(n),
            (None, Some(k)) => EpisodeLimits::targets(k),
            (None, None) => EpisodeLimits::ticks(10_000),
        };
        let learns = matches!(args.controller.as_str(), "representation" | "spark");
        if !learns && (args.load_brain.is_some() || args.save_brain.is_some() || args.frozen) {
            return Err(Error::InvalidParam(
                "--load-brain, --save-brain and --frozen need --controller representation or \
                 spark"
                    .into(),
            ));
        }
        // --no-context is --context off.
        let context = match (args.context, args.no_context) {
            (Some(c), _) => Some(c == OnOff::On),
            (None, true) => Some(false),
            (None, false) => None,
        };
        if args.behaviours.is_some() && args.controller == "representation" {
            return Err(Error::InvalidParam(
                "--behaviours needs --controller basic, random or spark".into(),
            ));
        }
        if context.is_some() && args.controller != "representation" {
            return Err(Error::InvalidParam(
                "--context and --no-context need --controller representation".into(),
            ));
        }
        if args.record_every == 0 {
            return Err(Error::InvalidParam("--record-every must be ≥ 1".into()));
        }
        Ok(Self {
            limits,
            brain: BrainOptions {
                load: args.load_brain.clone(),
                frozen: args.frozen,
                context,
                behaviours: args.behaviours.clone(),
            },
        })
    }
}

/// Run one episode.
pub fn run(args: RunArgs) -> Result<()> {
    let RunPlan { limits, brain } = RunPlan::new(&args)?;
    // Every output checked before any work (crate::output).
    crate::output::Outputs::new(args.force)
        .input(Some(&args.arena))
        .input(args.load_brain.as_deref())
        .file(args.trace.as_deref())
        .file(args.record.as_deref())
        .file(args.save_brain.as_deref())
        .check()?;
    let mut controller = controller_with(&args.controller, args.seed, &brain)?;
    let controller = controller.as_mut();
    // The live server binds now, before any work: a busy address fails here.
    let live = args.live.start(Some(1.0), controller.behaviours())?;
    debug_assert!(CONTROLLERS.contains(&controller.name()));
    let mut arena = Arena::load(&args.arena)?;
    args.noise.apply(&mut arena);
    let mut world = World::new(&arena, args.seed)?;
    // Open every output before the episode runs, so a bad path fails before any work.
    let mut trace = args
        .trace
        .as_deref()
        .map(|p| TraceWriter::create_with(p, args.force))
        .transpose()?;
    let mut recorder = match (&args.record, &live) {
        (None, None) => None,
        (path, live) => {
            let metadata = RunMetadata {
                arena: arena.name.clone(),
                controller: controller.name().to_string(),
                seed: args.seed,
                version: env!("CARGO_PKG_VERSION").to_string(),
                parameters: [
                    ("arena_file".to_string(), args.arena.display().to_string()),
                    ("max_ticks".to_string(), limits.max_ticks.to_string()),
                    (
                        "targets".to_string(),
                        limits
                            .targets
                            .map_or_else(|| "none".to_string(), |t| t.to_string()),
                    ),
                ]
                .into_iter()
                .collect(),
            };
            let options = RecordOptions {
                every_ticks: args.record_every,
                behaviours: controller.behaviours().cloned(),
                ..RecordOptions::default()
            };
            Some(McapObserver::open(
                path.as_deref().map(|p| (p, args.force)),
                live.as_ref(),
                &metadata,
                &arena,
                &world,
                options,
            )?)
        }
    };
    let mut bar = TickProgress::new(&limits, args.json);
    let mut observers = Observers::default();
    observers.0.push(&mut bar);
    if let Some(t) = trace.as_mut() {
        observers.0.push(t);
    }
    if let Some(r) = recorder.as_mut() {
        observers.0.push(r);
    }
    let summary = Episode::run(&mut world, controller, limits, &mut observers);
    drop(observers);
    if let Some(server) = &live {
        // The end of the run, or Ctrl-C: close the clients' connections.
        server.shutdown();
    }
    let summary = summary?;
    bar.0.finish_and_clear();
    let name = controller.name().to_string();
    if let Some(path) = &args.save_brain {
        // Only the learning controllers take --save-brain (RunPlan::new), and they have one.
        super::emit::save_brain(path, args.force, summary.interrupted, |p, f| {
            controller.save_brain(p, f).unwrap_or(Ok(()))
        })?;
    }
    let recorded = recorder.as_ref().and_then(|r| r.summary());
    if let Some(r) = recorded {
        if !args.json {
            outln!(
                "recorded {} ticks, {} messages, {} bytes to {}",
                r.ticks,
                r.messages,
                r.bytes,
                r.path.display()
            );
        }
    }
    if summary.interrupted && !args.json {
        outln!("interrupted (SIGINT or SIGTERM): the summary covers the ticks run so far");
    }
    if args.json {
        return super::emit::print_json(&RunSummary {
            arena: &arena.name,
            controller: &name,
            seed: args.seed,
            ticks: summary.ticks,
            targets_found: summary.targets_found,
            collisions: summary.collisions,
            actions_per_target: summary.actions_per_target,
            collisions_per_target: summary.collisions_per_target,
            interrupted: summary.interrupted,
        });
    }
    let opt = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.1}"));
    outln!(
        "arena {} ({}), controller {}, seed {}",
        arena.name,
        args.arena.display(),
        name,
        args.seed
    );
    outln!(
        "ticks {}  targets found {}  collisions {}",
        summary.ticks,
        summary.targets_found,
        summary.collisions
    );
    outln!(
        "mean actions per target {}  mean collisions per target {}",
        opt(summary.actions_per_target),
        opt(summary.collisions_per_target)
    );
    if !summary.per_target.is_empty() {
        const SHOWN: usize = 10;
        // A target that reappears elsewhere (the SPARK learning arena) keeps its number: the
        // list then counts the finds instead of repeating "#1".
        let numbered = summary.per_target.len() < 2
            || summary
                .per_target
                .iter()
                .any(|t| t.number != summary.per_target[0].number);
        let mut list: Vec<String> = summary
            .per_target
            .iter()
            .enumerate()
            .take(SHOWN)
            .map(|(k, t)| {
                let plural = |n: u64, one: &str, many: &str| {
                    format!("{n} {}", if n == 1 { one } else { many })
                };
                format!(
                    "{}: {}, {}",
                    if numbered {
                        format!("#{}", t.number)
                    } else {
                        format!("find {}", k + 1)
                    },
                    plural(t.actions, "action", "actions"),
                    plural(t.collisions, "collision", "collisions")
                )
            })
            .collect();
        if summary.per_target.len() > SHOWN {
            list.push(format!("… {} more", summary.per_target.len() - SHOWN));
        }
        outln!("per target: {}", list.join("; "));
    }
    if summary.hit_tick_cap {
        outln!(
            "stopped by the tick cap before {} targets",
            limits.targets.unwrap_or(0)
        );
    }
    Ok(())
}

/// A progress bar of ticks (and targets) on a terminal, never with `--json`.
struct TickProgress(indicatif::ProgressBar);

impl TickProgress {
    fn new(limits: &EpisodeLimits, json: bool) -> Self {
        use std::io::IsTerminal;
        if json || !std::io::stderr().is_terminal() {
            return Self(indicatif::ProgressBar::hidden());
        }
        let bar = indicatif::ProgressBar::new(limits.max_ticks);
        if let Ok(style) = indicatif::ProgressStyle::with_template(
            "{elapsed_precise} [{bar:30}] {pos}/{len} ticks {msg}",
        ) {
            bar.set_style(style.progress_chars("=> "));
        }
        Self(bar)
    }
}

impl crate::control::EpisodeObserver for TickProgress {
    fn on_tick(&mut self, world: &World, _record: &crate::control::TickRecord<'_>) -> Result<()> {
        if world.tick().is_multiple_of(1000) {
            self.0.set_position(world.tick());
            self.0
                .set_message(format!("{} targets", world.targets_found()));
        }
        Ok(())
    }
}
