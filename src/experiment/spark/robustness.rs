//! The robustness table (`experiment spark --noise-sweep`, and a section of `reproduce`):
//! Table 7.3's fixed / random / learned tests under sensor noise 0, 5, 10, 20 % and actuation
//! noise 5, 10 %, and on generated arenas (`arena generate`) the brain never saw.
//!
//! Each seed's brain learns once, clean, in the learning arena (the protocol of
//! [`run_seed_from`]); then every condition tests it, frozen, against the fixed and random
//! mixes on a fresh world of the same seed: "learned clean, tested noisy". The chapter's robot
//! learns in one arena and is tested in another (§7.7.3); testing a brain in conditions it
//! did not learn in asks the same question of noise. The generated arena of seed S is
//! `arena generate --seed S` (a SPARK testing arena of 7 obstacles and 10 numbered targets).

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::learning::random_test_controller;
use super::report::TableCell;
use super::testing::TestRun;
use super::{run_seed_from, SparkArenas, SparkProtocolParams, Table73, TestOutcome};
use crate::behaviour::Modulation;
use crate::control::{BasicController, Controller, SparkBrain, SparkController};
use crate::error::{Error, Result};
use crate::sim::{generate, Arena, ArenaKind, GenerateParams, NoiseSpec};

/// Sensor noise levels of the sweep (fractions of each sensor's range), actuation 0.
pub const SENSOR_LEVELS: [f32; 4] = [0.0, 0.05, 0.10, 0.20];
/// Actuation noise levels (fractions of the commanded turn and step), sensor 0; 0 is the
/// first row of [`SENSOR_LEVELS`].
pub const ACTUATION_LEVELS: [f32; 3] = [0.0, 0.05, 0.10];

/// One condition of the sweep.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Condition {
    /// `--sensor-noise`.
    pub sensor_noise: f32,
    /// `--actuation-noise`.
    pub actuation_noise: f32,
}

/// The noisy conditions in the table's order: sensor 0, 5, 10, 20 %, then actuation 5, 10 %.
pub fn conditions() -> Vec<Condition> {
    let mut c: Vec<Condition> = SENSOR_LEVELS
        .iter()
        .map(|&s| Condition {
            sensor_noise: s,
            actuation_noise: 0.0,
        })
        .collect();
    c.extend(ACTUATION_LEVELS.iter().skip(1).map(|&a| Condition {
        sensor_noise: 0.0,
        actuation_noise: a,
    }));
    c
}

/// One row: a condition and the three mixes' tests over the seeds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RobustnessRow {
    /// The noise.
    pub condition: Condition,
    /// Fixed, random and learned, mean ± 95 % CI over the seeds.
    pub table: Table73,
    /// Learned below both fixed and random in actions per target, the 95 % intervals apart.
    pub learned_wins: bool,
}

/// One seed's tests.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SeedTests {
    /// The seed.
    pub seed: u64,
    /// (fixed, random, learned) per condition, in [`conditions`]' order.
    pub noisy: Vec<[TestOutcome; 3]>,
    /// (fixed, random, learned) on the generated arena of this seed.
    pub generated: [TestOutcome; 3],
}

/// The sweep over the seeds.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RobustnessReport {
    /// The seeds (and the generated arenas' seeds).
    pub seeds: Vec<u64>,
    /// One row per condition.
    pub rows: Vec<RobustnessRow>,
    /// The three mixes on the generated arenas (clean).
    pub generated: RobustnessRow,
    /// Each seed's tests.
    pub per_seed: Vec<SeedTests>,
    /// Wall time, s.
    pub elapsed_s: f64,
}

impl RobustnessReport {
    /// The conditions where learned does not win (intervals apart, below both), in words.
    pub fn where_learned_stops_winning(&self) -> Vec<String> {
        self.rows
            .iter()
            .filter(|r| !r.learned_wins)
            .map(|r| condition_name(&r.condition))
            .chain((!self.generated.learned_wins).then(|| "the generated arenas".to_string()))
            .collect()
    }
}

/// "sensor 5 %", "actuation 10 %", "no noise".
pub fn condition_name(c: &Condition) -> String {
    let (s, a) = (100.0 * c.sensor_noise, 100.0 * c.actuation_noise);
    if s == 0.0 && a == 0.0 {
        "no noise".into()
    } else if a == 0.0 {
        format!("sensor {s:.0} %")
    } else if s == 0.0 {
        format!("actuation {a:.0} %")
    } else {
        format!("sensor {s:.0} %, actuation {a:.0} %")
    }
}

fn row(condition: Condition, tests: Vec<&[TestOutcome; 3]>) -> RobustnessRow {
    let table = Table73 {
        fixed: TableCell::of(tests.iter().map(|t| &t[0])),
        random: TableCell::of(tests.iter().map(|t| &t[1])),
        learned: TableCell::of(tests.iter().map(|t| &t[2])),
    };
    let below = |a: &TableCell, b: &TableCell| {
        a.actions.mean + a.actions.ci95 < b.actions.mean - b.actions.ci95
    };
    RobustnessRow {
        condition,
        learned_wins: below(&table.learned, &table.fixed) && below(&table.learned, &table.random),
        table,
    }
}

/// The three tests of `brain` (learned) and the baselines in `arena`, each on a fresh world of
/// `seed`, as [`run_seed_from`] runs Table 7.3's.
fn three_tests(
    arena: &Arena,
    p: &SparkProtocolParams,
    brain: &SparkBrain,
    seed: u64,
) -> Result<[TestOutcome; 3]> {
    let tests = TestRun {
        arena,
        seed,
        params: p,
        record_trajectory: false,
        plan: None,
        phase: "test",
    };
    let test = |c: &mut dyn Controller| tests.run(c);
    let fixed = test(&mut BasicController::new(
        p.spark.behaviours.clone(),
        Modulation::uniform(),
    ))?;
    let random = test(random_test_controller(p, &brain.params, seed)?.as_mut())?;
    let mut learned = SparkController::from_brain(brain.clone(), seed)?;
    learned.set_learning(false);
    let learned = test(&mut learned)?;
    Ok([fixed, random, learned])
}

/// `arena` with the condition's noise (and nothing else of its own noise).
fn noisy(arena: &Arena, c: &Condition) -> Arena {
    Arena {
        noise: NoiseSpec::with_overrides(None, Some(c.sensor_noise), Some(c.actuation_noise)),
        ..arena.clone()
    }
}

/// Test one seed's `brain` under every condition and on its generated arena.
pub fn test_seed(
    arenas: &SparkArenas,
    params: &SparkProtocolParams,
    brain: &SparkBrain,
    seed: u64,
) -> Result<SeedTests> {
    let mut out = Vec::new();
    for c in conditions() {
        out.push(three_tests(
            &noisy(&arenas.testing, &c),
            params,
            brain,
            seed,
        )?);
    }
    let generated = generate::generate(&GenerateParams::new(seed, ArenaKind::Spark))?;
    Ok(SeedTests {
        seed,
        noisy: out,
        generated: three_tests(&generated, params, brain, seed)?,
    })
}

/// The report of seeds' tests.
pub fn report(per_seed: Vec<SeedTests>, elapsed_s: f64) -> RobustnessReport {
    let rows = conditions()
        .into_iter()
        .enumerate()
        .map(|(i, c)| row(c, per_seed.iter().map(|s| &s.noisy[i]).collect()))
        .collect();
    let generated = row(
        Condition {
            sensor_noise: 0.0,
            actuation_noise: 0.0,
        },
        per_seed.iter().map(|s| &s.generated).collect(),
    );
    RobustnessReport {
        seeds: per_seed.iter().map(|s| s.seed).collect(),
        rows,
        generated,
        per_seed,
        elapsed_s,
    }
}

/// The sweep: for each seed (in parallel) learn a brain clean with the protocol of
/// [`run_seed_from`] (from `initial` if given) unless `brains` gives it, then test it under
/// every condition. `progress` is called after every learning target.
pub fn run_sweep(
    arenas: &SparkArenas,
    params: &SparkProtocolParams,
    initial: Option<&SparkBrain>,
    seeds: &[u64],
    brains: Option<&[SparkBrain]>,
    progress: &(dyn Fn() + Sync),
) -> Result<RobustnessReport> {
    params.validate()?;
    if seeds.is_empty() {
        return Err(Error::InvalidParam("at least one seed".into()));
    }
    if let Some(b) = brains {
        if b.len() != seeds.len() {
            return Err(Error::InvalidParam(format!(
                "{} brains for {} seeds",
                b.len(),
                seeds.len()
            )));
        }
    }
    let start = std::time::Instant::now();
    let per_seed: Result<Vec<SeedTests>> = seeds
        .par_iter()
        .enumerate()
        .map(|(i, &seed)| {
            let brain = match brains {
                Some(b) => b[i].clone(),
                None => run_seed_from(arenas, params, initial, seed, true, progress)?
                    .brain
                    .ok_or_else(|| Error::InvalidParam("the learning kept no brain".into()))?,
            };
            test_seed(arenas, params, &brain, seed)
        })
        .collect();
    Ok(report(per_seed?, start.elapsed().as_secs_f64()))
}
