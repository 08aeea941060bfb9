//! What the episode benches share (`mod common;` in `episode.rs` and `live.rs`): the arena,
//! the world and controller of seed 1, a bench recording's metadata, one episode with or
//! without an observer, and the helpers of their interleaved measurements.

use spark_rover::control::{
    controller_by_name, Controller, Episode, EpisodeLimits, EpisodeSummary,
};
use spark_rover::record::{McapObserver, RunMetadata};
use spark_rover::sim::{Arena, World};

/// `arenas/spark-testing.ron`, the arena of the episode benches.
pub fn arena() -> Arena {
    Arena::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/arenas/spark-testing.ron"
    ))
    .expect("spark-testing.ron loads")
}

/// A fresh world on `arena` and the controller named `controller`, both of seed 1.
pub fn setup(arena: &Arena, controller: &str) -> (World, Box<dyn Controller>) {
    (
        World::new(arena, 1).expect("world"),
        controller_by_name(controller, 1).expect("controller"),
    )
}

/// The metadata of a bench recording of `controller` on spark-testing, seed 1.
pub fn metadata(controller: &str) -> RunMetadata {
    RunMetadata {
        arena: "spark-testing".into(),
        controller: controller.into(),
        seed: 1,
        version: "bench".into(),
        parameters: Default::default(),
    }
}

/// `ticks` control ticks of the episode, observed by `observer` if any (else by none).
pub fn run(
    world: &mut World,
    controller: &mut dyn Controller,
    ticks: u64,
    observer: Option<&mut McapObserver>,
) -> EpisodeSummary {
    let limits = EpisodeLimits::ticks(ticks);
    match observer {
        Some(o) => Episode::run(world, controller, limits, o),
        None => Episode::run(world, controller, limits, &mut ()),
    }
    .expect("episode")
}

/// CPU time of this thread or of the whole process, seconds.
pub fn cpu_s(clock: libc::clockid_t) -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid timespec to write into; the clock ids are the standard ones.
    unsafe { libc::clock_gettime(clock, &mut ts) };
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}

/// The median of `v` (the upper one of an even count).
pub fn median(v: &[f64]) -> f64 {
    let mut v = v.to_vec();
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}
