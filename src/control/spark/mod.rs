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
use crate::behaviour::{BehaviourSet, Modulation, SparkBehaviours};
use crate::cnn::RdCnn;
use crate::error::{Error, Result};
use crate::perception::{
    drf, reward_spark, ActionElement, PatternVector, SensingNeuron, Simplex, SimplexSpace,
};
use crate::sim::{
    rng_stream, Command, Observation, SensorRole, STREAM_CNN_INIT, STREAM_CONTROLLER,
};

pub use crate::rng::STREAM_SPARK_SENSING;

mod params;

pub use params::{DrfUnit, SparkParams, SPARK_INPUTS};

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

    /// The brain, to be run with the behaviour set `asked` (`None`: the set it learned with).
    /// Another set than its own is [`Error::InvalidParam`] naming both (`origin` names the
    /// brain): its modulations weigh its own behaviours, in its own order.
    pub fn run_with(self, asked: Option<&BehaviourSet>, origin: &str) -> Result<Self> {
        match asked {
            Some(set) if *set != self.params.behaviour_set => Err(Error::InvalidParam(format!(
                "{origin}: the brain learned with the behaviours {} and cannot run with {set}: \
                 its modulations weigh its own behaviours (leave out --behaviours to run it \
                 with its own)",
                self.params.behaviour_set
            ))),
            _ => Ok(self),
        }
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
        let series = set.static_series();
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

    fn modulation(&self) -> Option<&[f32]> {
        self.last.as_ref().map(|l| l.modulation.weights())
    }

    fn behaviours(&self) -> Option<&crate::behaviour::BehaviourSet> {
        Some(self.behaviours.set())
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
