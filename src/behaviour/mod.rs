//! The SPARK basic behaviours and their modulation (§7.6.1, eqs. 7.12–7.16).
//!
//! A basic behaviour ([`Behaviour`]) proposes a rotation in radians (positive = left,
//! counter-clockwise) from the observation; a controller modulates a set of N ≥ 1 of them
//! ([`BehaviourSet`], by name) with weights `k_1 … k_N ≥ 0` summing to 1, a point of the
//! N-simplex ([`Modulation`], 7.15). The executed rotation is the modulated sum
//! `AF = Σ_i k_i·A_i` (7.16), clamped to [`BehaviourParams::max_turn_rad`], followed by a fixed
//! forward step. The chapter's three (optomotor reflex Ao, obstacle avoidance Aa, phonotaxis
//! Ap, with `AF = k_o·Ao + k_a·Aa + k_p·Ap`) are the default set; `wander` and
//! `anti-phonotaxis` are built in too, and a program adds its own with
//! [`register_behaviour`] (docs/extending.md).

use crate::error::Result;
use crate::sim::{Command, Observation};

mod builtin;
mod modulation;
mod params;
mod set;
mod traits;

pub use builtin::{AntiPhonotaxis, Avoidance, Optomotor, Phonotaxis, Wander, STREAM_WANDER};
pub use modulation::Modulation;
pub use params::{avoidance_rad, optomotor_rad, phonotaxis_rad, BehaviourLimit, BehaviourParams};
pub use set::{
    behaviour_by_name, known_behaviours, parse_behaviour_list, register_behaviour, series_name,
    BehaviourFactory, BehaviourSet, BUILTIN_BEHAVIOURS, CHAPTER_BEHAVIOURS,
};
pub use traits::{Behaviour, BehaviourClone, Context};

/// A set of basic behaviours with the one piece of state their modulation needs (the previous
/// executed turn): proposes each behaviour's rotation, executes a modulation of them.
#[derive(Debug, Clone)]
pub struct SparkBehaviours {
    /// The constants.
    pub params: BehaviourParams,
    set: BehaviourSet,
    behaviours: Vec<Box<dyn Behaviour>>,
    previous_turn_rad: f32,
}

impl Default for SparkBehaviours {
    fn default() -> Self {
        Self::new(BehaviourParams::default())
    }
}

impl SparkBehaviours {
    /// The chapter's three behaviours (optomotor, avoidance, phonotaxis) with these constants.
    pub fn new(params: BehaviourParams) -> Self {
        Self {
            behaviours: vec![
                Box::new(Optomotor),
                Box::new(Avoidance),
                Box::new(Phonotaxis),
            ],
            set: BehaviourSet::chapter(),
            params,
            previous_turn_rad: 0.0,
        }
    }

    /// The behaviours of `set`, built for a run of `seed`; an unknown name is an error.
    pub fn with_set(params: BehaviourParams, set: &BehaviourSet, seed: u64) -> Result<Self> {
        let behaviours = set.build(&params, seed)?;
        Ok(Self {
            behaviours,
            set: set.clone(),
            params,
            previous_turn_rad: 0.0,
        })
    }

    /// The set's names.
    pub fn set(&self) -> &BehaviourSet {
        &self.set
    }

    /// N, the number of behaviours.
    pub fn len(&self) -> usize {
        self.behaviours.len()
    }

    /// Never: a set has at least one behaviour.
    pub fn is_empty(&self) -> bool {
        self.behaviours.is_empty()
    }

    /// The rotations the behaviours propose for this observation, in the set's order, each
    /// limited as [`BehaviourParams::limit`] says. A missing phase (no target) gives
    /// phonotaxis 0; a missing distance sensor reads "nothing in range".
    pub fn propose(&mut self, obs: &Observation) -> Vec<f32> {
        let ctx = Context {
            params: &self.params,
            previous_turn_rad: self.previous_turn_rad,
        };
        let limit = match self.params.limit {
            BehaviourLimit::Own => None,
            BehaviourLimit::TurnLimit => Some(self.params.max_turn_rad),
        };
        self.behaviours
            .iter_mut()
            .map(|b| {
                let a = b.propose(obs, &ctx);
                match limit {
                    Some(m) => a.clamp(-m, m),
                    None => a,
                }
            })
            .collect()
    }

    /// The action for modulation `m`: `AF` (7.16) clamped to `max_turn_rad`, then the fixed
    /// step; remembers `AF` for the next optomotor reflex.
    pub fn act(&mut self, m: &Modulation, proposals: &[f32]) -> Command {
        let af = m.combine(proposals);
        let turn = if af.is_finite() {
            af.clamp(-self.params.max_turn_rad, self.params.max_turn_rad)
        } else {
            0.0
        };
        self.previous_turn_rad = turn;
        Command {
            turn_rad: turn,
            step_px: self.params.step_px,
        }
    }

    /// The previous executed turn `AF(t−1)`, rad.
    pub fn previous_turn_rad(&self) -> f32 {
        self.previous_turn_rad
    }

    /// Forget the previous turn and every behaviour's episode state (new episode).
    pub fn reset(&mut self) {
        self.previous_turn_rad = 0.0;
        for b in &mut self.behaviours {
            b.reset();
        }
    }
}

#[cfg(test)]
mod tests;
