//! Collision regressions on any arena: run fixed-seed episodes of some controllers
//! on some arenas, keep their ticks, targets and collision counts in a golden JSON file
//! together with the settings that made them, and check later runs against it.
//!
//! The crate's own `tests/golden/collisions.json` is one such file's `counts`; `spark-rover
//! regress --golden` makes them for a user's arenas, controllers and brains. This is the
//! command-line form of a [`Suite`] (`spark-rover regress bless|check --suite`, the same
//! episodes run by the same [`Suite::run`]).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

pub use super::suite::{relative_to, Counts};
use super::suite::{Suite, SuiteController};
use crate::error::Result;

/// What a regression runs: every arena × controller × seed, each episode until `targets`
/// targets or `max_ticks` ticks. Arena and brain paths are relative to the golden file's folder
/// (absolute when given so).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RegressSpec {
    /// Arena files (RON).
    pub arenas: Vec<PathBuf>,
    /// Controller names (`basic`, `random`, `spark`, `representation`).
    pub controllers: Vec<String>,
    /// Seeds.
    pub seeds: Vec<u64>,
    /// Stop an episode after this many targets.
    pub targets: u64,
    /// … or after this many ticks.
    pub max_ticks: u64,
    /// A SPARK brain (RON) that the `spark` controller runs frozen (no learning, no
    /// exploration); without it `spark` is a fresh, learning brain.
    #[serde(default)]
    pub spark_brain: Option<PathBuf>,
}

/// A golden file: the settings and the counts they gave, keyed `arena/controller/seedS`
/// (`arena` is the arena's `name`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Golden {
    /// What was run.
    pub spec: RegressSpec,
    /// What it gave.
    pub counts: BTreeMap<String, Counts>,
}

impl RegressSpec {
    /// The same episodes as a [`Suite`]: the `spark` controller runs `spark_brain`, frozen,
    /// when one is given.
    pub fn to_suite(&self) -> Suite {
        Suite {
            arenas: self.arenas.clone(),
            controllers: self
                .controllers
                .iter()
                .map(|c| SuiteController {
                    brain: (c == "spark").then(|| self.spark_brain.clone()).flatten(),
                    ..SuiteController::named(c)
                })
                .collect(),
            seeds: self.seeds.clone(),
            targets: self.targets,
            max_ticks: self.max_ticks,
            golden: None,
        }
    }

    /// Check the settings (as [`Suite::validate`]).
    pub fn validate(&self) -> Result<()> {
        self.to_suite().validate(Path::new("regress"))
    }
}

/// Run every episode of `spec`, paths resolved against `base`: [`Suite::run`] of
/// [`RegressSpec::to_suite`] (errors name `base` as the file).
pub fn compute(spec: &RegressSpec, base: &Path) -> Result<BTreeMap<String, Counts>> {
    spec.to_suite().run(base, base)
}

/// The differences between golden and current counts, one line per episode that differs
/// (empty when they agree).
pub fn differences(
    golden: &BTreeMap<String, Counts>,
    now: &BTreeMap<String, Counts>,
) -> Vec<String> {
    let show = |c: Option<&Counts>| match c {
        None => "missing".to_string(),
        Some(c) => format!(
            "{} ticks, {} targets, {} collisions, {} contact starts",
            c.ticks, c.targets_found, c.collisions, c.contact_starts
        ),
    };
    golden
        .keys()
        .chain(now.keys())
        .collect::<std::collections::BTreeSet<_>>()
        .into_iter()
        .filter(|k| golden.get(*k) != now.get(*k))
        .map(|k| {
            format!(
                "{k}: golden {}; now {}",
                show(golden.get(k)),
                show(now.get(k))
            )
        })
        .collect()
}
