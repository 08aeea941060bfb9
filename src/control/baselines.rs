//! The two baseline controllers of Table 7.3: fixed modulation (1/3, 1/3, 1/3) and modulation
//! redrawn uniformly on the simplex at every action (§7.7.3).

use rand_chacha::ChaCha8Rng;

use super::Controller;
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
}

/// `random`: the basic behaviours with a modulation redrawn uniformly on the simplex at every
/// action, from the controller's own ChaCha8 stream of the seed.
#[derive(Debug, Clone)]
pub struct RandomController {
    behaviours: SparkBehaviours,
    rng: ChaCha8Rng,
    last: Modulation,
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
        }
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
        self.last = Modulation::sample(&mut self.rng);
        let a = self.behaviours.propose(obs);
        self.behaviours.act(&self.last, &a)
    }

    fn on_episode_end(&mut self) {
        self.behaviours.reset();
    }
}
