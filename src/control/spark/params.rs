//! The constants of the SPARK controller ([`SparkParams`]) and their checks.

use serde::{Deserialize, Serialize};

use crate::behaviour::{BehaviourParams, BehaviourSet};
use crate::cnn::RdCnnParams;
use crate::error::Result;
use crate::perception::{ActionParams, FailurePolicy, SimplexConfig, SparkRewardGains};

/// The unit DRF is measured in when the action network learns from it (7.45, 7.46, 7.41).
///
/// Only ρ = min(DRF − b_q, 1) of (7.46) depends on it: the signs, the comparison with b_q and
/// the sensing neurons' learning (DRF < 0) are the same in any unit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, clap::ValueEnum)]
pub enum DrfUnit {
    /// The reward's own unit, as (7.46) writes ρ = DRF − b_q with no scale: SPARK's default.
    /// The cap ρ ≤ 1 then binds on most large reward changes near obstacles
    /// (|DRF| up to h_a·c_F = 400), each replacing the modulation by the explored one; in free
    /// space, where |DRF| is a fraction of one, ρ is proportional to the improvement, so the
    /// free-space modulation learns phonotaxis. Also the default of brain files written before
    /// [`DrfUnit::RewardRange`] existed.
    #[default]
    Raw,
    /// DRF as a fraction of the span of RF ([`SparkRewardGains::range`], ≈ 811 with the
    /// defaults), so DRF ∈ [−1, 1] (the earlier reading, docs/spark-earlier-readings.md). In free space the median |DRF| is
    /// ≈ 0.28, so ρ ≈ 3e-4 and the free-space modulation never leaves its first random draw.
    #[value(name = "range")]
    RewardRange,
}

/// The four sensors of the SPARK rover, in the order of [`SparkBrain::sensing`](super::SparkBrain::sensing).
pub const SPARK_INPUTS: [&str; 4] = ["front", "left", "right", "phase"];

/// The constants of the SPARK controller. The chapter's values where it gives them, this
/// implementation's documented choices where it does not.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SparkParams {
    /// The RD-CNN: the chapter's parameters with γ = 20 (§7.2, "both robot controllers").
    pub cnn: RdCnnParams,
    /// Half-width of the uniform second-layer initial state, U[−x, x]; default 0.005.
    pub x2_noise: f64,
    /// Capacity of the pattern vector; default 64.
    pub pattern_capacity: usize,
    /// The action network's learning constants (Appendix II). Default: the shared defaults
    /// (a_init 1, a_∞ 0, ρ_b 0.1) except
    /// - η_a = 0.001 (7.42): a_q then falls below the stop threshold 1e-4 of §7.7.2 after
    ///   ≈ 9200 emergences of a pattern, so learning spans several 30 000-action tests as in
    ///   the chapter (with η_a = 0.05 it would stop after ≈ 180 emergences, a few thousand
    ///   actions);
    /// - [`FailurePolicy::Keep`] after DRF ≤ 0. About half of SPARK's actions have DRF ≤ 0
    ///   (every step that turns or loses phase), so replacing the modulation by a random one
    ///   each time keeps every pattern's modulation uniformly scattered on the simplex, unlike
    ///   the concentrated regions of Fig. 7.20b, and it leaves frozen brains stuck against
    ///   obstacles (measured in docs/readings.md). `experiment spark --failure replace` runs
    ///   the other reading.
    pub action: ActionParams,
    /// Exploration width of the modulation: each λ component's standard deviation (7.44);
    /// default 0.2.
    pub exploration: SimplexConfig,
    /// The reward's gains (7.17): h_o = 1, h_a = 10, h_p = 10, c_F = 40 > c_L = c_R = 20.
    pub reward: SparkRewardGains,
    /// The basic behaviours (7.12–7.14) and the fixed forward step.
    pub behaviours: BehaviourParams,
    /// The unit of DRF in the action network's learning; default [`DrfUnit::Raw`], the
    /// reward's own unit (see [`DrfUnit`] and docs/readings.md). Under the earlier readings' task
    /// (3 px step, sliding contacts; docs/spark-earlier-readings.md) [`DrfUnit::RewardRange`] was chosen because (7.46) caps ρ = DRF − b_q at 1 "to avoid that, if PI results
    /// very high, ρ becomes greater than one"; in the reward's own unit that cap is the common
    /// case near obstacles, so the learning ignores how large an improvement was, and in the
    /// patterns that emerge both near obstacles and in free space (the sensing neurons settle
    /// into an "anything in range" step) the many small free-space updates toward phonotaxis
    /// outweigh the rare large near-obstacle ones toward avoidance (docs/spark-earlier-readings.md, where
    /// both units are measured under that task; docs/readings.md under today's).
    #[serde(default)]
    pub drf_unit: DrfUnit,
    /// The basic behaviours the pattern vector modulates, by name, in the order of each
    /// modulation's weights; default the chapter's optomotor, avoidance, phonotaxis (also the
    /// set of brain files written before sets existed). A brain learns with one set and runs
    /// with it.
    #[serde(default)]
    pub behaviour_set: BehaviourSet,
}

impl Default for SparkParams {
    fn default() -> Self {
        Self {
            cnn: RdCnnParams::with_gamma(crate::cnn::GAMMA_ROBOT),
            x2_noise: 0.005,
            pattern_capacity: 64,
            action: ActionParams {
                eta_a: 0.001,
                failure: FailurePolicy::Keep,
                ..ActionParams::default()
            },
            exploration: SimplexConfig::default(),
            reward: SparkRewardGains::default(),
            behaviours: BehaviourParams::default(),
            drf_unit: DrfUnit::Raw,
            behaviour_set: BehaviourSet::chapter(),
        }
    }
}

impl SparkParams {
    /// Check every value a user can set (see [`Self::check`]).
    pub fn validate(&self) -> Result<()> {
        self.check()
            .map_err(crate::control::brain_check::refused("SPARK parameters"))
    }

    /// Every value against a range that keeps the arithmetic finite and the settle bounded in
    /// work: the first one outside, as (its path within the parameters, why), e.g.
    /// (`action.eta_a`, `5 is not in [0, 1]`). Learning rates follow the one rule of both
    /// brains: in [0, 1], above which an update overshoots.
    pub fn check(&self) -> std::result::Result<(), (String, String)> {
        use crate::control::brain_check::{self as check, GAIN_LIMIT, SIGMA_LIMIT};
        check::cnn("cnn.", &self.cnn)?;
        // The cell map places the sensing neurons on the corners of a 4 × 4 grid.
        let (rows, cols) = (self.cnn.rows, self.cnn.cols);
        if (rows, cols) != (4, 4) {
            let field = if rows != 4 { "cnn.rows" } else { "cnn.cols" };
            return Err((
                field.into(),
                format!("the SPARK cell map needs a 4×4 RD-CNN, not {rows}×{cols}"),
            ));
        }
        check::within(
            "x2_noise",
            self.x2_noise,
            0.0,
            crate::cnn::MAX_INITIAL_STATE,
        )?;
        check::count(
            "pattern_capacity",
            self.pattern_capacity,
            1,
            check::PATTERN_CAPACITY_LIMIT,
        )?;
        check::action_params("action.", &self.action)?;
        check::within(
            "exploration.sigma",
            self.exploration.sigma,
            0.0,
            SIGMA_LIMIT,
        )?;
        let r = &self.reward;
        for (what, v) in [
            ("reward.h_o", r.h_o),
            ("reward.h_a", r.h_a),
            ("reward.h_p", r.h_p),
            ("reward.c_front", r.c_front),
            ("reward.c_side", r.c_side),
        ] {
            check::within(what, v, 0.0, GAIN_LIMIT)?;
        }
        let b = &self.behaviours;
        check::within(
            "behaviours.step_px",
            f64::from(b.step_px),
            0.0,
            check::STEP_LIMIT_PX,
        )?;
        for (what, v) in [
            ("behaviours.max_turn_rad", b.max_turn_rad),
            ("behaviours.avoid_max_rad", b.avoid_max_rad),
            ("behaviours.phonotaxis_max_rad", b.phonotaxis_max_rad),
        ] {
            check::within(what, f64::from(v), 0.0, check::ANGLE_LIMIT_RAD)?;
        }
        for (what, v) in [
            ("behaviours.avoid_front_gain", b.avoid_front_gain),
            ("behaviours.avoid_side_gain", b.avoid_side_gain),
            ("behaviours.phonotaxis_gain", b.phonotaxis_gain),
        ] {
            check::within(what, f64::from(v), -GAIN_LIMIT, GAIN_LIMIT)?;
        }
        self.behaviour_set
            .check_known()
            .map_err(|e| ("behaviour_set".to_string(), e.to_string()))?;
        let unit = self.drf_unit_size();
        if !(unit > 0.0 && unit.is_finite()) {
            return Err((
                "drf_unit".into(),
                format!("the DRF unit (the span of RF) is {unit}, not > 0"),
            ));
        }
        Ok(())
    }

    /// The size of [`SparkParams::drf_unit`] in reward units: 1, or the span of RF.
    pub fn drf_unit_size(&self) -> f64 {
        match self.drf_unit {
            DrfUnit::Raw => 1.0,
            DrfUnit::RewardRange => self.reward.range(f64::from(self.behaviours.max_turn_rad)),
        }
    }
}
