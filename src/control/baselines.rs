//! The two baseline controllers of Table 7.3: the fixed modulation, the centre of the simplex
//! (1/3, 1/3, 1/3 for the chapter's three behaviours; 1/N for a set of N), and a modulation
//! drawn uniformly on the simplex at every action or every target (§7.7.3).

use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::{Controller, Telemetry};
use crate::behaviour::{BehaviourParams, BehaviourSet, Modulation, SparkBehaviours};
use crate::error::{Error, Result};
use crate::sim::{rng_stream, Command, Observation, STREAM_CONTROLLER};

/// `basic`: the basic behaviours with a fixed modulation, by default the centre of the simplex
/// (1/3, 1/3, 1/3 for the chapter's set).
#[derive(Debug, Clone)]
pub struct BasicController {
    behaviours: SparkBehaviours,
    modulation: Modulation,
    series: Vec<&'static str>,
}

impl Default for BasicController {
    fn default() -> Self {
        Self::new(SparkBehaviours::default())
    }
}

impl BasicController {
    /// These behaviours with the fixed mix, the centre of the simplex.
    pub fn new(behaviours: SparkBehaviours) -> Self {
        let modulation = Modulation::uniform(behaviours.len());
        Self {
            series: behaviours.set().static_series(),
            behaviours,
            modulation,
        }
    }

    /// The chapter's three behaviours with these constants and `modulation` (of 3 weights).
    pub fn with_modulation(params: BehaviourParams, modulation: Modulation) -> Result<Self> {
        let behaviours = SparkBehaviours::new(params);
        if modulation.len() != behaviours.len() {
            return Err(Error::InvalidParam(format!(
                "a modulation of {} weights for {} behaviours",
                modulation.len(),
                behaviours.len()
            )));
        }
        Ok(Self {
            series: behaviours.set().static_series(),
            behaviours,
            modulation,
        })
    }

    /// The modulation in use.
    pub fn modulation(&self) -> &Modulation {
        &self.modulation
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

    fn modulation(&self) -> Option<&[f32]> {
        Some(self.modulation.weights())
    }

    fn behaviours(&self) -> Option<&BehaviourSet> {
        Some(self.behaviours.set())
    }

    /// The fixed modulation, for the recording's modulation plot.
    fn telemetry(&self, out: &mut Telemetry) {
        modulation_scalars(&self.series, &self.modulation, out);
    }
}

/// The weights of `m` as telemetry scalars, under the names SPARK publishes its own under
/// (`k_o`, `k_a`, `k_p` for the chapter's set).
fn modulation_scalars(series: &[&'static str], m: &Modulation, out: &mut Telemetry) {
    out.scalars.extend(
        series
            .iter()
            .zip(m.weights())
            .map(|(&name, &k)| (name, f64::from(k))),
    );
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
    series: Vec<&'static str>,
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

    /// The chapter's three behaviours with these constants.
    pub fn with_params(params: BehaviourParams, seed: u64) -> Self {
        Self::with_behaviours(SparkBehaviours::new(params), seed)
    }

    /// These behaviours (of any set), seeded from `seed` (stream [`STREAM_CONTROLLER`]).
    pub fn with_behaviours(behaviours: SparkBehaviours, seed: u64) -> Self {
        Self {
            series: behaviours.set().static_series(),
            last: Modulation::uniform(behaviours.len()),
            behaviours,
            rng: rng_stream(seed, STREAM_CONTROLLER),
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
    pub fn last_modulation(&self) -> &Modulation {
        &self.last
    }
}

impl Controller for RandomController {
    fn name(&self) -> &str {
        "random"
    }

    fn act(&mut self, obs: &Observation) -> Command {
        if self.redraw == RandomRedraw::EveryAction || !self.drawn {
            self.last = Modulation::sample(self.behaviours.len(), &mut self.rng);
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

    fn modulation(&self) -> Option<&[f32]> {
        self.drawn.then(|| self.last.weights())
    }

    fn behaviours(&self) -> Option<&BehaviourSet> {
        Some(self.behaviours.set())
    }

    /// The modulation drawn for the last action, for the recording's modulation plot.
    fn telemetry(&self, out: &mut Telemetry) {
        modulation_scalars(&self.series, &self.last, out);
    }
}
