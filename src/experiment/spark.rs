//! The SPARK protocol and Table 7.3 (§7.7; SPEC §7): learn the behaviour modulation in the
//! learning arena, test it every 30 000 actions in the testing arena, and compare fixed,
//! random and learned modulation on the same test.
//!
//! - Learning (§7.7.2): `spark-learning.ron`, a found target reappears at a random free place;
//!   stop when the mean a_q over the last 1000 emerged patterns is below 1e-4, or after 5000
//!   targets (or, a safety cap of this implementation, after `max_learning_actions`).
//! - Tests (§7.7.3): before learning, every 30 000 actions and once at the end, 10 target
//!   findings in `spark-testing.ron` (one per numbered position, visited in order) with a
//!   frozen copy of the brain. Each target has an action cap (1000): a target not found within
//!   it is capped, counted with the cap's actions and its collisions, and the test moves on to
//!   the next numbered target ([`CappedTarget`]).
//! - Table 7.3: the final test of the learned brain against the fixed modulation (1/3 each,
//!   `basic`) and the random one (`random`, [`RandomReading`]), each on a fresh testing world
//!   of the same seed.
//!
//! Metrics are per target attempted: mean actions and mean collisions per target.

use std::collections::VecDeque;
use std::sync::atomic::{AtomicU64, Ordering};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::recording::{MaybeRecording, RecordPlan};
use super::{mean_ci95, MeanCi};
use crate::behaviour::Modulation;
use crate::control::{
    BasicController, Controller, RandomController, RandomRedraw, SparkBrain, SparkController,
    SparkParams,
};
use crate::error::{Error, Result};
use crate::sim::{Arena, World, WorldParams};

/// One reading of the SPARK task where the chapter is silent or ours differed (issue 12): the
/// default, the chapter's words it rests on, and how to run the old one. README's and
/// REPORT's readings tables are this list (a test checks README's).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Reading {
    /// The default reading and the field that holds it (Markdown).
    pub reading: &'static str,
    /// The chapter's words or numbers it follows (Markdown).
    pub chapter: &'static str,
    /// The flag that runs the old reading (Markdown).
    pub old: &'static str,
}

/// The readings of the SPARK task ([`Reading`]).
pub const READINGS: &[Reading] = &[
    Reading {
        reading: "10 px step, one rover diameter (`BehaviourParams::step_px`)",
        chapter: "learned robot: 28 actions per target (Table 7.3) over ≈ 214 px",
        old: "`--step 3`",
    },
    Reading {
        reading: "every behaviour within the 45° turn limit (`BehaviourLimit::TurnLimit`)",
        chapter: "fixed and random \"take a lot of time to reach the target and suffer from many collisions\" (Fig. 7.21)",
        old: "`--behaviour-limit own`",
    },
    Reading {
        reading: "a step stops where it touches, no sliding (`ContactResponse::Stop`)",
        chapter: "95.4 collisions in 166.8 actions: the fixed robot sits pinned",
        old: "`--contact slide`",
    },
    Reading {
        reading: "a collision = an action in contact, contact starts beside it (`CollisionCount`)",
        chapter: "\"average number of collisions needed to find a target\"",
        old: "`--collisions contact-starts`",
    },
    Reading {
        reading: "ρ from DRF in the reward's unit (`DrfUnit::Raw`)",
        chapter: "ρ = DRF − b_q, capped at 1 (7.46)",
        old: "`--drf-unit range`",
    },
    Reading {
        reading: "test target capped at 1000 actions, the test moves on (`CappedTarget::MoveOn`)",
        chapter: "\"10 target findings\" per test",
        old: "`--capped-target end-test`",
    },
    Reading {
        reading: "random modulation drawn once per target (`RandomReading::EveryTarget`)",
        chapter: "\"randomly chosen modulation parameters\"; random 176.3 ≈ fixed 166.8 actions",
        old: "`--random every-action`, `--random untrained-brain`",
    },
];

/// [`READINGS`] as a Markdown table.
pub fn readings_table() -> String {
    let mut t =
        String::from("| reading (default) | the chapter's words | old reading |\n|---|---|---|\n");
    for r in READINGS {
        t.push_str(&format!("| {} | {} | {} |\n", r.reading, r.chapter, r.old));
    }
    t
}

/// What a test does with a target not found within its action cap.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum CappedTarget {
    /// Count it (the cap's actions and its collisions) and move on to the next numbered
    /// target, so every test attempts all its targets and a pinned robot's 1000 actions weigh
    /// in its mean, as the chapter's fixed and random robots' "lot of time" does (SPEC §7).
    #[default]
    MoveOn,
    /// Count it and end the test there (the reading before issue 12).
    EndTest,
}

/// Which reading of Table 7.3's "randomly chosen modulation parameters" (§7.7.3) the random
/// baseline runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum RandomReading {
    /// A modulation drawn uniformly on the simplex before every action (the reading before
    /// issue 12).
    EveryAction,
    /// One modulation drawn per target: the default, chosen by the chapter's printed numbers
    /// and words. Table 7.3's random robot is as slow as the fixed one (176.3 against 166.8
    /// actions per target) and Fig. 7.21 says both "take a lot of time to reach the target
    /// and suffer from many collisions". Measured over seeds 1–16 (against fixed 175.3
    /// actions, 139.4 collisions): one draw per target 211.2 ± 47.4 / 134.6 ± 38.4, a draw
    /// every action 50.4 ± 5.8 / 11.9 ± 4.0, the untrained brain 50.1 ± 4.7 / 11.2 ± 3.1 — only
    /// this reading is as slow as the fixed mix. (The learned robot, 28.4 ± 0.9 / 1.8 ± 0.9, is
    /// below all three.)
    #[default]
    EveryTarget,
    /// The untrained brain: each pattern's modulation drawn at its first occurrence (7.15)
    /// and never learned, as "at the beginning of the learning phase, the robot randomly
    /// modulates the basic behaviors due to the random initialization of the modulation
    /// parameters" (§7.7.2).
    UntrainedBrain,
}

/// The protocol's constants (§7.7.2, §7.7.3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SparkProtocolParams {
    /// Test every this many learning actions; default 30 000 (§7.7.3).
    pub test_every_actions: u64,
    /// Target findings per test; default 10 (one per numbered position, §7.7.3).
    pub test_targets: u64,
    /// A test target not found within this many actions is capped; default 1000 (SPEC §7).
    pub test_target_action_cap: u64,
    /// What a test does with a capped target; default [`CappedTarget::MoveOn`].
    #[serde(default)]
    pub capped_target: CappedTarget,
    /// The random baseline's reading; default [`RandomReading::EveryTarget`].
    #[serde(default)]
    pub random: RandomReading,
    /// The world's constants (contact response, collision counting) for learning and tests.
    #[serde(default)]
    pub world: WorldParams,
    /// Stop learning after this many targets; default 5000 (§7.7.2).
    pub max_targets: u64,
    /// The a_q stop: mean a_q over the last `a_q_window` emerged patterns below `a_q_stop`;
    /// defaults 1000 and 1e-4 (§7.7.2).
    pub a_q_window: usize,
    /// See `a_q_window`.
    pub a_q_stop: f64,
    /// Safety cap on the learning actions (this implementation's); default 1 500 000.
    pub max_learning_actions: u64,
    /// Fig. 7.20 keeps the modulations of the first and the last this many actions; default
    /// 30 000.
    pub record_actions: usize,
    /// The controller's constants.
    pub spark: SparkParams,
}

impl Default for SparkProtocolParams {
    fn default() -> Self {
        Self {
            test_every_actions: 30_000,
            test_targets: 10,
            test_target_action_cap: 1000,
            capped_target: CappedTarget::MoveOn,
            random: RandomReading::EveryTarget,
            world: WorldParams::default(),
            max_targets: 5000,
            a_q_window: 1000,
            a_q_stop: 1e-4,
            max_learning_actions: 1_500_000,
            record_actions: 30_000,
            spark: SparkParams::default(),
        }
    }
}

impl SparkProtocolParams {
    /// Switch every reading issue 12 changed back to issue 5's: 3 px step, sliding contacts
    /// counted by their starts, behaviours at their own limits, DRF in units of RF's span, the
    /// random modulation redrawn every action, a 2000-action cap that ends the test.
    pub fn apply_issue5_readings(&mut self) {
        use crate::behaviour::BehaviourLimit;
        use crate::control::DrfUnit;
        use crate::sim::{CollisionCount, ContactResponse};
        self.spark.behaviours.step_px = 3.0;
        self.spark.behaviours.limit = BehaviourLimit::Own;
        self.spark.drf_unit = DrfUnit::RewardRange;
        self.world.contact = ContactResponse::Slide;
        self.world.collisions = CollisionCount::ContactStarts;
        self.random = RandomReading::EveryAction;
        self.capped_target = CappedTarget::EndTest;
        self.test_target_action_cap = 2000;
    }

    /// Check the protocol's values.
    pub fn validate(&self) -> Result<()> {
        let bad = |what: &str| Error::InvalidParam(format!("SPARK protocol: {what} must be ≥ 1"));
        if self.test_every_actions == 0 {
            return Err(bad("test_every_actions"));
        }
        if self.test_targets == 0 {
            return Err(bad("test_targets"));
        }
        if self.test_target_action_cap == 0 {
            return Err(bad("test_target_action_cap"));
        }
        if self.max_targets == 0 {
            return Err(bad("max_targets"));
        }
        if self.a_q_window == 0 {
            return Err(bad("a_q_window"));
        }
        if !(self.a_q_stop.is_finite()) {
            return Err(Error::InvalidParam(
                "SPARK protocol: a_q_stop must be finite".into(),
            ));
        }
        let step = self.spark.behaviours.step_px;
        if !(step > 0.0 && step <= self.world.max_step_px) {
            return Err(Error::InvalidParam(format!(
                "SPARK step {step} px must be > 0 and ≤ the rover's full speed, {} px",
                self.world.max_step_px
            )));
        }
        self.spark.validate()
    }
}

/// One target of a test.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct TestTarget {
    /// The target's number.
    pub number: u32,
    /// Actions spent on it (the cap when not found).
    pub actions: u64,
    /// Collisions meanwhile (as [`WorldParams::collisions`] counts them).
    pub collisions: u64,
    /// Contact starts meanwhile (Rapier's `Started` edges), reported beside `collisions`.
    #[serde(default)]
    pub contact_starts: u64,
    /// Whether it was found within the cap.
    pub found: bool,
}

/// One test: up to `test_targets` target findings in the testing arena.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TestOutcome {
    /// Every target attempted, in order.
    pub targets: Vec<TestTarget>,
    /// Mean actions per target attempted.
    pub actions_per_target: f64,
    /// Mean collisions per target attempted.
    pub collisions_per_target: f64,
    /// Mean contact starts per target attempted.
    #[serde(default)]
    pub contact_starts_per_target: f64,
    /// Targets not found within the cap (capped targets).
    pub failures: u64,
    /// Rover positions (x, y) px, one per action, when asked for (figure data: not in the
    /// JSON, so a seed's record is the same whichever seed of a sweep kept the figures).
    #[serde(skip)]
    pub trajectory: Vec<(f32, f32)>,
    /// Rover positions (x, y) px after each action that started a collision, when asked for.
    #[serde(skip)]
    pub collision_points: Vec<(f32, f32)>,
}

/// A test, recorded as `spark-{phase}-{controller}-seed{seed}.mcap` when `plan` is set.
fn run_test_recorded(
    arena: &Arena,
    seed: u64,
    controller: &mut dyn Controller,
    p: &SparkProtocolParams,
    record_trajectory: bool,
    plan: Option<&RecordPlan>,
    phase: &str,
) -> Result<TestOutcome> {
    let mut world = World::with_params(arena, p.world.clone(), seed)?;
    let mut rec = MaybeRecording::new(
        plan.map(|plan| {
            plan.open(
                "spark",
                phase,
                controller.name(),
                seed,
                arena,
                &world,
                false,
            )
        })
        .transpose()?
        .flatten(),
    );
    run_test_in(&mut world, controller, p, record_trajectory, rec.observer())
}

/// Run one test in `world`, calling `observer` after every tick.
fn run_test_in(
    world: &mut World,
    controller: &mut dyn Controller,
    p: &SparkProtocolParams,
    record_trajectory: bool,
    observer: &mut dyn crate::control::EpisodeObserver,
) -> Result<TestOutcome> {
    let start_tick = world.tick();
    let mut out = Vec::new();
    let mut trajectory = Vec::new();
    let mut collision_points = Vec::new();
    if record_trajectory {
        let p = world.pose();
        trajectory.push((p.x_px, p.y_px));
    }
    let mut ticks = crate::control::TickLoop::new(world);
    let (targets, action_cap) = (p.test_targets, p.test_target_action_cap);
    let mut failures = 0;
    'targets: for _ in 0..targets {
        let start_collisions = world.collisions_total();
        let start_starts = world.contact_starts_total();
        let number = world.observation().target_number.unwrap_or(0);
        for k in 1..=action_cap {
            if ticks.stop_requested() {
                break 'targets;
            }
            let (_, outcome) = ticks.tick(world, controller, observer)?;
            if record_trajectory {
                trajectory.push((outcome.pose.x_px, outcome.pose.y_px));
                if outcome.in_contact {
                    collision_points.push((outcome.pose.x_px, outcome.pose.y_px));
                }
            }
            if let Some(n) = outcome.target_reached {
                out.push(TestTarget {
                    number: n,
                    actions: k,
                    collisions: world.collisions_total() - start_collisions,
                    contact_starts: world.contact_starts_total() - start_starts,
                    found: true,
                });
                continue 'targets;
            }
        }
        failures += 1;
        out.push(TestTarget {
            number,
            actions: action_cap,
            collisions: world.collisions_total() - start_collisions,
            contact_starts: world.contact_starts_total() - start_starts,
            found: false,
        });
        if p.capped_target == CappedTarget::EndTest || !world.skip_target() {
            break;
        }
        controller.on_target_abandoned();
    }
    controller.on_episode_end();
    let found = out.iter().filter(|t| t.found).count() as u64;
    observer.on_episode_end(
        world,
        &crate::control::EpisodeSummary {
            ticks: world.tick() - start_tick,
            targets_found: found,
            collisions: world.collisions_total(),
            actions_per_target: None,
            collisions_per_target: None,
            per_target: Vec::new(),
            hit_tick_cap: failures > 0,
            interrupted: ticks.stop_requested(),
        },
    )?;
    let n = out.len().max(1) as f64;
    Ok(TestOutcome {
        actions_per_target: out.iter().map(|t| t.actions).sum::<u64>() as f64 / n,
        collisions_per_target: out.iter().map(|t| t.collisions).sum::<u64>() as f64 / n,
        contact_starts_per_target: out.iter().map(|t| t.contact_starts).sum::<u64>() as f64 / n,
        targets: out,
        failures,
        trajectory,
        collision_points,
    })
}

/// Why learning stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StoppedBy {
    /// Mean a_q over the last emerged patterns fell below the threshold.
    #[serde(rename = "a_q")]
    AQ,
    /// The target count was reached.
    Targets,
    /// The safety cap on learning actions.
    Actions,
    /// SIGINT or SIGTERM ([`crate::interrupt`]).
    Interrupted,
}

impl std::fmt::Display for StoppedBy {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            StoppedBy::AQ => "the a_q criterion",
            StoppedBy::Targets => "the target count",
            StoppedBy::Actions => "the learning-action cap",
            StoppedBy::Interrupted => "SIGINT / SIGTERM",
        })
    }
}

impl StoppedBy {
    /// Why the seeds' learning stopped, in words: "the target count in all 16 seeds", or each
    /// cause with its count ("the target count in 14 of 16 seeds, the a_q criterion in 2").
    pub fn summary(stops: &[StoppedBy]) -> String {
        let n = stops.len();
        let mut counts: Vec<(StoppedBy, usize)> = Vec::new();
        for s in stops {
            match counts.iter_mut().find(|(k, _)| k == s) {
                Some((_, c)) => *c += 1,
                None => counts.push((*s, 1)),
            }
        }
        counts.sort_by_key(|c| std::cmp::Reverse(c.1));
        let seeds = if n == 1 { "seed" } else { "seeds" };
        match counts.as_slice() {
            [] => "no seed".to_string(),
            [(only, _)] if n == 1 => format!("{only}"),
            [(only, _)] => format!("{only} in all {n} {seeds}"),
            [(first, c), rest @ ..] => {
                let mut out = format!("{first} in {c} of {n} {seeds}");
                for (k, c) in rest {
                    out.push_str(&format!(", {k} in {c}"));
                }
                out
            }
        }
    }
}

/// The learning phase of one seed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LearningSummary {
    /// Actions learned.
    pub actions: u64,
    /// Targets found while learning.
    pub targets: u64,
    /// Collisions while learning.
    pub collisions: u64,
    /// What stopped it.
    pub stopped_by: StoppedBy,
    /// Mean a_q over the last emerged patterns at the stop.
    pub final_mean_a_q: f64,
    /// Patterns stored at the end.
    pub patterns: usize,
    /// Patterns inserted in all (Pnew).
    pub insertions: u64,
    /// The longest run of consecutive learning actions in contact with a wall or obstacle
    /// (a robot pinned while learning, issue 12).
    #[serde(default)]
    pub longest_contact_run: u64,
}

/// A test of the learning curve.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TestPoint {
    /// Learning actions before this test.
    pub after_actions: u64,
    /// The test.
    pub outcome: TestOutcome,
}

/// A recorded modulation of Fig. 7.20: the executed (k_o, k_a, k_p) and its pattern.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ModulationSample {
    /// The pattern code that chose it.
    pub code: u64,
    /// The modulation executed.
    pub k: [f32; 3],
}

/// Everything one seed produced.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SeedRun {
    /// The seed.
    pub seed: u64,
    /// The learning phase.
    pub learning: LearningSummary,
    /// The tests, the last one after the stop.
    pub tests: Vec<TestPoint>,
    /// Table 7.3: the final test of fixed, random and learned.
    pub fixed: TestOutcome,
    /// See `fixed`.
    pub random: TestOutcome,
    /// See `fixed`.
    pub learned: TestOutcome,
    /// Fig. 7.20: modulations of the first `record_actions` actions (when recorded).
    #[serde(skip)]
    pub first_modulations: Vec<ModulationSample>,
    /// Fig. 7.20: modulations of the last `record_actions` actions (when recorded).
    #[serde(skip)]
    pub last_modulations: Vec<ModulationSample>,
    /// The learned brain.
    #[serde(skip)]
    pub brain: Option<SparkBrain>,
}

/// The two arenas of the protocol.
#[derive(Debug, Clone)]
pub struct SparkArenas {
    /// `spark-learning.ron` (Fig. 7.19a).
    pub learning: Arena,
    /// `spark-testing.ron` (Fig. 7.19b).
    pub testing: Arena,
    /// Record the episodes to MCAP, if set: the learning run (`spark-learning-spark-seed{S}`,
    /// every [`RecordPlan::learning_every`]-th tick), each periodic test of the learned brain
    /// (`spark-test-after{A}-spark-seed{S}`, after A learning actions) and the final tests of
    /// fixed, random and learned (`spark-test-{basic,random,spark}-seed{S}`).
    pub record: Option<RecordPlan>,
}

/// Run the whole protocol for one seed. `record` keeps the figures' data (modulations,
/// trajectories) and the brain; `on_target` is called after every learning target.
pub fn run_seed(
    arenas: &SparkArenas,
    params: &SparkProtocolParams,
    seed: u64,
    record: bool,
    on_target: &(dyn Fn() + Sync),
) -> Result<SeedRun> {
    run_seed_from(arenas, params, None, seed, record, on_target)
}

/// [`run_seed`] starting from `initial` (a saved brain, learning on with its own constants)
/// instead of a fresh brain of `params.spark`. With `max_learning_actions = 0` this only tests
/// the brain against the baselines.
pub fn run_seed_from(
    arenas: &SparkArenas,
    params: &SparkProtocolParams,
    initial: Option<&SparkBrain>,
    seed: u64,
    record: bool,
    on_target: &(dyn Fn() + Sync),
) -> Result<SeedRun> {
    params.validate()?;
    let p = params;
    let brain = match initial {
        Some(b) => b.clone(),
        None => SparkBrain::new(p.spark.clone())?,
    };
    let mut controller = SparkController::from_brain(brain, seed)?;
    let mut world = World::with_params(&arenas.learning, p.world.clone(), seed)?;
    let plan = arenas.record.as_ref();
    let test_brain = |brain: &SparkBrain, after: u64| -> Result<TestOutcome> {
        let mut c = SparkController::from_brain(brain.clone(), seed)?;
        c.set_learning(false);
        run_test_recorded(
            &arenas.testing,
            seed,
            &mut c,
            p,
            false,
            plan,
            &format!("test-after{after}"),
        )
    };
    let mut tests = vec![TestPoint {
        after_actions: 0,
        outcome: test_brain(controller.brain(), 0)?,
    }];
    let mut learning_rec = MaybeRecording::new(
        plan.map(|plan| {
            plan.open(
                "spark",
                "learning",
                controller.name(),
                seed,
                &arenas.learning,
                &world,
                true,
            )
        })
        .transpose()?
        .flatten(),
    );
    let mut window: VecDeque<f64> = VecDeque::with_capacity(p.a_q_window);
    let mut window_sum = 0.0;
    let mut first = Vec::new();
    let mut last: VecDeque<ModulationSample> = VecDeque::new();
    let mut ticks = crate::control::TickLoop::new(&world);
    let mut actions = 0u64;
    let mut targets = 0u64;
    let (mut contact_run, mut longest_contact_run) = (0u64, 0u64);
    let stopped_by = loop {
        if ticks.stop_requested() {
            break StoppedBy::Interrupted;
        }
        if targets >= p.max_targets {
            break StoppedBy::Targets;
        }
        if actions >= p.max_learning_actions {
            break StoppedBy::Actions;
        }
        let (_, outcome) = ticks.tick(&mut world, &mut controller, learning_rec.observer())?;
        actions += 1;
        contact_run = if outcome.in_contact {
            contact_run + 1
        } else {
            0
        };
        longest_contact_run = longest_contact_run.max(contact_run);
        if outcome.target_reached.is_some() {
            targets += 1;
            on_target();
        }
        if let Some(step) = controller.last_step() {
            if window.len() == p.a_q_window {
                window_sum -= window.pop_front().unwrap_or(0.0);
            }
            window.push_back(step.a_q);
            window_sum += step.a_q;
            if record {
                let m = step.modulation;
                let s = ModulationSample {
                    code: step.code,
                    k: [m.k_o, m.k_a, m.k_p],
                };
                if first.len() < p.record_actions {
                    first.push(s);
                }
                if last.len() == p.record_actions {
                    last.pop_front();
                }
                last.push_back(s);
            }
        }
        if actions.is_multiple_of(p.test_every_actions) {
            tests.push(TestPoint {
                after_actions: actions,
                outcome: test_brain(controller.brain(), actions)?,
            });
        }
        if window.len() == p.a_q_window && window_sum / (p.a_q_window as f64) < p.a_q_stop {
            break StoppedBy::AQ;
        }
    };
    learning_rec.finish(&world, actions, targets)?;
    let final_mean_a_q = window_sum / window.len().max(1) as f64;
    let learned = {
        let mut c = SparkController::from_brain(controller.brain().clone(), seed)?;
        c.set_learning(false);
        run_test_recorded(&arenas.testing, seed, &mut c, p, record, plan, "test")?
    };
    if tests.last().map(|t| t.after_actions) != Some(actions) {
        tests.push(TestPoint {
            after_actions: actions,
            outcome: TestOutcome {
                trajectory: Vec::new(),
                collision_points: Vec::new(),
                ..learned.clone()
            },
        });
    }
    let fixed = run_test_recorded(
        &arenas.testing,
        seed,
        &mut BasicController::new(p.spark.behaviours.clone(), Modulation::uniform()),
        p,
        record,
        plan,
        "test",
    )?;
    let mut random_controller: Box<dyn Controller> = match p.random {
        RandomReading::EveryAction | RandomReading::EveryTarget => Box::new(
            RandomController::with_params(p.spark.behaviours.clone(), seed).with_redraw(
                if p.random == RandomReading::EveryAction {
                    RandomRedraw::EveryAction
                } else {
                    RandomRedraw::EveryTarget
                },
            ),
        ),
        RandomReading::UntrainedBrain => {
            // A fresh brain of the same constants: nothing learned.
            let brain = SparkBrain::new(initial.map_or(&p.spark, |b| &b.params).clone())?;
            let mut c = SparkController::from_brain(brain, seed)?.named("random");
            c.set_learning(false);
            Box::new(c)
        }
    };
    let random = run_test_recorded(
        &arenas.testing,
        seed,
        random_controller.as_mut(),
        p,
        record,
        plan,
        "test",
    )?;
    let brain = controller.into_brain();
    Ok(SeedRun {
        seed,
        learning: LearningSummary {
            actions,
            targets,
            collisions: world.collisions_total(),
            stopped_by,
            final_mean_a_q,
            patterns: brain.patterns.slots().len(),
            insertions: brain.patterns.insertions,
            longest_contact_run,
        },
        tests,
        fixed,
        random,
        learned,
        first_modulations: first,
        last_modulations: last.into_iter().collect(),
        brain: record.then_some(brain),
    })
}

/// Mean ± CI of actions and collisions per target.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TableCell {
    /// Mean actions per target.
    pub actions: MeanCi,
    /// Mean collisions per target.
    pub collisions: MeanCi,
    /// Test targets not found within the cap, summed over seeds.
    pub failures: u64,
}

impl TableCell {
    fn of<'a>(tests: impl Iterator<Item = &'a TestOutcome> + Clone) -> Self {
        let a: Vec<f64> = tests.clone().map(|t| t.actions_per_target).collect();
        let c: Vec<f64> = tests.clone().map(|t| t.collisions_per_target).collect();
        Self {
            actions: mean_ci95(&a),
            collisions: mean_ci95(&c),
            failures: tests.map(|t| t.failures).sum(),
        }
    }
}

/// Table 7.3 over the seeds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Table73 {
    /// Fixed modulation (1/3, 1/3, 1/3).
    pub fixed: TableCell,
    /// Random modulation ([`RandomReading`]).
    pub random: TableCell,
    /// The learned modulation.
    pub learned: TableCell,
}

/// The learning phase over the seeds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LearningStats {
    /// Actions learned.
    pub actions: MeanCi,
    /// Targets found while learning.
    pub targets: MeanCi,
    /// What stopped learning, per seed.
    pub stopped_by: Vec<StoppedBy>,
}

/// One point of the test curve over the seeds that reached it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CurvePoint {
    /// Learning actions before the test.
    pub after_actions: u64,
    /// Mean actions per target.
    pub actions: MeanCi,
    /// Mean collisions per target.
    pub collisions: MeanCi,
    /// Failed targets summed over seeds.
    pub failures: u64,
}

/// Issue 12's acceptance: learned against fixed and random (Table 7.3: learned / fixed is
/// 0.17 in actions and 0.05 in collisions).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Acceptance {
    /// Learned mean actions per target over fixed's (bound 0.35).
    pub actions_ratio: f64,
    /// Learned mean collisions per target over fixed's (bound 0.25).
    pub collisions_ratio: f64,
    /// actions_ratio ≤ 0.35.
    pub actions_ok: bool,
    /// collisions_ratio ≤ 0.25.
    pub collisions_ok: bool,
    /// Learned below random in actions, the two 95 % CIs apart.
    pub below_random_actions: bool,
    /// Learned below random in collisions, the two 95 % CIs apart.
    pub below_random_collisions: bool,
    /// Seeds whose final learned test had a capped target (bound 1).
    pub seeds_with_capped_learned_target: usize,
    /// The last test point's mean actions per target is below the first one's.
    pub curve_improves: bool,
}

/// The experiment over several seeds.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SparkReport {
    /// The seeds.
    pub seeds: Vec<u64>,
    /// Table 7.3.
    pub table_7_3: Table73,
    /// The learning phase.
    pub learning: LearningStats,
    /// The test curve, over the seeds that reached each test.
    pub tests: Vec<CurvePoint>,
    /// The acceptance ratios.
    pub acceptance: Acceptance,
    /// Each seed's own results.
    pub per_seed: Vec<SeedRun>,
    /// Wall-clock time of the whole run, s.
    pub elapsed_s: f64,
}

/// Aggregate seed runs into the report; the test curve takes the tests at multiples of
/// `test_every_actions` (a seed's extra test at its stop stays in its `per_seed` record).
pub fn report(runs: Vec<SeedRun>, test_every_actions: u64, elapsed_s: f64) -> SparkReport {
    let table = Table73 {
        fixed: TableCell::of(runs.iter().map(|r| &r.fixed)),
        random: TableCell::of(runs.iter().map(|r| &r.random)),
        learned: TableCell::of(runs.iter().map(|r| &r.learned)),
    };
    let mut after: Vec<u64> = runs
        .iter()
        .flat_map(|r| r.tests.iter().map(|t| t.after_actions))
        .collect();
    after.sort_unstable();
    after.dedup();
    let period = test_every_actions.max(1);
    let tests: Vec<CurvePoint> = after
        .into_iter()
        .filter(|a| a.is_multiple_of(period))
        .map(|a| {
            let outs: Vec<&TestOutcome> = runs
                .iter()
                .filter_map(|r| r.tests.iter().find(|t| t.after_actions == a))
                .map(|t| &t.outcome)
                .collect();
            let cell = TableCell::of(outs.iter().copied());
            CurvePoint {
                after_actions: a,
                actions: cell.actions,
                collisions: cell.collisions,
                failures: cell.failures,
            }
        })
        .collect();
    let base_a = table.fixed.actions.mean;
    let base_c = table.fixed.collisions.mean;
    let actions_ratio = table.learned.actions.mean / base_a;
    let collisions_ratio = if base_c > 0.0 {
        table.learned.collisions.mean / base_c
    } else if table.learned.collisions.mean > 0.0 {
        f64::INFINITY
    } else {
        0.0
    };
    let curve_improves = match (tests.first(), tests.last()) {
        (Some(a), Some(b)) if tests.len() > 1 => b.actions.mean < a.actions.mean,
        _ => false,
    };
    let apart_below = |l: &MeanCi, r: &MeanCi| l.mean + l.ci95 < r.mean - r.ci95;
    let acceptance = Acceptance {
        actions_ratio,
        collisions_ratio,
        actions_ok: actions_ratio <= 0.35,
        collisions_ok: collisions_ratio <= 0.25,
        below_random_actions: apart_below(&table.learned.actions, &table.random.actions),
        below_random_collisions: apart_below(&table.learned.collisions, &table.random.collisions),
        seeds_with_capped_learned_target: runs.iter().filter(|r| r.learned.failures > 0).count(),
        curve_improves,
    };
    let la: Vec<f64> = runs.iter().map(|r| r.learning.actions as f64).collect();
    let lt: Vec<f64> = runs.iter().map(|r| r.learning.targets as f64).collect();
    SparkReport {
        seeds: runs.iter().map(|r| r.seed).collect(),
        table_7_3: table,
        learning: LearningStats {
            actions: mean_ci95(&la),
            targets: mean_ci95(&lt),
            stopped_by: runs.iter().map(|r| r.learning.stopped_by).collect(),
        },
        tests,
        acceptance,
        per_seed: runs,
        elapsed_s,
    }
}

/// Run the protocol for every seed in parallel (rayon), each from a fresh brain or from
/// `initial`. The first seed keeps the figures' data. `progress` is called after every learning target of any seed.
pub fn run_seeds(
    arenas: &SparkArenas,
    params: &SparkProtocolParams,
    initial: Option<&SparkBrain>,
    seeds: &[u64],
    progress: &(dyn Fn(u64) + Sync),
) -> Result<SparkReport> {
    params.validate()?;
    if seeds.is_empty() {
        return Err(Error::InvalidParam("at least one seed".into()));
    }
    let start = std::time::Instant::now();
    let done = AtomicU64::new(0);
    let tick = || progress(done.fetch_add(1, Ordering::Relaxed) + 1);
    let runs: Result<Vec<SeedRun>> = seeds
        .par_iter()
        .enumerate()
        .map(|(i, &seed)| run_seed_from(arenas, params, initial, seed, i == 0, &tick))
        .collect();
    Ok(report(
        runs?,
        params.test_every_actions,
        start.elapsed().as_secs_f64(),
    ))
}

#[cfg(test)]
mod tests {
    use super::StoppedBy;

    #[test]
    fn stopped_by_summary_names_every_cause() {
        use StoppedBy::*;
        assert_eq!(StoppedBy::summary(&[Targets]), "the target count");
        assert_eq!(
            StoppedBy::summary(&[Targets, Targets]),
            "the target count in all 2 seeds"
        );
        // A stop by the actions cap is not reported as the a_q criterion.
        assert_eq!(
            StoppedBy::summary(&[Targets, Actions, Targets, AQ]),
            "the target count in 2 of 4 seeds, the learning-action cap in 1, the a_q criterion in 1"
        );
    }
}
