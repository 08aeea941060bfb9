//! One environment's episode logic, shared by `SparkEnvCore` (one env) and `SparkVecCore` (a
//! batch): the configuration checked once, and the step — action → command (a set of basic
//! behaviours with the modulation, or the turn) → world step → RF (7.17).

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::behaviour::{
    known_behaviours, BehaviourParams, BehaviourSet, Modulation, SparkBehaviours,
};
use crate::control::SparkController;
use crate::perception::{reward_spark, SparkRewardGains};
use crate::sim::{Arena, ArenaError, Command, World as SimWorld, WorldParams};

use super::convert::{arena_err, inputs_f32, load_arena, with_overrides};

/// What the environment's action means.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum ActionKind {
    /// One weight per behaviour of the set (`(k_o, k_a, k_p)` for the chapter's three),
    /// projected onto the simplex, weighing the basic behaviours (7.16).
    Modulation,
    /// The turn directly, a fraction of the behaviours' turn limit in [−1, 1].
    Turn,
}

/// The options [`EnvConfig::from_options`] reads.
const OPTIONS: [&str; 5] = [
    "action",
    "max_steps",
    "world_params",
    "behaviour_params",
    "behaviours",
];

/// An environment's configuration, checked: the arena, the world's and the behaviours'
/// parameters, the behaviour set the modulation weighs, the reward gains, the action kind,
/// the step cap.
#[derive(Debug, Clone)]
pub(super) struct EnvConfig {
    pub(super) arena: Arena,
    pub(super) world_params: WorldParams,
    pub(super) behaviour: BehaviourParams,
    /// The behaviours the modulation weighs, in the order of its components (the chapter's
    /// three unless the `behaviours` option names others; unused by the turn action).
    pub(super) behaviours: BehaviourSet,
    pub(super) gains: SparkRewardGains,
    pub(super) kind: ActionKind,
    pub(super) max_steps: u64,
}

impl EnvConfig {
    /// The configuration from a core's keyword options — the one place where the
    /// environments' options (`gymnasium.make(id, **kwargs)` and the vector env's, less
    /// `render_mode` and the vector env's own) are read, for the single env and the vector
    /// env alike: `action` ("modulation"), `max_steps` (1000), `world_params` and
    /// `behaviour_params` (dicts of overrides; `None`: the defaults), `behaviours` (the
    /// behaviour set the modulation weighs: a list of names or a comma-separated string, as
    /// the CLI's `--behaviours`; `None`: the chapter's three; only with the modulation
    /// action). An unknown option or a bad value is a `ValueError`.
    pub(super) fn from_options(arena: &str, options: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let mut action = String::from("modulation");
        let mut max_steps = 1000u64;
        let (mut world_params, mut behaviour_params) = (None, None);
        let mut behaviours = None;
        for (key, value) in options.into_iter().flat_map(|d| d.iter()) {
            let key: String = key.extract()?;
            let bad = |e: PyErr| PyValueError::new_err(format!("{key}: {e}"));
            match key.as_str() {
                "action" => action = value.extract().map_err(bad)?,
                "max_steps" => max_steps = value.extract().map_err(bad)?,
                "world_params" => world_params = Some(value).filter(|v| !v.is_none()),
                "behaviour_params" => behaviour_params = Some(value).filter(|v| !v.is_none()),
                "behaviours" if value.is_none() => behaviours = None,
                "behaviours" => behaviours = Some(behaviour_set(&value)?),
                _ => {
                    return Err(PyValueError::new_err(format!(
                        "unknown option {key:?} (known: {})",
                        OPTIONS.join(", ")
                    )))
                }
            }
        }
        Self::new(
            arena,
            &action,
            max_steps,
            world_params.as_ref(),
            behaviour_params.as_ref(),
            behaviours,
        )
    }

    /// The configuration from the options, read; bad input is a `ValueError`.
    fn new(
        arena: &str,
        action: &str,
        max_steps: u64,
        world_params: Option<&Bound<'_, PyAny>>,
        behaviour_params: Option<&Bound<'_, PyAny>>,
        behaviours: Option<BehaviourSet>,
    ) -> PyResult<Self> {
        let kind = match action {
            "modulation" => ActionKind::Modulation,
            "turn" => ActionKind::Turn,
            _ => {
                return Err(PyValueError::new_err(format!(
                    "unknown action {action:?} (known: modulation, turn)"
                )))
            }
        };
        if kind == ActionKind::Turn && behaviours.is_some() {
            return Err(PyValueError::new_err(
                "behaviours only apply to the modulation action (action=\"turn\" takes the \
                 turn itself): leave behaviours None",
            ));
        }
        if max_steps == 0 {
            return Err(PyValueError::new_err("max_steps must be ≥ 1"));
        }
        let world_params: WorldParams = with_overrides("world params", world_params)?;
        let behaviour: BehaviourParams = with_overrides("behaviour params", behaviour_params)?;
        for (what, v) in [
            ("step_px", behaviour.step_px),
            ("max_turn_rad", behaviour.max_turn_rad),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(PyValueError::new_err(format!(
                    "behaviour params: {what} = {v} is not ≥ 0"
                )));
            }
        }
        let arena = load_arena(arena)?;
        // Build one world now so a bad arena or bad world params fail here, not at reset.
        SimWorld::with_params(&arena, world_params.clone(), 0).map_err(arena_err)?;
        Ok(Self {
            arena,
            world_params,
            behaviour,
            behaviours: behaviours.unwrap_or_default(),
            gains: SparkRewardGains::default(),
            kind,
            max_steps,
        })
    }

    /// The number of action components: one weight per behaviour of the set for the
    /// modulation, 1 for the turn.
    pub(super) fn action_dim(&self) -> usize {
        match self.kind {
            ActionKind::Modulation => self.behaviours.len(),
            ActionKind::Turn => 1,
        }
    }

    /// The names of the behaviours the modulation weighs, in the order of its components;
    /// `None` for the turn action.
    pub(super) fn behaviour_names(&self) -> Option<Vec<String>> {
        (self.kind == ActionKind::Modulation).then(|| self.behaviours.names().to_vec())
    }

    /// A fresh world of `arena` from `seed`, with this configuration's world parameters.
    pub(super) fn world_in(&self, arena: &Arena, seed: u64) -> Result<SimWorld, ArenaError> {
        SimWorld::with_params(arena, self.world_params.clone(), seed)
    }

    /// The arena `spark-rover arena generate --seed SEED --size WxH --obstacles N --kind KIND`
    /// writes, checked to build a world with this configuration's parameters. Bad arguments
    /// raise ValueError.
    pub(super) fn generated_arena(
        &self,
        seed: u64,
        width: f32,
        height: f32,
        obstacles: Option<usize>,
        kind: &str,
    ) -> PyResult<Arena> {
        use crate::sim::{generate::generate, ArenaKind, GenerateParams};
        use clap::ValueEnum;
        // The names `arena generate --kind` takes.
        let kind = ArenaKind::from_str(kind, false).map_err(|_| {
            let known: Vec<&str> = ArenaKind::value_variants()
                .iter()
                .map(|k| k.name())
                .collect();
            PyValueError::new_err(format!(
                "unknown arena kind {kind:?} (known: {})",
                known.join(", ")
            ))
        })?;
        let mut p = GenerateParams::new(seed, kind);
        p.size_px = (width, height);
        if let Some(n) = obstacles {
            p.obstacles = n;
        }
        let arena = generate(&p).map_err(arena_err)?;
        self.world_in(&arena, 0).map_err(arena_err)?;
        Ok(arena)
    }
}

/// The `behaviours` option's value as a set: a comma-separated string (the CLI's
/// `--behaviours LIST`) or a sequence of names, each a known behaviour, at least one, none
/// twice. Anything else is a `ValueError` that names the known behaviours.
fn behaviour_set(value: &Bound<'_, PyAny>) -> PyResult<BehaviourSet> {
    let known = || known_behaviours().join(", ");
    let set = if let Ok(list) = value.extract::<String>() {
        BehaviourSet::parse(&list)
    } else if let Ok(names) = value.extract::<Vec<String>>() {
        BehaviourSet::new(&names)
    } else {
        return Err(PyValueError::new_err(format!(
            "behaviours: a list of names or a comma-separated string, not {} (known: {})",
            value.repr().map_or_else(|_| "?".into(), |r| r.to_string()),
            known()
        )));
    };
    // The crate's message without its "invalid parameter" prefix; `check_known`'s names the
    // known behaviours itself.
    let text = |e: crate::Error| match e {
        crate::Error::InvalidParam(m) => m,
        e => e.to_string(),
    };
    let set = set.map_err(|e| {
        PyValueError::new_err(format!("behaviours: {} (known: {})", text(e), known()))
    })?;
    set.check_known()
        .map_err(|e| PyValueError::new_err(format!("behaviours: {}", text(e))))?;
    Ok(set)
}

/// What one step gives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct StepResult {
    /// The new observation, the SPARK inputs scaled to [−1, 1].
    pub(super) obs: [f32; 4],
    /// RF (7.17) of the new observation with the executed turn as AF(t−1).
    pub(super) reward: f64,
    /// A target was reached.
    pub(super) terminated: bool,
    /// Not terminated and the episode's step count reached the cap.
    pub(super) truncated: bool,
    /// The rover touched a wall or obstacle during the action.
    pub(super) in_contact: bool,
    /// The executed turn, rad.
    pub(super) turn_rad: f32,
    /// The number of the target reached, if any.
    pub(super) target_reached: Option<u32>,
}

/// One environment's live state: the world, the behaviours' memory, the episode's step count.
pub(super) struct Episode {
    pub(super) world: SimWorld,
    pub(super) behaviours: SparkBehaviours,
    pub(super) steps: u64,
}

impl Episode {
    /// A new episode in a fresh world from `seed`: the behaviours built afresh (their memory
    /// cleared, a random one such as `wander` seeded from `seed`), 0 steps.
    pub(super) fn new(cfg: &EnvConfig, seed: u64) -> crate::error::Result<Self> {
        Self::new_in(cfg, &cfg.arena, seed)
    }

    /// As [`Episode::new`], in `arena` instead of the configuration's. The behaviours are
    /// those of the configuration's set, built for a run of `seed` as the CLI's `run --seed
    /// seed --behaviours …` builds them: the chapter's set gives the chapter's three.
    pub(super) fn new_in(cfg: &EnvConfig, arena: &Arena, seed: u64) -> crate::error::Result<Self> {
        Ok(Self {
            world: cfg.world_in(arena, seed)?,
            behaviours: SparkBehaviours::with_set(cfg.behaviour.clone(), &cfg.behaviours, seed)?,
            steps: 0,
        })
    }

    /// The current observation.
    pub(super) fn obs(&self) -> [f32; 4] {
        inputs_f32(self.world.observation())
    }

    /// The next episode in the same world (the step count from 0, the behaviours' previous
    /// turn kept); returns the observation.
    pub(super) fn resume(&mut self) -> [f32; 4] {
        self.steps = 0;
        self.obs()
    }

    /// One step with the action `a` (its first `cfg.action_dim()` components, finite: the
    /// caller checks).
    pub(super) fn step(&mut self, cfg: &EnvConfig, a: &[f32]) -> StepResult {
        let world = &mut self.world;
        let cmd = match cfg.kind {
            ActionKind::Modulation => {
                let basic = self.behaviours.propose(world.observation());
                let n = cfg.behaviours.len();
                self.behaviours.act(&Modulation::project(&a[..n]), &basic)
            }
            ActionKind::Turn => Command {
                turn_rad: a[0].clamp(-1.0, 1.0) * self.behaviours.params.max_turn_rad,
                step_px: self.behaviours.params.step_px,
            },
        };
        let cmd = world.clamp_command(&cmd);
        let out = world.step(&cmd);
        let inputs = SparkController::inputs(world.observation());
        let reward = reward_spark(
            f64::from(cmd.turn_rad),
            inputs[0],
            inputs[1],
            inputs[2],
            inputs[3],
            &cfg.gains,
        );
        self.steps += 1;
        let terminated = out.target_reached.is_some();
        StepResult {
            obs: inputs.map(|v| v as f32),
            reward,
            terminated,
            truncated: !terminated && self.steps >= cfg.max_steps,
            in_contact: out.in_contact,
            turn_rad: cmd.turn_rad,
            target_reached: out.target_reached,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn config(action: &str, behaviours: Option<&str>) -> EnvConfig {
        let set = behaviours.map(|b| BehaviourSet::parse(b).unwrap());
        EnvConfig::new("arenas/spark-learning.ron", action, 1000, None, None, set).unwrap()
    }

    /// The turns of `steps` steps from `seed` with the action `a`, continuing the world
    /// when a target is found.
    fn turns(cfg: &EnvConfig, seed: u64, a: &[f32], steps: usize) -> Vec<(f32, [f32; 4])> {
        let mut e = Episode::new(cfg, seed).unwrap();
        (0..steps)
            .map(|_| {
                let r = e.step(cfg, a);
                if r.terminated || r.truncated {
                    e.resume();
                }
                (r.turn_rad, r.obs)
            })
            .collect()
    }

    #[test]
    fn the_default_set_is_the_chapters_three_behaviours() {
        let cfg = config("modulation", None);
        assert!(cfg.behaviours.is_chapter());
        assert_eq!(cfg.action_dim(), 3);
        // Today's path: the chapter's three built by `SparkBehaviours::new`.
        let mut old = Episode::new(&cfg, 7).unwrap();
        old.behaviours = SparkBehaviours::new(cfg.behaviour.clone());
        let a = [0.2f32, 0.5, 0.3];
        let want: Vec<_> = (0..1500)
            .map(|_| {
                let r = old.step(&cfg, &a);
                if r.terminated || r.truncated {
                    old.resume();
                }
                (r.turn_rad, r.obs)
            })
            .collect();
        assert_eq!(turns(&cfg, 7, &a, 1500), want);
    }

    #[test]
    fn a_set_of_four_takes_four_weights() {
        let four = config(
            "modulation",
            Some("optomotor,avoidance,phonotaxis,anti-phonotaxis"),
        );
        assert_eq!(four.action_dim(), 4);
        let default = config("modulation", None);
        assert_eq!(
            turns(&four, 3, &[0.0, 0.0, 1.0, 0.0], 300),
            turns(&default, 3, &[0.0, 0.0, 1.0], 300)
        );
        let away = turns(&four, 3, &[0.0, 0.0, 0.0, 1.0], 300);
        assert_ne!(away, turns(&default, 3, &[0.0, 0.0, 1.0], 300));
        assert_eq!(config("turn", None).action_dim(), 1);
        assert!(config("turn", None).behaviour_names().is_none());
    }

    #[test]
    fn wander_draws_from_the_episode_seed() {
        let cfg = config("modulation", Some("wander"));
        assert_eq!(turns(&cfg, 5, &[1.0], 200), turns(&cfg, 5, &[1.0], 200));
        assert_ne!(turns(&cfg, 5, &[1.0], 200), turns(&cfg, 6, &[1.0], 200));
    }
}
