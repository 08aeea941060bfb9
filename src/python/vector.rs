//! `spark_rover._native.SparkVecCore`: the engine of the native vector environment
//! (`spark_rover.vector.SparkVectorEnv`): N environments in one object, stepped in parallel
//! (rayon) with the GIL released.
//!
//! Each environment is an [`Episode`] with its own world (its own seeded randomness), so a step
//! of env i depends on nothing but env i's state and action: the batch's numbers are the same
//! at any thread count, and the same as N single environments (`SparkEnvCore`) stepped one
//! after the other — Gymnasium's `SyncVectorEnv` over `SparkRover/Spark-v0` (tested).

use std::sync::OnceLock;

use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::{PyIndexError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use rayon::prelude::*;

use super::convert::arena_err;
use super::episode::{EnvConfig, Episode, StepResult};
use super::raster::Raster;
use crate::sim::Arena;

/// The most environments one batch holds.
const MAX_ENVS: usize = 65_536;
/// The most threads a batch's own pool may have.
const MAX_THREADS: usize = 256;

/// What happens to an environment that ended (terminated or truncated): Gymnasium's
/// `AutoresetMode`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Autoreset {
    /// The next step ignores its action and starts the next episode: it returns the reset
    /// observation, reward 0, not terminated, not truncated.
    NextStep,
    /// The step that ended starts the next episode at once: it returns the reset observation,
    /// the last one as `final_obs`.
    SameStep,
    /// No autoreset: the caller resets ended environments (`reset` with a mask).
    Disabled,
}

/// One environment of the batch and the last step's output for it.
struct Slot {
    episode: Option<Episode>,
    /// This env's generated arena (`use_generated_arenas`), else the configuration's.
    arena: Option<Box<Arena>>,
    /// With a generated arena, the raster of the episode's world, built at its first render
    /// (empty again with every new episode).
    raster: OnceLock<Raster>,
    /// Ended at the last step; under `NextStep` the next step resets it.
    ended: bool,
    out: StepResult,
    /// This step stepped the world (false on a `NextStep` autoreset step).
    stepped: bool,
    /// The observation the step ended on (`SameStep`), before the reset.
    final_obs: [f32; 4],
}

impl Slot {
    fn idle() -> Self {
        Self {
            episode: None,
            arena: None,
            raster: OnceLock::new(),
            ended: false,
            out: StepResult {
                obs: [0.0; 4],
                reward: 0.0,
                terminated: false,
                truncated: false,
                in_contact: false,
                turn_rad: 0.0,
                target_reached: None,
            },
            stepped: false,
            final_obs: [0.0; 4],
        }
    }

    /// Step with the action `a` under `mode`.
    fn step(&mut self, cfg: &EnvConfig, mode: Autoreset, a: &[f32]) {
        let Some(episode) = self.episode.as_mut() else {
            return;
        };
        if mode == Autoreset::NextStep && self.ended {
            let obs = episode.resume();
            self.out = StepResult {
                obs,
                ..Slot::idle().out
            };
            self.stepped = false;
            self.ended = false;
            return;
        }
        let mut r = episode.step(cfg, a);
        self.stepped = true;
        self.ended = r.terminated || r.truncated;
        if mode == Autoreset::SameStep && self.ended {
            self.final_obs = r.obs;
            r.obs = episode.resume();
            self.ended = false;
        }
        self.out = r;
    }
}

/// N target-finding environments of one configuration, stepped together; see the module doc.
///
/// `SparkVecCore(num_envs, arena, action="modulation", max_steps=1000, world_params=None,
/// behaviour_params=None, autoreset="next_step", num_threads=None)`: `autoreset` one of
/// `next_step`, `same_step`, `disabled`; `num_threads` a pool of its own for the batch
/// (`None`: rayon's global pool, one thread per core).
#[pyclass(module = "spark_rover._native")]
pub struct SparkVecCore {
    cfg: EnvConfig,
    mode: Autoreset,
    slots: Vec<Slot>,
    actions: Vec<f32>,
    pool: Option<rayon::ThreadPool>,
    raster: Raster,
}

impl SparkVecCore {
    fn n(&self) -> usize {
        self.slots.len()
    }

    /// `mask` as one flag per env (`None`: all).
    fn mask(&self, mask: Option<Vec<bool>>) -> PyResult<Vec<bool>> {
        match mask {
            None => Ok(vec![true; self.n()]),
            Some(m) if m.len() == self.n() => Ok(m),
            Some(m) => Err(PyValueError::new_err(format!(
                "mask has {} entries, the batch {} environments",
                m.len(),
                self.n()
            ))),
        }
    }

    /// `f(i, seeds[i])` for each env `i` with `mask[i]` (all without a mask; `None`
    /// elsewhere), in parallel on the batch's pool with the GIL released. `what` names the
    /// seeds in the error for a wrong count.
    fn per_env<T: Send>(
        &self,
        py: Python<'_>,
        what: &str,
        seeds: &[u64],
        mask: Option<Vec<bool>>,
        f: impl Fn(usize, u64) -> T + Sync,
    ) -> PyResult<Vec<Option<T>>> {
        let mask = self.mask(mask)?;
        if seeds.len() != self.n() {
            return Err(PyValueError::new_err(format!(
                "{} {what} for a batch of {} environments",
                seeds.len(),
                self.n()
            )));
        }
        let pool = &self.pool;
        Ok(py.detach(|| {
            let run = || {
                seeds
                    .par_iter()
                    .zip(&mask)
                    .enumerate()
                    .map(|(i, (&seed, &m))| m.then(|| f(i, seed)))
                    .collect()
            };
            match pool {
                Some(p) => p.install(run),
                None => run(),
            }
        }))
    }

    fn slot(&self, i: usize) -> PyResult<&Slot> {
        self.slots.get(i).ok_or_else(|| {
            PyIndexError::new_err(format!("env {i} of a batch of {} environments", self.n()))
        })
    }

    /// The batch's current observations, `(N, 4)` float32.
    fn observations<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let obs: Vec<f32> = self
            .slots
            .iter()
            .flat_map(|s| s.episode.as_ref().map_or([0.0; 4], Episode::obs))
            .collect();
        Ok(PyArray1::from_vec(py, obs)
            .reshape([self.n(), 4])?
            .into_any())
    }
}

#[pymethods]
impl SparkVecCore {
    #[new]
    #[pyo3(signature = (num_envs, arena, action = "modulation", max_steps = 1000, world_params = None, behaviour_params = None, autoreset = "next_step", num_threads = None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        num_envs: usize,
        arena: &str,
        action: &str,
        max_steps: u64,
        world_params: Option<&Bound<'_, PyAny>>,
        behaviour_params: Option<&Bound<'_, PyAny>>,
        autoreset: &str,
        num_threads: Option<usize>,
    ) -> PyResult<Self> {
        if !(1..=MAX_ENVS).contains(&num_envs) {
            return Err(PyValueError::new_err(format!(
                "num_envs = {num_envs}: must be 1 to {MAX_ENVS}"
            )));
        }
        let mode = match autoreset {
            "next_step" => Autoreset::NextStep,
            "same_step" => Autoreset::SameStep,
            "disabled" => Autoreset::Disabled,
            _ => {
                return Err(PyValueError::new_err(format!(
                    "unknown autoreset {autoreset:?} (known: next_step, same_step, disabled)"
                )))
            }
        };
        let pool = match num_threads {
            None => None,
            Some(t) if (1..=MAX_THREADS).contains(&t) => Some(
                rayon::ThreadPoolBuilder::new()
                    .num_threads(t)
                    .build()
                    .map_err(|e| PyRuntimeError::new_err(format!("thread pool: {e}")))?,
            ),
            Some(t) => {
                return Err(PyValueError::new_err(format!(
                    "num_threads = {t}: must be 1 to {MAX_THREADS}"
                )))
            }
        };
        let cfg = EnvConfig::new(arena, action, max_steps, world_params, behaviour_params)?;
        Ok(Self {
            raster: Raster::new(&cfg.arena),
            actions: vec![0.0; num_envs * cfg.kind.dim()],
            slots: (0..num_envs).map(|_| Slot::idle()).collect(),
            cfg,
            mode,
            pool,
        })
    }

    /// The number of environments.
    #[getter]
    fn num_envs(&self) -> usize {
        self.n()
    }

    /// The number of action components per environment (3 for the modulation, 1 for the turn).
    #[getter]
    fn action_dim(&self) -> usize {
        self.cfg.kind.dim()
    }

    /// The behaviours' turn limit, rad (the turn action's unit).
    #[getter]
    fn max_turn_rad(&self) -> f32 {
        self.cfg.behaviour.max_turn_rad
    }

    /// The autoreset mode: `next_step`, `same_step` or `disabled`.
    #[getter]
    fn autoreset(&self) -> &'static str {
        match self.mode {
            Autoreset::NextStep => "next_step",
            Autoreset::SameStep => "same_step",
            Autoreset::Disabled => "disabled",
        }
    }

    /// Whether each environment has been reset at least once.
    fn started(&self) -> Vec<bool> {
        self.slots.iter().map(|s| s.episode.is_some()).collect()
    }

    /// Start a new episode in a fresh world in each env `i` with `mask[i]` (all without a
    /// mask), from `seeds[i]` (one seed per env; unmasked entries are ignored). Returns the
    /// batch's observations `(N, 4)`.
    #[pyo3(signature = (seeds, mask = None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seeds: Vec<u64>,
        mask: Option<Vec<bool>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (cfg, slots) = (&self.cfg, &self.slots);
        let built = self.per_env(py, "seeds", &seeds, mask, |i, seed| {
            let arena = slots[i].arena.as_deref().unwrap_or(&cfg.arena);
            Episode::new_in(cfg, arena, seed)
        })?;
        let mut fresh = Vec::with_capacity(self.n());
        for b in built {
            fresh.push(b.transpose().map_err(arena_err)?);
        }
        for (slot, e) in self.slots.iter_mut().zip(fresh) {
            if let Some(e) = e {
                *slot = Slot {
                    episode: Some(e),
                    arena: slot.arena.take(),
                    ..Slot::idle()
                };
            }
        }
        self.observations(py)
    }

    /// Put each env `i` with `mask[i]` (all without a mask) in the arena `spark-rover arena
    /// generate --seed seeds[i] --size WxH --obstacles N --kind KIND` writes (one seed per env;
    /// unmasked entries are ignored), the single env's `use_generated_arena`; its next `reset`
    /// starts there. The arenas are generated in parallel; bad arguments raise ValueError and
    /// change no env.
    #[pyo3(signature = (seeds, mask = None, width = 300.0, height = 300.0, obstacles = None, kind = "spark"))]
    #[allow(clippy::too_many_arguments)]
    fn use_generated_arenas(
        &mut self,
        py: Python<'_>,
        seeds: Vec<u64>,
        mask: Option<Vec<bool>>,
        width: f32,
        height: f32,
        obstacles: Option<usize>,
        kind: &str,
    ) -> PyResult<()> {
        let cfg = &self.cfg;
        let built = self.per_env(py, "arena seeds", &seeds, mask, |_, seed| {
            cfg.generated_arena(seed, width, height, obstacles, kind)
        })?;
        let mut arenas = Vec::with_capacity(self.n());
        for b in built {
            arenas.push(b.transpose()?);
        }
        for (slot, a) in self.slots.iter_mut().zip(arenas) {
            if let Some(a) = a {
                slot.arena = Some(Box::new(a));
            }
        }
        Ok(())
    }

    /// Start the next episode in the same world in each env `i` with `mask[i]` (all without a
    /// mask): the rover where it is, the next target, the step count from 0 — the single env's
    /// `resume()`. Returns the batch's observations `(N, 4)`.
    #[pyo3(signature = (mask = None))]
    fn resume<'py>(
        &mut self,
        py: Python<'py>,
        mask: Option<Vec<bool>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let mask = self.mask(mask)?;
        for (i, (slot, &m)) in self.slots.iter().zip(&mask).enumerate() {
            if m && slot.episode.is_none() {
                return Err(PyRuntimeError::new_err(format!(
                    "env {i}: call reset() with a seed before resume()"
                )));
            }
        }
        for (slot, &m) in self.slots.iter_mut().zip(&mask) {
            if let (true, Some(e)) = (m, slot.episode.as_mut()) {
                e.resume();
                slot.ended = false;
            }
        }
        self.observations(py)
    }

    /// One step of every env with `actions`, a C-contiguous float32 `(N, action_dim)` array.
    /// Returns a tuple of arrays: obs `(N, 4)` float32, reward float64, terminated,
    /// truncated, in_contact (bool), turn_rad (float32), target_reached (int64, −1 when
    /// none), stepped (bool: false where a `next_step` autoreset took the step); then, under
    /// `same_step`, final_obs `(N, 4)` float32 (the observation an env ended on, zeros
    /// elsewhere) and ended (bool: the envs whose `final_obs` is set), else `None, None`.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: PyReadonlyArray2<'py, f32>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let (n, dim) = (self.n(), self.cfg.kind.dim());
        if actions.shape() != [n, dim] {
            return Err(PyValueError::new_err(format!(
                "actions have shape {:?}, the batch's action space ({n}, {dim})",
                actions.shape()
            )));
        }
        let given = actions
            .as_slice()
            .map_err(|e| PyValueError::new_err(format!("actions: {e}")))?;
        if let Some(k) = given.iter().position(|v| !v.is_finite()) {
            return Err(PyValueError::new_err(format!(
                "env {}: action {:?} is not finite",
                k / dim,
                &given[k / dim * dim..(k / dim + 1) * dim]
            )));
        }
        for (i, slot) in self.slots.iter().enumerate() {
            if slot.episode.is_none() {
                return Err(PyRuntimeError::new_err(format!(
                    "env {i}: call reset() before step()"
                )));
            }
            if self.mode == Autoreset::Disabled && slot.ended {
                return Err(PyRuntimeError::new_err(format!(
                    "env {i} ended and autoreset is disabled: reset it first \
                     (reset(options={{\"reset_mask\": mask}}))"
                )));
            }
        }
        self.actions.copy_from_slice(given);
        let (cfg, mode, acts) = (&self.cfg, self.mode, &self.actions);
        let slots = &mut self.slots;
        let pool = &self.pool;
        py.detach(|| match pool {
            Some(p) if n > 1 => p.install(|| step_all(slots, acts, dim, cfg, mode)),
            _ => step_all(slots, acts, dim, cfg, mode),
        });
        let s = &self.slots;
        let obs: Vec<f32> = s.iter().flat_map(|s| s.out.obs).collect();
        let col = |f: &dyn Fn(&Slot) -> bool| -> Vec<bool> { s.iter().map(f).collect() };
        let mut items: Vec<Bound<'py, PyAny>> = vec![
            PyArray1::from_vec(py, obs).reshape([n, 4])?.into_any(),
            PyArray1::from_iter(py, s.iter().map(|s| s.out.reward)).into_any(),
            PyArray1::from_vec(py, col(&|s| s.out.terminated)).into_any(),
            PyArray1::from_vec(py, col(&|s| s.out.truncated)).into_any(),
            PyArray1::from_vec(py, col(&|s| s.out.in_contact)).into_any(),
            PyArray1::from_iter(py, s.iter().map(|s| s.out.turn_rad)).into_any(),
            PyArray1::from_iter(
                py,
                s.iter().map(|s| s.out.target_reached.map_or(-1, i64::from)),
            )
            .into_any(),
            PyArray1::from_vec(py, col(&|s| s.stepped)).into_any(),
        ];
        if mode == Autoreset::SameStep {
            let ended = |s: &Slot| s.stepped && (s.out.terminated || s.out.truncated);
            let final_obs: Vec<f32> = s
                .iter()
                .flat_map(|s| if ended(s) { s.final_obs } else { [0.0; 4] })
                .collect();
            items.push(
                PyArray1::from_vec(py, final_obs)
                    .reshape([n, 4])?
                    .into_any(),
            );
            items.push(PyArray1::from_vec(py, col(&ended)).into_any());
        } else {
            items.push(py.None().into_bound(py));
            items.push(py.None().into_bound(py));
        }
        PyTuple::new(py, items)
    }

    /// Env `i`'s world as a dict of its live state: pose, tick, collisions, targets found,
    /// the episode's steps (an empty dict before its first reset).
    fn state<'py>(&self, py: Python<'py>, i: usize) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        if let Some(e) = &self.slot(i)?.episode {
            let w = &e.world;
            let p = w.pose();
            d.set_item("pose", (p.x_px, p.y_px, p.heading_rad))?;
            d.set_item("tick", w.tick())?;
            d.set_item("collisions_total", w.collisions_total())?;
            d.set_item("targets_found", w.targets_found())?;
            d.set_item("steps", e.steps)?;
        }
        Ok(d)
    }

    /// Give up env `i`'s active target of a numbered-sequence arena and enable the next one
    /// (the single env's `skip_target`); the step count restarts. Whether the rule allowed it.
    fn skip_target(&mut self, i: usize) -> PyResult<bool> {
        self.slot(i)?;
        let Some(e) = self.slots[i].episode.as_mut() else {
            return Err(PyRuntimeError::new_err(format!(
                "env {i}: call reset() before skip_target()"
            )));
        };
        e.steps = 0;
        Ok(e.world.skip_target())
    }

    /// Env `i`'s RGB image `(height, width, 3)` uint8, as the single env's `render()`.
    fn render<'py>(&self, py: Python<'py>, i: usize) -> PyResult<Bound<'py, PyAny>> {
        let slot = self.slot(i)?;
        match &slot.episode {
            // A generated arena's env is drawn from its world's own arena (the one its
            // last reset built, whatever `use_generated_arenas` set since), rastered once.
            Some(e) if slot.arena.is_some() => slot
                .raster
                .get_or_init(|| Raster::new(e.world.arena()))
                .draw(py, &e.world),
            Some(e) => self.raster.draw(py, &e.world),
            None => Err(PyRuntimeError::new_err(format!(
                "env {i}: call reset() before render()"
            ))),
        }
    }
}

/// Step each env with its action row, in parallel; each env's step touches its own state only.
/// One env is stepped on the calling thread (no hand-over to the pool).
fn step_all(slots: &mut [Slot], actions: &[f32], dim: usize, cfg: &EnvConfig, mode: Autoreset) {
    if slots.len() == 1 {
        slots[0].step(cfg, mode, actions);
        return;
    }
    slots
        .par_iter_mut()
        .zip(actions.par_chunks(dim))
        .for_each(|(slot, a)| slot.step(cfg, mode, a));
}
