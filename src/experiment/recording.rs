//! `--record-dir` for the experiments: which episodes are written to MCAP, and their names.

use std::path::PathBuf;

use crate::control::{EpisodeObserver, EpisodeSummary};
use crate::error::Result;
use crate::record::{McapObserver, RecordOptions, RunMetadata};
use crate::sim::{Arena, World};

/// Where an experiment records its episodes: one MCAP file per test episode at full rate, and
/// each learning run with every `learning_every`-th tick (its events all kept), named
/// `{experiment}-{phase}-{controller}-seed{S}.mcap` in `dir`.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordPlan {
    /// The folder (created and checked writable by the command line before any work).
    pub dir: PathBuf,
    /// Learning runs record the per-tick topics of every this-many-th tick. Default 100.
    pub learning_every: u64,
}

/// The default [`RecordPlan::learning_every`].
pub const DEFAULT_LEARNING_EVERY: u64 = 100;

impl RecordPlan {
    /// The file a phase's episode goes to.
    pub fn path(&self, experiment: &str, phase: &str, controller: &str, seed: u64) -> PathBuf {
        self.dir
            .join(format!("{experiment}-{phase}-{controller}-seed{seed}.mcap"))
    }

    /// Open the recording of one episode in `world` (an existing file of the same name is
    /// replaced, as the experiments' other outputs are).
    #[allow(clippy::too_many_arguments)]
    pub fn open(
        &self,
        experiment: &str,
        phase: &str,
        controller: &str,
        seed: u64,
        arena: &Arena,
        world: &World,
        learning: bool,
    ) -> Result<McapObserver> {
        let every = if learning {
            self.learning_every.max(1)
        } else {
            1
        };
        let metadata = RunMetadata {
            arena: arena.name.clone(),
            controller: controller.to_string(),
            seed,
            version: env!("CARGO_PKG_VERSION").to_string(),
            parameters: [
                ("experiment".to_string(), experiment.to_string()),
                ("phase".to_string(), phase.to_string()),
                ("record_every".to_string(), every.to_string()),
            ]
            .into(),
        };
        McapObserver::create(
            &self.path(experiment, phase, controller, seed),
            true,
            &metadata,
            arena,
            world,
            RecordOptions {
                every_ticks: every,
                ..RecordOptions::default()
            },
        )
    }
}

/// An optional recording as an episode observer (`()` when there is none).
pub(crate) struct MaybeRecording {
    recording: Option<McapObserver>,
    nothing: (),
}

impl MaybeRecording {
    /// `recording`, if any.
    pub fn new(recording: Option<McapObserver>) -> Self {
        Self {
            recording,
            nothing: (),
        }
    }

    /// The observer to call each tick.
    pub fn observer(&mut self) -> &mut dyn EpisodeObserver {
        match &mut self.recording {
            Some(r) => r,
            None => &mut self.nothing,
        }
    }

    /// Close the recording after an episode that has no [`EpisodeSummary`] of its own.
    pub fn finish(&mut self, world: &World, ticks: u64, targets_found: u64) -> Result<()> {
        self.observer().on_episode_end(
            world,
            &EpisodeSummary {
                ticks,
                targets_found,
                collisions: world.collisions_total(),
                actions_per_target: None,
                collisions_per_target: None,
                per_target: Vec::new(),
                hit_tick_cap: false,
                interrupted: crate::interrupt::interrupted(),
            },
        )
    }
}
