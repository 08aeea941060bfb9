use std::collections::{BTreeMap, BTreeSet};
use std::fmt;
use std::path::{Path, PathBuf};

use rayon::prelude::*;
use serde::de::DeserializeOwned;

use super::{Counts, Suite};
use crate::behaviour::{BehaviourSet, SparkBehaviours};
use crate::control::{
    BasicController, Controller, Episode, EpisodeLimits, RandomController, ReprMode,
    RepresentationBrain, RepresentationController, RepresentationParams, SparkBrain,
    SparkController, SparkParams, CONTROLLERS,
};
use crate::error::{Error, Result};
use crate::sim::{Arena, World};

pub(super) fn bad(file: &Path, field: impl Into<String>, reason: impl fmt::Display) -> Error {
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
            let spanned = de.span_error(e.into_inner());
            // The item the parser stopped after when it stopped between two (`seeds[1]`).
            let field = match crate::input::ron_error(text, &path, &spanned).path {
                p if p.is_empty() => "(top level)".to_string(),
                p => p,
            };
            return Err(bad(file, field, at(&spanned)));
        }
    };
    de.end()
        .map_err(|e| bad(file, "(end)", at(&de.span_error(e))))?;
    Ok(value)
}

/// `path` resolved against `base` unless absolute.
pub(super) fn resolve(base: &Path, path: &Path) -> PathBuf {
    if path.is_absolute() || base == Path::new(".") {
        path.to_path_buf()
    } else {
        base.join(path)
    }
}

/// Read and parse the parameter file `p` (a RON `what`, resolved against `base`) of the
/// suite `file`'s field `at`: the file's name as errors give it, and the parameters.
fn params_file<T: DeserializeOwned>(
    file: &Path,
    base: &Path,
    p: &Path,
    at: String,
    what: &str,
) -> Result<(String, T)> {
    let path = resolve(base, p);
    let text = crate::input::read_text(&path).map_err(|e| {
        bad(
            file,
            at.clone(),
            format!("cannot read {}: {e}", path.display()),
        )
    })?;
    let origin = path.display().to_string();
    let params =
        crate::control::brain_check::parse(&text, &origin, what).map_err(|e| bad(file, at, e))?;
    Ok((origin, params))
}

/// A controller ready to be built for each seed.
#[derive(Clone)]
enum Prepared {
    Basic(BehaviourSet),
    Random(BehaviourSet),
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
            Prepared::Basic(set) => Box::new(BasicController::new(SparkBehaviours::with_set(
                Default::default(),
                set,
                seed,
            )?)),
            Prepared::Random(set) => Box::new(RandomController::with_behaviours(
                SparkBehaviours::with_set(Default::default(), set, seed)?,
                seed,
            )),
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
    /// reads them). A file that cannot be read is [`Error::Unreadable`] ("cannot read
    /// FILE: why"); the rest are [`Error::Suite`], naming the file and the field.
    pub fn load(path: &Path) -> Result<Suite> {
        let text = crate::input::read_text(path).map_err(|source| Error::Unreadable {
            path: path.to_path_buf(),
            source,
        })?;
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
            if c.behaviours.is_some() && c.controller == "representation" {
                return Err(bad(
                    file,
                    at("behaviours"),
                    "the representation controller has no basic behaviours",
                ));
            }
            if let Err(e) = c.behaviours.as_ref().map_or(Ok(()), |s| s.check_known()) {
                return Err(bad(file, at("behaviours"), e));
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
        let prepared = match c.controller.as_str() {
            "basic" => Prepared::Basic(c.behaviours.clone().unwrap_or_default()),
            "random" => Prepared::Random(c.behaviours.clone().unwrap_or_default()),
            "spark" => {
                let set = c.behaviours.as_ref();
                let brain = if let Some(p) = &c.brain {
                    let path = resolve(base, p);
                    SparkBrain::load(&path)
                        .and_then(|b| b.run_with(set, &path.display().to_string()))
                        .map_err(|e| bad(file, at("brain"), e))?
                } else if let Some(p) = &c.params {
                    let (_, mut params): (_, SparkParams) =
                        params_file(file, base, p, at("params"), "SPARK parameter file")?;
                    if let Some(set) = set {
                        params.behaviour_set = set.clone();
                    }
                    SparkBrain::new(params).map_err(|e| bad(file, at("params"), e))?
                } else {
                    SparkBrain::new(SparkParams {
                        behaviour_set: set.cloned().unwrap_or_default(),
                        ..SparkParams::default()
                    })?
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
                    let (origin, params): (_, RepresentationParams) =
                        params_file(file, base, p, at("params"), "representation parameter file")?;
                    let brain = RepresentationBrain::new(params);
                    brain
                        .validate(&origin)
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
    pub(super) fn ready<'a>(&'a self, file: &Path, base: &Path) -> Result<Ready<'a>> {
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
pub(super) struct Ready<'a> {
    suite: &'a Suite,
    arenas: Vec<Arena>,
    controllers: Vec<Prepared>,
}

impl Ready<'_> {
    pub(super) fn run(&self) -> Result<BTreeMap<String, Counts>> {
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

/// `path` as seen from `base` (relative when both resolve, else as given).
pub fn relative_to(base: &Path, path: &Path) -> PathBuf {
    match (std::fs::canonicalize(base), std::fs::canonicalize(path)) {
        (Ok(b), Ok(p)) => pathdiff::diff_paths(&p, &b).unwrap_or(p),
        _ => path.to_path_buf(),
    }
}
