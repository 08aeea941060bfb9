//! The representation-layer controller (§7.3–7.4, Fig. 7.9): the RD-CNN's Turing pattern
//! chooses the action itself.
//!
//! Each iteration: the six sensors (front, right, left, back obstacle distances; target distance
//! T and orientation O) pass through their sensing neurons (7.9–7.11) into the first-layer cells
//! of Fig. 7.2b; the CNN is re-initialised (second layer from U[−0.005, 0.005]) and settled at
//! γ = 20; the pattern is looked up in (or inserted into) the pattern vector; its element of the
//! action network proposes the action (7.44); the next iteration's reward change DRF (7.8) teaches
//! the element (7.45, 7.46, 7.41) and, when negative, the sensing neurons. With no target visible
//! the robot searches at random (§7.3.1). The memory block (§7.3.5) can override the action by
//! following a stored successful sequence.
//!
//! Everything learned lives in a [`RepresentationBrain`], saved and loaded as RON.
//!
//! Randomness, one ChaCha8 stream of the seed per concern: exploration λ and random actions
//! [`STREAM_CONTROLLER`], the CNN's second-layer noise [`STREAM_CNN_INIT`], the sensing neurons'
//! draws [`STREAM_SENSING`], the random search [`STREAM_SEARCH`].

use std::path::Path;

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::Controller;
use crate::cnn::{trials::X2_NOISE, RdCnn, RdCnnParams};
use crate::error::{Error, Result};
use crate::perception::{
    reward_representation, ActionElement, ActionParams, ActionSpace, Consult, Follow, Memory,
    MemoryEntry, MemoryParams, MotorAction, MotorConfig, PatternVector, SensedObject,
    SensingNeuron,
};
use crate::sim::{
    rng_stream, Command, Observation, SensorRole, STREAM_CNN_INIT, STREAM_CONTROLLER,
};

pub use crate::rng::{STREAM_SEARCH, STREAM_SENSING};

/// The attribute of the target-distance object in the memory block's object list.
pub const TARGET_DISTANCE_ATTRIBUTE: u32 = u32::MAX;
/// The attribute of the target-orientation object.
pub const TARGET_ORIENTATION_ATTRIBUTE: u32 = u32::MAX - 1;

/// The representation layer's sensors, in the order of [`RepresentationBrain::sensing`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ReprSensor {
    /// Front obstacle distance → C(1,1).
    Front,
    /// Right obstacle distance → C(1,4).
    Right,
    /// Left obstacle distance → C(4,1).
    Left,
    /// Back obstacle distance → C(4,4).
    Back,
    /// Target distance T → C(2,2), C(3,3).
    TargetDistance,
    /// Target orientation O → C(2,3), C(3,2).
    TargetOrientation,
}

impl ReprSensor {
    /// All six, in brain order.
    pub const ALL: [ReprSensor; 6] = [
        ReprSensor::Front,
        ReprSensor::Right,
        ReprSensor::Left,
        ReprSensor::Back,
        ReprSensor::TargetDistance,
        ReprSensor::TargetOrientation,
    ];

    /// The first-layer cells (row-major index `4(i−1) + (j−1)` of the 4×4 grid) this sensor
    /// initialises (Fig. 7.2b; the corner reading follows Fig. 7.15).
    pub fn cells(self) -> &'static [usize] {
        match self {
            ReprSensor::Front => &[0],
            ReprSensor::Right => &[3],
            ReprSensor::Left => &[12],
            ReprSensor::Back => &[15],
            ReprSensor::TargetDistance => &[5, 10],
            ReprSensor::TargetOrientation => &[6, 9],
        }
    }

    /// A short label (F, R, L, B, T, O as in Fig. 7.14).
    pub fn label(self) -> &'static str {
        match self {
            ReprSensor::Front => "F",
            ReprSensor::Right => "R",
            ReprSensor::Left => "L",
            ReprSensor::Back => "B",
            ReprSensor::TargetDistance => "T",
            ReprSensor::TargetOrientation => "O",
        }
    }
}

/// The obstacle sensors' roles, in brain order.
const OBSTACLE_ROLES: [SensorRole; 4] = [
    SensorRole::Front,
    SensorRole::Right,
    SensorRole::Left,
    SensorRole::Back,
];

/// The constants of the reward (7.8).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ReprRewardParams {
    /// k_i of (7.8) for front, right, left, back (D in units of the sensor's range, floored at
    /// 0.05). Default 0.01 each: an obstacle matters only close by (0.16 at a quarter range).
    pub k: [f64; 4],
    /// h_D of (7.8), the target distance's gain (D_T in units of the visibility radius, 1 with
    /// no target visible). Default 1.
    pub h_d: f64,
    /// h_A of (7.8), the target orientation's gain (|φ_T| in radians, π with no target
    /// visible). Default 0.3.
    pub h_a: f64,
    /// The DRF credited to the action that reached a target (the target then vanishes, so RF's
    /// own change would be meaningless). Default 1.
    pub reach_drf: f64,
}

impl Default for ReprRewardParams {
    fn default() -> Self {
        Self {
            k: [0.01; 4],
            h_d: 1.0,
            h_a: 0.3,
            reach_drf: 1.0,
        }
    }
}

/// The random search with no target visible (§7.3.1: "It is desirable that the robot performs
/// a random search in absence of targets within the sensor range").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, clap::ValueEnum)]
pub enum SearchStep {
    /// A random motor action: module U[0, 1] (half the full step on average) and a random turn.
    /// Measured: phase-2 Nsteps 2.2× the chapter's, 93 % of it search.
    Uniform,
    /// A random turn and the full step (SPEC §6: "a random turn and the full step"): the
    /// search covers the arena twice as fast, phase-2 Nsteps near the chapter's 97.2.
    #[default]
    Full,
}

/// Every constant of the representation controller. Defaults in each field's doc.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RepresentationParams {
    /// γ of the RD-CNN (7.3): 20, the 39-pattern regime of Fig. 7.8 (SPEC §1).
    pub gamma: f64,
    /// Capacity of the pattern vector (§7.3.2 gives none). Default 512: with SPEC §3's 64 the
    /// six inputs make more patterns than fit, LRU eviction never stops and Pnew never falls
    /// (measured: about 8 new patterns per cycle after 400 cycles, against 0.1 with 512).
    pub pattern_capacity: usize,
    /// The action network's learning constants (Appendix II).
    pub action: ActionParams,
    /// The motor action's limits and exploration widths (7.44).
    pub motor: MotorConfig,
    /// The reward (7.8).
    pub reward: ReprRewardParams,
    /// The memory block (§7.3.5).
    pub memory: MemoryParams,
    /// Module 1 of a [`MotorAction`] is this step, px. Default 10 (the world's full speed).
    pub max_step_px: f64,
    /// A distance sensor reading at or under this, px, counts as touching an obstacle for the
    /// memory block (the controller does not see the world's collision events). Default 0.5.
    pub contact_px: f64,
    /// The random search's step with no target visible (§7.3.1: "It is desirable that the
    /// robot performs a random search in absence of targets within the sensor range").
    /// Default [`SearchStep::Full`].
    #[serde(default)]
    pub search: SearchStep,
    /// Bound of the sensing neurons' levels, |θ| ≤ bound after every learning step; `None`
    /// leaves (7.9)–(7.11) unbounded, so the levels drift to ±100. Default `None`: bounding
    /// them to ±3, the range of the initial conditions of Table 7.1 ("each x1 drawn from
    /// {−3, 0, 3}"), made phase 2 worse (95.7 ± 4.6 → 113.7 ± 31.6 over 8 seeds) and phase 3
    /// far worse (259 capped cycles against 35).
    #[serde(default)]
    pub sensing_bound: Option<f64>,
}

impl Default for RepresentationParams {
    fn default() -> Self {
        Self {
            gamma: 20.0,
            pattern_capacity: 512,
            action: ActionParams::default(),
            motor: MotorConfig::default(),
            reward: ReprRewardParams::default(),
            memory: MemoryParams::default(),
            max_step_px: 10.0,
            contact_px: 0.5,
            search: SearchStep::Full,
            sensing_bound: None,
        }
    }
}

/// Everything the representation layer learned: the sensing neurons, the pattern vector with
/// each pattern's action element, and the memory. Saved and loaded as RON.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RepresentationBrain {
    /// The constants it was learned with.
    pub params: RepresentationParams,
    /// One sensing neuron per sensor, in [`ReprSensor::ALL`] order.
    pub sensing: [SensingNeuron; 6],
    /// The pattern vector and the action network.
    pub patterns: PatternVector<ActionElement<MotorAction>>,
    /// The memory block.
    pub memory: Memory<MotorAction>,
    /// Iterations lived (the pattern vector's clock).
    pub iterations: u64,
}

impl RepresentationBrain {
    /// A newborn brain: flat sensing neurons (Fig. 7.10), no patterns, empty memory.
    pub fn new(params: RepresentationParams) -> Self {
        Self {
            params,
            sensing: Default::default(),
            patterns: PatternVector::new(params.pattern_capacity),
            memory: Memory::new(params.memory),
            iterations: 0,
        }
    }

    /// The first-layer initial state for sensor inputs `inputs` (in [`ReprSensor::ALL`]
    /// order): each input through its neuron into its cells, the other cells 0.
    pub fn initial_x1(&self, inputs: &[f64; 6]) -> [f64; 16] {
        let mut x1 = [0.0; 16];
        for (k, s) in ReprSensor::ALL.iter().enumerate() {
            let v = self.sensing[k].output(inputs[k]);
            for &c in s.cells() {
                x1[c] = v;
            }
        }
        x1
    }

    /// Write the brain as RON.
    pub fn save(&self, path: &Path) -> Result<()> {
        crate::ronfile::save(path, self)
    }

    /// Read a brain written by [`Self::save`].
    pub fn load(path: &Path) -> Result<Self> {
        let origin = path.display().to_string();
        let text = crate::ronfile::read(path)?;
        let brain: Self = super::brain_check::parse(&text, &origin, "representation brain")?;
        brain.validate(&origin)?;
        Ok(brain)
    }

    /// Check the brain (issue 14): positive sizes, sorted sensing levels, the pattern
    /// vector's capacity and unique codes, each action in its range, a_q ≥ 0; errors name
    /// the field.
    pub fn validate(&self, origin: &str) -> Result<()> {
        use super::brain_check as check;
        let p = &self.params;
        let max_turn = p.motor.max_turn_rad;
        let mut checked = Ok(());
        for (what, v) in [
            ("params.gamma", p.gamma),
            ("params.max_step_px", p.max_step_px),
            ("params.motor.max_turn_rad", max_turn),
        ] {
            if !(v > 0.0 && v.is_finite()) && checked.is_ok() {
                checked = Err((what.to_string(), format!("{v} is not > 0")));
            }
        }
        if p.pattern_capacity == 0 && checked.is_ok() {
            checked = Err(("params.pattern_capacity".into(), "0 is not ≥ 1".into()));
        }
        let checked = checked
            .and_then(|()| check::sensing(&self.sensing))
            .and_then(|()| {
                check::patterns(&self.patterns, p.pattern_capacity, |w| {
                    if !(w.module >= 0.0 && w.module <= 1.0) {
                        return Err((".module".into(), format!("{} is not in [0, 1]", w.module)));
                    }
                    if !(w.phase_rad.abs() <= max_turn) {
                        return Err((
                            ".phase_rad".into(),
                            format!("{} is beyond ±max_turn_rad ({max_turn})", w.phase_rad),
                        ));
                    }
                    Ok(())
                })
            });
        check::invariant(origin, "representation brain", checked)
    }
}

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
    /// Iterations where a pattern emerged (a target was visible and memory did not act).
    pub patterns_emerged: u64,
    /// New patterns inserted into the pattern vector (Pnew's numerator).
    pub new_patterns: u64,
    /// Iterations of random search.
    pub search: u64,
    /// Iterations driven by the memory block.
    pub from_memory: u64,
    /// Settles that hit the CNN's time cap.
    pub not_converged: u64,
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
    /// with attribute [`TARGET_DISTANCE_ATTRIBUTE`] and its orientation mapped to [0, 1] with
    /// [`TARGET_ORIENTATION_ATTRIBUTE`] — both "nothing" when no target is visible. A stored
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
        self.learn_previous(rf);
        self.reached = false;
        if self.touching(obs) {
            self.brain.memory.collided();
        }
        let (inputs, visible) = Self::inputs(obs);
        let objects = Self::objects(obs);
        self.brain.iterations += 1;
        self.counters.iterations += 1;
        let now = self.brain.iterations;
        let params = self.brain.params;

        // The stored sequences are made of emerged patterns, which need a visible target: with
        // none visible the memory is not consulted (and a followed sequence is lost).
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
            let a = match params.memory.follow {
                Follow::StoredActions => e.action,
                Follow::StoredPatterns => e
                    .code
                    .and_then(|c| self.brain.patterns.find(c))
                    .map_or(e.action, |i| self.brain.patterns.slots()[i].data.w),
            };
            (a, None, None, true)
        } else if !visible {
            self.counters.search += 1;
            let a = match params.search {
                SearchStep::Uniform => MotorAction::random(&params.motor, &mut self.rng_search),
                SearchStep::Full => MotorAction {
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
            let a = element.propose(explore, &params.motor, &mut self.rng_explore);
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
        self.reached = false;
        self.brain.memory.reset_episode();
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
mod tests {
    use super::*;

    #[test]
    fn cells_follow_fig_7_2b() {
        let mut brain = RepresentationBrain::new(RepresentationParams::default());
        for (k, sn) in brain.sensing.iter_mut().enumerate() {
            sn.levels = [k as f64 + 1.0; 10];
        }
        let x1 = brain.initial_x1(&[0.0; 6]);
        let mut expect = [0.0; 16];
        expect[0] = 1.0; // F → C(1,1)
        expect[3] = 2.0; // R → C(1,4)
        expect[12] = 3.0; // L → C(4,1)
        expect[15] = 4.0; // B → C(4,4)
        expect[5] = 5.0; // T → C(2,2)
        expect[10] = 5.0; // T → C(3,3)
        expect[6] = 6.0; // O → C(2,3)
        expect[9] = 6.0; // O → C(3,2)
        assert_eq!(x1, expect);
    }

    #[test]
    fn brain_round_trips_through_ron() {
        let mut c = RepresentationController::new(3).unwrap();
        // Fill the brain with something learned.
        for sn in c.brain.sensing.iter_mut() {
            let mut rng = rng_stream(1, 9);
            for _ in 0..50 {
                sn.learn(rng.random_range(-1.0..=1.0), &mut rng);
            }
        }
        let params = c.brain.params;
        for code in [255u64, 13107, 52428] {
            let rng = &mut c.rng_explore;
            c.brain.patterns.observe(code, code, || {
                ActionElement::new(&params.action, &params.motor, rng)
            });
        }
        c.brain.memory.record(MemoryEntry {
            code: Some(255),
            objects: vec![SensedObject::NOTHING; 4],
            action: MotorAction {
                module: 0.3,
                phase_rad: -0.1,
            },
        });
        c.brain.memory.target_reached();
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("brain.ron");
        c.brain().save(&path).unwrap();
        let back = RepresentationBrain::load(&path).unwrap();
        assert_eq!(&back, c.brain());
        assert!(RepresentationBrain::load(&dir.path().join("missing.ron")).is_err());
        std::fs::write(&path, "(nonsense").unwrap();
        assert!(RepresentationBrain::load(&path).is_err());
    }

    /// An observation with every obstacle sensor seeing attribute 1 at `front_px` (front) and
    /// 20 px (the others), and a target visible 30 px ahead.
    fn seen(front_px: f32) -> Observation {
        use crate::sim::{AngleReading, DistanceReading, TargetRangeReading};
        let d = |role, raw_px: f32| DistanceReading {
            role,
            raw_px,
            scaled: 2.0 * raw_px / 40.0 - 1.0,
            range_px: 40.0,
            attribute: Some(1),
        };
        Observation {
            distance: vec![
                d(SensorRole::Front, front_px),
                d(SensorRole::Left, 20.0),
                d(SensorRole::Right, 20.0),
                d(SensorRole::Back, 20.0),
            ],
            target_number: Some(1),
            target_range: Some(TargetRangeReading {
                visible: true,
                distance_px: 30.0,
                distance_scaled: -0.25,
                orientation: AngleReading {
                    angle_rad: 0.0,
                    scaled: 0.0,
                },
            }),
            ..Default::default()
        }
    }

    #[test]
    fn replayed_steps_are_recorded_so_a_promoted_sequence_has_no_hole() {
        let mut c = RepresentationController::new(5).unwrap();
        // A stored successful sequence of three steps, all at the objects of `seen(20)`.
        let objects = RepresentationController::objects(&seen(20.0));
        for code in [11u64, 12, 13] {
            c.brain.memory.record(MemoryEntry {
                code: Some(code),
                objects: objects.clone(),
                action: MotorAction {
                    module: 0.5,
                    phase_rad: 0.0,
                },
            });
        }
        c.brain.memory.target_reached();
        let mut c =
            RepresentationController::with_brain(c.into_brain(), ReprMode::Frozen, 5).unwrap();
        c.set_context(true);
        // Two replayed steps, then the target goes out of sight (the replay fails; a search
        // step, not recorded), then it is seen again and the low-level layer acts (the failed
        // sequence is not tried again in this cycle).
        c.act(&seen(20.0));
        c.act(&seen(20.0));
        assert_eq!(c.counters().from_memory, 2);
        let mut lost = seen(20.0);
        if let Some(t) = lost.target_range.as_mut() {
            t.visible = false;
        }
        c.act(&lost);
        assert_eq!(c.brain().memory.stats.replay_failures, 1);
        c.act(&seen(20.0));
        assert_eq!(c.counters().from_memory, 2);
        assert_eq!(c.counters().patterns_emerged, 1);
        c.on_target_reached(1);
        let ltm = c.brain().memory.ltm();
        assert_eq!(ltm.len(), 2, "the partial replay's cycle was promoted");
        let codes: Vec<Option<u64>> = ltm[1].entries.iter().map(|e| e.code).collect();
        assert_eq!(
            codes.len(),
            3,
            "both replayed steps and the emerged one: {codes:?}"
        );
        assert_eq!(&codes[..2], &[Some(11), Some(12)]);
    }
}
