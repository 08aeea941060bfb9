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

use super::learning::{fixed_test_controller, random_test_controller};
use super::report::TableCell;
use super::testing::TestRun;
use super::{run_seed_from, SparkArenas, SparkProtocolParams, Table73, TestOutcome};
use crate::control::{Controller, SparkBrain, SparkController};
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
    /// Learned below both fixed and random in actions per target, the 95 % intervals apart
    /// ([`RULE`]); false for a single seed, which has no interval.
    pub learned_wins: bool,
}

/// The rule a row's "learned wins" applies, in words.
pub const RULE: &str = "learned wins a condition when the top of its 95 % interval of actions \
    per target (mean + t(0.975, n-1)*s/sqrt(n) over the n seeds) is below the bottom of both \
    fixed's and random's (mean - the same half-width)";

/// The half-width of a 95 % interval of a mean of `n` seeds, in seed-to-seed standard
/// deviations: t(0.975, n − 1)/√n (8.98 at 2 seeds, 2.48 at 3, 0.92 at 7); `None` below 2
/// seeds, which have no spread.
pub fn interval_factor(n: usize) -> Option<f64> {
    use statrs::distribution::{ContinuousCDF, StudentsT};
    if n < 2 {
        return None;
    }
    let t = StudentsT::new(0.0, 1.0, (n - 1) as f64)
        .ok()?
        .inverse_cdf(0.975);
    Some(t / (n as f64).sqrt())
}

/// The fewest seeds from which a mean's 95 % interval is narrower than one seed-to-seed
/// standard deviation ([`interval_factor`] below 1): 7. The rule asks learned's mean to sit
/// below each baseline's by more than `interval_factor(n)` times the two mixes' standard
/// deviations added; below this count that is more than their whole spread across seeds, so
/// learned can pass only by a margin larger than the seeds' own scatter, and a failed row
/// says nothing.
pub fn min_conclusive_seeds() -> usize {
    (2..)
        .find(|&n| interval_factor(n).is_some_and(|k| k < 1.0))
        .expect("t(0.975, n-1)/sqrt(n) falls below 1")
}

/// What a row's test says under [`RULE`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// The intervals are apart: learned is below both baselines.
    Wins,
    /// Learned's mean is not below both baselines' means: more seeds at this spread will
    /// not make it win.
    DoesNotWin,
    /// Learned's mean is below both, but the intervals overlap (or one seed has none):
    /// too few seeds to conclude. `seeds_needed`: the fewest seeds at which the rule would
    /// pass were the means and standard deviations as they are now (`None` for one seed).
    TooFewSeeds { seeds_needed: Option<usize> },
}

/// The fewest seeds, up to 10 000, at which learned's interval would sit below `baseline`'s
/// with the means and standard deviations of these cells; `None` for fewer than 2 seeds, or
/// when learned's mean is not below.
fn seeds_to_separate(learned: &TableCell, baseline: &TableCell) -> Option<usize> {
    let sd = |c: &TableCell| Some(c.actions.ci95 / interval_factor(c.actions.n)?);
    let spread = sd(learned)? + sd(baseline)?;
    let gap = baseline.actions.mean - learned.actions.mean;
    if gap.is_nan() || gap <= 0.0 {
        return None;
    }
    (2..=10_000).find(|&n| interval_factor(n).is_some_and(|k| k * spread < gap))
}

impl RobustnessRow {
    /// The row under [`RULE`].
    pub fn verdict(&self) -> Verdict {
        let t = &self.table;
        if self.learned_wins {
            return Verdict::Wins;
        }
        let below = |b: &TableCell| t.learned.actions.mean < b.actions.mean;
        if !(below(&t.fixed) && below(&t.random)) {
            return Verdict::DoesNotWin;
        }
        let needed = [&t.fixed, &t.random]
            .iter()
            .map(|b| seeds_to_separate(&t.learned, b))
            .collect::<Option<Vec<usize>>>()
            .map(|v| v.into_iter().max().unwrap_or(2));
        Verdict::TooFewSeeds {
            seeds_needed: needed,
        }
    }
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

    /// The conditions, in words, whose [`Verdict`] `keep` accepts.
    pub fn conditions_where(&self, keep: impl Fn(&Verdict) -> bool) -> Vec<String> {
        self.rows
            .iter()
            .filter(|r| keep(&r.verdict()))
            .map(|r| condition_name(&r.condition))
            .chain(keep(&self.generated.verdict()).then(|| "the generated arenas".to_string()))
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
        learned_wins: tests.len() >= 2
            && below(&table.learned, &table.fixed)
            && below(&table.learned, &table.random),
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
        interrupts_learning: false,
    };
    let test = |c: &mut dyn Controller| tests.run(c);
    let fixed = test(&mut fixed_test_controller(p, &brain.params, seed)?)?;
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::MeanCi;

    fn cell(mean: f64, ci95: f64, n: usize) -> TableCell {
        let m = MeanCi { mean, ci95, n };
        TableCell {
            actions: m,
            collisions: m,
            failures: 0,
        }
    }

    #[test]
    fn the_rule_needs_seven_seeds_for_an_interval_under_one_standard_deviation() {
        // t(0.975, 1)/√2 = 12.706/1.414; t(0.975, 5)/√6 = 1.050; t(0.975, 6)/√7 = 0.925.
        assert!((interval_factor(2).unwrap() - 8.985).abs() < 1e-3);
        assert!((interval_factor(6).unwrap() - 1.0494).abs() < 1e-3);
        assert!((interval_factor(7).unwrap() - 0.9248).abs() < 1e-3);
        assert_eq!(interval_factor(1), None);
        assert_eq!(min_conclusive_seeds(), 7);
    }

    #[test]
    fn a_row_below_both_means_with_overlapping_intervals_has_too_few_seeds() {
        // The 2-seed no-noise row: learned 27.1 ± 3.8, fixed 175.3 ± 0.0, random 209.1 ±
        // 1588.9 (sd 176.8): the gap of 182 exceeds 176.8 + 0.4 times t/√n from 7 seeds.
        let r = RobustnessRow {
            condition: conditions()[0],
            table: Table73 {
                fixed: cell(175.3, 0.0, 2),
                random: cell(209.1, 1588.9, 2),
                learned: cell(27.1, 3.8, 2),
            },
            learned_wins: false,
        };
        assert_eq!(
            r.verdict(),
            Verdict::TooFewSeeds {
                seeds_needed: Some(7)
            }
        );
        let mut worse = r.clone();
        worse.table.learned = cell(180.0, 3.8, 2);
        assert_eq!(worse.verdict(), Verdict::DoesNotWin);
        let mut one = r.clone();
        one.table = Table73 {
            fixed: cell(175.3, 0.0, 1),
            random: cell(209.1, 0.0, 1),
            learned: cell(27.1, 0.0, 1),
        };
        assert_eq!(one.verdict(), Verdict::TooFewSeeds { seeds_needed: None });
    }
}
