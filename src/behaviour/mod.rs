//! The SPARK basic behaviours: optomotor reflex, potential-field obstacle avoidance and
//! phonotaxis, and their modulation (§7.6.1, eqs. 7.12–7.16).
//!
//! Every behaviour proposes a rotation in radians (positive = left, counter-clockwise); the
//! executed rotation is the modulated sum `AF = k_o·Ao + k_a·Aa + k_p·Ap` (7.16), clamped to
//! [`BehaviourParams::max_turn_rad`], followed by a fixed forward step.

use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::perception::{project_to_simplex, ActionSpace, Simplex3, SimplexConfig};
use crate::sim::{Command, Observation, SensorRole};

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

/// The three rotations proposed by the basic behaviours at one tick, rad.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct BasicActions {
    /// Optomotor reflex Ao (7.12).
    pub optomotor_rad: f32,
    /// Obstacle avoidance Aa (7.13).
    pub avoidance_rad: f32,
    /// Phonotaxis Ap (7.14).
    pub phonotaxis_rad: f32,
}

/// Modulation parameters `(k_o, k_a, k_p)`, non-negative and summing to 1 (7.15).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Modulation {
    /// Weight of the optomotor reflex.
    pub k_o: f32,
    /// Weight of obstacle avoidance.
    pub k_a: f32,
    /// Weight of phonotaxis.
    pub k_p: f32,
}

impl Default for Modulation {
    fn default() -> Self {
        Self::uniform()
    }
}

impl Modulation {
    /// `(1/3, 1/3, 1/3)`: the chapter's fixed baseline (Table 7.3).
    pub fn uniform() -> Self {
        Self {
            k_o: 1.0 / 3.0,
            k_a: 1.0 / 3.0,
            k_p: 1.0 / 3.0,
        }
    }

    /// A checked modulation: each k finite, ≥ 0, summing to 1 within 1e-4.
    pub fn new(k_o: f32, k_a: f32, k_p: f32) -> Result<Self> {
        let ks = [k_o, k_a, k_p];
        if ks.iter().any(|k| !k.is_finite() || *k < 0.0) || ((k_o + k_a + k_p) - 1.0).abs() > 1e-4 {
            return Err(Error::InvalidParam(format!(
                "modulation ({k_o}, {k_a}, {k_p}) must be ≥ 0 and sum to 1"
            )));
        }
        Ok(Self { k_o, k_a, k_p })
    }

    /// Drawn uniformly on the simplex (7.15), by [`Simplex3::uniform`] (the one simplex
    /// implementation, shared with the action network).
    pub fn sample<R: Rng + ?Sized>(rng: &mut R) -> Self {
        Self::from(Simplex3::uniform(rng))
    }

    /// The Euclidean projection of any `(k_o, k_a, k_p)` onto the simplex (used after the
    /// Appendix II exploration step), by [`project_to_simplex`]. Non-finite inputs give the
    /// uniform modulation.
    pub fn project(k: [f32; 3]) -> Self {
        let mut k = k.map(f64::from);
        project_to_simplex(&mut k);
        Self::from(Simplex3(k))
    }

    /// As a point of the action network's simplex.
    pub fn to_simplex(self) -> Simplex3 {
        Simplex3([self.k_o, self.k_a, self.k_p].map(f64::from))
    }

    /// `AF = k_o·Ao + k_a·Aa + k_p·Ap` (7.16), unclamped.
    pub fn combine(&self, a: &BasicActions) -> f32 {
        self.k_o * a.optomotor_rad + self.k_a * a.avoidance_rad + self.k_p * a.phonotaxis_rad
    }
}

impl From<Simplex3> for Modulation {
    /// `(k_o, k_a, k_p)` from a simplex point, renormalised in f32 (a point whose weights sum
    /// to 0 gives the uniform modulation).
    fn from(s: Simplex3) -> Self {
        let k = s.0.map(|v| if v.is_finite() { v.max(0.0) } else { 0.0 });
        let sum: f64 = k.iter().sum();
        if !(sum > 0.0) {
            return Self::uniform();
        }
        Self {
            k_o: (k[0] / sum) as f32,
            k_a: (k[1] / sum) as f32,
            k_p: (k[2] / sum) as f32,
        }
    }
}

impl From<Modulation> for Simplex3 {
    fn from(m: Modulation) -> Self {
        m.to_simplex()
    }
}

/// The action network learns modulations directly (§7.6.2): every operation goes through
/// [`Simplex3`], the one simplex implementation.
impl ActionSpace for Modulation {
    type Config = SimplexConfig;
    fn random<R: Rng + ?Sized>(cfg: &SimplexConfig, rng: &mut R) -> Self {
        Self::from(Simplex3::random(cfg, rng))
    }
    fn explore<R: Rng + ?Sized>(&self, a_q: f64, cfg: &SimplexConfig, rng: &mut R) -> Self {
        Self::from(self.to_simplex().explore(a_q, cfg, rng))
    }
    fn blend(&self, executed: &Self, rho: f64) -> Self {
        Self::from(self.to_simplex().blend(&executed.to_simplex(), rho))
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

/// The three behaviours with the one piece of state they need (the previous executed turn).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SparkBehaviours {
    /// The constants.
    pub params: BehaviourParams,
    previous_turn_rad: f32,
}

impl SparkBehaviours {
    /// Behaviours with these constants.
    pub fn new(params: BehaviourParams) -> Self {
        Self {
            params,
            previous_turn_rad: 0.0,
        }
    }

    /// The rotations the behaviours propose for this observation. A missing phase (no target)
    /// gives `Ap = 0`; a missing distance sensor reads "nothing in range".
    pub fn propose(&self, obs: &Observation) -> BasicActions {
        let phase = obs.target_phase.map_or(0.0, |p| p.scaled);
        let a = BasicActions {
            optomotor_rad: optomotor_rad(self.previous_turn_rad),
            avoidance_rad: avoidance_rad(
                &self.params,
                obs.scaled(SensorRole::Front),
                obs.scaled(SensorRole::Left),
                obs.scaled(SensorRole::Right),
            ),
            phonotaxis_rad: phonotaxis_rad(&self.params, phase),
        };
        match self.params.limit {
            BehaviourLimit::Own => a,
            BehaviourLimit::TurnLimit => {
                let m = self.params.max_turn_rad;
                let lim = |v: f32| v.clamp(-m, m);
                BasicActions {
                    optomotor_rad: lim(a.optomotor_rad),
                    avoidance_rad: lim(a.avoidance_rad),
                    phonotaxis_rad: lim(a.phonotaxis_rad),
                }
            }
        }
    }

    /// The action for modulation `m`: `AF` (7.16) clamped to `max_turn_rad`, then the fixed
    /// step; remembers `AF` for the next optomotor reflex.
    pub fn act(&mut self, m: &Modulation, actions: &BasicActions) -> Command {
        let af = m.combine(actions);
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

    /// Forget the previous turn (new episode).
    pub fn reset(&mut self) {
        self.previous_turn_rad = 0.0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn sampled_modulation_is_on_the_simplex() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        for _ in 0..1000 {
            let m = Modulation::sample(&mut rng);
            assert!(m.k_o >= 0.0 && m.k_a >= 0.0 && m.k_p >= 0.0);
            assert!((m.k_o + m.k_a + m.k_p - 1.0).abs() < 1e-5);
        }
    }

    #[test]
    fn projection_onto_simplex() {
        let m = Modulation::project([2.0, 0.0, 0.0]);
        assert_eq!((m.k_o, m.k_a, m.k_p), (1.0, 0.0, 0.0));
        let m = Modulation::project([0.5, 0.5, 0.5]);
        assert!((m.k_o - 1.0 / 3.0).abs() < 1e-6);
        let m = Modulation::project([0.2, 0.3, 0.5]);
        assert!((m.k_p - 0.5).abs() < 1e-6);
    }

    #[test]
    fn avoidance_turns_away_from_the_nearer_side() {
        let p = BehaviourParams::default();
        assert_eq!(avoidance_rad(&p, 1.0, 1.0, 1.0), 0.0);
        assert!(
            avoidance_rad(&p, 1.0, -0.5, 1.0) < 0.0,
            "left near: turn right"
        );
        assert!(
            avoidance_rad(&p, 1.0, 1.0, -0.5) > 0.0,
            "right near: turn left"
        );
        assert!(avoidance_rad(&p, -1.0, 1.0, 1.0) > avoidance_rad(&p, 0.5, 1.0, 1.0));
    }

    #[test]
    fn phonotaxis_turns_toward_the_target() {
        let p = BehaviourParams::default();
        assert!(phonotaxis_rad(&p, 0.1) > 0.0);
        assert!(phonotaxis_rad(&p, -0.1) < 0.0);
        assert_eq!(phonotaxis_rad(&p, 1.0), p.phonotaxis_max_rad);
    }

    #[test]
    fn optomotor_cancels_the_previous_turn() {
        let mut b = SparkBehaviours::default();
        let a = BasicActions {
            optomotor_rad: 0.0,
            avoidance_rad: 0.3,
            phonotaxis_rad: 0.0,
        };
        let cmd = b.act(&Modulation::new(0.0, 1.0, 0.0).unwrap(), &a);
        assert!((cmd.turn_rad - 0.3).abs() < 1e-6);
        let obs = Observation::default();
        assert!((b.propose(&obs).optomotor_rad + 0.3).abs() < 1e-6);
    }
}
