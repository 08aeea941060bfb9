//! Collision regressions on any arena (issue 17): run fixed-seed episodes of some controllers
//! on some arenas, keep their ticks, targets and collision counts in a golden JSON file
//! together with the settings that made them, and check later runs against it.
//!
//! The crate's own `tests/golden/collisions.json` is one such file's `counts`; `spark-rover
//! regress` makes them for a user's arenas, controllers and brains.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::control::{
    controller_by_name, Controller, Episode, EpisodeLimits, SparkBrain, SparkController,
};
use crate::error::{Error, Result};
use crate::sim::{Arena, World};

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

/// One episode's counts.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Counts {
    /// Ticks run.
    pub ticks: u64,
    /// Targets reached.
    pub targets_found: u64,
    /// Collisions (actions in contact, the world's default count).
    pub collisions: u64,
    /// Contact starts.
    pub contact_starts: u64,
    /// Collisions per target reached, in order.
    pub collisions_per_target: Vec<u64>,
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
    /// Check the settings.
    pub fn validate(&self) -> Result<()> {
        let bad = |what: &str| Err(Error::InvalidParam(format!("regress: {what}")));
        if self.arenas.is_empty() {
            return bad("at least one arena");
        }
        if self.controllers.is_empty() {
            return bad("at least one controller");
        }
        if self.seeds.is_empty() {
            return bad("at least one seed");
        }
        if self.targets == 0 || self.max_ticks == 0 {
            return bad("targets and max_ticks must be ≥ 1");
        }
        for c in &self.controllers {
            controller_by_name(c, 0)?;
        }
        Ok(())
    }
}

/// `path` resolved against `base` (the golden file's folder) unless absolute.
fn resolve(base: &Path, path: &Path) -> PathBuf {
    if path.is_absolute() {
        path.to_path_buf()
    } else {
        base.join(path)
    }
}

/// Run every episode of `spec`, paths resolved against `base`.
pub fn compute(spec: &RegressSpec, base: &Path) -> Result<BTreeMap<String, Counts>> {
    spec.validate()?;
    let brain = spec
        .spark_brain
        .as_ref()
        .map(|p| SparkBrain::load(&resolve(base, p)))
        .transpose()?;
    let mut out = BTreeMap::new();
    for path in &spec.arenas {
        let arena = Arena::load(resolve(base, path))?;
        for name in &spec.controllers {
            for &seed in &spec.seeds {
                let mut controller: Box<dyn Controller> = match (name.as_str(), &brain) {
                    ("spark", Some(b)) => {
                        let mut c = SparkController::from_brain(b.clone(), seed)?;
                        c.set_learning(false);
                        Box::new(c)
                    }
                    _ => controller_by_name(name, seed)?,
                };
                let mut world = World::new(&arena, seed)?;
                let limits = EpisodeLimits {
                    max_ticks: spec.max_ticks,
                    targets: Some(spec.targets),
                };
                let s = Episode::run(&mut world, controller.as_mut(), limits, &mut ())?;
                out.insert(
                    format!("{}/{name}/seed{seed}", arena.name),
                    Counts {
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
    Ok(out)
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

/// `path` as seen from `base` (relative when both resolve, else as given).
pub fn relative_to(base: &Path, path: &Path) -> PathBuf {
    match (std::fs::canonicalize(base), std::fs::canonicalize(path)) {
        (Ok(b), Ok(p)) => pathdiff::diff_paths(&p, &b).unwrap_or(p),
        _ => path.to_path_buf(),
    }
}
