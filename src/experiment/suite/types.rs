use std::collections::BTreeMap;
use std::fmt;
use std::path::PathBuf;

use serde::{Deserialize, Serialize};

/// The default of [`Suite::targets`].
pub const DEFAULT_TARGETS: u64 = 10;
/// The default of [`Suite::max_ticks`].
pub const DEFAULT_MAX_TICKS: u64 = 50_000;

fn default_targets() -> u64 {
    DEFAULT_TARGETS
}

fn default_max_ticks() -> u64 {
    DEFAULT_MAX_TICKS
}

/// A regression suite: every arena × controller × seed, each episode until `targets` targets
/// or `max_ticks` ticks. Paths are relative to the suite file's folder (absolute when given
/// so); `arenas/NAME.ron` of a shipped arena falls back to its built-in copy when no such file
/// exists.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Suite {
    /// Arena files (RON). Episodes are keyed by each arena's `name`, so the names must differ.
    pub arenas: Vec<PathBuf>,
    /// The controllers.
    pub controllers: Vec<SuiteController>,
    /// Seeds (of the world's target draws and the controller's streams).
    pub seeds: Vec<u64>,
    /// Stop an episode after this many targets [default 10].
    #[serde(default = "default_targets")]
    pub targets: u64,
    /// … or after this many ticks [default 50000].
    #[serde(default = "default_max_ticks")]
    pub max_ticks: u64,
    /// The golden file (JSON) [default: the suite file's name with `.golden.json`, beside it].
    #[serde(default)]
    pub golden: Option<PathBuf>,
}

/// One controller of a [`Suite`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SuiteController {
    /// `basic`, `random`, `spark` or `representation`.
    pub controller: String,
    /// Its name in the episode keys (`arena/label/seedS`) [default: `controller`]; needed
    /// to tell apart two entries of one controller.
    #[serde(default)]
    pub label: Option<String>,
    /// spark | representation: a learned brain (RON, from `--save-brain`).
    #[serde(default)]
    pub brain: Option<PathBuf>,
    /// spark | representation: a newborn brain with these constants (a RON file of
    /// `SparkParams` or `RepresentationParams`, the `params` of a saved brain).
    #[serde(default)]
    pub params: Option<PathBuf>,
    /// spark | representation: no exploration, no learning [default: true with `brain`,
    /// false otherwise].
    #[serde(default)]
    pub frozen: Option<bool>,
    /// representation: the contextual layer (memory block) on or off [default: as the
    /// brain's parameters say].
    #[serde(default)]
    pub context: Option<bool>,
    /// basic | random | spark: the basic behaviours to modulate, a list of names
    /// (`behaviours: ["optomotor", "avoidance", "phonotaxis", "wander"]`) [default: the
    /// chapter's three; with `brain` the set it learned with, and another set is refused].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub behaviours: Option<crate::behaviour::BehaviourSet>,
}

impl SuiteController {
    /// The controller `name` with every setting at its default.
    pub fn named(name: &str) -> Self {
        Self {
            controller: name.to_string(),
            label: None,
            brain: None,
            params: None,
            frozen: None,
            context: None,
            behaviours: None,
        }
    }

    /// Its name in the episode keys.
    pub fn label(&self) -> &str {
        self.label.as_deref().unwrap_or(&self.controller)
    }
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

/// A suite's golden file: the counts of every episode, keyed `arena/label/seedS`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SuiteGolden {
    /// The suite that made it, relative to the golden file's folder (for people; not read).
    pub suite: PathBuf,
    /// The counts.
    pub episodes: BTreeMap<String, Counts>,
}

/// One changed count: which episode, which field, the golden value and the new one.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Difference {
    /// `arena/label/seedS`.
    pub episode: String,
    /// `ticks`, `targets_found`, `collisions`, `contact_starts`, `collisions_per_target[i]`
    /// (the first index that differs; when more do, `(first of N entries that differ)`), or
    /// `episode` when
    /// one side has no such episode.
    pub field: String,
    /// The golden file's value (`missing` when it has no such episode).
    pub expected: String,
    /// This run's value (`missing` when the suite no longer has the episode).
    pub got: String,
}

/// What [`check_suite`](super::check_suite) found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SuiteCheck {
    /// The suite file.
    pub suite: PathBuf,
    /// Its golden file.
    pub golden: PathBuf,
    /// Episodes run.
    pub episodes: usize,
    /// Episodes whose counts all match.
    pub matching: usize,
    /// Every changed count, by episode then field.
    pub differences: Vec<Difference>,
}

impl SuiteCheck {
    /// No count changed.
    pub fn passed(&self) -> bool {
        self.differences.is_empty()
    }

    /// The episodes with a difference.
    pub fn failed_episodes(&self) -> Vec<&str> {
        let mut v: Vec<&str> = self
            .differences
            .iter()
            .map(|d| d.episode.as_str())
            .collect();
        v.dedup();
        v
    }

    /// "N of M episodes differ from GOLDEN" (the `regress check` error line).
    pub fn summary(&self) -> String {
        format!(
            "{} of {} episodes differ from {}",
            self.failed_episodes().len(),
            self.matching + self.failed_episodes().len(),
            self.golden.display()
        )
    }
}

impl fmt::Display for SuiteCheck {
    /// `N episodes match`, or a table of the differences (episode, field, expected, got);
    /// [`SuiteCheck::summary`] counts the episodes that differ.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.passed() {
            return write!(f, "{} episodes match", self.episodes);
        }
        let head = ["episode", "field", "expected", "got"];
        let rows: Vec<[&str; 4]> = self
            .differences
            .iter()
            .map(|d| [&*d.episode, &*d.field, &*d.expected, &*d.got])
            .collect();
        let mut width = head.map(|h| h.chars().count());
        for r in &rows {
            for (w, c) in width.iter_mut().zip(r) {
                *w = (*w).max(c.chars().count());
            }
        }
        let lines: Vec<String> = std::iter::once(&head)
            .chain(&rows)
            .map(|r| {
                let line = r
                    .iter()
                    .zip(width)
                    .map(|(c, w)| format!("{c:<w$}"))
                    .collect::<Vec<_>>()
                    .join("  ");
                line.trim_end().to_string()
            })
            .collect();
        write!(f, "{}", lines.join("\n"))
    }
}

/// What [`bless_suite`](super::bless_suite) wrote.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Blessed {
    /// The suite file.
    pub suite: PathBuf,
    /// The golden file written.
    pub golden: PathBuf,
    /// Episodes run.
    pub episodes: usize,
}
