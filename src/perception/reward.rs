//! Reward functions: the representation experiment's (7.8) and SPARK's (7.17), and the
//! difference of reward DRF(t) = RF(t) − RF(t−1).

use serde::{Deserialize, Serialize};

/// Distances are floored here before dividing by them, so D ∈ (0, 1] in (7.8).
pub const DISTANCE_FLOOR: f64 = 0.05;

/// (7.8): RF = −Σ_i k_i/D_i² − h_D·D_T − h_A·|φ_T|, each D in units of its sensor's range,
/// D_T the target distance in the same units (1 when no target is visible), φ_T in radians.
pub fn reward_representation(
    obstacle_distances: &[f64],
    k: &[f64],
    target_distance: f64,
    target_angle_rad: f64,
    h_d: f64,
    h_a: f64,
) -> f64 {
    let obstacles: f64 = obstacle_distances
        .iter()
        .zip(k)
        .map(|(&d, &ki)| {
            let d = d.clamp(DISTANCE_FLOOR, 1.0);
            ki / (d * d)
        })
        .sum();
    -obstacles - h_d * target_distance - h_a * target_angle_rad.abs()
}

/// Gains of SPARK's reward (7.17).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SparkRewardGains {
    /// h_o, the optomotor term's gain. Default 1.
    pub h_o: f64,
    /// h_a, the avoidance term's gain. Default 10.
    pub h_a: f64,
    /// h_p, the phonotaxis term's gain. Default 10.
    pub h_p: f64,
    /// c_F, the front sensor's weight in r_F. Default 40.
    ///
    /// The chapter prints no value; it says the obstacle terms weigh more than the target's
    /// ("crucial to preserve the robot integrity") and the front sensor most. With c_F = 40 the
    /// front term h_a·r_F equals the largest target term (h_p·1) at ≈ 9 px from an obstacle
    /// (D_F ≈ −0.54), so obstacles dominate the reward once they are close; the former default
    /// c_F = 2 let the target term dominate down to ≈ 1 px, and the learned modulation then
    /// favoured phonotaxis and grazed obstacles (README, "SPARK").
    pub c_front: f64,
    /// c_L = c_R, the side sensors' weight. Default 20 (half the front's, as the side range
    /// is half the front's): the side term equals the largest target term at ≈ 4 px.
    pub c_side: f64,
}

impl Default for SparkRewardGains {
    fn default() -> Self {
        Self {
            h_o: 1.0,
            h_a: 10.0,
            h_p: 10.0,
            c_front: 40.0,
            c_side: 20.0,
        }
    }
}

impl SparkRewardGains {
    /// The span of RF (7.17): every term is ≤ 0, and RF runs from 0 (no turn, nothing in
    /// range, heading at the target) down to −(h_o·max_turn + h_a·(c_F + 2·c_S) + h_p)
    /// (largest turn, every sensor touching, target behind). A DRF divided by it lies in
    /// [−1, 1].
    pub fn range(&self, max_turn_rad: f64) -> f64 {
        self.h_o * max_turn_rad.abs() + self.h_a * (self.c_front + 2.0 * self.c_side) + self.h_p
    }
}

/// (7.17): RF = h_o·r_o + h_a·(r_F + r_L + r_R) + h_p·r_p with r_o = −|AF(t−1)|,
/// r_X = −c_X·e^(−8(D_X+1)) (D scaled to [−1, 1]) and r_p = −|p| (p scaled to [−1, 1]).
pub fn reward_spark(
    previous_turn_rad: f64,
    d_front: f64,
    d_left: f64,
    d_right: f64,
    phase: f64,
    g: &SparkRewardGains,
) -> f64 {
    let r = |c: f64, d: f64| -c * (-8.0 * (d + 1.0)).exp();
    let r_o = -previous_turn_rad.abs();
    let r_a = r(g.c_front, d_front) + r(g.c_side, d_left) + r(g.c_side, d_right);
    let r_p = -phase.abs();
    g.h_o * r_o + g.h_a * r_a + g.h_p * r_p
}

/// DRF(t) = RF(t) − RF(t−1); zero on the first iteration.
pub fn drf(rf: f64, previous: Option<f64>) -> f64 {
    previous.map_or(0.0, |p| rf - p)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closer_obstacles_and_farther_targets_lower_the_reward() {
        let base = reward_representation(&[1.0; 4], &[1.0; 4], 0.5, 0.2, 1.0, 1.0);
        assert!((base - (-4.0 - 0.5 - 0.2)).abs() < 1e-12);
        assert!(reward_representation(&[0.5, 1.0, 1.0, 1.0], &[1.0; 4], 0.5, 0.2, 1.0, 1.0) < base);
        assert!(reward_representation(&[1.0; 4], &[1.0; 4], 0.9, 0.2, 1.0, 1.0) < base);
        // A touching sensor is floored, not infinite.
        assert!(reward_representation(&[0.0; 4], &[1.0; 4], 0.0, 0.0, 1.0, 1.0).is_finite());
    }

    #[test]
    fn spark_reward_matches_7_17() {
        let g = SparkRewardGains::default();
        let e16 = (-16.0f64).exp();
        // Nothing near (D = +1), heading at the target, no previous turn: only e^−16 terms.
        let far = reward_spark(0.0, 1.0, 1.0, 1.0, 0.0, &g);
        assert!((far + 10.0 * (40.0 + 2.0 * 20.0) * e16).abs() < 1e-12);
        assert!(far.abs() < 1e-3);
        // Touching in front (D = −1): −h_a·c_F (and the sides' e^−16 terms).
        let touch = reward_spark(0.0, -1.0, 1.0, 1.0, 0.0, &g);
        assert!((touch + 10.0 * 40.0 + 10.0 * 40.0 * e16).abs() < 1e-9);
        // The front term matches the largest target term (h_p·1 = 10) ≈ 9 px from an
        // obstacle: D_F = 2·9.2/40 − 1.
        let front_9px = reward_spark(0.0, 2.0 * 9.22 / 40.0 - 1.0, 1.0, 1.0, 0.0, &g);
        assert!((front_9px + 10.0).abs() < 0.05, "{front_9px}");
        // The front weighs more than a side.
        assert!(
            reward_spark(0.0, -0.5, 1.0, 1.0, 0.0, &g) < reward_spark(0.0, 1.0, -0.5, 1.0, 0.0, &g)
        );
        assert!((reward_spark(0.3, 1.0, 1.0, 1.0, -0.5, &g) - (-0.3 - 5.0)).abs() < 1e-3);
        // The span: 1·π/4 + 10·(40 + 2·20) + 10 ≈ 810.8, and no RF falls below −span.
        let span = g.range(std::f64::consts::FRAC_PI_4);
        assert!((span - (std::f64::consts::FRAC_PI_4 + 810.0)).abs() < 1e-12);
        let worst = reward_spark(std::f64::consts::FRAC_PI_4, -1.0, -1.0, -1.0, 1.0, &g);
        assert!((worst + span).abs() < 1e-9);
        assert_eq!(drf(2.0, None), 0.0);
        assert_eq!(drf(2.0, Some(3.0)), -1.0);
    }
}
