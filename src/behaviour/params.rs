//! The behaviours' constants and the chapter's three rotation rules (7.12–7.14).

use serde::{Deserialize, Serialize};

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
