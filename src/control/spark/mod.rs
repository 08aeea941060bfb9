//! The SPARK controller (§7.6, Appendix II): the RD-CNN pattern modulates the basic
//! behaviours instead of choosing the action.
//!
//! Each control tick:
//! 1. the front, left, right distance readings and the target phase (all scaled to [−1, 1]) go
//!    through one [`SensingNeuron`] each (7.9–7.11);
//! 2. their outputs are the first-layer initial states of the RD-CNN (γ = 20) with the SPARK
//!    cell map — Front → C(1,1), Right → C(1,4), Left → C(4,1), C(4,4) = 0,
//!    phase → C(2,3) and C(3,2), every other cell 0 — and every second-layer cell drawn from
//!    U[−0.005, 0.005];
//! 3. the settled pattern's code selects an element of the [`PatternVector`], which holds a
//!    modulation `(k_1, …, k_N)` of the brain's N basic behaviours on the simplex (drawn
//!    uniformly at its first occurrence, 7.15) with its search amplitude a_q and mean reward
//!    increase b_q; for the chapter's set `(k_o, k_a, k_p)`;
//! 4. the executed modulation (explored by a_q·λ and projected back onto the simplex while
//!    learning, 7.44) weighs the basic behaviours: `AF = Σ_i k_i·A_i` (7.16), for the chapter's
//!    set `k_o·Ao + k_a·Aa + k_p·Ap`, then the fixed forward step.
//!
//! Learning, at the next tick: the reward RF (7.17) of the new observation, DRF = RF(t) −
//! RF(t−1); the element that chose the last action learns by Appendix II (7.45, 7.46, 7.41),
//! and when DRF < 0 every sensing neuron learns on the input that led to that action (§7.3.4).
//! A target reached changes the phase without any action's merit, so no DRF is formed across
//! it. All of that lives in a [`SparkBrain`], which saves to and loads from RON; learning and
//! exploration can be frozen ([`SparkController::set_learning`]).

use std::path::Path;

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::{Controller, EventKind};
use crate::behaviour::{BehaviourParams, BehaviourSet, Modulation, SparkBehaviours};
use crate::cnn::{RdCnn, RdCnnParams};
use crate::error::{Error, Result};
use crate::perception::{
    drf, reward_spark, ActionElement, ActionParams, FailurePolicy, PatternVector, SensingNeuron,
    Simplex, SimplexConfig, SimplexSpace, SparkRewardGains,
};
use crate::sim::{
    rng_stream, Command, Observation, SensorRole, STREAM_CNN_INIT, STREAM_CONTROLLER,
};

pub use crate::rng::STREAM_SPARK_SENSING;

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

/// The four sensors of the SPARK rover, in the order of [`SparkBrain::sensing`].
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
            .map_err(|(path, why)| Error::InvalidParam(format!("SPARK parameters: {path}: {why}")))
    }

    /// Every value against a range that keeps the arithmetic finite and the settle bounded in
    /// work: the first one outside, as (its path within the parameters, why), e.g.
    /// (`action.eta_a`, `5 is not in [0, 1]`). Learning rates follow the one rule of both
    /// brains: in [0, 1], above which an update overshoots.
    pub fn check(&self) -> std::result::Result<(), (String, String)> {
        use super::brain_check::{self as check, GAIN_LIMIT, SIGMA_LIMIT};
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

/// What the SPARK controller learns: one sensing neuron per input and the pattern vector of
/// modulations. Saves to and loads from RON.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SparkBrain {
    /// The constants it learned with.
    pub params: SparkParams,
    /// Sensing neurons for front, left, right, phase ([`SPARK_INPUTS`]).
    pub sensing: [SensingNeuron; 4],
    /// The pattern vector: per code, the modulation (as a simplex point) with a_q and b_q.
    pub patterns: PatternVector<ActionElement<Simplex>>,
    /// Actions learned so far (iterations of the pattern vector's clock).
    pub actions: u64,
}

impl SparkBrain {
    /// A fresh brain: flat sensing neurons (all levels 0, Fig. 7.10), an empty pattern vector.
    pub fn new(params: SparkParams) -> Result<Self> {
        params.validate()?;
        Ok(Self {
            sensing: Default::default(),
            patterns: PatternVector::new(params.pattern_capacity),
            actions: 0,
            params,
        })
    }

    /// The brain as RON text.
    pub fn to_ron(&self) -> Result<String> {
        crate::ronfile::to_string(self)
    }

    /// A brain from RON text; `origin` names it in errors. Validated like an arena
    /// ([`Self::validate`]).
    pub fn from_ron(text: &str, origin: &str) -> Result<Self> {
        let brain: Self = super::brain_check::parse(text, origin, "SPARK brain")?;
        super::brain_check::invariant_in(text, origin, "SPARK brain", brain.problem())?;
        Ok(brain)
    }

    /// Check the brain: its parameters, sorted sensing levels, the pattern vector's capacity
    /// and unique codes, each modulation on the simplex of the brain's behaviour set, a_q ≥ 0;
    /// errors name the field.
    pub fn validate(&self, origin: &str) -> Result<()> {
        super::brain_check::invariant(origin, "SPARK brain", self.problem())
    }

    /// The first problem [`Self::validate`] finds: the field's path and why.
    fn problem(&self) -> super::brain_check::Checked {
        use super::brain_check as check;
        self.params
            .check()
            .map_err(|(path, why)| (format!("params.{path}"), why))?;
        let n = self.params.behaviour_set.len();
        check::sensing(&self.sensing).and_then(|()| {
            check::patterns(&self.patterns, self.params.pattern_capacity, |w| {
                let Simplex(k) = w;
                if k.len() != n {
                    return Err((
                        ".0".into(),
                        format!(
                            "{} weights for a set of {n} behaviours ({})",
                            k.len(),
                            self.params.behaviour_set
                        ),
                    ));
                }
                if let Some(i) = k.iter().position(|v| !(*v >= 0.0 && *v <= 1.0)) {
                    return Err((format!(".0[{i}]"), format!("{} is not in [0, 1]", k[i])));
                }
                let sum: f64 = k.iter().sum();
                if (sum - 1.0).abs() > 1e-6 {
                    return Err((".0".into(), format!("the weights sum to {sum}, not 1")));
                }
                Ok(())
            })
        })
    }

    /// Write the brain to a RON file.
    pub fn save(&self, path: &Path, force: bool) -> Result<()> {
        crate::ronfile::save(path, force, self)
    }

    /// Read a brain from a RON file.
    pub fn load(path: &Path) -> Result<Self> {
        let text = crate::ronfile::read(path)?;
        Self::from_ron(&text, &path.display().to_string())
    }

    /// The learned modulation of `code`, if the pattern is stored.
    pub fn modulation_of(&self, code: u64) -> Option<Modulation> {
        self.patterns
            .find(code)
            .map(|i| Modulation::from(self.patterns.slots()[i].data.w.clone()))
    }
}

/// What the controller did at its last tick, for the protocol's statistics and figures.
#[derive(Debug, Clone, PartialEq)]
pub struct SparkStep {
    /// The emerged pattern's code.
    pub code: u64,
    /// Whether the code was new to the pattern vector.
    pub new_pattern: bool,
    /// The executed modulation.
    pub modulation: Modulation,
    /// a_q of the emerged element after its emergence (7.42).
    pub a_q: f64,
    /// The reward RF (7.17) of the observation acted on.
    pub rf: f64,
    /// DRF used to learn from the previous action (`None` on the first tick after a reset).
    pub drf: Option<f64>,
}

/// The action awaiting its reward.
#[derive(Debug, Clone)]
struct Pending {
    code: u64,
    executed: Simplex,
    inputs: [f64; 4],
}

/// The SPARK controller: sensors → sensing neurons → RD-CNN → pattern → modulation → action.
#[derive(Debug, Clone)]
pub struct SparkController {
    brain: SparkBrain,
    cnn: RdCnn,
    behaviours: SparkBehaviours,
    learning: bool,
    rng_explore: ChaCha8Rng,
    rng_cnn: ChaCha8Rng,
    rng_sensing: ChaCha8Rng,
    previous_rf: Option<f64>,
    pending: Option<Pending>,
    last: Option<SparkStep>,
    settle_failures: u64,
    name: &'static str,
    /// The telemetry series of each weight ([`BehaviourSet::series`]).
    series: Vec<&'static str>,
}

impl SparkController {
    /// A fresh, learning controller with default parameters, seeded from `seed`.
    pub fn new(seed: u64) -> Result<Self> {
        Self::from_brain(SparkBrain::new(SparkParams::default())?, seed)
    }

    /// A learning controller around `brain`, its random streams from `seed`: exploration and
    /// new modulations on [`STREAM_CONTROLLER`], the CNN's second layer on [`STREAM_CNN_INIT`],
    /// sensing-neuron learning on [`STREAM_SPARK_SENSING`]; the brain's behaviour set is built
    /// for `seed` (a behaviour with randomness has its own stream).
    pub fn from_brain(brain: SparkBrain, seed: u64) -> Result<Self> {
        brain.params.validate()?;
        let cnn = RdCnn::new(brain.params.cnn)?;
        if cnn.cells() != 16 {
            return Err(Error::InvalidParam(format!(
                "the SPARK cell map needs a 4×4 RD-CNN, not {}×{}",
                brain.params.cnn.rows, brain.params.cnn.cols
            )));
        }
        let set = &brain.params.behaviour_set;
        let behaviours = SparkBehaviours::with_set(brain.params.behaviours.clone(), set, seed)?;
        let series = set
            .series()
            .iter()
            .map(|s| crate::behaviour::intern(s))
            .collect();
        Ok(Self {
            behaviours,
            series,
            brain,
            cnn,
            learning: true,
            rng_explore: rng_stream(seed, STREAM_CONTROLLER),
            rng_cnn: rng_stream(seed, STREAM_CNN_INIT),
            rng_sensing: rng_stream(seed, STREAM_SPARK_SENSING),
            previous_rf: None,
            pending: None,
            last: None,
            settle_failures: 0,
            name: "spark",
        })
    }

    /// The same controller under another name (recordings and traces are named by it): the
    /// untrained brain as Table 7.3's random baseline is `random`.
    pub fn named(mut self, name: &'static str) -> Self {
        self.name = name;
        self
    }

    /// Turn learning and exploration on or off (off: the learned modulation is executed as is,
    /// nothing changes in the brain except the pattern vector's occurrence lags).
    pub fn set_learning(&mut self, on: bool) {
        self.learning = on;
        self.pending = None;
    }

    /// Whether it learns.
    pub fn learning(&self) -> bool {
        self.learning
    }

    /// The brain.
    pub fn brain(&self) -> &SparkBrain {
        &self.brain
    }

    /// The brain, consuming the controller.
    pub fn into_brain(self) -> SparkBrain {
        self.brain
    }

    /// What happened at the last tick.
    pub fn last_step(&self) -> Option<&SparkStep> {
        self.last.as_ref()
    }

    /// The basic behaviours it modulates.
    pub fn behaviour_set(&self) -> &BehaviourSet {
        &self.brain.params.behaviour_set
    }

    /// The action network's space: the set's N and the exploration width.
    fn space(&self) -> SimplexSpace {
        SimplexSpace {
            dim: self.brain.params.behaviour_set.len(),
            exploration: self.brain.params.exploration,
        }
    }

    /// Settles that failed (input rejected): the tick then used the uniform modulation.
    pub fn settle_failures(&self) -> u64 {
        self.settle_failures
    }

    /// The four scaled inputs (front, left, right, phase); a missing phase reads 0.
    pub fn inputs(obs: &Observation) -> [f64; 4] {
        [
            f64::from(obs.scaled(SensorRole::Front)),
            f64::from(obs.scaled(SensorRole::Left)),
            f64::from(obs.scaled(SensorRole::Right)),
            f64::from(obs.target_phase.map_or(0.0, |p| p.scaled)),
        ]
    }

    /// The SPARK cell map: first-layer initial states from the sensing neurons'
    /// outputs `[front, left, right, phase]`, cell index c = 4·(i−1) + (j−1).
    pub fn cell_map(sn: [f64; 4]) -> [f64; 16] {
        let mut x1 = [0.0; 16];
        let [front, left, right, phase] = sn;
        x1[0] = front; // C(1,1)
        x1[3] = right; // C(1,4)
        x1[12] = left; // C(4,1)
        x1[6] = phase; // C(2,3)
        x1[9] = phase; // C(3,2)
        x1
    }

    fn reward(&self, inputs: &[f64; 4]) -> f64 {
        reward_spark(
            f64::from(self.behaviours.previous_turn_rad()),
            inputs[0],
            inputs[1],
            inputs[2],
            inputs[3],
            &self.brain.params.reward,
        )
    }

    /// Learn from the reward change the pending action brought (Appendix II, §7.3.4); the
    /// action network sees DRF in [`SparkParams::drf_unit`].
    fn learn(&mut self, pending: Pending, drf: f64) {
        let params = self.brain.params.action;
        let cfg = self.space();
        let unit = self.brain.params.drf_unit_size();
        if let Some(i) = self.brain.patterns.find(pending.code) {
            let el = &mut self.brain.patterns.slot_mut(i).data;
            el.learn(
                &pending.executed,
                drf / unit,
                &params,
                &cfg,
                &mut self.rng_explore,
            );
        }
        if drf < 0.0 {
            for (sn, &x) in self.brain.sensing.iter_mut().zip(&pending.inputs) {
                sn.learn(x, &mut self.rng_sensing);
            }
        }
    }
}

impl Controller for SparkController {
    fn name(&self) -> &str {
        self.name
    }

    fn telemetry(&self, out: &mut super::Telemetry) {
        let Some(l) = &self.last else { return };
        out.set_pattern_4x4(l.code);
        out.scalars.extend([
            ("rf", l.rf),
            ("drf", l.drf.unwrap_or(0.0)),
            ("pattern_code", l.code as f64),
            ("new_pattern", l.new_pattern as u8 as f64),
            ("a_q", l.a_q),
        ]);
        out.scalars.extend(
            self.series
                .iter()
                .zip(l.modulation.weights())
                .map(|(&name, &k)| (name, f64::from(k))),
        );
        if l.new_pattern {
            out.events
                .push((EventKind::NewPattern, format!("new pattern {}", l.code)));
        }
    }

    fn act(&mut self, obs: &Observation) -> Command {
        let inputs = Self::inputs(obs);
        let rf = self.reward(&inputs);
        let d = self.previous_rf.map(|p| drf(rf, Some(p)));
        if let (Some(p), Some(d)) = (self.pending.take(), d) {
            if self.learning {
                self.learn(p, d);
            }
        }
        self.previous_rf = Some(rf);

        let sn = [0, 1, 2, 3].map(|k| self.brain.sensing[k].output(inputs[k]));
        let x1 = Self::cell_map(sn);
        let noise = self.brain.params.x2_noise;
        let mut x2 = [0.0; 16];
        if noise > 0.0 {
            for v in &mut x2 {
                *v = self.rng_cnn.random_range(-noise..=noise);
            }
        }
        let basic = self.behaviours.propose(obs);
        let Ok(settled) = self.cnn.settle(&x1, &x2) else {
            self.settle_failures += 1;
            self.last = None;
            return self
                .behaviours
                .act(&Modulation::uniform(self.series.len()), &basic);
        };
        let code = settled.pattern.code;
        let now = self.brain.actions;
        let params = self.brain.params.action;
        let cfg = self.space();
        let rng = &mut self.rng_explore;
        let (i, new_pattern) = self
            .brain
            .patterns
            .observe(code, now, || ActionElement::new(&params, &cfg, rng));
        let el = &mut self.brain.patterns.slot_mut(i).data;
        if self.learning {
            el.emerged(&params);
        }
        let executed = el.propose(self.learning, &cfg, &mut self.rng_explore);
        let a_q = el.a_q;
        self.brain.actions += 1;
        let modulation = Modulation::from(executed.clone());
        if self.learning {
            self.pending = Some(Pending {
                code,
                executed,
                inputs,
            });
        }
        let command = self.behaviours.act(&modulation, &basic);
        self.last = Some(SparkStep {
            code,
            new_pattern,
            modulation,
            a_q,
            rf,
            drf: d,
        });
        command
    }

    fn on_target_reached(&mut self, _number: u32) {
        // The phase jumps to the next target: no action earned that reward change.
        self.previous_rf = None;
        self.pending = None;
    }

    fn on_target_abandoned(&mut self) {
        self.previous_rf = None;
        self.pending = None;
    }

    fn on_episode_end(&mut self) {
        self.behaviours.reset();
        self.previous_rf = None;
        self.pending = None;
    }

    fn save_brain(&self, path: &std::path::Path, force: bool) -> Option<Result<()>> {
        Some(self.brain.save(path, force))
    }
}

#[cfg(test)]
mod tests;
