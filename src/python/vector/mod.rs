//! `spark_rover._native.SparkVecCore`: the engine of the native vector environment
//! (`spark_rover.vector.SparkVectorEnv`): N environments in one object, split over threads in
//! contiguous chunks and stepped in parallel with the GIL released.
//!
//! Each environment is an [`Episode`] with its own world (its own seeded randomness), so a step
//! of env i depends on nothing but env i's state and action: the batch's numbers are the same
//! at any thread count, and the same as N single environments (`SparkEnvCore`) stepped one
//! after the other — Gymnasium's `SyncVectorEnv` over `SparkRover/Spark-v0` (tested).
//!
//! A step is one call: the actions are checked and copied into the chunks, the GIL is
//! released while the calling thread and persistent workers step the envs' contiguous chunks
//! ([`pool`]), and the results come back as one array per quantity and
//! one info dict of arrays — nothing per env. `step_async` / `step_wait` split the call, so
//! the caller's Python runs while the worlds step.

mod columns;
mod pool;
mod slot;

use numpy::{PyArray1, PyArray2, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::{PyIndexError, PyRuntimeError, PyValueError};
use pyo3::intern;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use super::convert::py_err;
use super::episode::{EnvConfig, Episode};
use super::raster::Raster;
use columns::{convert_actions, rows4, Columns};
use pool::Pool;
use slot::{Autoreset, Slot};

/// The most environments one batch holds.
const MAX_ENVS: usize = 65_536;
/// The most threads a batch may have.
const MAX_THREADS: usize = 256;

/// N target-finding environments of one configuration, stepped together; see the module doc.
///
/// `SparkVecCore(num_envs, arena, autoreset="next_step", num_threads=None, **options)`: the
/// options those of the single env's core (`EnvConfig::from_options`); `autoreset` one of
/// `next_step`, `same_step`, `disabled`; `num_threads` the threads that step the batch (the
/// calling one and `num_threads − 1` workers; `None`: one per core), each stepping a
/// contiguous chunk of the envs.
#[pyclass(module = "spark_rover._native")]
pub struct SparkVecCore {
    pool: Pool,
    n: usize,
    raster: Raster,
    cols: Columns,
    /// A `step_async` waits for its `step_wait`.
    pending: bool,
}

impl SparkVecCore {
    fn n(&self) -> usize {
        self.n
    }

    fn cfg(&self) -> &EnvConfig {
        self.pool.cfg()
    }

    /// Refuse anything but `step_wait` while a `step_async` is pending.
    fn idle(&self) -> PyResult<()> {
        if self.pending {
            return Err(PyRuntimeError::new_err(
                "step_async() is pending: call step_wait() first",
            ));
        }
        Ok(())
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

    /// `f(slot i, seeds[i])` for each env `i` with `mask[i]` (all without a mask; `None`
    /// elsewhere), the chunks in parallel with the GIL released. `what` names the seeds in
    /// the error for a wrong count.
    fn per_env<T: Send>(
        &self,
        py: Python<'_>,
        what: &str,
        seeds: &[u64],
        mask: Option<Vec<bool>>,
        f: impl Fn(&Slot, u64) -> T + Sync,
    ) -> PyResult<Vec<Option<T>>> {
        self.idle()?;
        let mask = self.mask(mask)?;
        if seeds.len() != self.n() {
            return Err(PyValueError::new_err(format!(
                "{} {what} for a batch of {} environments",
                seeds.len(),
                self.n()
            )));
        }
        let pool = &self.pool;
        let parts = py.detach(|| {
            pool.per_chunk(|k, chunk| {
                let r = pool.range(k);
                chunk
                    .slots
                    .iter()
                    .zip(&seeds[r.clone()])
                    .zip(&mask[r])
                    .map(|((s, &seed), &m)| m.then(|| f(s, seed)))
                    .collect::<Vec<_>>()
            })
        });
        Ok(parts.into_iter().flatten().collect())
    }

    /// Env `i`'s chunk, locked, and its place there.
    fn slot(&self, i: usize) -> PyResult<(std::sync::MutexGuard<'_, pool::Chunk>, usize)> {
        if i >= self.n() {
            return Err(PyIndexError::new_err(format!(
                "env {i} of a batch of {} environments",
                self.n()
            )));
        }
        let (k, j) = self.pool.locate(i);
        Ok((self.pool.chunk(k), j))
    }

    /// The batch's current observations, `(N, 4)` float32.
    fn observations<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        let mut obs = Vec::with_capacity(self.n() * 4);
        self.pool.for_each_slot(|_, s| {
            obs.extend(s.episode.as_ref().map_or([0.0; 4], Episode::obs));
        });
        rows4(py, &obs).into_any()
    }

    /// Check `actions` (an `(N, action_dim)` array, or `(N,)` for a one-component action;
    /// float32 C-contiguous is taken as it is, anything else converted by numpy) and every
    /// env's readiness, and copy the actions into the chunks. On an error no env has changed
    /// (the chunks' action buffers are read by a step only).
    fn take_actions(&mut self, actions: &Bound<'_, PyAny>) -> PyResult<()> {
        let (n, dim) = (self.n(), self.cfg().action_dim());
        let converted;
        let arr = match actions.cast::<PyArray2<f32>>() {
            Ok(a) if a.shape() == [n, dim] && a.is_c_contiguous() => a,
            _ => {
                converted = convert_actions(actions, n, dim)?;
                &converted
            }
        };
        // SAFETY: the array is C-contiguous; with the GIL held and no Python code run until
        // the copy below is made, nothing writes to it meanwhile.
        let given = unsafe { arr.as_slice() }
            .map_err(|e| PyValueError::new_err(format!("actions: {e}")))?;
        if let Some(k) = given.iter().position(|v| !v.is_finite()) {
            return Err(PyValueError::new_err(format!(
                "env {}: action {:?} is not finite",
                k / dim,
                &given[k / dim * dim..(k / dim + 1) * dim]
            )));
        }
        let disabled = self.pool.mode() == Autoreset::Disabled;
        for k in 0..self.pool.num_chunks() {
            let r = self.pool.range(k);
            let mut chunk = self.pool.chunk(k);
            for (j, s) in chunk.slots.iter().enumerate() {
                let i = r.start + j;
                if s.episode.is_none() {
                    return Err(PyRuntimeError::new_err(format!(
                        "env {i}: call reset() before step()"
                    )));
                }
                if disabled && s.ended {
                    return Err(PyRuntimeError::new_err(format!(
                        "env {i} ended and autoreset is disabled: reset it first \
                         (reset(options={{\"reset_mask\": mask}}))"
                    )));
                }
            }
            chunk
                .actions
                .copy_from_slice(&given[r.start * dim..r.end * dim]);
        }
        Ok(())
    }

    /// The last step's `(obs, reward, terminated, truncated, info)`; see `step`.
    fn outputs<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        if let Some(msg) = self.pool.take_failure() {
            return Err(PyRuntimeError::new_err(format!(
                "a world's step failed: {msg}"
            )));
        }
        self.cols.gather(&self.pool);
        let c = &self.cols;
        let obs = rows4(py, &c.obs);
        let reward = PyArray1::from_slice(py, &c.reward);
        let terminated = PyArray1::from_slice(py, &c.terminated);
        let truncated = PyArray1::from_slice(py, &c.truncated);
        let info = PyDict::new(py);
        // The three masks are one array (read-only by convention, as Gymnasium's wrappers
        // treat them): two arrays fewer per step.
        let fill = |d: &Bound<'py, PyDict>, mask: &[bool]| -> PyResult<()> {
            let mask = PyArray1::from_slice(py, mask);
            d.set_item(
                intern!(py, "in_contact"),
                PyArray1::from_slice(py, &c.in_contact),
            )?;
            d.set_item(intern!(py, "_in_contact"), &mask)?;
            d.set_item(
                intern!(py, "turn_rad"),
                PyArray1::from_slice(py, &c.turn_rad),
            )?;
            d.set_item(intern!(py, "_turn_rad"), &mask)?;
            d.set_item(
                intern!(py, "target_reached"),
                PyArray1::from_slice(py, &c.target_reached),
            )?;
            d.set_item(intern!(py, "_target_reached"), mask)?;
            Ok(())
        };
        fill(&info, &c.info_mask)?;
        if c.ended.iter().any(|&e| e) {
            // Gymnasium's SAME_STEP info: the ended envs' last observations in an object
            // array (None elsewhere), their step's info in `final_info`.
            let fo = py
                .import(intern!(py, "numpy"))?
                .getattr(intern!(py, "full"))?
                .call1((self.n, py.None(), intern!(py, "object")))?;
            for (i, _) in c.ended.iter().enumerate().filter(|(_, &e)| e) {
                fo.set_item(i, PyArray1::from_slice(py, &c.final_obs[i * 4..i * 4 + 4]))?;
            }
            info.set_item(intern!(py, "final_obs"), fo)?;
            info.set_item(
                intern!(py, "_final_obs"),
                PyArray1::from_slice(py, &c.ended),
            )?;
            let final_info = PyDict::new(py);
            fill(&final_info, &c.ended)?;
            info.set_item(intern!(py, "final_info"), final_info)?;
            info.set_item(
                intern!(py, "_final_info"),
                PyArray1::from_slice(py, &c.ended),
            )?;
        }
        PyTuple::new(
            py,
            [
                obs.into_any(),
                reward.into_any(),
                terminated.into_any(),
                truncated.into_any(),
                info.into_any(),
            ],
        )
    }
}

#[pymethods]
impl SparkVecCore {
    #[new]
    #[pyo3(signature = (num_envs, arena, autoreset = "next_step", num_threads = None, **options))]
    fn new(
        num_envs: usize,
        arena: &str,
        autoreset: &str,
        num_threads: Option<usize>,
        options: Option<&Bound<'_, PyDict>>,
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
        let threads = match num_threads {
            None => std::thread::available_parallelism().map_or(1, |n| n.get()),
            Some(t) if (1..=MAX_THREADS).contains(&t) => t,
            Some(t) => {
                return Err(PyValueError::new_err(format!(
                    "num_threads = {t}: must be 1 to {MAX_THREADS}"
                )))
            }
        };
        let cfg = EnvConfig::from_options(arena, options)?;
        Ok(Self {
            raster: Raster::new(&cfg.arena),
            pool: Pool::new(cfg, mode, num_envs, threads),
            n: num_envs,
            cols: Columns::default(),
            pending: false,
        })
    }

    /// The number of environments.
    #[getter]
    fn num_envs(&self) -> usize {
        self.n()
    }

    /// The number of threads that step the batch (one per chunk of envs).
    #[getter]
    fn num_threads(&self) -> usize {
        self.pool.threads()
    }

    /// The number of action components per environment: one weight per behaviour of the set
    /// for the modulation (3 for the chapter's), 1 for the turn.
    #[getter]
    fn action_dim(&self) -> usize {
        self.cfg().action_dim()
    }

    /// The names of the behaviours the modulation weighs, in the order of the action's
    /// components; `None` for the turn action.
    #[getter]
    fn behaviours(&self) -> Option<Vec<String>> {
        self.cfg().behaviour_names()
    }

    /// The behaviours' turn limit, rad (the turn action's unit).
    #[getter]
    fn max_turn_rad(&self) -> f32 {
        self.cfg().behaviour.max_turn_rad
    }

    /// The autoreset mode: `next_step`, `same_step` or `disabled`.
    #[getter]
    fn autoreset(&self) -> &'static str {
        match self.pool.mode() {
            Autoreset::NextStep => "next_step",
            Autoreset::SameStep => "same_step",
            Autoreset::Disabled => "disabled",
        }
    }

    /// Whether each environment has been reset at least once.
    fn started(&self) -> PyResult<Vec<bool>> {
        self.idle()?;
        let mut v = Vec::with_capacity(self.n());
        self.pool.for_each_slot(|_, s| v.push(s.episode.is_some()));
        Ok(v)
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
        let cfg = self.cfg();
        let built = self.per_env(py, "seeds", &seeds, mask, |slot, seed| {
            let arena = slot.arena.as_deref().unwrap_or(&cfg.arena);
            Episode::new_in(cfg, arena, seed)
        })?;
        let mut fresh = Vec::with_capacity(self.n());
        for b in built {
            fresh.push(b.transpose().map_err(py_err)?);
        }
        let mut fresh = fresh.into_iter();
        for k in 0..self.pool.num_chunks() {
            let mut chunk = self.pool.chunk(k);
            for slot in chunk.slots.iter_mut() {
                if let Some(Some(e)) = fresh.next() {
                    *slot = slot.restarted(e);
                }
            }
        }
        Ok(self.observations(py))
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
        let cfg = self.cfg();
        let built = self.per_env(py, "arena seeds", &seeds, mask, |_, seed| {
            cfg.generated_arena(seed, width, height, obstacles, kind)
        })?;
        let mut arenas = Vec::with_capacity(self.n());
        for b in built {
            arenas.push(b.transpose()?);
        }
        let mut arenas = arenas.into_iter();
        for k in 0..self.pool.num_chunks() {
            let mut chunk = self.pool.chunk(k);
            for slot in chunk.slots.iter_mut() {
                if let Some(Some(a)) = arenas.next() {
                    slot.arena = Some(Box::new(a));
                }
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
        self.idle()?;
        let mask = self.mask(mask)?;
        let mut problem = None;
        self.pool.for_each_slot(|i, s| {
            if problem.is_none() && mask[i] && s.episode.is_none() {
                problem = Some(i);
            }
        });
        if let Some(i) = problem {
            return Err(PyRuntimeError::new_err(format!(
                "env {i}: call reset() with a seed before resume()"
            )));
        }
        for k in 0..self.pool.num_chunks() {
            let start = self.pool.range(k).start;
            let mut chunk = self.pool.chunk(k);
            for (j, slot) in chunk.slots.iter_mut().enumerate() {
                if let (true, Some(e)) = (mask[start + j], slot.episode.as_mut()) {
                    e.resume();
                    slot.ended = false;
                }
            }
        }
        Ok(self.observations(py))
    }

    /// One step of every env with `actions`, an `(N, action_dim)` float array (`(N,)` for a
    /// one-component action; C-contiguous float32 is taken without a copy). Returns `(obs,
    /// reward, terminated, truncated, info)`: obs `(N, 4)` float32, reward float64,
    /// terminated and truncated bool, and `info` a dict of `(N,)` arrays, `in_contact`
    /// (bool), `turn_rad` (float32), `target_reached` (int64, −1 when none), each with its
    /// Gymnasium mask `_in_contact`, … (False where the env has no info this step: a
    /// `next_step` autoreset step, or under `same_step` an env that ended, whose info is in
    /// `final_info`, its last observation in `final_obs`, an object array, with the masks
    /// `_final_info`, `_final_obs`). Bad actions raise ValueError and step no env.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        self.idle()?;
        self.take_actions(actions)?;
        let pool = &mut self.pool;
        py.detach(|| pool.step_here())
            .map_err(|e| PyRuntimeError::new_err(format!("worker thread: {e}")))?;
        self.outputs(py)
    }

    /// Start a step with `actions` (as `step`) and return at once: the worlds step on the
    /// worker threads while the caller goes on; `step_wait()` gives the result. Until then
    /// every other call but `step_wait` raises RuntimeError.
    fn step_async(&mut self, py: Python<'_>, actions: &Bound<'_, PyAny>) -> PyResult<()> {
        self.idle()?;
        self.take_actions(actions)?;
        let pool = &mut self.pool;
        py.detach(|| pool.start())
            .map_err(|e| PyRuntimeError::new_err(format!("worker thread: {e}")))?;
        self.pending = true;
        Ok(())
    }

    /// Wait for the step `step_async` started (with the GIL released) and return its
    /// result, as `step` does.
    fn step_wait<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        if !self.pending {
            return Err(PyRuntimeError::new_err("step_wait() without step_async()"));
        }
        let pool = &self.pool;
        py.detach(|| pool.wait());
        self.pending = false;
        self.outputs(py)
    }

    /// Whether a `step_async` waits for its `step_wait`.
    #[getter]
    fn pending(&self) -> bool {
        self.pending
    }

    /// Env `i`'s world as a dict of its live state: pose, tick, collisions, targets found,
    /// the episode's steps (an empty dict before its first reset).
    fn state<'py>(&self, py: Python<'py>, i: usize) -> PyResult<Bound<'py, PyDict>> {
        self.idle()?;
        let d = PyDict::new(py);
        let (chunk, j) = self.slot(i)?;
        if let Some(e) = &chunk.slots[j].episode {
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
        self.idle()?;
        let (mut chunk, j) = self.slot(i)?;
        let Some(e) = chunk.slots[j].episode.as_mut() else {
            return Err(PyRuntimeError::new_err(format!(
                "env {i}: call reset() before skip_target()"
            )));
        };
        e.steps = 0;
        Ok(e.world.skip_target())
    }

    /// Env `i`'s RGB image `(height, width, 3)` uint8, as the single env's `render()`.
    fn render<'py>(&self, py: Python<'py>, i: usize) -> PyResult<Bound<'py, PyAny>> {
        self.idle()?;
        let (chunk, j) = self.slot(i)?;
        let slot = &chunk.slots[j];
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
