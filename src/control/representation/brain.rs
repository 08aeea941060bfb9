//! The representation layer's sensors, constants and brain ([`RepresentationBrain`], saved
//! and loaded as RON).

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::Result;
use crate::perception::{
    ActionElement, ActionParams, Memory, MemoryParams, MotorAction, MotorConfig, PatternVector,
    SensingNeuron,
};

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
    /// A random motor action: module U[0, 1] (half the full step on average) and a random turn;
    /// the search then dominates Nsteps (measured in docs/table-7-2.md).
    Uniform,
    /// A random turn and the full step (the reading of §7.3.1's random search): the
    /// search covers the arena twice as fast (docs/table-7-2.md).
    #[default]
    Full,
    /// The reactive layer acts during the search: with no target visible, when any obstacle
    /// sensor sees something within its range (scaled reading < 1), the pattern-driven layer
    /// acts exactly as with a target visible (T = +1, O = 0: perceive, observe/propose, record
    /// in the STM, learn in phase 1); with nothing sensed, the full step. The chapter: "the reactive/adaptive layer is itself
    /// sufficient to make the robot able to avoid obstacles and find targets" (§7.3.3); the
    /// reward (7.8) has its obstacle terms at all times and the four obstacle sensors always
    /// set the corner cells (Fig. 7.2b); the random search is "in absence of targets within
    /// the sensor range" (§7.3.1). Not the default: it lengthens phase 2 (measured in
    /// docs/table-7-2.md).
    Reactive,
}

/// What the frozen controller of the test phases (2 and 3) does after an action that did not
/// raise the reward. Appendix II: "Once performed the Aq, the current DRF is evaluated. If
/// DRF ≤ 0 the action is replaced by a random one. If DRF is positive the action is confirmed
/// and if DRF > bq the weights … are updated"; §7.4 says the test phases perform no random
/// actions, and gives the contextual layer the role of "self-confidence" where "it is often
/// required to worsen temporarily the RF" (measured in docs/table-7-2.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, clap::ValueEnum)]
pub enum TestEscape {
    /// No random action in the test phases (§7.4: "it no longer performs random actions").
    #[default]
    None,
    /// In the test phases, when the last DRF was ≤ 0 the next pattern-driven action is replaced
    /// by a random motor action (module U[0, 1], turn within the limit); the weights are not
    /// touched, and actions the memory block drives are exempt (its "self-confidence").
    RandomOnDrf,
}

/// Every constant of the representation controller. Defaults in each field's doc.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RepresentationParams {
    /// γ of the RD-CNN (7.3): 20, the 39-pattern regime of Fig. 7.8.
    pub gamma: f64,
    /// Capacity of the pattern vector (§7.3.2 gives none). Default 512: with the SPARK brain's 64 the
    /// six inputs make more patterns than fit, LRU eviction never stops and Pnew never falls
    /// (measured in docs/table-7-2.md).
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
    /// {−3, 0, 3}"), made phases 2 and 3 worse (measured in docs/table-7-2.md).
    #[serde(default)]
    pub sensing_bound: Option<f64>,
    /// What the frozen controller does after DRF ≤ 0 in the test phases. Default
    /// [`TestEscape::None`].
    #[serde(default)]
    pub test_escape: TestEscape,
}

impl Default for RepresentationParams {
    fn default() -> Self {
        Self {
            gamma: crate::cnn::GAMMA_ROBOT,
            pattern_capacity: 512,
            action: ActionParams::default(),
            motor: MotorConfig::default(),
            reward: ReprRewardParams::default(),
            memory: MemoryParams::default(),
            max_step_px: 10.0,
            contact_px: 0.5,
            search: SearchStep::Full,
            sensing_bound: None,
            test_escape: TestEscape::None,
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
    pub fn save(&self, path: &Path, force: bool) -> Result<()> {
        crate::ronfile::save(path, force, self)
    }

    /// Read a brain written by [`Self::save`].
    pub fn load(path: &Path) -> Result<Self> {
        let text = crate::ronfile::read(path)?;
        Self::from_ron(&text, &path.display().to_string())
    }

    /// The brain as RON text, as [`Self::save`] writes it.
    pub fn to_ron(&self) -> Result<String> {
        crate::ronfile::to_string(self)
    }

    /// A brain from RON text; `origin` names it in errors. Validated ([`Self::validate`]).
    pub fn from_ron(text: &str, origin: &str) -> Result<Self> {
        use super::super::brain_check as check;
        let brain: Self = check::parse(text, origin, "representation brain")?;
        check::invariant_in(text, origin, "representation brain", brain.problem())?;
        Ok(brain)
    }

    /// Check the brain: every parameter in its range ([`RepresentationParams::check`]),
    /// sorted sensing levels within their bound, the pattern vector's capacity and unique
    /// codes, each learned and remembered action in its range, a_q ≥ 0; errors name the file
    /// and the field's path.
    pub fn validate(&self, origin: &str) -> Result<()> {
        super::super::brain_check::invariant(origin, "representation brain", self.problem())
    }

    /// The first problem [`Self::validate`] finds: the field's path and why.
    fn problem(&self) -> super::super::brain_check::Checked {
        use super::super::brain_check as check;
        let p = &self.params;
        let max_turn = p.motor.max_turn_rad;
        // Brains saved before learning confined its blends may hold a phase a
        // rounding past the limit (one ulp was seen): accepted up to 4 ulps, since the world
        // clamps every command to the limit and the next update confines the weight.
        let max_turn_loaded = max_turn * (1.0 + 4.0 * f64::EPSILON);
        let action = |w: &MotorAction| -> check::Checked {
            check::within(".module", w.module, 0.0, 1.0)?;
            if !(w.phase_rad.abs() <= max_turn_loaded) {
                return Err((
                    ".phase_rad".into(),
                    format!("{} is beyond ±max_turn_rad ({max_turn})", w.phase_rad),
                ));
            }
            Ok(())
        };
        p.check()
            .map_err(|(path, why)| (format!("params.{path}"), why))
            .and_then(|()| check::sensing(&self.sensing))
            .and_then(|()| check::patterns(&self.patterns, p.pattern_capacity, action))
            .and_then(|()| {
                let at = |path: String| move |(p, why): check::Problem| (format!("{path}{p}"), why);
                for (i, e) in self.memory.stm().iter().enumerate() {
                    action(&e.action).map_err(at(format!("memory.stm[{i}].action")))?;
                }
                for (s, seq) in self.memory.ltm().iter().enumerate() {
                    for (i, e) in seq.entries.iter().enumerate() {
                        action(&e.action)
                            .map_err(at(format!("memory.ltm[{s}].entries[{i}].action")))?;
                    }
                }
                // The memory's constants are the params' (the controller keeps both).
                memory_params("memory.params.", &self.memory.params)
            })
    }
}

impl RepresentationParams {
    /// Check every constant (see [`Self::check`]); the controller refuses parameters that fail.
    pub fn validate(&self) -> Result<()> {
        self.check().map_err(super::super::brain_check::refused(
            "representation parameters",
        ))
    }

    /// Every constant against a range that keeps the arithmetic finite and the settle bounded
    /// in work: the first one outside, as (its path within the parameters, why). Learning
    /// rates follow the one rule of both brains: in [0, 1], above which an update overshoots.
    pub fn check(&self) -> std::result::Result<(), (String, String)> {
        use super::super::brain_check::{self as check, GAIN_LIMIT, SIGMA_LIMIT};
        // γ within the RD-CNN's own range (the other RD-CNN constants are the chapter's).
        check::cnn("", &crate::cnn::RdCnnParams::with_gamma(self.gamma))?;
        check::count(
            "pattern_capacity",
            self.pattern_capacity,
            1,
            check::PATTERN_CAPACITY_LIMIT,
        )?;
        check::action_params("action.", &self.action)?;
        check::positive(
            "motor.max_turn_rad",
            self.motor.max_turn_rad,
            check::ANGLE_LIMIT_RAD,
        )?;
        check::within(
            "motor.sigma_module",
            self.motor.sigma_module,
            0.0,
            SIGMA_LIMIT,
        )?;
        check::within(
            "motor.sigma_phase",
            self.motor.sigma_phase,
            0.0,
            SIGMA_LIMIT,
        )?;
        for (i, &k) in self.reward.k.iter().enumerate() {
            check::within(format!("reward.k[{i}]"), k, 0.0, GAIN_LIMIT)?;
        }
        check::within("reward.h_d", self.reward.h_d, 0.0, GAIN_LIMIT)?;
        check::within("reward.h_a", self.reward.h_a, 0.0, GAIN_LIMIT)?;
        check::within(
            "reward.reach_drf",
            self.reward.reach_drf,
            -GAIN_LIMIT,
            GAIN_LIMIT,
        )?;
        memory_params("memory.", &self.memory)?;
        check::positive("max_step_px", self.max_step_px, check::STEP_LIMIT_PX)?;
        check::within("contact_px", self.contact_px, 0.0, check::STEP_LIMIT_PX)?;
        if let Some(b) = self.sensing_bound {
            check::within("sensing_bound", b, 0.0, crate::perception::LEVEL_LIMIT)?;
        }
        Ok(())
    }
}

/// The memory block's constants: sizes up to [`MEMORY_LIMIT`](super::super::brain_check),
/// thresholds and reliability steps in [0, 1] (a difference and `valid` live there).
fn memory_params(at: &str, m: &MemoryParams) -> std::result::Result<(), (String, String)> {
    use super::super::brain_check::{self as check, MEMORY_LIMIT};
    check::count(format!("{at}stm_len"), m.stm_len, 0, MEMORY_LIMIT)?;
    check::count(format!("{at}ltm_capacity"), m.ltm_capacity, 0, MEMORY_LIMIT)?;
    check::count(format!("{at}track_window"), m.track_window, 0, MEMORY_LIMIT)?;
    for (what, v) in [
        ("match_threshold", m.match_threshold),
        ("valid_init", m.valid_init),
        ("valid_up", m.valid_up),
        ("valid_down", m.valid_down),
        ("valid_down_collision", m.valid_down_collision),
        ("clear_threshold", m.clear_threshold),
    ] {
        check::within(format!("{at}{what}"), v, 0.0, 1.0)?;
    }
    Ok(())
}
