//! Statistical check of Table 7.3 (§7.7.3, issue 12): the whole SPARK protocol with its
//! default readings, for seeds 17–22 (not among the seeds 1–16 the readings were measured
//! on), then the learned modulation against the fixed and the random baselines on the same
//! test in `spark-testing.ron`.
//!
//! The chapter: actions per target 166.8 / 176.3 / 28, collisions 95.4 / 40.7 / 5 (fixed /
//! random / learned), i.e. learned / fixed 0.17 and 0.05. The bounds are issue 12's:
//! learned ≤ 0.35× fixed in actions and ≤ 0.25× fixed in collisions, below random on both
//! with the 95 % CIs apart, and no capped learned test target.

use spark_rover::experiment::spark::{run_seeds, SparkArenas, SparkProtocolParams};
use spark_rover::sim::Arena;

const SEEDS: [u64; 6] = [17, 18, 19, 20, 21, 22];

#[test]
fn learned_beats_fixed_and_random_on_both_metrics() {
    let load = |name: &str| {
        Arena::load(format!("{}/arenas/{name}.ron", env!("CARGO_MANIFEST_DIR"))).unwrap()
    };
    let arenas = SparkArenas {
        learning: load("spark-learning"),
        testing: load("spark-testing"),
        record: None,
    };
    let report = run_seeds(
        &arenas,
        &SparkProtocolParams::default(),
        None,
        &SEEDS,
        &|| {},
    )
    .unwrap();
    let t = &report.table_7_3;
    let a = &report.acceptance;
    eprintln!(
        "actions fixed {} random {} learned {}; collisions fixed {} random {} learned {}",
        t.fixed.actions,
        t.random.actions,
        t.learned.actions,
        t.fixed.collisions,
        t.random.collisions,
        t.learned.collisions
    );
    assert!(a.actions_ratio <= 0.35, "actions ratio {}", a.actions_ratio);
    assert!(
        a.collisions_ratio <= 0.25,
        "collisions ratio {}",
        a.collisions_ratio
    );
    assert!(
        a.below_random_actions,
        "{:?} vs {:?}",
        t.learned.actions, t.random.actions
    );
    assert!(
        a.below_random_collisions,
        "{:?} vs {:?}",
        t.learned.collisions, t.random.collisions
    );
    assert_eq!(a.seeds_with_capped_learned_target, 0);
}
