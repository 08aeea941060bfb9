//! One episode: a controller driving a world until a tick budget or a number of targets, with
//! read-only per-tick observers (the trace writer, later the MCAP recorder) (§7.4, §7.7.3).

use serde::{Deserialize, Serialize};

use super::Controller;
use crate::error::{Error, Result};
use crate::sim::{Command, Observation, StepOutcome, World};

/// When an episode stops.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct EpisodeLimits {
    /// Stop after this many control ticks (the cap when `targets` is set).
    pub max_ticks: u64,
    /// Stop as soon as this many targets have been reached.
    pub targets: Option<u64>,
}

impl EpisodeLimits {
    /// The tick cap used with a target count and no explicit tick budget.
    pub const DEFAULT_TICK_CAP: u64 = 1_000_000;

    /// Run exactly `n` ticks.
    pub fn ticks(n: u64) -> Self {
        Self {
            max_ticks: n,
            targets: None,
        }
    }

    /// Run until `k` targets, capped at [`Self::DEFAULT_TICK_CAP`] ticks.
    pub fn targets(k: u64) -> Self {
        Self {
            max_ticks: Self::DEFAULT_TICK_CAP,
            targets: Some(k),
        }
    }
}

/// What one tick looked like, handed to observers after the world stepped.
#[derive(Clone, Copy)]
pub struct TickRecord<'a> {
    /// The observation the controller acted on.
    pub observation: &'a Observation,
    /// The command it returned, as executed (after the world's clamping).
    pub command: Command,
    /// What the step did.
    pub outcome: StepOutcome,
    /// Collision starts in the episode so far, this tick's included.
    pub collisions_total: u64,
    /// The controller, for its [`super::Controller::telemetry`].
    pub controller: &'a dyn Controller,
}

/// A read-only per-tick hook with no-op defaults (like Rapier's `EventHandler`).
pub trait EpisodeObserver {
    /// Called after every tick.
    fn on_tick(&mut self, _world: &World, _record: &TickRecord<'_>) -> Result<()> {
        Ok(())
    }
    /// Called once at the end with the summary.
    fn on_episode_end(&mut self, _world: &World, _summary: &EpisodeSummary) -> Result<()> {
        Ok(())
    }
}

impl EpisodeObserver for () {}

/// Several observers called in turn.
#[derive(Default)]
pub struct Observers<'a>(pub Vec<&'a mut dyn EpisodeObserver>);

impl EpisodeObserver for Observers<'_> {
    fn on_tick(&mut self, world: &World, record: &TickRecord<'_>) -> Result<()> {
        self.0.iter_mut().try_for_each(|o| o.on_tick(world, record))
    }
    fn on_episode_end(&mut self, world: &World, summary: &EpisodeSummary) -> Result<()> {
        self.0
            .iter_mut()
            .try_for_each(|o| o.on_episode_end(world, summary))
    }
}

/// Per-target tallies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct TargetTally {
    /// The target's number.
    pub number: u32,
    /// Actions (ticks) since the previous target (or the start).
    pub actions: u64,
    /// Collision starts since the previous target (or the start).
    pub collisions: u64,
}

/// The result of one episode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpisodeSummary {
    /// Ticks run.
    pub ticks: u64,
    /// Targets reached.
    pub targets_found: u64,
    /// Collision starts in the whole episode.
    pub collisions: u64,
    /// Mean actions per target found (`None` when none was found).
    pub actions_per_target: Option<f64>,
    /// Mean collisions per target found, over the ticks up to the last target (`None` when
    /// none was found).
    pub collisions_per_target: Option<f64>,
    /// Each target found, in order.
    pub per_target: Vec<TargetTally>,
    /// Whether the tick cap stopped a target-count episode early.
    pub hit_tick_cap: bool,
    /// Whether SIGINT or SIGTERM ended the episode early (see [`crate::interrupt`]).
    pub interrupted: bool,
}

/// The one control tick every protocol runs (an episode, a SPARK learning run, a SPARK test, a
/// representation cycle): the controller acts on the world's observation, the world clamps and
/// executes the command, a reached target is told to the controller, then the observer sees
/// the tick. Each protocol keeps its own stop rules around it; [`TickLoop::stop_requested`] is
/// the stop flag it checks first (SIGINT / SIGTERM by default, [`TickLoop::with_stop`] injects
/// another).
pub struct TickLoop {
    obs: Observation,
    stop: fn() -> bool,
}

impl TickLoop {
    /// A loop over `world`, stopped by [`crate::interrupt::interrupted`].
    pub fn new(world: &World) -> Self {
        Self {
            obs: world.observation().clone(),
            stop: crate::interrupt::interrupted,
        }
    }

    /// The same loop with another stop flag (a test's, an embedding application's).
    pub fn with_stop(self, stop: fn() -> bool) -> Self {
        Self { stop, ..self }
    }

    /// Whether the loop should stop before the next tick.
    pub fn stop_requested(&self) -> bool {
        (self.stop)()
    }

    /// The observation the last tick's controller acted on.
    pub fn observation(&self) -> &Observation {
        &self.obs
    }

    /// Run one tick; returns the command as executed and what the step did.
    pub fn tick(
        &mut self,
        world: &mut World,
        controller: &mut dyn Controller,
        observer: &mut dyn EpisodeObserver,
    ) -> Result<(Command, StepOutcome)> {
        self.obs.clone_from(world.observation());
        let command = world.clamp_command(&controller.act(&self.obs));
        let outcome = world.step(&command);
        if let Some(number) = outcome.target_reached {
            controller.on_target_reached(number);
        }
        observer.on_tick(
            world,
            &TickRecord {
                observation: &self.obs,
                command,
                outcome,
                collisions_total: world.collisions_total(),
                controller: &*controller,
            },
        )?;
        Ok((command, outcome))
    }
}

/// Runs episodes.
pub struct Episode;

impl Episode {
    /// Run `controller` in `world` until `limits`, calling `observer` after every tick.
    pub fn run(
        world: &mut World,
        controller: &mut dyn Controller,
        limits: EpisodeLimits,
        observer: &mut dyn EpisodeObserver,
    ) -> Result<EpisodeSummary> {
        if limits.targets == Some(0) {
            return Err(Error::InvalidParam("target count must be ≥ 1".into()));
        }
        let mut per_target = Vec::new();
        let (mut last_tick, mut last_collisions) = (world.tick(), world.collisions_total());
        let start_tick = world.tick();
        let mut ticks = TickLoop::new(world);
        let mut interrupted = false;
        while world.tick() - start_tick < limits.max_ticks {
            if ticks.stop_requested() {
                interrupted = true;
                break;
            }
            if let Some(k) = limits.targets {
                if per_target.len() as u64 >= k {
                    break;
                }
            }
            let (_, outcome) = ticks.tick(world, controller, observer)?;
            if let Some(number) = outcome.target_reached {
                per_target.push(TargetTally {
                    number,
                    actions: world.tick() - last_tick,
                    collisions: world.collisions_total() - last_collisions,
                });
                last_tick = world.tick();
                last_collisions = world.collisions_total();
            }
        }
        controller.on_episode_end();
        let found = per_target.len() as u64;
        let mean = |f: fn(&TargetTally) -> u64| {
            (found > 0).then(|| per_target.iter().map(f).sum::<u64>() as f64 / found as f64)
        };
        let summary = EpisodeSummary {
            ticks: world.tick() - start_tick,
            targets_found: found,
            collisions: world.collisions_total(),
            actions_per_target: mean(|t| t.actions),
            collisions_per_target: mean(|t| t.collisions),
            hit_tick_cap: !interrupted && limits.targets.is_some_and(|k| found < k),
            interrupted,
            per_target,
        };
        observer.on_episode_end(world, &summary)?;
        Ok(summary)
    }
}
