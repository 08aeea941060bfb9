//! The per-tick controller plugin and the controllers (§7.3, §7.6).
//!
//! A [`Controller`] sees an [`Observation`] each control tick and returns a [`Command`]; it has
//! no-op hooks for target reached and episode end, like Rapier's `EventHandler`. Controllers are
//! found by name with [`controller_by_name`]; [`Episode`] runs one in a [`crate::sim::World`].

mod baselines;
mod episode;
mod representation;
mod trace;

pub use baselines::{BasicController, RandomController};
pub use episode::{
    Episode, EpisodeLimits, EpisodeObserver, EpisodeSummary, TargetTally, TickRecord,
};
pub use representation::{
    RandomMotorController, ReprCounters, ReprMode, ReprRewardParams, ReprSensor, ReprStep,
    RepresentationBrain, RepresentationController, RepresentationParams, STREAM_SEARCH,
    STREAM_SENSING,
};
pub use trace::TraceWriter;

use crate::error::{Error, Result};
use crate::sim::{Command, Observation};

/// The per-tick plugin: maps an observation to a command.
pub trait Controller {
    /// The name the CLI knows it by.
    fn name(&self) -> &str;
    /// Choose this tick's action.
    fn act(&mut self, obs: &Observation) -> Command;
    /// Called after the tick in which target `number` was reached.
    fn on_target_reached(&mut self, _number: u32) {}
    /// Called once when the episode ends.
    fn on_episode_end(&mut self) {}
}

/// Names of the controllers [`controller_by_name`] knows.
pub const CONTROLLERS: [&str; 3] = ["basic", "random", "representation"];

/// A controller by name, seeded with `seed` (each controller draws from its own stream).
pub fn controller_by_name(name: &str, seed: u64) -> Result<Box<dyn Controller>> {
    match name {
        "basic" => Ok(Box::new(BasicController::default())),
        "random" => Ok(Box::new(RandomController::new(seed))),
        "representation" => Ok(Box::new(RepresentationController::new(seed)?)),
        _ => Err(Error::InvalidParam(format!(
            "unknown controller {name:?} (known: {})",
            CONTROLLERS.join(", ")
        ))),
    }
}
