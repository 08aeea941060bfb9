//! `spark_rover._native.SparkEnvCore`: the engine of the Gymnasium environments.

use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use super::convert::py_err;
use super::episode::{EnvConfig, Episode};
use super::raster::Raster;

/// The engine of `spark_rover.gym`: one target-finding episode at a time in an arena.
///
/// `step(action)` → `(obs, reward, terminated, truncated, info)`: the action becomes a
/// command (the set of basic behaviours with the modulation, or the turn), the world steps,
/// the reward is RF (7.17) of the new observation with the executed turn as AF(t−1) — the RF
/// the SPARK controller computes at its next tick; terminated when a target is reached,
/// truncated after `max_steps` steps. `info`: `in_contact`, `turn_rad`, `target_reached` (the
/// target's number, −1 when none: always an int, so that Gymnasium's vector envs can batch it).
#[pyclass(module = "spark_rover._native")]
pub struct SparkEnvCore {
    cfg: EnvConfig,
    episode: Option<Episode>,
    raster: Raster,
}

#[pymethods]
impl SparkEnvCore {
    /// `SparkEnvCore(arena, **options)`: the options as `EnvConfig::from_options` reads them
    /// (`action`, `max_steps`, `world_params`, `behaviour_params`, `behaviours`).
    #[new]
    #[pyo3(signature = (arena, **options))]
    fn new(arena: &str, options: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let cfg = EnvConfig::from_options(arena, options)?;
        Ok(Self {
            raster: Raster::new(&cfg.arena),
            cfg,
            episode: None,
        })
    }

    /// Replace the arena by a generated one — the layout `spark-rover arena generate --seed
    /// SEED --size WxH --obstacles N --kind KIND` writes — keeping the world's and the
    /// behaviours' parameters; the next `reset` starts in it. Bad arguments raise ValueError.
    #[pyo3(signature = (seed, width = 300.0, height = 300.0, obstacles = None, kind = "spark"))]
    fn use_generated_arena(
        &mut self,
        seed: u64,
        width: f32,
        height: f32,
        obstacles: Option<usize>,
        kind: &str,
    ) -> PyResult<()> {
        let arena = self
            .cfg
            .generated_arena(seed, width, height, obstacles, kind)?;
        self.raster = Raster::new(&arena);
        self.cfg.arena = arena;
        self.episode = None;
        Ok(())
    }

    /// Start an episode: a new world from `seed`; returns the first observation.
    fn reset<'py>(&mut self, py: Python<'py>, seed: u64) -> PyResult<Bound<'py, PyArray1<f32>>> {
        let episode = Episode::new(&self.cfg, seed).map_err(py_err)?;
        let obs = episode.obs();
        self.episode = Some(episode);
        Ok(PyArray1::from_slice(py, &obs))
    }

    /// Start the next episode in the same world: the rover where it is, the next target (the
    /// learning arena's target has reappeared elsewhere), the step count from 0, the
    /// behaviours' previous turn kept — the SPARK learning protocol's sequence of target
    /// findings. Returns the observation.
    fn resume<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f32>>> {
        let Some(episode) = self.episode.as_mut() else {
            return Err(PyRuntimeError::new_err("call reset() before resume()"));
        };
        Ok(PyArray1::from_slice(py, &episode.resume()))
    }

    /// Give up the active target of a numbered-sequence arena (the testing arena) and enable
    /// the next one, as a test does with a capped target (`World::skip_target`); the step
    /// count restarts. Whether the arena's rule allowed it.
    fn skip_target(&mut self) -> PyResult<bool> {
        let Some(episode) = self.episode.as_mut() else {
            return Err(PyRuntimeError::new_err("call reset() before skip_target()"));
        };
        episode.steps = 0;
        Ok(episode.world.skip_target())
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
        let a: Vec<f32> = match action.extract::<PyReadonlyArray1<f32>>() {
            Ok(arr) => arr
                .as_slice()
                .map_err(|e| PyValueError::new_err(e.to_string()))?
                .to_vec(),
            Err(_) => action
                .extract()
                .map_err(|_| PyValueError::new_err("action must be a sequence of floats"))?,
        };
        let n = a.len();
        let want = self.cfg.action_dim();
        if n != want {
            return Err(PyValueError::new_err(format!(
                "action has {n} components, the action space {want}"
            )));
        }
        if a.iter().any(|v| !v.is_finite()) {
            return Err(PyValueError::new_err(format!("action {a:?} is not finite")));
        }
        let Some(episode) = self.episode.as_mut() else {
            return Err(PyRuntimeError::new_err("call reset() before step()"));
        };
        let r = episode.step(&self.cfg, &a);
        let info = PyDict::new(py);
        info.set_item("in_contact", r.in_contact)?;
        info.set_item("turn_rad", r.turn_rad)?;
        info.set_item("target_reached", r.target_reached.map_or(-1, i64::from))?;
        let obs = PyArray1::from_slice(py, &r.obs);
        Ok((obs, r.reward, r.terminated, r.truncated, info))
    }

    /// The behaviours' turn limit, rad (the turn action's unit).
    #[getter]
    fn max_turn_rad(&self) -> f32 {
        self.cfg.behaviour.max_turn_rad
    }

    /// The number of action components: one weight per behaviour of the set for the
    /// modulation, 1 for the turn.
    #[getter]
    fn action_dim(&self) -> usize {
        self.cfg.action_dim()
    }

    /// The names of the behaviours the modulation weighs, in the order of the action's
    /// components; `None` for the turn action.
    #[getter]
    fn behaviours(&self) -> Option<Vec<String>> {
        self.cfg.behaviour_names()
    }

    /// Steps in this episode.
    #[getter]
    fn steps(&self) -> u64 {
        self.episode.as_ref().map_or(0, |e| e.steps)
    }

    /// The world, as a dict of its live state: pose, tick, collisions, targets found.
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        if let Some(Episode { world: w, .. }) = &self.episode {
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
        match &self.episode {
            Some(e) => self.raster.draw(py, &e.world),
            None => Err(PyRuntimeError::new_err("call reset() before render()")),
        }
    }
}
