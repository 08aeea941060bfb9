//! The per-tick controller plugin and the controllers (§7.3, §7.6).
//!
//! A [`Controller`] sees an [`Observation`] each control tick and returns a [`Command`]; it has
//! no-op hooks for target reached and episode end, like Rapier's `EventHandler`. Controllers are
//! found by name with [`controller_by_name`] (or [`controller_with`], for a learned or frozen
//! brain); [`Episode`] runs one in a [`crate::sim::World`].

mod baselines;
pub(crate) mod brain_check;
mod episode;
mod representation;
mod spark;
mod trace;

pub use baselines::{BasicController, RandomController, RandomRedraw};
pub use episode::{
    Episode, EpisodeLimits, EpisodeObserver, EpisodeSummary, Observers, TargetTally, TickLoop,
    TickRecord,
};
pub use representation::{
    RandomMotorController, ReprCounters, ReprMode, ReprRewardParams, ReprSensor, ReprStep,
    RepresentationBrain, RepresentationController, RepresentationParams, SearchStep, TestEscape,
    STREAM_SEARCH, STREAM_SENSING,
};
pub use spark::{
    DrfUnit, SparkBrain, SparkController, SparkParams, SparkStep, SPARK_INPUTS,
    STREAM_SPARK_SENSING,
};
pub use trace::TraceWriter;

use crate::behaviour::BehaviourSet;
use crate::error::{Error, Result};
use crate::sim::{Command, Observation};
use serde::Serialize;

/// The first-layer steady state of the RD-CNN for one tick.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct PatternFrame {
    /// Rows of the cell grid.
    pub rows: usize,
    /// Columns of the cell grid.
    pub cols: usize,
    /// First-layer outputs y1, row-major, `rows * cols` values in [−1, 1].
    pub y1: Vec<f64>,
    /// The pattern code (7.6).
    pub code: u64,
}

/// The kind of an event.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum EventKind {
    /// The rover reached a target.
    TargetReached,
    /// The rover hit a wall or an obstacle.
    Collision,
    /// The perception produced a pattern not seen before.
    NewPattern,
    /// A pattern was promoted to long-term memory.
    LtmPromotion,
    /// A long-term memory entry was replayed.
    LtmReplay,
    /// Anything else worth a log line.
    Info,
}

impl EventKind {
    /// The name written in the `foxglove.Log` `name` field, which `inspect` counts.
    pub fn as_str(self) -> &'static str {
        match self {
            EventKind::TargetReached => "target_reached",
            EventKind::Collision => "collision",
            EventKind::NewPattern => "new_pattern",
            EventKind::LtmPromotion => "ltm_promotion",
            EventKind::LtmReplay => "ltm_replay",
            EventKind::Info => "info",
        }
    }
}

/// What a controller perceived and decided in the tick just taken, for observers such as the
/// MCAP recorder. Filled by [`Controller::telemetry`] into a reused value.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Telemetry {
    /// The settled first layer and its pattern code (7.6).
    pub pattern: Option<PatternFrame>,
    /// Named scalars for plots (RF, DRF, a_q, k_o, …).
    pub scalars: Vec<(&'static str, f64)>,
    /// Events of this tick: (kind, message).
    pub events: Vec<(EventKind, String)>,
}

impl Telemetry {
    /// The 4×4 pattern of `code` (7.6) as first-layer signs, y1 = +1 where the bit is set and
    /// −1 elsewhere: the Turing pattern as the chapter draws it.
    pub fn set_pattern_4x4(&mut self, code: u64) {
        let y1 = (0..16)
            .map(|c| if code >> c & 1 == 1 { 1.0 } else { -1.0 })
            .collect();
        self.pattern = Some(PatternFrame {
            rows: 4,
            cols: 4,
            y1,
            code,
        });
    }

    /// Empty it, keeping the allocations.
    pub fn clear(&mut self) {
        self.pattern = None;
        self.scalars.clear();
        self.events.clear();
    }
}

/// The per-tick plugin: maps an observation to a command.
pub trait Controller {
    /// The name the CLI knows it by.
    fn name(&self) -> &str;
    /// Choose this tick's action.
    fn act(&mut self, obs: &Observation) -> Command;
    /// Called after the tick in which target `number` was reached.
    fn on_target_reached(&mut self, _number: u32) {}
    /// Called after a test gave up its active target (not found within the test's action cap)
    /// and moved on to the next one: no action earned the change of target. Default: nothing.
    fn on_target_abandoned(&mut self) {}
    /// Called once when the episode ends.
    fn on_episode_end(&mut self) {}
    /// Describe the tick just taken into `out` (already cleared). Default: nothing.
    fn telemetry(&self, _out: &mut Telemetry) {}
    /// The weights of the basic behaviours' modulation executed at the tick just taken, in
    /// its set's order, for a controller that modulates basic behaviours (`basic`, `random`,
    /// `spark`); `None` otherwise (the default) or when the tick executed none.
    fn modulation(&self) -> Option<&[f32]> {
        None
    }
    /// The set of basic behaviours whose weights [`Controller::modulation`] gives, for a
    /// controller that modulates basic behaviours; `None` otherwise (the default). A recording
    /// declares one modulation series per behaviour of it.
    fn behaviours(&self) -> Option<&crate::behaviour::BehaviourSet> {
        None
    }
    /// Write the learned brain (RON) to `path` (`force`: replace an existing file); `None`
    /// for a controller that has no brain (the default).
    fn save_brain(&self, _path: &std::path::Path, _force: bool) -> Option<Result<()>> {
        None
    }
}

/// Names of the controllers [`controller_by_name`] knows.
pub const CONTROLLERS: [&str; 4] = ["basic", "random", "representation", "spark"];

/// A controller by name, seeded with `seed` (each controller draws from its own stream); the
/// learning ones with a newborn brain that learns ([`controller_with`] gives others).
pub fn controller_by_name(name: &str, seed: u64) -> Result<Box<dyn Controller>> {
    controller_with(name, seed, &BrainOptions::default())
}

/// How [`controller_with`] builds a controller that learns (`representation`, `spark`); the
/// others have no brain and ignore it. The default: a newborn brain that learns.
#[derive(Debug, Clone, Default)]
pub struct BrainOptions {
    /// Start from this learned brain (RON) instead of a newborn one.
    pub load: Option<std::path::PathBuf>,
    /// No exploration, no learning (the test phases).
    pub frozen: bool,
    /// `representation` only: switch the contextual layer (the memory block, §7.3.5) on or
    /// off; `None` keeps what the brain's parameters say.
    pub context: Option<bool>,
    /// `basic`, `random`, `spark`: the basic behaviours to modulate; `None` is the chapter's
    /// three, or for a loaded brain the set it learned with (another set than the brain's is
    /// refused, naming both).
    pub behaviours: Option<BehaviourSet>,
}

/// A controller by name, seeded with `seed`, its brain (if it has one) as `brain` says: the
/// one function every controller is built by name through.
pub fn controller_with(name: &str, seed: u64, brain: &BrainOptions) -> Result<Box<dyn Controller>> {
    let set = brain.behaviours.as_ref();
    if set.is_some() && name == "representation" {
        return Err(Error::InvalidParam(
            "the representation controller has no basic behaviours (--behaviours needs basic, \
             random or spark)"
                .into(),
        ));
    }
    let behaviours = || {
        let set = set.cloned().unwrap_or_default();
        crate::behaviour::SparkBehaviours::with_set(Default::default(), &set, seed)
    };
    match name {
        "basic" => Ok(Box::new(BasicController::new(behaviours()?))),
        "random" => Ok(Box::new(RandomController::with_behaviours(
            behaviours()?,
            seed,
        ))),
        "representation" => {
            let b = match &brain.load {
                Some(path) => RepresentationBrain::load(path)?,
                None => RepresentationBrain::new(RepresentationParams::default()),
            };
            let mode = if brain.frozen {
                ReprMode::Frozen
            } else {
                ReprMode::Learning
            };
            let mut c = RepresentationController::with_brain(b, mode, seed)?;
            if let Some(on) = brain.context {
                c.set_context(on);
            }
            Ok(Box::new(c))
        }
        "spark" => {
            let b = match &brain.load {
                Some(path) => SparkBrain::load(path)?.run_with(set, &path.display().to_string())?,
                None => SparkBrain::new(SparkParams {
                    behaviour_set: set.cloned().unwrap_or_default(),
                    ..SparkParams::default()
                })?,
            };
            let mut c = SparkController::from_brain(b, seed)?;
            c.set_learning(!brain.frozen);
            Ok(Box::new(c))
        }
        _ => Err(Error::InvalidParam(format!(
            "unknown controller {name:?} (known: {})",
            CONTROLLERS.join(", ")
        ))),
    }
}
