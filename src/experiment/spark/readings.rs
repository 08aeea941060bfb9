use serde::{Deserialize, Serialize};

use crate::control::SparkParams;
use crate::error::{Error, Result};
use crate::sim::WorldParams;

/// One reading of the SPARK task where the chapter is silent or where this project's earlier
/// readings differed: the default, the chapter's words it rests on, and how to run the old
/// one. README's and REPORT's readings tables are this list (a test checks README's).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Reading {
    /// The default reading and the field that holds it (Markdown).
    pub reading: &'static str,
    /// The chapter's words or numbers it follows (Markdown).
    pub chapter: &'static str,
    /// The flag that runs the old reading (Markdown).
    pub old: &'static str,
}

/// The readings of the SPARK task ([`Reading`]).
pub const READINGS: &[Reading] = &[
    Reading {
        reading: "10 px step, one rover diameter (`BehaviourParams::step_px`)",
        chapter: "learned robot: 28 actions per target (Table 7.3) over ≈ 214 px",
        old: "`--step 3`",
    },
    Reading {
        reading: "every behaviour within the 45° turn limit (`BehaviourLimit::TurnLimit`)",
        chapter: "fixed and random \"take a lot of time to reach the target and suffer from many collisions\" (Fig. 7.21)",
        old: "`--behaviour-limit own`",
    },
    Reading {
        reading: "a step stops where it touches, no sliding (`ContactResponse::Stop`)",
        chapter: "95.4 collisions in 166.8 actions: the fixed robot sits pinned",
        old: "`--contact slide`",
    },
    Reading {
        reading: "a collision = an action in contact, contact starts beside it (`CollisionCount`)",
        chapter: "\"average number of collisions needed to find a target\"",
        old: "`--collisions contact-starts`",
    },
    Reading {
        reading: "ρ from DRF in the reward's unit (`DrfUnit::Raw`)",
        chapter: "ρ = DRF − b_q, capped at 1 (7.46)",
        old: "`--drf-unit range`",
    },
    Reading {
        reading: "test target capped at 1000 actions, the test moves on (`CappedTarget::MoveOn`)",
        chapter: "\"10 target findings\" per test",
        old: "`--capped-target end-test`",
    },
    Reading {
        reading: "random modulation drawn once per target (`RandomReading::EveryTarget`)",
        chapter: "\"randomly chosen modulation parameters\"; random 176.3 ≈ fixed 166.8 actions",
        old: "`--random every-action`, `--random untrained-brain`",
    },
];

/// [`READINGS`] as a Markdown table.
pub fn readings_table() -> String {
    let mut t =
        String::from("| reading (default) | the chapter's words | old reading |\n|---|---|---|\n");
    for r in READINGS {
        t.push_str(&format!("| {} | {} | {} |\n", r.reading, r.chapter, r.old));
    }
    t
}

/// What a test does with a target not found within its action cap.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum CappedTarget {
    /// Count it (the cap's actions and its collisions) and move on to the next numbered
    /// target, so every test attempts all its targets and a pinned robot's 1000 actions weigh
    /// in its mean, as the chapter's fixed and random robots' "lot of time" does.
    #[default]
    MoveOn,
    /// Count it and end the test there (the earlier readings, `--earlier-readings`).
    EndTest,
}

/// Which reading of Table 7.3's "randomly chosen modulation parameters" (§7.7.3) the random
/// baseline runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum RandomReading {
    /// A modulation drawn uniformly on the simplex before every action (the earlier readings,
    /// `--earlier-readings`).
    EveryAction,
    /// One modulation drawn per target: the default, chosen by the chapter's printed numbers
    /// and words. Table 7.3's random robot is as slow as the fixed one (176.3 against 166.8
    /// actions per target) and Fig. 7.21 says both "take a lot of time to reach the target
    /// and suffer from many collisions". Of the three readings only this one is as slow as the
    /// fixed mix; the learned robot is below all three (measured in docs/readings.md).
    #[default]
    EveryTarget,
    /// The untrained brain: each pattern's modulation drawn at its first occurrence (7.15)
    /// and never learned, as "at the beginning of the learning phase, the robot randomly
    /// modulates the basic behaviors due to the random initialization of the modulation
    /// parameters" (§7.7.2).
    UntrainedBrain,
}

/// The protocol's constants (§7.7.2, §7.7.3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SparkProtocolParams {
    /// Test every this many learning actions; default 30 000 (§7.7.3).
    pub test_every_actions: u64,
    /// Target findings per test; default 10 (one per numbered position, §7.7.3).
    pub test_targets: u64,
    /// A test target not found within this many actions is capped; default 1000 (this
    /// project's reading: the chapter gives no cap; see docs/readings.md).
    pub test_target_action_cap: u64,
    /// What a test does with a capped target; default [`CappedTarget::MoveOn`].
    #[serde(default)]
    pub capped_target: CappedTarget,
    /// The random baseline's reading; default [`RandomReading::EveryTarget`].
    #[serde(default)]
    pub random: RandomReading,
    /// The world's constants (contact response, collision counting) for learning and tests.
    #[serde(default)]
    pub world: WorldParams,
    /// Stop learning after this many targets; default 5000 (§7.7.2).
    pub max_targets: u64,
    /// The a_q stop: mean a_q over the last `a_q_window` emerged patterns below `a_q_stop`;
    /// defaults 1000 and 1e-4 (§7.7.2).
    pub a_q_window: usize,
    /// See `a_q_window`.
    pub a_q_stop: f64,
    /// Safety cap on the learning actions (this implementation's); default 1 500 000.
    pub max_learning_actions: u64,
    /// Fig. 7.20 keeps the modulations of the first and the last this many actions; default
    /// 30 000.
    pub record_actions: usize,
    /// The controller's constants.
    pub spark: SparkParams,
}

impl Default for SparkProtocolParams {
    fn default() -> Self {
        Self {
            test_every_actions: 30_000,
            test_targets: 10,
            test_target_action_cap: 1000,
            capped_target: CappedTarget::MoveOn,
            random: RandomReading::EveryTarget,
            world: WorldParams::default(),
            max_targets: 5000,
            a_q_window: 1000,
            a_q_stop: 1e-4,
            max_learning_actions: 1_500_000,
            record_actions: 30_000,
            spark: SparkParams::default(),
        }
    }
}

impl SparkProtocolParams {
    /// Restore the earlier readings, the task as this project first ran it (`--earlier-readings`,
    /// docs/spark-earlier-readings.md): 3 px step, sliding contacts counted by their starts,
    /// behaviours at their own limits, DRF in units of RF's span, the random modulation redrawn
    /// every action, a 2000-action cap that ends the test.
    pub fn apply_earlier_readings(&mut self) {
        use crate::behaviour::BehaviourLimit;
        use crate::control::DrfUnit;
        use crate::sim::{CollisionCount, ContactResponse};
        self.spark.behaviours.step_px = 3.0;
        self.spark.behaviours.limit = BehaviourLimit::Own;
        self.spark.drf_unit = DrfUnit::RewardRange;
        self.world.contact = ContactResponse::Slide;
        self.world.collisions = CollisionCount::ContactStarts;
        self.random = RandomReading::EveryAction;
        self.capped_target = CappedTarget::EndTest;
        self.test_target_action_cap = 2000;
    }

    /// Check the protocol's values.
    pub fn validate(&self) -> Result<()> {
        let bad = |what: &str| Error::InvalidParam(format!("SPARK protocol: {what} must be ≥ 1"));
        if self.test_every_actions == 0 {
            return Err(bad("test_every_actions"));
        }
        if self.test_targets == 0 {
            return Err(bad("test_targets"));
        }
        if self.test_target_action_cap == 0 {
            return Err(bad("test_target_action_cap"));
        }
        if self.max_targets == 0 {
            return Err(bad("max_targets"));
        }
        if self.a_q_window == 0 {
            return Err(bad("a_q_window"));
        }
        if !(self.a_q_stop.is_finite()) {
            return Err(Error::InvalidParam(
                "SPARK protocol: a_q_stop must be finite".into(),
            ));
        }
        let step = self.spark.behaviours.step_px;
        if !(step > 0.0 && step <= self.world.max_step_px) {
            return Err(Error::InvalidParam(format!(
                "SPARK step {step} px must be > 0 and ≤ the rover's full speed, {} px",
                self.world.max_step_px
            )));
        }
        self.spark.validate()
    }
}
