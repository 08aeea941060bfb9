//! One environment of the batch: its episode, its arena, the autoreset state and the last
//! step's output.

use std::sync::OnceLock;

use super::super::episode::{EnvConfig, Episode, StepResult};
use super::super::raster::Raster;
use crate::sim::Arena;

/// What happens to an environment that ended (terminated or truncated): Gymnasium's
/// `AutoresetMode`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Autoreset {
    /// The next step ignores its action and starts the next episode: it returns the reset
    /// observation, reward 0, not terminated, not truncated.
    NextStep,
    /// The step that ended starts the next episode at once: it returns the reset observation,
    /// the last one as `final_obs`.
    SameStep,
    /// No autoreset: the caller resets ended environments (`reset` with a mask).
    Disabled,
}

/// One environment of the batch and the last step's output for it.
pub(super) struct Slot {
    pub(super) episode: Option<Episode>,
    /// This env's generated arena (`use_generated_arenas`), else the configuration's.
    pub(super) arena: Option<Box<Arena>>,
    /// With a generated arena, the raster of the episode's world, built at its first render
    /// (empty again with every new episode).
    pub(super) raster: OnceLock<Raster>,
    /// Ended at the last step; under `NextStep` the next step resets it.
    pub(super) ended: bool,
    pub(super) out: StepResult,
    /// This step stepped the world (false on a `NextStep` autoreset step).
    pub(super) stepped: bool,
    /// The observation the step ended on (`SameStep`), before the reset.
    pub(super) final_obs: [f32; 4],
}

impl Slot {
    pub(super) fn idle() -> Self {
        Self {
            episode: None,
            arena: None,
            raster: OnceLock::new(),
            ended: false,
            out: StepResult {
                obs: [0.0; 4],
                reward: 0.0,
                terminated: false,
                truncated: false,
                in_contact: false,
                turn_rad: 0.0,
                target_reached: None,
            },
            stepped: false,
            final_obs: [0.0; 4],
        }
    }

    /// A slot with a new episode `e`, keeping this slot's arena.
    pub(super) fn restarted(&mut self, e: Episode) -> Self {
        Slot {
            episode: Some(e),
            arena: self.arena.take(),
            ..Slot::idle()
        }
    }

    /// The episode ended at this step and `final_obs` holds its last observation
    /// (`SameStep`).
    pub(super) fn ended_now(&self) -> bool {
        self.stepped && (self.out.terminated || self.out.truncated)
    }

    /// Step with the action `a` under `mode`.
    pub(super) fn step(&mut self, cfg: &EnvConfig, mode: Autoreset, a: &[f32]) {
        let Some(episode) = self.episode.as_mut() else {
            return;
        };
        if mode == Autoreset::NextStep && self.ended {
            let obs = episode.resume();
            self.out = StepResult {
                obs,
                ..Slot::idle().out
            };
            self.stepped = false;
            self.ended = false;
            return;
        }
        let mut r = episode.step(cfg, a);
        self.stepped = true;
        self.ended = r.terminated || r.truncated;
        if mode == Autoreset::SameStep && self.ended {
            self.final_obs = r.obs;
            r.obs = episode.resume();
            self.ended = false;
        }
        self.out = r;
    }
}
