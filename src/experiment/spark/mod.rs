//! The SPARK protocol and Table 7.3 (§7.5–§7.7): learn the behaviour modulation in the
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

mod behaviours;
mod learning;
mod readings;
mod report;
pub mod robustness;
mod testing;
#[cfg(test)]
mod tests;

pub use behaviours::{
    behaviour_weights, weights_table, BehaviourWeight, BehaviourWeights, WeightVerdict, WEIGHT_RULE,
};
pub use learning::{
    run_seed, run_seed_from, LearningSummary, ModulationSample, SeedRun, SeedWeights, SparkArenas,
    StoppedBy, TestPoint,
};
pub use readings::{
    readings_table, CappedTarget, RandomReading, Reading, SparkProtocolParams, READINGS,
};
pub use report::{
    report, run_seeds, Acceptance, CurvePoint, LearningStats, SparkReport, Table73, TableCell,
};
pub use testing::{TestOutcome, TestTarget};
