//! `spark-rover experiment spark`: the SPARK protocol and Table 7.3 (§7.7).

use std::path::PathBuf;

use clap::Args;

use crate::behaviour::BehaviourLimit;
use crate::control::{DrfUnit, SparkBrain};
use crate::error::Result;
use crate::experiment::chapter;
use crate::experiment::recording::RecordPlan;
use crate::experiment::shards;
use crate::experiment::spark::{
    run_seeds, CappedTarget, RandomReading, SparkArenas, SparkProtocolParams, SparkReport,
    StoppedBy,
};
use crate::perception::FailurePolicy;
use crate::sim::{Arena, CollisionCount, ContactResponse};

/// Seeds run without `--seed` or `--seeds`.
const DEFAULT_SEEDS: u64 = 1;

/// Arguments of `spark-rover experiment spark`.
#[derive(Debug, Args)]
#[command(after_help = concat!("\
Examples:
  spark-rover experiment spark --seed 1
  spark-rover experiment spark --seeds 8 --out figs/ --json > table73.json
  spark-rover experiment spark --seed 3 --save-brain brain.ron
  spark-rover experiment spark --seeds 8 --load-brain brain.ron --max-actions 0
  spark-rover experiment spark --seed 1 --record-dir recordings/
  spark-rover experiment spark --seed 1 --live --speed 20   # watch seed 1 learn in Foxglove

--seeds N runs seeds 1..=N (without --seed or --seeds: seed 1), in parallel; a progress bar
shows on a terminal (never with --json). --out writes fig_7_20_modulation.png,
fig_7_21_trajectories.png and test_curve.png (of the first seed, and of all seeds for the
curve). --save-brain writes the first seed's learned brain (RON); load it with
`spark-rover run --controller spark --load-brain FILE`.

--record-dir writes, per seed S, the learning run spark-learning-spark-seedS.mcap, each periodic
test of the learned brain spark-test-afterA-spark-seedS.mcap (after A actions) and the final
tests spark-test-{basic,random,spark}-seedS.mcap (fixed, random, learned).

", crate::output::policy_help!()))]
pub struct SparkArgs {
    #[command(flatten)]
    pub seeds: super::SeedArgs,
    /// Learning arena (Fig. 7.19a).
    #[arg(long, value_name = "FILE", default_value = "arenas/spark-learning.ron")]
    pub learning_arena: PathBuf,
    /// Testing arena (Fig. 7.19b).
    #[arg(long, value_name = "FILE", default_value = "arenas/spark-testing.ron")]
    pub testing_arena: PathBuf,
    /// Stop learning after this many targets (§7.7.2: 5000).
    #[arg(long, value_name = "K", default_value_t = SparkProtocolParams::default().max_targets)]
    pub max_targets: u64,
    /// Test every this many learning actions (§7.7.3: 30000).
    #[arg(long, value_name = "N", default_value_t = SparkProtocolParams::default().test_every_actions)]
    pub test_every: u64,
    /// η_a of (7.42), how fast a_q shrinks per emergence.
    #[arg(long, value_name = "ETA", default_value_t = SparkProtocolParams::default().spark.action.eta_a)]
    pub eta_a: f64,
    /// After DRF ≤ 0: keep (the weights; SPARK's default, see SparkParams) | replace (by a
    /// random modulation).
    #[arg(long, value_enum, value_name = "POLICY", hide_possible_values = true)]
    pub failure: Option<FailurePolicy>,
    /// The unit of DRF when the modulations learn (7.46's ρ = min(DRF − b_q, 1)): raw (the
    /// reward's own unit, SPARK's default, see SparkParams) | range (a fraction of RF's span,
    /// the earlier reading).
    #[arg(long, value_enum, value_name = "UNIT", hide_possible_values = true)]
    pub drf_unit: Option<DrfUnit>,
    /// The forward step of every action, px [default: 10, one rover diameter; 3 in the earlier
    /// readings].
    #[arg(long, value_name = "PX")]
    pub step: Option<f32>,
    /// What a step does at a wall or obstacle: stop (where it touches, no sliding; default) |
    /// slide (the solver slides the disc along it; the earlier reading).
    #[arg(long, value_enum, value_name = "RESPONSE", hide_possible_values = true)]
    pub contact: Option<ContactResponse>,
    /// What counts as a collision: actions-in-contact (default) | contact-starts (the earlier
    /// reading). Both are reported.
    #[arg(long, value_enum, value_name = "COUNT", hide_possible_values = true)]
    pub collisions: Option<CollisionCount>,
    /// How far each basic behaviour may propose to turn: turn-limit (the executed 45°; default)
    /// | own (avoidance and phonotaxis up to 90°; the earlier reading).
    #[arg(long, value_enum, value_name = "LIMIT", hide_possible_values = true)]
    pub behaviour_limit: Option<BehaviourLimit>,
    /// Table 7.3's random baseline: every-target (one modulation drawn per target; default) |
    /// every-action (redrawn before every action; the earlier reading) | untrained-brain (each
    /// pattern's first random draw, 7.15). docs/readings.md compares them.
    #[arg(long, value_enum, value_name = "READING", hide_possible_values = true)]
    pub random: Option<RandomReading>,
    /// A test target not found within the cap (1000 actions): move-on (count it, go to the next
    /// target; default) | end-test (count it, end the test; the earlier reading).
    #[arg(long, value_enum, value_name = "WHAT", hide_possible_values = true)]
    pub capped_target: Option<CappedTarget>,
    /// Restore every earlier reading of the SPARK task, as this project first ran it (3 px
    /// step, sliding contacts, collisions counted by contact starts, behaviours at their own
    /// limits, DRF in RF's span, the random modulation redrawn every action, a capped target
    /// ends the test at 2000 actions; docs/readings.md); the flags above override single
    /// readings.
    #[arg(long, alias = "issue5-readings")]
    pub earlier_readings: bool,
    /// c_F of (7.17): the front sensor's weight in r_F (the chapter prints no value; it says
    /// the obstacle terms weigh more than the target's, the front most: at 40 the front term
    /// matches the largest target term ≈ 9 px from an obstacle).
    #[arg(long, value_name = "C", default_value_t = SparkProtocolParams::default().spark.reward.c_front)]
    pub c_front: f64,
    /// c_L = c_R of (7.17): the side sensors' weight.
    #[arg(long, value_name = "C", default_value_t = SparkProtocolParams::default().spark.reward.c_side)]
    pub c_side: f64,
    /// Safety cap on the learning actions of each seed.
    #[arg(long, value_name = "N", default_value_t = SparkProtocolParams::default().max_learning_actions)]
    pub max_actions: u64,
    /// Write the figures into this folder.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Start every seed from this brain (RON) instead of a fresh one; with --max-actions 0
    /// this only tests it against the baselines.
    #[arg(long, value_name = "FILE.ron")]
    pub load_brain: Option<PathBuf>,
    /// Write the first seed's learned brain to this RON file.
    #[arg(long, value_name = "FILE.ron")]
    pub save_brain: Option<PathBuf>,
    /// Print the report as JSON (no progress bar).
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub output: super::OutputArgs,
}

/// Print a report as a table.
pub fn print_report(r: &SparkReport) {
    print_table(r)
}

/// Run the experiment and print its report (a table, or JSON with `--json`).
pub fn run(args: SparkArgs) -> Result<()> {
    let json = args.json;
    execute(args)?.print(json, print_table)
}

/// Run the experiment: every output it writes (figures, brain, shard lines, recordings), and
/// the report, not printed ([`super::Outcome::print`] prints it as `run` does,
/// [`super::Outcome::to_json`] gives its `--json`).
pub fn execute(args: SparkArgs) -> Result<super::Outcome<SparkReport>> {
    let seeds = args.seeds.resolve(DEFAULT_SEEDS)?;
    let mut params = SparkProtocolParams {
        max_targets: args.max_targets,
        test_every_actions: args.test_every,
        max_learning_actions: args.max_actions,
        ..SparkProtocolParams::default()
    };
    params.spark.reward.c_front = args.c_front;
    params.spark.reward.c_side = args.c_side;
    params.spark.action.eta_a = args.eta_a;
    if args.earlier_readings {
        params.apply_issue5_readings();
    }
    if let Some(f) = args.failure {
        params.spark.action.failure = f;
    }
    if let Some(u) = args.drf_unit {
        params.spark.drf_unit = u;
    }
    if let Some(step) = args.step {
        params.spark.behaviours.step_px = step;
    }
    if let Some(c) = args.contact {
        params.world.contact = c;
    }
    if let Some(c) = args.collisions {
        params.world.collisions = c;
    }
    if let Some(l) = args.behaviour_limit {
        params.spark.behaviours.limit = l;
    }
    if let Some(r) = args.random {
        params.random = r;
    }
    if let Some(c) = args.capped_target {
        params.capped_target = c;
    }
    params.validate()?;
    // Every output checked before any work (crate::output).
    let figure_paths = args
        .out
        .as_deref()
        .map(crate::plot::spark::FigurePaths::in_dir);
    crate::output::Outputs::new(args.output.force)
        .input(Some(&args.learning_arena))
        .input(Some(&args.testing_arena))
        .input(args.load_brain.as_deref())
        .file(args.save_brain.as_deref())
        .file(args.seeds.shard_out.as_deref())
        .file(figure_paths.as_ref().map(|p| p.modulation.as_path()))
        .file(figure_paths.as_ref().map(|p| p.trajectories.as_path()))
        .file(figure_paths.as_ref().map(|p| p.test_curve.as_path()))
        .dir(args.out.as_deref())
        .check()?;
    if let Some(dir) = &args.output.record_dir {
        let ours: Vec<String> = seeds.iter().map(|s| format!("-seed{s}.mcap")).collect();
        crate::output::check_dir(dir, args.output.force, |name| {
            name.starts_with("spark-") && ours.iter().any(|o| name.ends_with(o.as_str()))
        })?;
    }
    let initial = match &args.load_brain {
        Some(path) => Some(SparkBrain::load(path)?),
        None => None,
    };
    if let Some(dir) = &args.output.record_dir {
        crate::cli::prepare_dir(dir)?;
    }
    let live = args.output.live.start(None)?;
    let arenas = SparkArenas {
        record: RecordPlan::new(
            args.output.record_dir.clone(),
            args.output.record_every,
            live.clone(),
            &seeds,
        ),
        learning: Arena::load(&args.learning_arena)?,
        testing: Arena::load(&args.testing_arena)?,
    };
    let figures = match &args.out {
        Some(dir) => {
            crate::cli::prepare_dir(dir)?;
            let paths = crate::plot::spark::FigurePaths::in_dir(dir);
            paths.check()?;
            Some(paths)
        }
        None => None,
    };
    // A bar on a terminal, a line at least every 10 s on a pipe (crate::cli::progress).
    let bar = crate::cli::progress::Progress::counted(
        params.max_targets * seeds.len() as u64,
        "learning targets",
    );
    bar.set_message(format!("{} seed(s)", seeds.len()));
    let progress = || bar.inc(1);
    let report = run_seeds(&arenas, &params, initial.as_ref(), &seeds, &progress);
    // The end of the run, or Ctrl-C: close the live clients' connections.
    if let Some(server) = &live {
        server.shutdown();
    }
    let report = report?;
    bar.finish();
    let interrupted = crate::interrupt::interrupted();
    if let (Some(path), Some(brain)) = (
        &args.save_brain,
        report.per_seed.first().and_then(|r| r.brain.as_ref()),
    ) {
        crate::cli::save_brain(path, args.output.force, interrupted, |p, f| {
            brain.save(p, f)
        })?;
    }
    if interrupted {
        // Cut-short results are not written as if complete (a merge would take them).
        if figures.is_some() || args.seeds.shard_out.is_some() {
            eprintln!("spark-rover: interrupted: --out and --shard-out not written");
        }
        return Ok(super::Outcome {
            report,
            interrupted: true,
            shard_message: None,
        });
    }
    if let (Some(dir), Some(_)) = (&args.out, &figures) {
        // The three figures as one unit: staged, then moved onto their names together.
        let staged = crate::output::Staged::new(dir, args.output.force)?;
        let paths = crate::plot::spark::FigurePaths::in_dir(staged.path());
        crate::plot::spark::draw_all(&paths, &report, &arenas.testing)?;
        staged.commit(&[])?;
    }
    let mut shard_message = None;
    if let Some(path) = &args.seeds.shard_out {
        let n = shards::write_spark(
            path,
            &params,
            args.seeds.part(DEFAULT_SEEDS)?,
            &report.per_seed,
            args.output.force,
        )?;
        shard_message = Some(format!(
            "shard: {n} seed(s) {:?} written to {}",
            report.seeds,
            path.display()
        ));
    }
    Ok(super::Outcome {
        report,
        interrupted: false,
        shard_message,
    })
}

fn print_table(r: &SparkReport) {
    let t = &r.table_7_3;
    outln!(
        "Table 7.3 over {} seed(s) {:?} (per target, mean ± 95 % CI):",
        r.seeds.len(),
        r.seeds
    );
    outln!(
        "{:<10} {:>20} {:>20} {:>9}",
        "",
        "actions",
        "collisions",
        "capped"
    );
    for (name, c) in [
        ("fixed", t.fixed),
        ("random", t.random),
        ("learned", t.learned),
    ] {
        outln!(
            "{name:<10} {:>20} {:>20} {:>9}",
            format!("{:.1}", c.actions),
            format!("{:.2}", c.collisions),
            c.failures
        );
    }
    outln!("(chapter: {})", chapter::TABLE_7_3.summary());
    let l = &r.learning;
    outln!(
        "learning: {:.0} actions, {:.0} targets; stopped by {}",
        l.actions,
        l.targets,
        StoppedBy::summary(&l.stopped_by)
    );
    outln!("test curve (after actions: actions/target, collisions/target, n):");
    for p in &r.tests {
        outln!(
            "  {:>8}: {:>16} {:>14} n={}",
            p.after_actions,
            format!("{:.1}", p.actions),
            format!("{:.2}", p.collisions),
            p.actions.n
        );
    }
    let a = &r.acceptance;
    let (actions, collisions) = chapter::TABLE_7_3.learned_over_fixed();
    outln!(
        "learned / fixed: actions {:.3} (chapter {actions:.2}), collisions {:.3} (chapter {collisions:.2})",
        a.actions_ratio, a.collisions_ratio
    );
    outln!(
        "learned below random, the two 95 % intervals apart: in actions {}, in collisions {}; seeds with a capped learned test target: {}",
        if a.below_random_actions { "yes" } else { "no" },
        if a.below_random_collisions { "yes" } else { "no" },
        a.seeds_with_capped_learned_target
    );
    // A merged sweep has no wall time of its own (its shards ran apart): `merge` reports 0.
    if r.elapsed_s > 0.0 {
        outln!("elapsed {:.1} s", r.elapsed_s);
    }
}
