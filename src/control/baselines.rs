//! The two baseline controllers of Table 7.3: fixed modulation (1/3, 1/3, 1/3) and modulation
//! redrawn uniformly on the simplex at every action (§7.7.3).

use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::{Controller, Telemetry};
use crate::behaviour::{BehaviourParams, Modulation, SparkBehaviours};
use crate::sim::{rng_stream, Command, Observation, STREAM_CONTROLLER};

/// `basic`: the basic behaviours with the fixed modulation (1/3, 1/3, 1/3).
#[derive(Debug, Clone, Default)]
pub struct BasicController {
    behaviours: SparkBehaviours,
    modulation: Modulation,
}

impl BasicController {
    /// With explicit behaviour constants and modulation.
    pub fn new(params: BehaviourParams, modulation: Modulation) -> Self {
        Self {
            behaviours: SparkBehaviours::new(params),
            modulation,
        }
    }

    /// The modulation in use.
    pub fn modulation(&self) -> Modulation {
        self.modulation
    }
}

impl Controller for BasicController {
    fn name(&self) -> &str {
        "basic"
    }

    fn act(&mut self, obs: &Observation) -> Command {
        let a = self.behaviours.propose(obs);
        self.behaviours.act(&self.modulation, &a)
    }

    fn on_episode_end(&mut self) {
        self.behaviours.reset();
    }

    /// The fixed modulation, for the recording's modulation plot.
    fn telemetry(&self, out: &mut Telemetry) {
        modulation_scalars(&self.modulation, out);
    }
}

/// `k_o`, `k_a`, `k_p` of `m` as telemetry scalars (the names SPARK publishes its own under).
fn modulation_scalars(m: &Modulation, out: &mut Telemetry) {
    out.scalars.extend([
        ("k_o", f64::from(m.k_o)),
        ("k_a", f64::from(m.k_a)),
        ("k_p", f64::from(m.k_p)),
    ]);
}

/// When [`RandomController`] draws a new modulation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RandomRedraw {
    /// Before every action.
    #[default]
    EveryAction,
    /// At the start and after every target reached or given up: one random modulation per
    /// target.
    EveryTarget,
}

/// `random`: the basic behaviours with a modulation drawn uniformly on the simplex, before
/// every action or once per target ([`RandomRedraw`]), from the controller's own ChaCha8
/// stream of the seed.
#[derive(Debug, Clone)]
pub struct RandomController {
    behaviours: SparkBehaviours,
    rng: ChaCha8Rng,
    last: Modulation,
    redraw: RandomRedraw,
    drawn: bool,
}

impl RandomController {
    /// Seeded from `seed` (stream [`STREAM_CONTROLLER`]).
    pub fn new(seed: u64) -> Self {
        Self::with_params(BehaviourParams::default(), seed)
    }

    /// With explicit behaviour constants.
    pub fn with_params(params: BehaviourParams, seed: u64) -> Self {
        Self {
            behaviours: SparkBehaviours::new(params),
            rng: rng_stream(seed, STREAM_CONTROLLER),
            last: Modulation::uniform(),
            redraw: RandomRedraw::EveryAction,
            drawn: false,
        }
    }

    /// Draw the modulation as `redraw` says.
    pub fn with_redraw(mut self, redraw: RandomRedraw) -> Self {
        self.redraw = redraw;
        self
    }

    /// The modulation drawn for the last action.
    pub fn last_modulation(&self) -> Modulation {
        self.last
    }
}

impl Controller for RandomController {
    fn name(&self) -> &str {
        "random"
    }

    fn act(&mut self, obs: &Observation) -> Command {
        if self.redraw == RandomRedraw::EveryAction || !self.drawn {
            self.last = Modulation::sample(&mut self.rng);
            self.drawn = true;
        }
        let a = self.behaviours.propose(obs);
        self.behaviours.act(&self.last, &a)
    }

    fn on_target_reached(&mut self, _number: u32) {
        self.drawn = false;
    }

    fn on_target_abandoned(&mut self) {
        self.drawn = false;
    }

    fn on_episode_end(&mut self) {
        self.behaviours.reset();
        self.drawn = false;
    }

    /// The modulation drawn for the last action, for the recording's modulation plot.
    fn telemetry(&self, out: &mut Telemetry) {
        modulation_scalars(&self.last, out);
    }
}
