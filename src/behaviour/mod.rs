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

use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::perception::{project_to_simplex, Simplex};
use crate::sim::{Command, Observation};

mod builtin;
mod set;

pub use builtin::{AntiPhonotaxis, Avoidance, Optomotor, Phonotaxis, Wander, STREAM_WANDER};
pub(crate) use set::intern;
pub use set::{
    behaviour_by_name, known_behaviours, register_behaviour, series_name, BehaviourFactory,
    BehaviourSet, BUILTIN_BEHAVIOURS, CHAPTER_BEHAVIOURS,
};

/// The behaviours' constants. The chapter gives the shapes (7.12–7.14), not the gains; these
/// defaults are this implementation's choice.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BehaviourParams {
    /// The fixed forward step of every action, px; default 10, one rover diameter (this
    /// project's reading where the chapter gives no length; see docs/readings.md).
    /// The chapter's learned robot finds a target of the testing arena in 28 actions (Table
    /// 7.3); its start-to-target distances average ≈ 214 px, so a step needs ≥ 7.3 px on a
    /// straight line and ≈ 9.5 px on the 1.3× path a good controller takes. The earlier readings
    /// (`--earlier-readings`) used 3 px, where no controller can take fewer than ≈ 68 actions.
    pub step_px: f32,
    /// Largest executed rotation per action, rad; default π/4.
    pub max_turn_rad: f32,
    /// How far each basic behaviour may propose to turn; default
    /// [`BehaviourLimit::TurnLimit`] (this project's reading, so that at contact the behaviours
    /// can balance; see docs/readings.md).
    #[serde(default)]
    pub limit: BehaviourLimit,
    /// Largest avoidance rotation, rad; default π/2 (7.13).
    pub avoid_max_rad: f32,
    /// Weight of the front proximity in the avoidance field; default 1 (7.13).
    pub avoid_front_gain: f32,
    /// Weight of the left/right proximity difference in the avoidance field; default 1 (7.13).
    pub avoid_side_gain: f32,
    /// Phonotaxis gain: `Ap = gain · phase_rad`, clamped (7.14); default 1.
    pub phonotaxis_gain: f32,
    /// Largest phonotaxis rotation, rad; default π/2 (7.14).
    pub phonotaxis_max_rad: f32,
}

/// How far each basic behaviour may propose to turn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum BehaviourLimit {
    /// Every proposed rotation (Ao, Aa, Ap) is limited to the executed turn limit
    /// [`BehaviourParams::max_turn_rad`]: the robot turns at most that much per action
    /// whatever a behaviour asks, so at contact the behaviours can balance (avoidance against
    /// phonotaxis and the optomotor reflex), which is how the chapter's fixed robot "takes a
    /// lot of time to reach the target and suffer\[s\] from many collisions" (Fig. 7.21).
    #[default]
    TurnLimit,
    /// Each behaviour keeps its own limit ([`BehaviourParams::avoid_max_rad`],
    /// [`BehaviourParams::phonotaxis_max_rad`]), so a saturated avoidance (π/2) always
    /// outweighs phonotaxis (the earlier readings, `--earlier-readings`).
    Own,
}

impl Default for BehaviourParams {
    fn default() -> Self {
        use std::f32::consts::PI;
        Self {
            step_px: 10.0,
            max_turn_rad: PI / 4.0,
            limit: BehaviourLimit::TurnLimit,
            avoid_max_rad: PI / 2.0,
            avoid_front_gain: 1.0,
            avoid_side_gain: 1.0,
            phonotaxis_gain: 1.0,
            phonotaxis_max_rad: PI / 2.0,
        }
    }
}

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
/// ([`SparkBehaviours`]).
///
/// Implement [`name`](Self::name) and [`propose`](Self::propose); a behaviour with state kept
/// over an episode (a memory, a random stream) may also implement [`reset`](Self::reset).
/// Any `Clone` type works: [`BehaviourClone`] is implemented for it.
pub trait Behaviour: BehaviourClone + Send + Sync + std::fmt::Debug {
    /// The name sets and brain files know it by ([`BehaviourSet`]).
    fn name(&self) -> &str;
    /// The rotation it proposes for `obs`, rad, positive to the left. Under
    /// [`BehaviourLimit::TurnLimit`] the set limits it to ±`max_turn_rad`.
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

/// Modulation parameters `(k_1, …, k_N)`, one per behaviour of a set, non-negative and summing
/// to 1 (7.15); for the chapter's set `(k_o, k_a, k_p)`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Modulation(Vec<f32>);

impl Modulation {
    /// The centre of the simplex, every weight `1/N` (N ≥ 1): the fixed mix, for the chapter's
    /// set `(1/3, 1/3, 1/3)` (Table 7.3).
    pub fn uniform(n: usize) -> Self {
        let n = n.max(1);
        Self(vec![1.0 / n as f32; n])
    }

    /// A checked modulation: at least one weight, each finite and ≥ 0, summing to 1 within
    /// 1e-4.
    pub fn new(k: Vec<f32>) -> Result<Self> {
        let bad = k.is_empty()
            || k.iter().any(|v| !v.is_finite() || *v < 0.0)
            || (sum_in_order(&k) - 1.0).abs() > 1e-4;
        if bad {
            return Err(Error::InvalidParam(format!(
                "modulation {k:?} must have at least one weight, each ≥ 0, summing to 1"
            )));
        }
        Ok(Self(k))
    }

    /// `n` weights drawn uniformly on the simplex (7.15), by [`Simplex::uniform`] (the one
    /// simplex implementation, shared with the action network).
    pub fn sample<R: Rng + ?Sized>(n: usize, rng: &mut R) -> Self {
        Self::from(Simplex::uniform(n, rng))
    }

    /// The Euclidean projection of any weights onto the simplex (used after the Appendix II
    /// exploration step), by [`project_to_simplex`]. Non-finite inputs give the uniform
    /// modulation.
    pub fn project(k: &[f32]) -> Self {
        let mut k: Vec<f64> = k.iter().map(|&v| f64::from(v)).collect();
        project_to_simplex(&mut k);
        Self::from(Simplex(k))
    }

    /// The weights, in the set's order.
    pub fn weights(&self) -> &[f32] {
        &self.0
    }

    /// N, the number of weights.
    pub fn len(&self) -> usize {
        self.0.len()
    }

    /// Never for a checked modulation.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// As a point of the action network's simplex.
    pub fn to_simplex(&self) -> Simplex {
        Simplex(self.0.iter().map(|&v| f64::from(v)).collect())
    }

    /// `AF = Σ_i k_i·A_i` (7.16), unclamped, summed in the set's order (for the chapter's set
    /// `k_o·Ao + k_a·Aa + k_p·Ap`); a missing proposal counts 0.
    pub fn combine(&self, proposals: &[f32]) -> f32 {
        let mut terms = self.0.iter().zip(proposals).map(|(k, a)| k * a);
        let first = terms.next().unwrap_or(0.0);
        terms.fold(first, |s, t| s + t)
    }
}

/// `Σ v` in order, starting from the first term (so no `0.0 +` changes the sign of a −0).
fn sum_in_order(v: &[f32]) -> f32 {
    let mut it = v.iter().copied();
    let first = it.next().unwrap_or(0.0);
    it.fold(first, |s, t| s + t)
}

impl From<Simplex> for Modulation {
    /// The weights of a simplex point, renormalised in f32 (a point whose weights sum to 0
    /// gives the uniform modulation).
    fn from(s: Simplex) -> Self {
        let k: Vec<f64> =
            s.0.iter()
                .map(|&v| if v.is_finite() { v.max(0.0) } else { 0.0 })
                .collect();
        let sum: f64 = k.iter().sum();
        if !(sum > 0.0) {
            return Self::uniform(k.len());
        }
        Self(k.iter().map(|v| (v / sum) as f32).collect())
    }
}

impl From<Modulation> for Simplex {
    fn from(m: Modulation) -> Self {
        m.to_simplex()
    }
}

/// Optomotor reflex (7.12): `Ao(t) = −AF(t−1)`.
pub fn optomotor_rad(previous_turn_rad: f32) -> f32 {
    -previous_turn_rad
}

/// Obstacle avoidance as a simplified potential field (7.13), from the scaled front, left and
/// right readings `d ∈ [−1, 1]` (−1 touching, +1 nothing in range).
///
/// With proximities `π_X = (1 − d_X)/2 ∈ [0, 1]`:
/// `Aa = avoid_max · clamp(g_s·(π_R − π_L) + s·g_f·π_F, −1, 1)`, `s = +1` if `π_R ≥ π_L`
/// (turn left, away from the nearer right side; ties turn left) else −1. The side term turns
/// away from the nearer side; the front term adds a turn toward the freer side that grows as the
/// front gets near. Nothing in range gives 0.
pub fn avoidance_rad(p: &BehaviourParams, d_front: f32, d_left: f32, d_right: f32) -> f32 {
    let prox = |d: f32| {
        if d.is_finite() {
            ((1.0 - d) / 2.0).clamp(0.0, 1.0)
        } else {
            0.0
        }
    };
    let (f, l, r) = (prox(d_front), prox(d_left), prox(d_right));
    let s = if r >= l { 1.0 } else { -1.0 };
    let field = p.avoid_side_gain * (r - l) + s * p.avoid_front_gain * f;
    p.avoid_max_rad * field.clamp(-1.0, 1.0)
}

/// Phonotaxis (7.14): `Ap = clamp(gain · phase_rad, ±phonotaxis_max_rad)` turning toward the
/// target; `phase_scaled` is the phase sensor's reading in [−1, 1] (phase/π).
pub fn phonotaxis_rad(p: &BehaviourParams, phase_scaled: f32) -> f32 {
    if !phase_scaled.is_finite() {
        return 0.0;
    }
    let phase_rad = phase_scaled.clamp(-1.0, 1.0) * std::f32::consts::PI;
    (p.phonotaxis_gain * phase_rad).clamp(-p.phonotaxis_max_rad, p.phonotaxis_max_rad)
}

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
