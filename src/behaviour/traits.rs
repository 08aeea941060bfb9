//! What a basic behaviour is: the [`Behaviour`] trait and the [`Context`] it proposes in.

use super::params::BehaviourParams;
use crate::sim::Observation;

/// The context a behaviour proposes in: the behaviours' constants and the rotation executed
/// at the previous action.
#[derive(Debug, Clone, Copy)]
pub struct Context<'a> {
    /// The behaviours' constants (turn limit, gains).
    pub params: &'a BehaviourParams,
    /// The rotation executed at the previous action, `AF(t−1)`, rad (0 at an episode's start).
    pub previous_turn_rad: f32,
}

/// A basic behaviour: a direct sensory-motor pathway that proposes a rotation from what the
/// rover senses (§7.5). One value per run; a set of them is modulated by a controller
/// ([`SparkBehaviours`](super::SparkBehaviours)).
///
/// Implement [`name`](Self::name) and [`propose`](Self::propose); a behaviour with state kept
/// over an episode (a memory, a random stream) may also implement [`reset`](Self::reset).
/// Any `Clone` type works: [`BehaviourClone`] is implemented for it.
pub trait Behaviour: BehaviourClone + Send + Sync + std::fmt::Debug {
    /// The name sets and brain files know it by ([`BehaviourSet`](super::BehaviourSet)).
    fn name(&self) -> &str;
    /// The rotation it proposes for `obs`, rad, positive to the left. Under
    /// [`BehaviourLimit::TurnLimit`](super::BehaviourLimit::TurnLimit) the set limits it to ±`max_turn_rad`.
    fn propose(&mut self, obs: &Observation, ctx: &Context<'_>) -> f32;
    /// Forget what the behaviour kept over an episode (called at an episode's end). Default:
    /// nothing.
    fn reset(&mut self) {}
}

/// Cloning a boxed [`Behaviour`]: implemented for every `Clone` behaviour.
pub trait BehaviourClone {
    /// A boxed copy.
    fn clone_box(&self) -> Box<dyn Behaviour>;
}

impl<T: Behaviour + Clone + 'static> BehaviourClone for T {
    fn clone_box(&self) -> Box<dyn Behaviour> {
        Box::new(self.clone())
    }
}

impl Clone for Box<dyn Behaviour> {
    fn clone(&self) -> Self {
        self.clone_box()
    }
}
