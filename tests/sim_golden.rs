//! Golden regression: ticks and collisions (actions in contact, and contact starts beside
//! them) of `basic` and `random` on both SPARK arenas for a few seeds, pinned in
//! `tests/golden/collisions.json`. Any change in physics, sensors,
//! behaviours or arenas shows up here.
//!
//! Regenerate (after a deliberate change, and say why in the commit):
//!
//! ```text
//! SPARK_ROVER_BLESS=1 cargo test --release --test sim_golden
//! ```

mod common;

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};
use spark_rover::control::{controller_by_name, Episode, EpisodeLimits};
use spark_rover::sim::{Arena, World};

const GOLDEN: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden/collisions.json");
const ARENAS: [&str; 2] = ["spark-learning", "spark-testing"];
const CONTROLLERS: [&str; 2] = ["basic", "random"];
const SEEDS: [u64; 3] = [1, 2, 3];
/// Each episode: until 10 targets, capped at this many ticks.
const TARGETS: u64 = 10;
const TICK_CAP: u64 = 50_000;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Entry {
    ticks: u64,
    targets_found: u64,
    collisions: u64,
    contact_starts: u64,
    collisions_per_target: Vec<u64>,
}

fn compute() -> BTreeMap<String, Entry> {
    let mut out = BTreeMap::new();
    for arena_name in ARENAS {
        let path = format!("{}/arenas/{arena_name}.ron", env!("CARGO_MANIFEST_DIR"));
        let arena = Arena::load(&path).unwrap();
        for controller in CONTROLLERS {
            for seed in SEEDS {
                let mut world = World::new(&arena, seed).unwrap();
                let mut c = controller_by_name(controller, seed).unwrap();
                let limits = EpisodeLimits {
                    max_ticks: TICK_CAP,
                    targets: Some(TARGETS),
                };
                let s = Episode::run(&mut world, c.as_mut(), limits, &mut ()).unwrap();
                out.insert(
                    format!("{arena_name}/{controller}/seed{seed}"),
                    Entry {
                        ticks: s.ticks,
                        targets_found: s.targets_found,
                        collisions: s.collisions,
                        contact_starts: world.contact_starts_total(),
                        collisions_per_target: s.per_target.iter().map(|t| t.collisions).collect(),
                    },
                );
            }
        }
    }
    out
}

#[test]
fn collisions_match_the_golden_file() {
    common::check_golden(GOLDEN, "sim_golden", "behaviour", &compute(), |now| {
        serde_json::to_string_pretty(now).unwrap() + "\n"
    });
}
