//! Golden regression of the SPARK experiment (§7.7, issue 5): for a few fixed seeds, the
//! per-target actions and collisions on `spark-testing.ron` of the fixed modulation, the
//! random one, and a brain learned by a short fixed-seed run of the protocol (its tests
//! included), pinned in `tests/golden/spark.json`. Any change in the world, the behaviours,
//! the RD-CNN, the perception blocks or the controller shows up here.
//!
//! Regenerate (after a deliberate change, and say why in the commit):
//!
//! ```text
//! SPARK_ROVER_BLESS=1 cargo test --release --test spark_golden
//! ```

mod common;

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};
use spark_rover::experiment::spark::{
    run_seed, SparkArenas, SparkProtocolParams, TestOutcome, TestTarget,
};
use spark_rover::sim::Arena;

const GOLDEN: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden/spark.json");
const SEEDS: [u64; 3] = [1, 2, 3];
/// The short learning run: this many actions, a test every `TEST_EVERY`.
const LEARNING_ACTIONS: u64 = 20_000;
const TEST_EVERY: u64 = 10_000;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Entry {
    actions: Vec<u64>,
    collisions: Vec<u64>,
    found: usize,
}

impl Entry {
    fn of(t: &TestOutcome) -> Self {
        let col = |f: fn(&TestTarget) -> u64| t.targets.iter().map(f).collect();
        Self {
            actions: col(|t| t.actions),
            collisions: col(|t| t.collisions),
            found: t.targets.iter().filter(|t| t.found).count(),
        }
    }
}

fn arenas() -> SparkArenas {
    let load = |name: &str| {
        Arena::load(format!("{}/arenas/{name}.ron", env!("CARGO_MANIFEST_DIR"))).unwrap()
    };
    SparkArenas {
        learning: load("spark-learning"),
        testing: load("spark-testing"),
        record: None,
    }
}

fn compute() -> BTreeMap<String, Entry> {
    let arenas = arenas();
    let params = SparkProtocolParams {
        max_learning_actions: LEARNING_ACTIONS,
        test_every_actions: TEST_EVERY,
        ..SparkProtocolParams::default()
    };
    let mut out = BTreeMap::new();
    for seed in SEEDS {
        let run = run_seed(&arenas, &params, seed, false, &|| {}).unwrap();
        out.insert(format!("seed{seed}/fixed"), Entry::of(&run.fixed));
        out.insert(format!("seed{seed}/random"), Entry::of(&run.random));
        out.insert(format!("seed{seed}/learned"), Entry::of(&run.learned));
        for t in &run.tests {
            out.insert(
                format!("seed{seed}/test_after_{:06}", t.after_actions),
                Entry::of(&t.outcome),
            );
        }
        out.insert(
            format!("seed{seed}/learning"),
            Entry {
                actions: vec![run.learning.actions],
                collisions: vec![run.learning.collisions],
                found: run.learning.targets as usize,
            },
        );
    }
    out
}

#[test]
fn spark_counts_match_the_golden_file() {
    common::check_golden(
        GOLDEN,
        "spark_golden",
        "SPARK behaviour",
        &compute(),
        |now| serde_json::to_string(now).unwrap().replace("},", "},\n") + "\n",
    );
}

#[test]
fn the_same_seed_gives_the_same_run() {
    let arenas = arenas();
    let params = SparkProtocolParams {
        max_learning_actions: 3000,
        test_every_actions: 1000,
        ..SparkProtocolParams::default()
    };
    let a = run_seed(&arenas, &params, 7, true, &|| {}).unwrap();
    let b = run_seed(&arenas, &params, 7, true, &|| {}).unwrap();
    assert_eq!(a.learned, b.learned);
    assert_eq!(a.tests, b.tests);
    assert_eq!(a.brain, b.brain);
    assert_eq!(a.last_modulations, b.last_modulations);
}
