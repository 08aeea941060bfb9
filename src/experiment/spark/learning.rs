use std::collections::VecDeque;

use serde::{Deserialize, Serialize};

use super::testing::TestRun;
use super::{RandomReading, SparkProtocolParams, TestOutcome};
use crate::behaviour::{BehaviourSet, SparkBehaviours};
use crate::control::{
    BasicController, Controller, RandomController, RandomRedraw, SparkBrain, SparkController,
    SparkParams,
};
use crate::error::Result;
use crate::experiment::recording::{EpisodeId, MaybeRecording, RecordPlan};
use crate::sim::{Arena, World};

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
    /// (a robot pinned while learning: the trap docs/readings.md describes).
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

/// A recorded modulation of Fig. 7.20: the executed (k_o, k_a, k_p) and its pattern (kept for
/// a set of three behaviours, whose simplex the figure draws).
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
    /// The learned brain (every seed's: the robustness sweep tests each one).
    #[serde(skip)]
    pub brain: Option<SparkBrain>,
    /// For a set other than the chapter's three: the set and each behaviour's mean weight in
    /// the final tests (absent for the chapter's set, whose report is Table 7.3's alone).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub weights: Option<SeedWeights>,
}

/// A seed's mean modulation weights in its final tests, per basic behaviour.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SeedWeights {
    /// The behaviours, in the weights' order.
    pub set: BehaviourSet,
    /// The learned mix: each behaviour's weight averaged over the final test's actions.
    pub learned: Vec<f64>,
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
        TestRun {
            arena: &arenas.testing,
            seed,
            params: p,
            record_trajectory: false,
            plan,
            phase: &format!("test-after{after}"),
            // The first test runs before the learning run opens; the others interrupt it.
            interrupts_learning: after > 0,
        }
        .run(&mut c)
    };
    let mut tests = vec![TestPoint {
        after_actions: 0,
        outcome: test_brain(controller.brain(), 0)?,
    }];
    let mut learning_rec = MaybeRecording::new(
        plan.map(|plan| {
            let episode = EpisodeId {
                experiment: "spark",
                phase: "learning",
                controller: controller.name(),
                seed,
                learning: true,
                behaviours: controller.behaviours(),
                interrupts_learning: false,
            };
            plan.open(&episode, &arenas.learning, &world)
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
            // Fig. 7.20 draws the chapter's 2-simplex: only a set of three has one.
            if let (true, [k0, k1, k2]) = (record, step.modulation.weights()) {
                let s = ModulationSample {
                    code: step.code,
                    k: [*k0, *k1, *k2],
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
    learning_rec.finish(&world, actions, targets, ticks.stop_requested())?;
    let final_mean_a_q = window_sum / window.len().max(1) as f64;
    // The final tests: the learned brain, the fixed and the random modulation.
    let final_test = TestRun {
        arena: &arenas.testing,
        seed,
        params: p,
        record_trajectory: record,
        plan,
        phase: "test",
        interrupts_learning: false,
    };
    let learned = {
        let mut c = SparkController::from_brain(controller.brain().clone(), seed)?;
        c.set_learning(false);
        final_test.run(&mut c)?
    };
    if tests.last().map(|t| t.after_actions) != Some(actions) {
        tests.push(TestPoint {
            after_actions: actions,
            outcome: TestOutcome {
                trajectory: Vec::new(),
                collision_points: Vec::new(),
                mean_weights: Vec::new(),
                ..learned.clone()
            },
        });
    }
    let brain_params = initial.map_or(&p.spark, |b| &b.params);
    let fixed = final_test.run(&mut fixed_test_controller(p, brain_params, seed)?)?;
    let mut random_controller = random_test_controller(p, brain_params, seed)?;
    let random = final_test.run(random_controller.as_mut())?;
    let brain = controller.into_brain();
    let weights = (!brain.params.behaviour_set.is_chapter()).then(|| SeedWeights {
        set: brain.params.behaviour_set.clone(),
        learned: learned.mean_weights.clone(),
    });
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
        weights,
        brain: Some(brain),
    })
}

/// The fixed mix of Table 7.3's tests: the behaviours of `brain_params`'s set with the
/// protocol's constants, weighed by the centre of the simplex (1/N each).
pub(super) fn fixed_test_controller(
    p: &SparkProtocolParams,
    brain_params: &SparkParams,
    seed: u64,
) -> Result<BasicController> {
    Ok(BasicController::new(baseline_behaviours(
        p,
        brain_params,
        seed,
    )?))
}

/// The behaviours of the baselines: `brain_params`'s set, the protocol's constants.
fn baseline_behaviours(
    p: &SparkProtocolParams,
    brain_params: &SparkParams,
    seed: u64,
) -> Result<SparkBehaviours> {
    SparkBehaviours::with_set(
        p.spark.behaviours.clone(),
        &brain_params.behaviour_set,
        seed,
    )
}

/// The "random" mix of Table 7.3's tests under the protocol's reading `p.random`: the random
/// modulation redrawn every action or every target, or (`UntrainedBrain`) a fresh brain of
/// `brain_params` — nothing learned — frozen.
pub(super) fn random_test_controller(
    p: &SparkProtocolParams,
    brain_params: &SparkParams,
    seed: u64,
) -> Result<Box<dyn Controller>> {
    Ok(match p.random {
        RandomReading::EveryAction | RandomReading::EveryTarget => Box::new(
            RandomController::with_behaviours(baseline_behaviours(p, brain_params, seed)?, seed)
                .with_redraw(if p.random == RandomReading::EveryAction {
                    RandomRedraw::EveryAction
                } else {
                    RandomRedraw::EveryTarget
                }),
        ),
        RandomReading::UntrainedBrain => {
            let brain = SparkBrain::new(brain_params.clone())?;
            let mut c = SparkController::from_brain(brain, seed)?.named("random");
            c.set_learning(false);
            Box::new(c)
        }
    })
}
