//! A basic behaviour the crate does not contain, defined here, registered by name, and
//! modulated by a SPARK learning run and its tests (docs/extending.md walks through it).
//!
//! `cargo run --release --example custom_behaviour` learns with the chapter's three behaviours
//! plus `wall-following` on the shipped arenas (4 seeds, a short protocol) and prints Table 7.3
//! for that set and each behaviour's learned weight; `-- --quick` runs a few hundred actions.

use spark_rover::behaviour::{register_behaviour, Behaviour, BehaviourSet, Context};
use spark_rover::experiment::spark::{
    run_seeds, weights_table, SparkArenas, SparkProtocolParams, SparkReport,
};
use spark_rover::sim::{Arena, Observation, SensorRole};

/// Wall following from the side sensors: keep the nearer side's wall at the reading `keep`
/// (in the sensors' [−1, 1] scale), turning away when nearer and toward it when farther,
/// `A_wf = clamp(s·g·(keep − d_s), −1, 1)·max_turn` with `d_s` the nearer side's reading and
/// `s` = +1 for a wall on the right (turn left, away), −1 on the left. Nothing in range on
/// either side proposes no turn.
#[derive(Debug, Clone)]
pub struct WallFollowing {
    /// The side reading to keep, in [−1, 1].
    pub keep: f32,
    /// The gain g.
    pub gain: f32,
}

impl Behaviour for WallFollowing {
    fn name(&self) -> &str {
        "wall-following"
    }

    fn propose(&mut self, obs: &Observation, ctx: &Context<'_>) -> f32 {
        let (left, right) = (obs.scaled(SensorRole::Left), obs.scaled(SensorRole::Right));
        let (side, d) = if right <= left {
            (1.0, right)
        } else {
            (-1.0, left)
        };
        if d >= 1.0 {
            return 0.0;
        }
        (side * self.gain * (self.keep - d)).clamp(-1.0, 1.0) * ctx.params.max_turn_rad
    }
}

/// Register `wall-following`, learn with it and the chapter's three, and test; `quick` runs a
/// few hundred actions on two seeds (for a test), otherwise 4 seeds of a short protocol.
pub fn run(quick: bool) -> spark_rover::error::Result<SparkReport> {
    register_behaviour("wall-following", |_params, _seed| {
        Box::new(WallFollowing {
            keep: 0.0,
            gain: 2.0,
        })
    })?;
    let root = env!("CARGO_MANIFEST_DIR");
    let arenas = SparkArenas {
        learning: Arena::load(format!("{root}/arenas/spark-learning.ron"))?,
        testing: Arena::load(format!("{root}/arenas/spark-testing.ron"))?,
        record: None,
    };
    let mut params = SparkProtocolParams::default();
    params.spark.behaviour_set =
        BehaviourSet::parse("optomotor,avoidance,phonotaxis,wall-following")?;
    let seeds: Vec<u64> = if quick {
        params.max_learning_actions = 300;
        params.test_every_actions = 300;
        params.test_targets = 2;
        params.test_target_action_cap = 100;
        vec![1, 2]
    } else {
        params.max_learning_actions = 150_000;
        (1..=4).collect()
    };
    run_seeds(&arenas, &params, None, &seeds, &|| {})
}

/// The report as text: Table 7.3 for the set, then the behaviours' learned weights.
pub fn table(r: &SparkReport) -> String {
    let t = &r.table_7_3;
    let mut s = format!(
        "Table 7.3 with wall-following, {} seeds (per target, mean ± 95 % CI)\n{:<8} {:>18} {:>18}\n",
        r.seeds.len(),
        "",
        "actions",
        "collisions"
    );
    for (name, c) in [
        ("fixed", t.fixed),
        ("random", t.random),
        ("learned", t.learned),
    ] {
        s.push_str(&format!(
            "{name:<8} {:>18} {:>18}\n",
            format!("{:.1}", c.actions),
            format!("{:.2}", c.collisions)
        ));
    }
    if let Some(w) = &r.behaviours {
        s.push_str(&weights_table(w));
    }
    s
}

#[allow(dead_code)]
fn main() {
    let quick = std::env::args().any(|a| a == "--quick");
    match run(quick) {
        Ok(report) => print!("{}", table(&report)),
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(e.exit_code());
        }
    }
}
