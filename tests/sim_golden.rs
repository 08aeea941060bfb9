//! Golden regression: ticks and collisions (actions in contact, and contact starts beside
//! them) of `basic` and `random` on both SPARK arenas for a few seeds, pinned in
//! `tests/golden/collisions.json`. Any change in physics, sensors, behaviours or arenas shows
//! up here. The episodes are run by `experiment::regress`, a `Suite` of `experiment::suite`,
//! the code behind `spark-rover regress`, so the crate's own regression is the one users get.
//!
//! Regenerate (after a deliberate change, and say why in the commit):
//!
//! ```text
//! SPARK_ROVER_BLESS=1 cargo test --release --test sim_golden
//! ```

mod common;

use std::path::{Path, PathBuf};

use spark_rover::experiment::regress::{compute, RegressSpec};

const GOLDEN: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden/collisions.json");

#[test]
fn collisions_match_the_golden_file() {
    let spec = RegressSpec {
        arenas: ["spark-learning", "spark-testing"]
            .iter()
            .map(|a| PathBuf::from(format!("arenas/{a}.ron")))
            .collect(),
        controllers: vec!["basic".into(), "random".into()],
        seeds: vec![1, 2, 3],
        targets: 10,
        max_ticks: 50_000,
        spark_brain: None,
    };
    let now = compute(&spec, Path::new(env!("CARGO_MANIFEST_DIR"))).unwrap();
    common::check_golden(GOLDEN, "sim_golden", "behaviour", &now, |now| {
        serde_json::to_string_pretty(now).unwrap() + "\n"
    });
}
