use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::behaviours::BehaviourWeights;
use super::{run_seed_from, SeedRun, SparkArenas, SparkProtocolParams, StoppedBy, TestOutcome};
use crate::control::SparkBrain;
use crate::error::{Error, Result};
use crate::experiment::{mean_ci95, MeanCi};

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
    pub(super) fn of<'a>(tests: impl Iterator<Item = &'a TestOutcome> + Clone) -> Self {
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
    /// Random modulation ([`RandomReading`](super::RandomReading)).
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

/// The checks of the Table 7.3 report: learned against fixed and random (Table 7.3: learned /
/// fixed is 0.17 in actions and 0.05 in collisions).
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
    /// For a behaviour set other than the chapter's three: each behaviour's learned weight in
    /// the final tests against the fixed mix's 1/N, with the verdicts of
    /// [`WEIGHT_RULE`](super::WEIGHT_RULE) (absent for the chapter's set).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub behaviours: Option<BehaviourWeights>,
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
        behaviours: super::behaviours::behaviour_weights(
            &runs,
            apart_below(&table.learned.actions, &table.fixed.actions),
        ),
        acceptance,
        per_seed: runs,
        elapsed_s,
    }
}

/// Run the protocol for every seed in parallel (rayon), each from a fresh brain or from
/// `initial`. The first seed keeps the figures' data. `progress` is called after every
/// learning target of any seed.
pub fn run_seeds(
    arenas: &SparkArenas,
    params: &SparkProtocolParams,
    initial: Option<&SparkBrain>,
    seeds: &[u64],
    progress: &(dyn Fn() + Sync),
) -> Result<SparkReport> {
    params.validate()?;
    if seeds.is_empty() {
        return Err(Error::InvalidParam("at least one seed".into()));
    }
    let start = std::time::Instant::now();
    let runs: Result<Vec<SeedRun>> = seeds
        .par_iter()
        .enumerate()
        .map(|(i, &seed)| run_seed_from(arenas, params, initial, seed, i == 0, progress))
        .collect();
    Ok(report(
        runs?,
        params.test_every_actions,
        start.elapsed().as_secs_f64(),
    ))
}
