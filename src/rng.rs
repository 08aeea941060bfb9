//! Every random number in spark-rover comes from one ChaCha8 generator per concern: the key is
//! the run's seed, the stream number is the concern's, listed here so that no two concerns
//! share one (a test checks it). A concern with its own stream keeps its draws when another
//! concern's use of randomness changes (same seed and same build give the same numbers).

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Stream of the RD-CNN pattern statistics' random trials (Table 7.1, Fig. 7.6, basins):
/// stream 0, which `ChaCha8Rng::seed_from_u64(seed)` starts on.
pub const STREAM_TRIALS: u64 = 0;
/// Stream of the world's target placement (`ReappearRandomFree`).
pub const STREAM_TARGETS: u64 = 1;
/// Stream of a controller's own randomness (modulation draws, exploration).
pub const STREAM_CONTROLLER: u64 = 2;
/// Stream of the RD-CNN's initial second-layer state.
pub const STREAM_CNN_INIT: u64 = 3;
/// Stream of the representation layer's sensing neurons' random steps (7.9, 7.10).
pub const STREAM_SENSING: u64 = 4;
/// Stream of the representation layer's random search with no target visible (§7.3.1).
pub const STREAM_SEARCH: u64 = 5;
/// Stream of the representation layer's test-phase random actions: the escape on DRF ≤ 0
/// (`TestEscape::RandomOnDrf`) and the placebo arm's replacement of the memory's actions.
pub const STREAM_REPR_TEST_RANDOM: u64 = 6;
/// Stream of the SPARK sensing neurons' learning draws (7.9): its own concern, so that
/// exploration and CNN noise keep their draws when the afferent learning changes.
pub const STREAM_SPARK_SENSING: u64 = 12;
/// Stream of the distance rays' Gaussian range noise (`noise.range_sigma`, `sim::noise`).
pub const STREAM_RANGE_NOISE: u64 = 13;
/// Stream of the distance rays' dropout draws (`noise.dropout`).
pub const STREAM_DROPOUT: u64 = 14;
/// Stream of the heading noise on each turn (`noise.turn_sigma`).
pub const STREAM_TURN_NOISE: u64 = 15;
/// Stream of the length noise on each step (`noise.step_sigma`).
pub const STREAM_STEP_NOISE: u64 = 16;
/// Stream of `arena generate`'s layout draws.
pub const STREAM_ARENA_LAYOUT: u64 = 17;
/// Stream of the `wander` basic behaviour's random turns.
pub const STREAM_WANDER: u64 = 18;

/// Every stream, with its name.
pub const STREAMS: [(&str, u64); 14] = [
    ("trials", STREAM_TRIALS),
    ("targets", STREAM_TARGETS),
    ("controller", STREAM_CONTROLLER),
    ("cnn_init", STREAM_CNN_INIT),
    ("sensing", STREAM_SENSING),
    ("search", STREAM_SEARCH),
    ("repr_test_random", STREAM_REPR_TEST_RANDOM),
    ("spark_sensing", STREAM_SPARK_SENSING),
    ("range_noise", STREAM_RANGE_NOISE),
    ("dropout", STREAM_DROPOUT),
    ("turn_noise", STREAM_TURN_NOISE),
    ("step_noise", STREAM_STEP_NOISE),
    ("arena_layout", STREAM_ARENA_LAYOUT),
    ("wander", STREAM_WANDER),
];

/// The ChaCha8 generator for one concern: key from `seed`, stream number `stream`
/// (`ChaCha8Rng::seed_from_u64(seed)` then `set_stream(stream)`; rand_chacha 0.9).
pub fn rng_stream(seed: u64, stream: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(stream);
    rng
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng;

    #[test]
    fn every_concern_has_its_own_stream() {
        let mut seen = std::collections::BTreeSet::new();
        for (name, s) in STREAMS {
            assert!(seen.insert(s), "stream {s} ({name}) is used twice");
        }
    }

    #[test]
    fn the_trials_stream_is_the_default_one() {
        let mut a = ChaCha8Rng::seed_from_u64(7);
        let mut b = rng_stream(7, STREAM_TRIALS);
        for _ in 0..8 {
            assert_eq!(a.random::<u64>(), b.random::<u64>());
        }
    }
}
