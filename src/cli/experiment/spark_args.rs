//! The arguments of `spark-rover experiment spark` and the one plan they make
//! ([`SparkPlan`]): shared by Table 7.3 (`spark.rs`) and the robustness sweep of
//! `--noise-sweep` (`robustness.rs`).

use std::path::PathBuf;

use clap::Args;

use crate::behaviour::{BehaviourLimit, BehaviourSet};
use crate::control::{DrfUnit, SparkBrain};
use crate::error::Result;
use crate::experiment::spark::{CappedTarget, RandomReading, SparkArenas, SparkProtocolParams};
use crate::perception::FailurePolicy;
use crate::sim::{Arena, CollisionCount, ContactResponse};

use super::finish::SharedPlan;

/// Seeds run without `--seed` or `--seeds`.
pub const DEFAULT_SEEDS: u64 = 1;

/// Seeds of the `--noise-sweep` without `--seed` or `--seeds`.
pub const DEFAULT_SWEEP_SEEDS: u64 = 16;

/// The largest `--max-targets` (far above any learning run's: the action cap stops it first).
pub const MAX_TARGETS: u64 = 1_000_000_000;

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
  spark-rover experiment spark --seeds 2 --sensor-noise 0.05 --actuation-noise 0.05 --json
  spark-rover experiment spark --noise-sweep --out figs/   # the robustness table, 16 seeds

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
    pub seeds: super::args::SeedArgs,
    /// Learning arena (Fig. 7.19a).
    #[arg(long, value_name = "FILE", default_value = "arenas/spark-learning.ron")]
    pub learning_arena: PathBuf,
    /// Testing arena (Fig. 7.19b).
    #[arg(long, value_name = "FILE", default_value = "arenas/spark-testing.ron")]
    pub testing_arena: PathBuf,
    /// Stop learning after this many targets (§7.7.2: 5000), 1 to 1000000000.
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
    /// The basic behaviours the learned modulation weighs, comma-separated, from optomotor,
    /// avoidance, phonotaxis, wander (a seeded random turn) and anti-phonotaxis (turn away from
    /// the target) [default: optomotor,avoidance,phonotaxis, the chapter's three; with
    /// --load-brain the set the brain learned with, and another set is refused]. The fixed mix
    /// is the centre of this set's simplex (1/N each).
    #[arg(long, value_name = "LIST", value_parser = crate::behaviour::parse_behaviour_list)]
    pub behaviours: Option<BehaviourSet>,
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
    pub output: super::args::OutputArgs,
    /// Noise in both arenas (learning and tests), over each arena's own `noise` section.
    #[command(flatten)]
    pub noise: crate::cli::arena::NoiseArgs,
    /// The robustness table instead of Table 7.3: each seed learns once, clean, then fixed,
    /// random and learned are tested at sensor noise 0, 5, 10, 20 %, actuation noise 5, 10 %
    /// and on the generated arena of the seed [default seeds: 1..=16].
    #[arg(long, conflicts_with_all = ["sensor_noise", "actuation_noise", "shard", "save_brain", "record_dir", "live"])]
    pub noise_sweep: bool,
}

/// `experiment spark` as one typed plan, built and validated once from [`SparkArgs`] before
/// anything is read or written; the run uses only the plan.
#[derive(Debug, Clone)]
pub struct SparkPlan {
    /// The seeds, the recordings, the live stream and the figures folder.
    pub shared: SharedPlan,
    /// The protocol's constants, validated.
    pub params: SparkProtocolParams,
    /// `--learning-arena`.
    pub learning_arena: PathBuf,
    /// `--testing-arena`.
    pub testing_arena: PathBuf,
    /// `--load-brain`.
    pub load_brain: Option<PathBuf>,
    /// `--behaviours`, if given (the protocol's set is in `params`).
    pub behaviours: Option<BehaviourSet>,
    /// `--save-brain`.
    pub save_brain: Option<PathBuf>,
    /// `--sensor-noise` and `--actuation-noise`.
    pub noise: crate::cli::arena::NoiseArgs,
    /// `--json`.
    pub json: bool,
}

impl SparkPlan {
    /// The plan of `args`: its seeds (by default [`DEFAULT_SEEDS`], [`DEFAULT_SWEEP_SEEDS`]
    /// with `--noise-sweep`) and its protocol, validated.
    pub fn new(args: SparkArgs) -> Result<Self> {
        let default_seeds = if args.noise_sweep {
            DEFAULT_SWEEP_SEEDS
        } else {
            DEFAULT_SEEDS
        };
        let seeds = args.seeds.plan(default_seeds)?;
        let params = protocol_params(&args)?;
        Ok(Self {
            shared: SharedPlan {
                seeds,
                output: args.output,
                out: args.out,
            },
            params,
            learning_arena: args.learning_arena,
            testing_arena: args.testing_arena,
            load_brain: args.load_brain,
            behaviours: args.behaviours,
            save_brain: args.save_brain,
            noise: args.noise,
            json: args.json,
        })
    }

    /// The seeds to run.
    pub fn seeds(&self) -> &[u64] {
        &self.shared.seeds.seeds
    }

    /// The brain of `--load-brain`, if any, checked against `--behaviours` (another set than
    /// the brain's is refused, naming both).
    pub fn initial_brain(&self) -> Result<Option<SparkBrain>> {
        self.load_brain
            .as_deref()
            .map(|path| {
                SparkBrain::load(path)?
                    .run_with(self.behaviours.as_ref(), &path.display().to_string())
            })
            .transpose()
    }

    /// The two arenas, the noise flags applied over their own noise; recording nothing.
    pub fn arenas(&self) -> Result<SparkArenas> {
        let mut arenas = SparkArenas {
            learning: Arena::load(&self.learning_arena)?,
            testing: Arena::load(&self.testing_arena)?,
            record: None,
        };
        self.noise.apply(&mut arenas.learning);
        self.noise.apply(&mut arenas.testing);
        Ok(arenas)
    }
}

/// The protocol's constants from the command line, validated: the defaults
/// ([`SparkProtocolParams::default`]), then what the flags give.
fn protocol_params(args: &SparkArgs) -> Result<SparkProtocolParams> {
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
        params.apply_earlier_readings();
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
    if let Some(set) = &args.behaviours {
        params.spark.behaviour_set = set.clone();
    }
    if params.max_targets > MAX_TARGETS {
        return Err(crate::Error::InvalidParam(format!(
            "--max-targets must be at most {MAX_TARGETS}, got {}",
            params.max_targets
        )));
    }
    params.validate()?;
    Ok(params)
}
