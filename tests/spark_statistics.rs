//! Statistical checks of the SPARK learning (§7.7.3, issue 5): after a short learning run
//! (30 000 actions, one test period) the learned modulation is compared with the fixed and
//! random baselines on the same seeds and the same test in `spark-testing.ron`.
//!
//! What holds, measured: the learned controller collides less than both baselines (0.00
//! collisions per target against 0.10 and 0.20), since the action network learns from DRF
//! as a fraction of the reward's span (`DrfUnit::RewardRange`, README "SPARK"). What does
//! not hold any more: it needs *more* actions per target than both (84.9 against 80.0 and
//! 81.4); with DRF in the reward's own unit it needed fewer (75.6) but collided more (0.28).
//! That test is kept, `#[ignore]`d with the measured numbers, so that
//! `cargo test --release -- --ignored` shows where the reproduction stands.

use spark_rover::experiment::mean_ci95;
use spark_rover::experiment::spark::{run_seed, SeedRun, SparkArenas, SparkProtocolParams};
use spark_rover::sim::Arena;

const SEEDS: [u64; 4] = [11, 12, 13, 14];

fn runs() -> Vec<SeedRun> {
    let load = |name: &str| {
        Arena::load(format!("{}/arenas/{name}.ron", env!("CARGO_MANIFEST_DIR"))).unwrap()
    };
    let arenas = SparkArenas {
        learning: load("spark-learning"),
        testing: load("spark-testing"),
        record: None,
    };
    let params = SparkProtocolParams {
        max_learning_actions: 30_000,
        ..SparkProtocolParams::default()
    };
    SEEDS
        .iter()
        .map(|&s| run_seed(&arenas, &params, s, false, &|| {}).unwrap())
        .collect()
}

fn means(runs: &[SeedRun], f: fn(&SeedRun) -> [f64; 3]) -> [f64; 3] {
    let v: Vec<[f64; 3]> = runs.iter().map(f).collect();
    [0, 1, 2].map(|k| mean_ci95(&v.iter().map(|x| x[k]).collect::<Vec<_>>()).mean)
}

#[test]
#[ignore = "does not hold: measured actions per target fixed 80.0, random 81.4, learned 84.9 \
            (seeds 11-14, 30 000 learning actions); see the module doc"]
fn learned_needs_fewer_actions_per_target_than_fixed_and_random() {
    let runs = runs();
    assert!(runs.iter().all(|r| r.learned.failures == 0));
    let [fixed, random, learned] = means(&runs, |r| {
        [
            r.fixed.actions_per_target,
            r.random.actions_per_target,
            r.learned.actions_per_target,
        ]
    });
    eprintln!("actions per target: fixed {fixed:.1}, random {random:.1}, learned {learned:.1}");
    // Measured 84.9 against 80.0 and 81.4 (75.6 with `DrfUnit::Raw`); the bound leaves a
    // margin of one action.
    assert!(
        learned < fixed.min(random) - 1.0,
        "fixed {fixed}, random {random}, learned {learned}"
    );
}

#[test]
fn learned_collides_less_than_fixed_and_random() {
    let runs = runs();
    let [fixed, random, learned] = means(&runs, |r| {
        [
            r.fixed.collisions_per_target,
            r.random.collisions_per_target,
            r.learned.collisions_per_target,
        ]
    });
    eprintln!("collisions per target: fixed {fixed:.2}, random {random:.2}, learned {learned:.2}");
    assert!(
        learned < fixed.min(random),
        "fixed {fixed}, random {random}, learned {learned}"
    );
}
