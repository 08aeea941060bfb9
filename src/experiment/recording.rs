//! `--record-dir` and `--live` for the experiments: which episodes are written to MCAP, and
//! their names; which are streamed live.

use std::path::PathBuf;
use std::sync::Arc;

use crate::control::{EpisodeObserver, EpisodeSummary};
use crate::error::Result;
use crate::record::{LiveServer, McapObserver, RecordOptions, RunMetadata};
use crate::sim::{Arena, World};

/// Where an experiment records its episodes: one MCAP file per test episode at full rate, and
/// each learning run with every `learning_every`-th tick (its events all kept), named
/// `{experiment}-{phase}-{controller}-seed{S}.mcap` in `dir`; and which it streams live: every
/// episode of one seed, in turn, with the same messages.
#[derive(Debug, Clone)]
pub struct RecordPlan {
    /// The folder (created and checked writable by the command line before any work); `None`
    /// to stream live only.
    pub dir: Option<PathBuf>,
    /// Learning runs record the per-tick topics of every this-many-th tick. Default 100.
    pub learning_every: u64,
    /// The live stream, if any.
    pub live: Option<LivePlan>,
}

/// `--live` of an experiment: the server, and the seed whose episodes it shows (the seeds run
/// in parallel; one viewer follows one rover).
#[derive(Debug, Clone)]
pub struct LivePlan {
    /// The running server.
    pub server: Arc<LiveServer>,
    /// The seed streamed (the first of the run's seeds).
    pub seed: u64,
}

/// The default [`RecordPlan::learning_every`].
pub const DEFAULT_LEARNING_EVERY: u64 = 100;

impl RecordPlan {
    /// The plan of `--record-dir DIR`, `--record-every K` and `--live` (which streams the
    /// first of `seeds`); `None` with neither a folder nor a server.
    pub fn new(
        dir: Option<PathBuf>,
        learning_every: u64,
        live: Option<Arc<LiveServer>>,
        seeds: &[u64],
    ) -> Option<Self> {
        if dir.is_none() && live.is_none() {
            return None;
        }
        Some(Self {
            dir,
            learning_every,
            live: live
                .zip(seeds.first())
                .map(|(server, &seed)| LivePlan { server, seed }),
        })
    }

    /// The file `episode` goes to (with a folder).
    pub fn path(&self, episode: &EpisodeId<'_>) -> Option<PathBuf> {
        let EpisodeId {
            experiment,
            phase,
            controller,
            seed,
            ..
        } = episode;
        self.dir
            .as_ref()
            .map(|dir| dir.join(format!("{experiment}-{phase}-{controller}-seed{seed}.mcap")))
    }

    /// Open the recording and/or the live stream of `episode` in `world` (an existing file of
    /// the same name is replaced, as the experiments' other outputs are); `None` when this
    /// episode is neither recorded nor streamed.
    pub fn open(
        &self,
        episode: &EpisodeId<'_>,
        arena: &Arena,
        world: &World,
    ) -> Result<Option<McapObserver>> {
        let every = if episode.learning {
            self.learning_every.max(1)
        } else {
            1
        };
        let metadata = RunMetadata {
            arena: arena.name.clone(),
            controller: episode.controller.to_string(),
            seed: episode.seed,
            version: env!("CARGO_PKG_VERSION").to_string(),
            parameters: [
                ("experiment".to_string(), episode.experiment.to_string()),
                ("phase".to_string(), episode.phase.to_string()),
                ("record_every".to_string(), every.to_string()),
            ]
            .into(),
        };
        let path = self.path(episode);
        let live = self
            .live
            .as_ref()
            .filter(|live| live.seed == episode.seed && !episode.interrupts_learning)
            .map(|live| &live.server);
        if path.is_none() && live.is_none() {
            return Ok(None);
        }
        McapObserver::open(
            path.as_deref().map(|p| (p, true)),
            live,
            &metadata,
            arena,
            world,
            RecordOptions {
                every_ticks: every,
                behaviours: episode.behaviours.cloned(),
                ..RecordOptions::default()
            },
        )
        .map(Some)
    }
}

/// Which episode of an experiment a recording is of: it names the file
/// (`{experiment}-{phase}-{controller}-seed{seed}.mcap`), fills the metadata and says how
/// often the per-tick topics are kept.
#[derive(Debug, Clone, Copy)]
pub struct EpisodeId<'a> {
    /// The experiment (`spark`, `representation`).
    pub experiment: &'a str,
    /// The phase or test (`learning`, `test-after30000`, `phase2-context`).
    pub phase: &'a str,
    /// The controller's name.
    pub controller: &'a str,
    /// The experiment's seed.
    pub seed: u64,
    /// A learning run (every [`RecordPlan::learning_every`]-th tick) or a test (every tick).
    pub learning: bool,
    /// The basic behaviours the controller modulates, if any
    /// ([`Controller::behaviours`](crate::control::Controller::behaviours)): a set other than
    /// the chapter's is named in the metadata and its weight series in the schema.
    pub behaviours: Option<&'a crate::behaviour::BehaviourSet>,
    /// A test that runs while the learning run of the same seed is open (the protocol's
    /// periodic tests): recorded to its file, but not streamed live. The live stream follows
    /// one clock at a time; sent in between, such a test would take the viewer back and
    /// forth between two episodes' simulated times (a new session at each test, the learning
    /// run's time going backwards when it resumes), and in a run as fast as it goes the
    /// viewer's plots never filled.
    pub interrupts_learning: bool,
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

    /// Close the recording after an episode that has no [`EpisodeSummary`] of its own;
    /// `interrupted`: its tick loop was stopped (marks the file interrupted).
    pub fn finish(
        &mut self,
        world: &World,
        ticks: u64,
        targets_found: u64,
        interrupted: bool,
    ) -> Result<()> {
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
                interrupted,
            },
        )
    }
}
