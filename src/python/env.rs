//! `spark_rover._native.SparkEnvCore`: the engine of the Gymnasium environments.

use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::behaviour::{BehaviourParams, Modulation, SparkBehaviours};
use crate::control::SparkController;
use crate::perception::{reward_spark, SparkRewardGains};
use crate::sim::{Arena, Command, World as SimWorld, WorldParams};

use super::convert::{arena_err, inputs_f32, load_arena, with_overrides};
use super::raster::Raster;

/// What the environment's action means.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum ActionKind {
    /// `(k_o, k_a, k_p)`, projected onto the simplex, weighing the basic behaviours (7.16).
    Modulation,
    /// The turn directly, a fraction of the behaviours' turn limit in [−1, 1].
    Turn,
}

/// The engine of `spark_rover.gym`: one target-finding episode at a time in an arena.
///
/// `step(action)` → `(obs, reward, terminated, truncated, info)`: the action becomes a
/// command (the SPARK basic behaviours with the modulation, or the turn), the world steps,
/// the reward is RF (7.17) of the new observation with the executed turn as AF(t−1) — the RF
/// the SPARK controller computes at its next tick; terminated when a target is reached,
/// truncated after `max_steps` steps.
#[pyclass(module = "spark_rover._native")]
pub struct SparkEnvCore {
    arena: Arena,
    world_params: WorldParams,
    behaviours: SparkBehaviours,
    gains: SparkRewardGains,
    kind: ActionKind,
    max_steps: u64,
    world: Option<SimWorld>,
    steps: u64,
    raster: Raster,
}

#[pymethods]
impl SparkEnvCore {
    #[new]
    #[pyo3(signature = (arena, action = "modulation", max_steps = 1000, world_params = None, behaviour_params = None))]
    fn new(
        arena: &str,
        action: &str,
        max_steps: u64,
        world_params: Option<&Bound<'_, PyAny>>,
        behaviour_params: Option<&Bound<'_, PyAny>>,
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
            raster: Raster::new(&arena),
            arena,
            world_params,
            behaviours: SparkBehaviours::new(behaviour),
            gains: SparkRewardGains::default(),
            kind,
            max_steps,
            world: None,
            steps: 0,
        })
    }

    /// Start an episode: a new world from `seed`; returns the first observation.
    fn reset<'py>(&mut self, py: Python<'py>, seed: u64) -> PyResult<Bound<'py, PyArray1<f32>>> {
        let world = SimWorld::with_params(&self.arena, self.world_params.clone(), seed)
            .map_err(arena_err)?;
        let obs = inputs_f32(world.observation());
        self.world = Some(world);
        self.behaviours.reset();
        self.steps = 0;
        Ok(PyArray1::from_slice(py, &obs))
    }

    /// Start the next episode in the same world: the rover where it is, the next target (the
    /// learning arena's target has reappeared elsewhere), the step count from 0, the
    /// behaviours' previous turn kept — the SPARK learning protocol's sequence of target
    /// findings. Returns the observation.
    fn resume<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f32>>> {
        let Some(world) = &self.world else {
            return Err(PyRuntimeError::new_err("call reset() before resume()"));
        };
        self.steps = 0;
        Ok(PyArray1::from_slice(py, &inputs_f32(world.observation())))
    }

    /// Give up the active target of a numbered-sequence arena (the testing arena) and enable
    /// the next one, as a test does with a capped target (`World::skip_target`); the step
    /// count restarts. Whether the arena's rule allowed it.
    fn skip_target(&mut self) -> PyResult<bool> {
        let Some(world) = self.world.as_mut() else {
            return Err(PyRuntimeError::new_err("call reset() before skip_target()"));
        };
        self.steps = 0;
        Ok(world.skip_target())
    }

    /// One step; see the class doc.
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: &Bound<'py, PyAny>,
    ) -> PyResult<(
        Bound<'py, PyArray1<f32>>,
        f64,
        bool,
        bool,
        Bound<'py, PyDict>,
    )> {
        let mut a = [0.0f32; 3];
        let n = match action.extract::<PyReadonlyArray1<f32>>() {
            Ok(arr) => {
                let s = arr
                    .as_slice()
                    .map_err(|e| PyValueError::new_err(e.to_string()))?;
                for (d, v) in a.iter_mut().zip(s) {
                    *d = *v;
                }
                s.len()
            }
            Err(_) => {
                let v: Vec<f32> = action
                    .extract()
                    .map_err(|_| PyValueError::new_err("action must be a sequence of floats"))?;
                for (d, x) in a.iter_mut().zip(&v) {
                    *d = *x;
                }
                v.len()
            }
        };
        let want = match self.kind {
            ActionKind::Modulation => 3,
            ActionKind::Turn => 1,
        };
        if n != want {
            return Err(PyValueError::new_err(format!(
                "action has {n} components, the action space {want}"
            )));
        }
        if a[..n].iter().any(|v| !v.is_finite()) {
            return Err(PyValueError::new_err(format!(
                "action {:?} is not finite",
                &a[..n]
            )));
        }
        let kind = self.kind;
        let max_turn = self.behaviours.params.max_turn_rad;
        let step_px = self.behaviours.params.step_px;
        let Some(world) = self.world.as_mut() else {
            return Err(PyRuntimeError::new_err("call reset() before step()"));
        };
        let cmd = match kind {
            ActionKind::Modulation => {
                let basic = self.behaviours.propose(world.observation());
                self.behaviours.act(&Modulation::project(a), &basic)
            }
            ActionKind::Turn => Command {
                turn_rad: a[0].clamp(-1.0, 1.0) * max_turn,
                step_px,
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
            &self.gains,
        );
        self.steps += 1;
        let terminated = out.target_reached.is_some();
        let truncated = !terminated && self.steps >= self.max_steps;
        let info = PyDict::new(py);
        info.set_item("in_contact", out.in_contact)?;
        info.set_item("turn_rad", cmd.turn_rad)?;
        info.set_item("target_reached", out.target_reached)?;
        let obs = PyArray1::from_slice(py, &inputs.map(|v| v as f32));
        Ok((obs, reward, terminated, truncated, info))
    }

    /// The behaviours' turn limit, rad (the turn action's unit).
    #[getter]
    fn max_turn_rad(&self) -> f32 {
        self.behaviours.params.max_turn_rad
    }

    /// Steps in this episode.
    #[getter]
    fn steps(&self) -> u64 {
        self.steps
    }

    /// The world, as a dict of its live state: pose, tick, collisions, targets found.
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        if let Some(w) = &self.world {
            let p = w.pose();
            d.set_item("pose", (p.x_px, p.y_px, p.heading_rad))?;
            d.set_item("tick", w.tick())?;
            d.set_item("collisions_total", w.collisions_total())?;
            d.set_item("targets_found", w.targets_found())?;
        }
        Ok(d)
    }

    /// An RGB image `(height, width, 3)` uint8 of the arena, target and rover.
    fn render<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        match &self.world {
            Some(w) => self.raster.draw(py, w),
            None => Err(PyRuntimeError::new_err("call reset() before render()")),
        }
    }
}
