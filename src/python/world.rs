//! `spark_rover._native.World`: the arena world.

use numpy::PyArray1;
use pyo3::prelude::*;

use crate::sim::{Command, World as SimWorld, WorldParams};

use super::convert::{arena_err, inputs_f32, load_arena, serialize, to_py, with_overrides};
use super::raster::Raster;

/// The arena world ([`crate::sim::World`]): `World(arena_file, seed=1, params=None)`, params a
/// dict of [`WorldParams`] fields to change (e.g. `{"contact": "slide"}`).
#[pyclass(module = "spark_rover._native")]
pub struct World {
    world: SimWorld,
}

#[pymethods]
impl World {
    #[new]
    #[pyo3(signature = (arena, seed = 1, params = None))]
    fn new(arena: &str, seed: u64, params: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let params: WorldParams = with_overrides("world params", params)?;
        let arena = load_arena(arena)?;
        let world = SimWorld::with_params(&arena, params, seed).map_err(arena_err)?;
        Ok(Self { world })
    }

    /// The current observation as a dict (the fields of `Observation`).
    fn observation<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &serialize(self.world.observation())?)
    }

    /// The SPARK inputs (front, left, right, phase) scaled to [−1, 1], float32.
    fn spark_inputs<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f32>> {
        PyArray1::from_slice(py, &inputs_f32(self.world.observation()))
    }

    /// The command the world would execute: `(turn_rad, step_px)` clamped, non-finite → 0.
    fn clamp_command(&self, turn_rad: f32, step_px: f32) -> (f32, f32) {
        let c = self.world.clamp_command(&Command { turn_rad, step_px });
        (c.turn_rad, c.step_px)
    }

    /// Execute one action (turn, then step); returns the outcome as a dict.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        turn_rad: f32,
        step_px: f32,
    ) -> PyResult<Bound<'py, PyAny>> {
        let out = self.world.step(&Command { turn_rad, step_px });
        to_py(py, &serialize(&out)?)
    }

    /// The rover's pose `(x_px, y_px, heading_rad)`.
    fn pose(&self) -> (f32, f32, f32) {
        let p = self.world.pose();
        (p.x_px, p.y_px, p.heading_rad)
    }

    /// The targets' live state, a list of dicts.
    fn targets<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &serialize(self.world.targets())?)
    }

    /// Give up the active target of a numbered sequence; whether the rule allowed it.
    fn skip_target(&mut self) -> bool {
        self.world.skip_target()
    }

    /// The world's parameters as a dict.
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &serialize(self.world.params())?)
    }

    /// The arena as a dict.
    fn arena<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &serialize(self.world.arena())?)
    }

    #[getter]
    fn tick(&self) -> u64 {
        self.world.tick()
    }
    #[getter]
    fn collisions_total(&self) -> u64 {
        self.world.collisions_total()
    }
    #[getter]
    fn targets_found(&self) -> u64 {
        self.world.targets_found()
    }

    /// An RGB image of the arena and rover, `(height, width, 3)` uint8, 1 px per arena px,
    /// y up.
    fn render<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        Raster::new(self.world.arena()).draw(py, &self.world)
    }
}
