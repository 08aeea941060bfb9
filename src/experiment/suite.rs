//! Regression suites (issue 17): a RON file names arenas, controllers (with brain or parameter
//! files), seeds and limits; [`bless_suite`] runs every arena × controller × seed episode and
//! writes its ticks, targets and collisions to a golden JSON file, [`check_suite`] runs them
//! again (in parallel) and lists every count that changed. `spark-rover regress bless|check
//! --suite FILE.ron` is these two functions; the crate's own `tests/sim_golden.rs` runs its
//! episodes through the same [`Suite::run`].
//!
//! A suite file (paths relative to the suite's folder; `docs/usage.md` has the whole schema):
//!
//! ```text
//! (
//!     arenas: ["arenas/mine.ron", "arenas/other.ron"],
//!     controllers: [
//!         (controller: "basic"),
//!         (controller: "random"),
//!         (controller: "spark", brain: "brains/spark.ron", label: "spark-learned"),
//!     ],
//!     seeds: [1, 2, 3],
//!     targets: 10,        // stop each episode after 10 targets … [default 10]
//!     max_ticks: 50000,   // … or 50000 ticks [default 50000]
//!     golden: "mine.golden.json", // [default: the suite's name with .golden.json, beside it]
//! )
//! ```
//!
//! From `cargo test` in your own crate:
//!
//! ```
//! use spark_rover::experiment::suite::{bless_suite, check_suite};
//!
//! let dir = tempfile::tempdir()?;
//! let suite = dir.path().join("collisions.ron");
//! // `arenas/NAME.ron` of a shipped arena is built in when no such file exists.
//! std::fs::write(
//!     &suite,
//!     r#"(
//!         arenas: ["arenas/spark-testing.ron"],
//!         controllers: [(controller: "basic"), (controller: "random")],
//!         seeds: [1, 2],
//!         targets: 3,
//!     )"#,
//! )?;
//! let blessed = bless_suite(&suite)?; // once, and after a deliberate change
//! assert_eq!(blessed.episodes, 4);
//! assert!(blessed.golden.ends_with("collisions.golden.json"));
//!
//! let check = check_suite(&suite)?; // in the test
//! assert!(check.passed(), "{check}");
//! assert_eq!(check.to_string(), "4 episodes match");
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use std::collections::{BTreeMap, BTreeSet};
use std::fmt;
use std::path::{Path, PathBuf};

use rayon::prelude::*;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use crate::control::{
    BasicController, Controller, Episode, EpisodeLimits, RandomController, ReprMode,
    RepresentationBrain, RepresentationController, RepresentationParams, SparkBrain,
    SparkController, SparkParams, CONTROLLERS,
};
use crate::error::{Error, Result};
use crate::output::parent_of;
use crate::sim::{Arena, World};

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
    /// (the first index that differs, with how many do when more than one), or `episode` when
    /// one side has no such episode.
    pub field: String,
    /// The golden file's value (`missing` when it has no such episode).
    pub expected: String,
    /// This run's value (`missing` when the suite no longer has the episode).
    pub got: String,
}

/// What [`check_suite`] found.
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
}

impl fmt::Display for SuiteCheck {
    /// `N episodes match`, or a table of the differences (episode, field, expected, got)
    /// and a line counting the episodes that differ.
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
        for r in std::iter::once(&head).chain(&rows) {
            let line = r
                .iter()
                .zip(width)
                .map(|(c, w)| format!("{c:<w$}"))
                .collect::<Vec<_>>()
                .join("  ");
            writeln!(f, "{}", line.trim_end())?;
        }
        write!(
            f,
            "{} of {} episodes differ from {}",
            self.failed_episodes().len(),
            self.matching + self.failed_episodes().len(),
            self.golden.display()
        )
    }
}

/// What [`bless_suite`] wrote.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Blessed {
    /// The suite file.
    pub suite: PathBuf,
    /// The golden file written.
    pub golden: PathBuf,
    /// Episodes run.
    pub episodes: usize,
}

fn bad(file: &Path, field: impl Into<String>, reason: impl fmt::Display) -> Error {
    Error::Suite {
        file: file.to_path_buf(),
        field: field.into(),
        reason: reason.to_string(),
    }
}

/// Parse RON `text` (of `file`, named in errors) into `T`, every error naming the field's
/// path (`controllers[1].frozen`) and its line and column. Optional fields take a bare value
/// (`brain: "b.ron"`, not `Some("b.ron")`).
fn parse_ron<T: DeserializeOwned>(text: &str, file: &Path) -> Result<T> {
    let options =
        ron::Options::default().with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME);
    let at = |e: &ron::error::SpannedError| {
        format!(
            "{} (line {}, column {})",
            e.code, e.span.start.line, e.span.start.col
        )
    };
    let mut de = ron::Deserializer::from_str_with_options(text, &options)
        .map_err(|e| bad(file, "(top level)", at(&e)))?;
    let value = match serde_path_to_error::deserialize(&mut de) {
        Ok(v) => v,
        Err(e) => {
            let path = e.path().to_string();
            let field = if path == "." || path == "?" {
                "(top level)".to_string()
            } else {
                path
            };
            let spanned = de.span_error(e.into_inner());
            return Err(bad(file, field, at(&spanned)));
        }
    };
    de.end()
        .map_err(|e| bad(file, "(end)", at(&de.span_error(e))))?;
    Ok(value)
}

/// `path` resolved against `base` unless absolute.
fn resolve(base: &Path, path: &Path) -> PathBuf {
    if path.is_absolute() || base == Path::new(".") {
        path.to_path_buf()
    } else {
        base.join(path)
    }
}

/// A controller ready to be built for each seed.
#[derive(Clone)]
enum Prepared {
    Basic,
    Random,
    Spark {
        brain: Box<SparkBrain>,
        learning: bool,
    },
    Representation {
        brain: Box<RepresentationBrain>,
        mode: ReprMode,
        context: Option<bool>,
    },
}

impl Prepared {
    fn build(&self, seed: u64) -> Result<Box<dyn Controller>> {
        Ok(match self {
            Prepared::Basic => Box::new(BasicController::default()),
            Prepared::Random => Box::new(RandomController::new(seed)),
            Prepared::Spark { brain, learning } => {
                let mut c = SparkController::from_brain(SparkBrain::clone(brain), seed)?;
                c.set_learning(*learning);
                Box::new(c)
            }
            Prepared::Representation {
                brain,
                mode,
                context,
            } => {
                let mut c = RepresentationController::with_brain(
                    RepresentationBrain::clone(brain),
                    *mode,
                    seed,
                )?;
                if let Some(on) = context {
                    c.set_context(*on);
                }
                Box::new(c)
            }
        })
    }
}

impl Suite {
    /// Read and parse the suite file `path` (its paths are not followed yet: [`Suite::run`]
    /// reads them). Errors are [`Error::Suite`], naming the file and the field.
    pub fn load(path: &Path) -> Result<Suite> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| bad(path, "(file)", format!("cannot read: {e}")))?;
        Self::from_ron_str(&text, path)
    }

    /// Parse a suite from RON `text`; `file` names it in errors.
    pub fn from_ron_str(text: &str, file: &Path) -> Result<Suite> {
        let suite: Suite = parse_ron(text, file)?;
        suite.validate(file)?;
        Ok(suite)
    }

    /// Check the settings that need no file: something to run, limits ≥ 1, known controllers,
    /// options only where they apply, no two episodes under one key.
    pub fn validate(&self, file: &Path) -> Result<()> {
        if self.arenas.is_empty() {
            return Err(bad(file, "arenas", "give at least one arena file"));
        }
        if self.controllers.is_empty() {
            return Err(bad(file, "controllers", "give at least one controller"));
        }
        if self.seeds.is_empty() {
            return Err(bad(file, "seeds", "give at least one seed"));
        }
        if self.targets == 0 {
            return Err(bad(file, "targets", "must be ≥ 1"));
        }
        if self.max_ticks == 0 {
            return Err(bad(file, "max_ticks", "must be ≥ 1"));
        }
        let mut seen = BTreeSet::new();
        for (i, s) in self.seeds.iter().enumerate() {
            if !seen.insert(s) {
                return Err(bad(file, format!("seeds[{i}]"), format!("seed {s} twice")));
            }
        }
        let mut labels = BTreeMap::new();
        for (i, c) in self.controllers.iter().enumerate() {
            let at = |f: &str| format!("controllers[{i}].{f}");
            if !CONTROLLERS.contains(&c.controller.as_str()) {
                return Err(bad(
                    file,
                    at("controller"),
                    format!(
                        "unknown controller {:?} (known: {})",
                        c.controller,
                        CONTROLLERS.join(", ")
                    ),
                ));
            }
            let learns = matches!(c.controller.as_str(), "spark" | "representation");
            for (name, given) in [
                ("brain", c.brain.is_some()),
                ("params", c.params.is_some()),
                ("frozen", c.frozen.is_some()),
            ] {
                if given && !learns {
                    return Err(bad(
                        file,
                        at(name),
                        format!(
                            "{} has no brain (only spark and representation)",
                            c.controller
                        ),
                    ));
                }
            }
            if c.brain.is_some() && c.params.is_some() {
                return Err(bad(
                    file,
                    at("params"),
                    "give a brain or params, not both (a brain carries its params)",
                ));
            }
            if c.context.is_some() && c.controller != "representation" {
                return Err(bad(
                    file,
                    at("context"),
                    "only the representation controller has a contextual layer",
                ));
            }
            let label = c.label();
            if label.is_empty() || label.contains('/') {
                return Err(bad(
                    file,
                    at("label"),
                    format!("{label:?}: a label must be non-empty and without '/'"),
                ));
            }
            if let Some(j) = labels.insert(label.to_string(), i) {
                return Err(bad(
                    file,
                    at("label"),
                    format!(
                        "{label:?} is also controllers[{j}]'s name in the episode keys; give \
                         one a different label"
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The golden file of the suite file `file`: `golden` resolved against its folder, or
    /// `NAME.golden.json` beside it.
    pub fn golden_path(&self, file: &Path) -> PathBuf {
        match &self.golden {
            Some(g) if g.is_absolute() => g.clone(),
            Some(g) => file.with_file_name(g),
            None => {
                let stem = file
                    .file_stem()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_else(|| "suite".into());
                file.with_file_name(format!("{stem}.golden.json"))
            }
        }
    }

    /// The arena files, resolved against `base`.
    pub fn arena_paths(&self, base: &Path) -> Vec<PathBuf> {
        self.arenas.iter().map(|a| resolve(base, a)).collect()
    }

    fn load_arena(&self, file: &Path, base: &Path, i: usize) -> Result<Arena> {
        let written = &self.arenas[i];
        let path = resolve(base, written);
        let arena = if !path.exists() && written.is_relative() {
            match Arena::builtin(written) {
                Some(a) => a,
                None => Arena::load(&path),
            }
        } else {
            Arena::load(&path)
        };
        let arena = arena.map_err(|e| bad(file, format!("arenas[{i}]"), e))?;
        World::new(&arena, 0).map_err(|e| bad(file, format!("arenas[{i}]"), e))?;
        Ok(arena)
    }

    fn prepare(&self, file: &Path, base: &Path, i: usize) -> Result<Prepared> {
        let c = &self.controllers[i];
        let at = |f: &str| format!("controllers[{i}].{f}");
        let frozen = c.frozen.unwrap_or(c.brain.is_some());
        let from = |what: &str, p: &PathBuf| -> Result<(PathBuf, String)> {
            let path = resolve(base, p);
            let text = std::fs::read_to_string(&path).map_err(|e| {
                bad(
                    file,
                    at(what),
                    format!("cannot read {}: {e}", path.display()),
                )
            })?;
            Ok((path, text))
        };
        let prepared = match c.controller.as_str() {
            "basic" => Prepared::Basic,
            "random" => Prepared::Random,
            "spark" => {
                let brain = if let Some(p) = &c.brain {
                    let path = resolve(base, p);
                    SparkBrain::load(&path).map_err(|e| bad(file, at("brain"), e))?
                } else if let Some(p) = &c.params {
                    let (path, text) = from("params", p)?;
                    let params: SparkParams = crate::control::brain_check::parse(
                        &text,
                        &path.display().to_string(),
                        "SPARK parameter file",
                    )
                    .map_err(|e| bad(file, at("params"), e))?;
                    SparkBrain::new(params).map_err(|e| bad(file, at("params"), e))?
                } else {
                    SparkBrain::new(SparkParams::default())?
                };
                Prepared::Spark {
                    brain: Box::new(brain),
                    learning: !frozen,
                }
            }
            "representation" => {
                let brain = if let Some(p) = &c.brain {
                    let path = resolve(base, p);
                    RepresentationBrain::load(&path).map_err(|e| bad(file, at("brain"), e))?
                } else if let Some(p) = &c.params {
                    let (path, text) = from("params", p)?;
                    let params: RepresentationParams = crate::control::brain_check::parse(
                        &text,
                        &path.display().to_string(),
                        "representation parameter file",
                    )
                    .map_err(|e| bad(file, at("params"), e))?;
                    let brain = RepresentationBrain::new(params);
                    brain
                        .validate(&path.display().to_string())
                        .map_err(|e| bad(file, at("params"), e))?;
                    brain
                } else {
                    RepresentationBrain::new(RepresentationParams::default())
                };
                Prepared::Representation {
                    brain: Box::new(brain),
                    mode: if frozen {
                        ReprMode::Frozen
                    } else {
                        ReprMode::Learning
                    },
                    context: c.context,
                }
            }
            other => {
                return Err(bad(
                    file,
                    at("controller"),
                    format!("unknown controller {other:?}"),
                ))
            }
        };
        // Built once here so that a brain the controller refuses is a suite error.
        prepared.build(0).map_err(|e| {
            bad(
                file,
                at(if c.brain.is_some() { "brain" } else { "params" }),
                e,
            )
        })?;
        Ok(prepared)
    }

    /// Run every episode, in parallel (rayon), paths resolved against `base`; `file` (the
    /// suite file) names the suite in errors. Each episode is deterministic and independent,
    /// so the counts do not depend on the number of threads.
    pub fn run(&self, file: &Path, base: &Path) -> Result<BTreeMap<String, Counts>> {
        self.ready(file, base)?.run()
    }

    /// Read every arena and brain of the suite, so that a bad one is an error before any
    /// episode runs.
    fn ready<'a>(&'a self, file: &Path, base: &Path) -> Result<Ready<'a>> {
        self.validate(file)?;
        let arenas = (0..self.arenas.len())
            .map(|i| self.load_arena(file, base, i))
            .collect::<Result<Vec<_>>>()?;
        let mut names = BTreeMap::new();
        for (i, a) in arenas.iter().enumerate() {
            if let Some(j) = names.insert(a.name.clone(), i) {
                return Err(bad(
                    file,
                    format!("arenas[{i}]"),
                    format!(
                        "its name {:?} is also arenas[{j}]'s; episodes are keyed by the \
                         arena's name, so give one of them another `name`",
                        a.name
                    ),
                ));
            }
        }
        let controllers = (0..self.controllers.len())
            .map(|i| self.prepare(file, base, i))
            .collect::<Result<Vec<_>>>()?;
        Ok(Ready {
            suite: self,
            arenas,
            controllers,
        })
    }
}

/// A suite with its arenas and brains read.
struct Ready<'a> {
    suite: &'a Suite,
    arenas: Vec<Arena>,
    controllers: Vec<Prepared>,
}

impl Ready<'_> {
    fn run(&self) -> Result<BTreeMap<String, Counts>> {
        let (arenas, controllers, suite) = (&self.arenas, &self.controllers, self.suite);
        let limits = EpisodeLimits {
            max_ticks: suite.max_ticks,
            targets: Some(suite.targets),
        };
        let jobs: Vec<(usize, usize, u64)> = (0..arenas.len())
            .flat_map(|a| {
                (0..controllers.len())
                    .flat_map(move |c| suite.seeds.iter().map(move |&s| (a, c, s)))
            })
            .collect();
        let done: Vec<Result<(String, Counts)>> = jobs
            .par_iter()
            .map(|&(a, c, seed)| {
                let arena = &arenas[a];
                let mut controller = controllers[c].build(seed)?;
                let mut world = World::new(arena, seed)?;
                let s = Episode::run(&mut world, controller.as_mut(), limits, &mut ())?;
                Ok((
                    format!("{}/{}/seed{seed}", arena.name, suite.controllers[c].label()),
                    Counts {
                        ticks: s.ticks,
                        targets_found: s.targets_found,
                        collisions: s.collisions,
                        contact_starts: world.contact_starts_total(),
                        collisions_per_target: s.per_target.iter().map(|t| t.collisions).collect(),
                    },
                ))
            })
            .collect();
        done.into_iter().collect()
    }
}

/// Every count of `now` that differs from `golden`, by episode then field; an episode on one
/// side only is one row with field `episode`.
pub fn differences(
    golden: &BTreeMap<String, Counts>,
    now: &BTreeMap<String, Counts>,
) -> Vec<Difference> {
    let keys: BTreeSet<&String> = golden.keys().chain(now.keys()).collect();
    let mut out = Vec::new();
    for k in keys {
        let row = |field: &str, expected: String, got: String| Difference {
            episode: k.clone(),
            field: field.to_string(),
            expected,
            got,
        };
        match (golden.get(k), now.get(k)) {
            (Some(g), Some(n)) => {
                for (field, e, v) in [
                    ("ticks", g.ticks, n.ticks),
                    ("targets_found", g.targets_found, n.targets_found),
                    ("collisions", g.collisions, n.collisions),
                    ("contact_starts", g.contact_starts, n.contact_starts),
                ] {
                    if e != v {
                        out.push(row(field, e.to_string(), v.to_string()));
                    }
                }
                // One row for the per-target list: its first difference, and how many.
                let (gp, np) = (&g.collisions_per_target, &n.collisions_per_target);
                let differing: Vec<usize> = (0..gp.len().max(np.len()))
                    .filter(|&i| gp.get(i) != np.get(i))
                    .collect();
                if let Some(&i) = differing.first() {
                    let show = |x: Option<&u64>| x.map_or("none".to_string(), u64::to_string);
                    let field = if differing.len() == 1 {
                        format!("collisions_per_target[{i}]")
                    } else {
                        format!("collisions_per_target[{i}] (1st of {})", differing.len())
                    };
                    out.push(row(&field, show(gp.get(i)), show(np.get(i))));
                }
            }
            (Some(_), None) => out.push(row("episode", "present".into(), "missing".into())),
            (None, Some(_)) => out.push(row("episode", "missing".into(), "present".into())),
            (None, None) => {}
        }
    }
    out
}

/// Load the suite file `suite`, resolving its paths, for bless and check.
fn open(suite: &Path) -> Result<(Suite, PathBuf, PathBuf)> {
    let s = Suite::load(suite)?;
    let golden = s.golden_path(suite);
    Ok((s, parent_of(suite), golden))
}

/// Check that the golden file `golden` of `suite` is no input of it (the output policy).
fn check_outputs(s: &Suite, suite: &Path, base: &Path, golden: &Path) -> Result<()> {
    let mut outputs = crate::output::Outputs::new(true)
        .input(Some(suite))
        .file(Some(golden));
    let arenas = s.arena_paths(base);
    for a in &arenas {
        outputs = outputs.input(Some(a));
    }
    let brains: Vec<PathBuf> = s
        .controllers
        .iter()
        .flat_map(|c| c.brain.iter().chain(c.params.iter()))
        .map(|p| resolve(base, p))
        .collect();
    for b in &brains {
        outputs = outputs.input(Some(b));
    }
    outputs.check()
}

/// Run every episode of the suite file `suite` and write their counts to its golden file
/// (replacing it, through a temporary file renamed when complete; its folder is made if
/// missing).
pub fn bless_suite(suite: impl AsRef<Path>) -> Result<Blessed> {
    let suite = suite.as_ref();
    let (s, base, golden) = open(suite)?;
    // The golden file's folder is made if missing, and proved writable before any work.
    crate::output::prepare_dir(&parent_of(&golden))?;
    check_outputs(&s, suite, &base, &golden)?;
    let episodes = s.run(suite, &base)?;
    let doc = SuiteGolden {
        suite: super::regress::relative_to(&parent_of(&golden), suite),
        episodes,
    };
    let text =
        serde_json::to_string_pretty(&doc).map_err(|e| Error::Io(std::io::Error::other(e)))?;
    crate::output::write_atomic(&golden, true, (text + "\n").as_bytes())?;
    Ok(Blessed {
        suite: suite.to_path_buf(),
        golden,
        episodes: doc.episodes.len(),
    })
}

/// Read a suite's golden file.
pub fn load_golden(golden: &Path) -> Result<SuiteGolden> {
    let text = std::fs::read_to_string(golden)
        .map_err(|e| bad(golden, "(file)", format!("cannot read: {e}")))?;
    let mut de = serde_json::Deserializer::from_str(&text);
    let doc: SuiteGolden = serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let path = e.path().to_string();
        bad(
            golden,
            path,
            format!("not a suite golden file: {}", e.inner()),
        )
    })?;
    de.end()
        .map_err(|e| bad(golden, "(end)", format!("not a suite golden file: {e}")))?;
    Ok(doc)
}

/// Run every episode of the suite file `suite` again and compare each count with its golden
/// file. `Ok` whether or not the counts match ([`SuiteCheck::passed`]); `Err` for a bad suite
/// or golden file, or a failure while running.
pub fn check_suite(suite: impl AsRef<Path>) -> Result<SuiteCheck> {
    let suite = suite.as_ref();
    let (s, base, golden) = open(suite)?;
    let ready = s.ready(suite, &base)?;
    if !golden.exists() {
        return Err(bad(
            suite,
            "golden",
            format!(
                "{} does not exist: bless the suite first (spark-rover regress bless --suite {})",
                golden.display(),
                suite.display()
            ),
        ));
    }
    let expected = load_golden(&golden)?;
    let now = ready.run()?;
    let differences = differences(&expected.episodes, &now);
    let failed: BTreeSet<&str> = differences.iter().map(|d| d.episode.as_str()).collect();
    Ok(SuiteCheck {
        suite: suite.to_path_buf(),
        golden,
        episodes: now.len(),
        matching: now.keys().filter(|k| !failed.contains(k.as_str())).count(),
        differences,
    })
}
