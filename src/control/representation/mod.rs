//! The representation-layer controller (§7.3–7.4, Fig. 7.9): the RD-CNN's Turing pattern
//! chooses the action itself.
//!
//! Each iteration: the six sensors (front, right, left, back obstacle distances; target distance
//! T and orientation O) pass through their sensing neurons (7.9–7.11) into the first-layer cells
//! of Fig. 7.2b; the CNN is re-initialised (second layer from U[−0.005, 0.005]) and settled at
//! γ = 20; the pattern is looked up in (or inserted into) the pattern vector; its element of the
//! action network proposes the action (7.44); the next iteration's reward change DRF (7.8) teaches
//! the element (7.45, 7.46, 7.41) and, when negative, the sensing neurons. With no target visible
//! the robot searches at random (§7.3.1) — under [`SearchStep::Reactive`] only while no obstacle
//! is sensed, the pattern-driven layer acting otherwise. The memory block (§7.3.5) can override
//! the action by following a stored successful sequence.
//!
//! Everything learned lives in a [`RepresentationBrain`], saved and loaded as RON.
//!
//! Randomness, one ChaCha8 stream of the seed per concern: exploration λ and random actions
//! [`STREAM_CONTROLLER`], the CNN's second-layer noise [`STREAM_CNN_INIT`], the sensing neurons'
//! draws [`STREAM_SENSING`], the random search [`STREAM_SEARCH`].

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::Controller;
use crate::cnn::{trials::X2_NOISE, RdCnn, RdCnnParams};
use crate::error::{Error, Result};
use crate::perception::{
    reward_representation, ActionElement, ActionSpace, Consult, Follow, MemoryEntry, MotorAction,
    MotorConfig, SensedObject,
};
use crate::sim::{
    rng_stream, Command, Observation, SensorRole, STREAM_CNN_INIT, STREAM_CONTROLLER,
};

pub use crate::rng::{STREAM_REPR_TEST_RANDOM, STREAM_SEARCH, STREAM_SENSING};

mod brain;

pub use brain::{
    ReprRewardParams, ReprSensor, RepresentationBrain, RepresentationParams, SearchStep, TestEscape,
};

/// The attribute of the target-distance object in the memory block's object list.
pub const TARGET_DISTANCE_ATTRIBUTE: u32 = u32::MAX;
/// The attribute of the target-orientation object.
pub const TARGET_ORIENTATION_ATTRIBUTE: u32 = u32::MAX - 1;

/// The obstacle sensors' roles, in brain order.
const OBSTACLE_ROLES: [SensorRole; 4] = [
    SensorRole::Front,
    SensorRole::Right,
    SensorRole::Left,
    SensorRole::Back,
];

/// How the controller runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ReprMode {
    /// Phase 1: exploration (7.44) and every learning rule on.
    Learning,
    /// Phases 2 and 3: no random actions (search aside), learning frozen.
    Frozen,
}

/// Running counts of the controller.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct ReprCounters {
    /// Iterations acted.
    pub iterations: u64,
    /// Iterations where a pattern emerged and drove the action (memory did not act): a target
    /// was visible, or, with [`SearchStep::Reactive`], no target but an obstacle sensed.
    pub patterns_emerged: u64,
    /// New patterns inserted into the pattern vector (Pnew's numerator).
    pub new_patterns: u64,
    /// Iterations of random search (no pattern, no memory).
    pub search: u64,
    /// Iterations driven by the memory block.
    pub from_memory: u64,
    /// Settles that hit the CNN's time cap.
    pub not_converged: u64,
    /// Pattern-driven actions replaced by a random one after DRF ≤ 0
    /// ([`TestEscape::RandomOnDrf`]).
    #[serde(default)]
    pub escapes: u64,
}

/// What the last iteration did, for observers (Fig. 7.17).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ReprStep {
    /// The pattern that emerged, if any.
    pub code: Option<u64>,
    /// The action executed.
    pub action: MotorAction,
    /// The reward (7.8) of the observation acted on.
    pub rf: f64,
    /// Whether the memory block chose the action.
    pub from_memory: bool,
}

#[derive(Debug, Clone, Copy)]
struct Pending {
    rf: f64,
    slot: Option<usize>,
    code: Option<u64>,
    executed: MotorAction,
    inputs: [f64; 6],
}

/// The `representation` controller.
pub struct RepresentationController {
    brain: RepresentationBrain,
    cnn: RdCnn,
    mode: ReprMode,
    rng_explore: ChaCha8Rng,
    rng_cnn: ChaCha8Rng,
    rng_sensing: ChaCha8Rng,
    rng_search: ChaCha8Rng,
    rng_test: ChaCha8Rng,
    placebo: bool,
    last_drf: Option<f64>,
    pending: Option<Pending>,
    reached: bool,
    counters: ReprCounters,
    last: Option<ReprStep>,
}

impl RepresentationController {
    /// A newborn brain with the default constants, learning, seeded from `seed`.
    pub fn new(seed: u64) -> Result<Self> {
        Self::with_brain(
            RepresentationBrain::new(RepresentationParams::default()),
            ReprMode::Learning,
            seed,
        )
    }

    /// Drive with `brain` in `mode`; every stream derived from `seed`.
    pub fn with_brain(brain: RepresentationBrain, mode: ReprMode, seed: u64) -> Result<Self> {
        brain.params.validate()?;
        let cnn = RdCnn::new(RdCnnParams::with_gamma(brain.params.gamma))?;
        if cnn.cells() != 16 {
            return Err(Error::InvalidParam(
                "the representation layer needs a 4×4 RD-CNN".into(),
            ));
        }
        Ok(Self {
            brain,
            cnn,
            mode,
            rng_explore: rng_stream(seed, STREAM_CONTROLLER),
            rng_cnn: rng_stream(seed, STREAM_CNN_INIT),
            rng_sensing: rng_stream(seed, STREAM_SENSING),
            rng_search: rng_stream(seed, STREAM_SEARCH),
            rng_test: rng_stream(seed, STREAM_REPR_TEST_RANDOM),
            placebo: false,
            last_drf: None,
            pending: None,
            reached: false,
            counters: ReprCounters::default(),
            last: None,
        })
    }

    /// The brain.
    pub fn brain(&self) -> &RepresentationBrain {
        &self.brain
    }

    /// Take the brain out.
    pub fn into_brain(self) -> RepresentationBrain {
        self.brain
    }

    /// Switch the contextual layer on or off.
    pub fn set_context(&mut self, on: bool) {
        self.brain.params.memory.enabled = on;
        self.brain.memory.params.enabled = on;
    }

    /// The placebo arm of the context comparison: the contextual layer runs as it would (it
    /// matches, follows and scores its sequences, at the same moments), but wherever it would
    /// drive the action a random motor action (module U[0, 1], turn within the limit) is
    /// executed instead. Turns the contextual layer on when `on`.
    pub fn set_placebo(&mut self, on: bool) {
        self.placebo = on;
        if on {
            self.set_context(true);
        }
    }

    /// The running counts.
    pub fn counters(&self) -> ReprCounters {
        self.counters
    }

    /// What the last iteration did.
    pub fn last_step(&self) -> Option<ReprStep> {
        self.last
    }

    /// The six sensor inputs in [−1, 1] ([`ReprSensor::ALL`] order) and whether a target is
    /// visible. With no target visible T = +1 (far) and O = 0.
    pub fn inputs(obs: &Observation) -> ([f64; 6], bool) {
        let mut x = [1.0; 6];
        for (k, role) in OBSTACLE_ROLES.iter().enumerate() {
            x[k] = f64::from(obs.scaled(*role));
        }
        let t = obs.target_range.filter(|t| t.visible);
        x[4] = t.map_or(1.0, |t| f64::from(t.distance_scaled));
        x[5] = t.map_or(0.0, |t| f64::from(t.orientation.scaled));
        (x, t.is_some())
    }

    /// The reward (7.8) of an observation.
    pub fn reward(&self, obs: &Observation) -> f64 {
        let r = &self.brain.params.reward;
        let d: Vec<f64> = OBSTACLE_ROLES
            .iter()
            .map(|role| {
                obs.distance_by_role(*role).map_or(1.0, |s| {
                    f64::from(s.raw_px) / f64::from(s.range_px.max(f32::EPSILON))
                })
            })
            .collect();
        let t = obs.target_range.filter(|t| t.visible);
        let d_t = t.map_or(1.0, |t| (f64::from(t.distance_scaled) + 1.0) / 2.0);
        let phi = t.map_or(std::f64::consts::PI, |t| f64::from(t.orientation.angle_rad));
        reward_representation(&d, &r.k, d_t, phi, r.h_d, r.h_a)
    }

    /// The objects of §7.3.5: each obstacle sensor's closest obstacle (distance in range units,
    /// its attribute), then the target as two objects — its distance in visibility-radius units
    /// with attribute `u32::MAX` and its orientation mapped to [0, 1] with attribute
    /// `u32::MAX - 1` — both "nothing" when no target is visible. A stored
    /// successful sequence is relative to the target, so the target must match too.
    pub fn objects(obs: &Observation) -> Vec<SensedObject> {
        let mut v: Vec<SensedObject> = OBSTACLE_ROLES
            .iter()
            .map(|role| {
                obs.distance_by_role(*role)
                    .map_or(SensedObject::NOTHING, |s| SensedObject {
                        distance: f64::from(s.raw_px) / f64::from(s.range_px.max(f32::EPSILON)),
                        attribute: s.attribute,
                    })
            })
            .collect();
        let t = obs.target_range.filter(|t| t.visible);
        v.push(t.map_or(SensedObject::NOTHING, |t| SensedObject {
            distance: (f64::from(t.distance_scaled) + 1.0) / 2.0,
            attribute: Some(TARGET_DISTANCE_ATTRIBUTE),
        }));
        v.push(t.map_or(SensedObject::NOTHING, |t| SensedObject {
            distance: (f64::from(t.orientation.scaled) + 1.0) / 2.0,
            attribute: Some(TARGET_ORIENTATION_ATTRIBUTE),
        }));
        v
    }

    fn touching(&self, obs: &Observation) -> bool {
        obs.distance
            .iter()
            .any(|d| f64::from(d.raw_px) <= self.brain.params.contact_px)
    }

    /// Learn from the reward change that the previous action brought.
    fn learn_previous(&mut self, rf: f64) {
        let Some(p) = self.pending.take() else {
            return;
        };
        let drf = if self.reached {
            self.brain.params.reward.reach_drf
        } else {
            rf - p.rf
        };
        self.last_drf = Some(drf);
        if self.mode != ReprMode::Learning {
            return;
        }
        let (Some(slot), Some(code)) = (p.slot, p.code) else {
            return;
        };
        let params = self.brain.params;
        if let Some(s) = self.brain.patterns.slots().get(slot) {
            if s.code != code {
                return;
            }
        } else {
            return;
        }
        self.brain.patterns.slot_mut(slot).data.learn(
            &p.executed,
            drf,
            &params.action,
            &params.motor,
            &mut self.rng_explore,
        );
        if drf < 0.0 {
            for (sn, &input) in self.brain.sensing.iter_mut().zip(&p.inputs) {
                sn.learn_within(input, params.sensing_bound, &mut self.rng_sensing);
            }
        }
    }

    /// Settle the CNN for `inputs`: the pattern code.
    fn perceive(&mut self, inputs: &[f64; 6]) -> u64 {
        let x1 = self.brain.initial_x1(inputs);
        let mut x2 = [0.0; 16];
        for v in &mut x2 {
            *v = self.rng_cnn.random_range(-X2_NOISE..=X2_NOISE);
        }
        match self.cnn.settle(&x1, &x2) {
            Ok(s) => {
                if !s.converged {
                    self.counters.not_converged += 1;
                }
                s.pattern.code
            }
            // The inputs are sized and finite by construction; keep acting if not.
            Err(_) => 0,
        }
    }

    fn command(&self, a: &MotorAction) -> Command {
        Command {
            turn_rad: a.phase_rad as f32,
            step_px: (a.module * self.brain.params.max_step_px) as f32,
        }
    }
}

impl Controller for RepresentationController {
    fn name(&self) -> &str {
        "representation"
    }

    fn telemetry(&self, out: &mut super::Telemetry) {
        let Some(l) = &self.last else { return };
        if let Some(code) = l.code {
            out.set_pattern_4x4(code);
            out.scalars.push(("pattern_code", code as f64));
        }
        out.scalars.extend([
            ("rf", l.rf),
            ("from_memory", l.from_memory as u8 as f64),
            ("action_module", l.action.module),
            ("action_phase_rad", l.action.phase_rad),
        ]);
    }

    fn act(&mut self, obs: &Observation) -> Command {
        let rf = self.reward(obs);
        self.last_drf = None;
        self.learn_previous(rf);
        self.reached = false;
        if self.touching(obs) {
            self.brain.memory.collided();
        }
        let (inputs, visible) = Self::inputs(obs);
        // With no target visible the pattern-driven layer still acts under
        // `SearchStep::Reactive` when an obstacle sensor sees something in range.
        let pattern_driven = visible
            || (self.brain.params.search == SearchStep::Reactive
                && inputs[..OBSTACLE_ROLES.len()].iter().any(|&x| x < 1.0));
        let objects = Self::objects(obs);
        self.brain.iterations += 1;
        self.counters.iterations += 1;
        let now = self.brain.iterations;
        let params = self.brain.params;

        // Under `Consult::TargetVisible` the memory is not consulted with no target visible (and
        // a followed sequence is lost).
        let consult = visible || params.memory.consult == Consult::EveryIteration;
        let remembered = if consult {
            self.brain.memory.act(&objects)
        } else {
            self.brain.memory.lost();
            None
        };
        // The pattern the STM records for this step: the emerged one, or the stored one a
        // replay follows.
        let mut recorded_code = None;
        let (action, slot, code, from_memory) = if let Some(e) = remembered {
            self.counters.from_memory += 1;
            recorded_code = e.code;
            let a = if self.placebo {
                MotorAction::random(&params.motor, &mut self.rng_test)
            } else {
                match params.memory.follow {
                    Follow::StoredActions => e.action,
                    Follow::StoredPatterns => e
                        .code
                        .and_then(|c| self.brain.patterns.find(c))
                        .map_or(e.action, |i| self.brain.patterns.slots()[i].data.w),
                }
            };
            (a, None, None, true)
        } else if !pattern_driven {
            self.counters.search += 1;
            let a = match params.search {
                SearchStep::Uniform => MotorAction::random(&params.motor, &mut self.rng_search),
                SearchStep::Full | SearchStep::Reactive => MotorAction {
                    module: 1.0,
                    phase_rad: self
                        .rng_search
                        .random_range(-params.motor.max_turn_rad..=params.motor.max_turn_rad),
                },
            };
            (a, None, None, false)
        } else {
            let code = self.perceive(&inputs);
            self.counters.patterns_emerged += 1;
            let rng = &mut self.rng_explore;
            let (slot, new) = self.brain.patterns.observe(code, now, || {
                ActionElement::new(&params.action, &params.motor, rng)
            });
            if new {
                self.counters.new_patterns += 1;
            }
            let explore = self.mode == ReprMode::Learning;
            let element = &mut self.brain.patterns.slot_mut(slot).data;
            if explore {
                element.emerged(&params.action);
            }
            let mut a = element.propose(explore, &params.motor, &mut self.rng_explore);
            // Appendix II's "If DRF ≤ 0 the action is replaced by a random one", in the test
            // phases only and without touching the weights (TestEscape::RandomOnDrf).
            if self.mode == ReprMode::Frozen
                && params.test_escape == TestEscape::RandomOnDrf
                && self.last_drf.is_some_and(|d| d <= 0.0)
            {
                a = MotorAction::random(&params.motor, &mut self.rng_test);
                self.counters.escapes += 1;
            }
            (a, Some(slot), Some(code), false)
        };
        // The STM holds the patterns the robot went through (§7.3.5), emerged or replayed, so
        // that a sequence promoted after a partial replay has no hole; random-search steps are
        // not recorded.
        if code.is_some() || from_memory {
            self.brain.memory.record(MemoryEntry {
                code: code.or(recorded_code),
                objects,
                action,
            });
        }
        self.pending = Some(Pending {
            rf,
            slot,
            code,
            executed: action,
            inputs,
        });
        self.last = Some(ReprStep {
            code,
            action,
            rf,
            from_memory,
        });
        self.command(&action)
    }

    fn on_target_reached(&mut self, _number: u32) {
        self.reached = true;
        self.brain.memory.target_reached();
    }

    fn on_episode_end(&mut self) {
        // Learn from the last action before the episode stops (a reached target's credit).
        if self.reached {
            self.learn_previous(0.0);
        }
        self.pending = None;
        self.last_drf = None;
        self.reached = false;
        self.brain.memory.reset_episode();
    }

    fn save_brain(&self, path: &std::path::Path, force: bool) -> Option<Result<()>> {
        Some(self.brain.save(path, force))
    }
}

/// The untrained baseline of Table 7.2's scale: a random motor action every iteration, nothing
/// learned (the random search everywhere).
pub struct RandomMotorController {
    cfg: MotorConfig,
    max_step_px: f64,
    rng: ChaCha8Rng,
}

impl RandomMotorController {
    /// Seeded from `seed` (stream [`STREAM_SEARCH`]).
    pub fn new(seed: u64) -> Self {
        let p = RepresentationParams::default();
        Self {
            cfg: p.motor,
            max_step_px: p.max_step_px,
            rng: rng_stream(seed, STREAM_SEARCH),
        }
    }
}

impl Controller for RandomMotorController {
    fn name(&self) -> &str {
        "random-motor"
    }

    fn act(&mut self, _obs: &Observation) -> Command {
        let a = MotorAction::random(&self.cfg, &mut self.rng);
        Command {
            turn_rad: a.phase_rad as f32,
            step_px: (a.module * self.max_step_px) as f32,
        }
    }
}

#[cfg(test)]
mod tests;
