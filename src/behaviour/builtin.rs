//! The built-in basic behaviours: the chapter's three (optomotor reflex, obstacle avoidance,
//! phonotaxis, §7.6.1, eqs. 7.12–7.14) and two more that show the shape of a behaviour
//! (wander, anti-phonotaxis).

use rand::Rng;
use rand_chacha::ChaCha8Rng;

use super::params::{avoidance_rad, optomotor_rad, phonotaxis_rad};
use super::traits::{Behaviour, Context};
use crate::sim::{rng_stream, Observation, SensorRole};

/// The random stream of [`Wander`]'s turns: its own concern, so that adding `wander` to a set
/// changes no other behaviour's or the controller's draws.
pub use crate::rng::STREAM_WANDER;

/// The target phase in [−1, 1] (phase/π), 0 when no target is sensed.
fn phase_scaled(obs: &Observation) -> f32 {
    obs.target_phase.map_or(0.0, |p| p.scaled)
}

/// Optomotor reflex (7.12): `Ao(t) = −AF(t−1)`, compensating the previous executed rotation.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Optomotor;

impl Behaviour for Optomotor {
    fn name(&self) -> &str {
        "optomotor"
    }
    fn propose(&mut self, _obs: &Observation, ctx: &Context<'_>) -> f32 {
        optomotor_rad(ctx.previous_turn_rad)
    }
}

/// Obstacle avoidance (7.13), the potential field of [`avoidance_rad`] from the front, left and
/// right readings.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Avoidance;

impl Behaviour for Avoidance {
    fn name(&self) -> &str {
        "avoidance"
    }
    fn propose(&mut self, obs: &Observation, ctx: &Context<'_>) -> f32 {
        avoidance_rad(
            ctx.params,
            obs.scaled(SensorRole::Front),
            obs.scaled(SensorRole::Left),
            obs.scaled(SensorRole::Right),
        )
    }
}

/// Phonotaxis (7.14), [`phonotaxis_rad`]: turn toward the target.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Phonotaxis;

impl Behaviour for Phonotaxis {
    fn name(&self) -> &str {
        "phonotaxis"
    }
    fn propose(&mut self, obs: &Observation, ctx: &Context<'_>) -> f32 {
        phonotaxis_rad(ctx.params, phase_scaled(obs))
    }
}

/// Anti-phonotaxis: turn away from the target, `A_ap(t) = −f_p(p(t))`, the exact opposite of
/// phonotaxis (7.14). A behaviour that only hurts the task: a learned modulation should give
/// it little weight.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AntiPhonotaxis;

impl Behaviour for AntiPhonotaxis {
    fn name(&self) -> &str {
        "anti-phonotaxis"
    }
    fn propose(&mut self, obs: &Observation, ctx: &Context<'_>) -> f32 {
        -phonotaxis_rad(ctx.params, phase_scaled(obs))
    }
}

/// Wander: a random turn within the executed turn limit, `A_w(t) = u(t)·max_turn`, `u(t)` drawn
/// uniformly in [−1, 1] at every action from its own ChaCha8 stream of the run's seed
/// ([`STREAM_WANDER`]), so the same seed gives the same turns. Neither helps nor hurts on
/// average: a learned modulation should find it useless near obstacles and targets.
#[derive(Debug, Clone)]
pub struct Wander {
    rng: ChaCha8Rng,
}

impl Wander {
    /// Seeded from `seed` (stream [`STREAM_WANDER`]).
    pub fn new(seed: u64) -> Self {
        Self {
            rng: rng_stream(seed, STREAM_WANDER),
        }
    }
}

impl Behaviour for Wander {
    fn name(&self) -> &str {
        "wander"
    }
    fn propose(&mut self, _obs: &Observation, ctx: &Context<'_>) -> f32 {
        let u: f32 = self.rng.random_range(-1.0..=1.0);
        u * ctx.params.max_turn_rad
    }
}
