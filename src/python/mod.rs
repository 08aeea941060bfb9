//! The `spark_rover` Python extension module (cargo feature `python`, built by maturin; see
//! docs/python.md). The Python package `spark_rover` (python/spark_rover/) re-exports it as
//! `spark_rover._native` and adds the Gymnasium environments (`spark_rover.gym`).
//!
//! Everything here calls the library: [`World`] is [`crate::sim::World`], [`SparkEnvCore`]
//! turns an action into a command with the SPARK basic behaviours
//! ([`crate::behaviour::SparkBehaviours`]) as the SPARK controller does, and rewards with
//! (7.17) ([`crate::perception::reward_spark`]); the experiments are the CLI's
//! ([`crate::cli::experiment::spark::execute`]), parsed by the same clap arguments. A user's
//! error is a Python exception (`ValueError` for bad input, `RuntimeError` for a failure while
//! working), never a panic.

use std::path::PathBuf;

use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray1};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use rapier2d::math::{Pose, Vector};
use rapier2d::parry::shape::SharedShape;
use serde_json::Value;

use crate::behaviour::{BehaviourParams, Modulation, SparkBehaviours};
use crate::cnn::{RdCnn, RdCnnParams};
use crate::control::SparkController;
use crate::perception::{reward_spark, SparkRewardGains};
use crate::sim::{Arena, ArenaError, Command, Observation, World as SimWorld, WorldParams};

/// A crate error as a Python exception: bad input (exit code 2) is a `ValueError`, anything
/// else a `RuntimeError`.
fn py_err(e: crate::Error) -> PyErr {
    if e.exit_code() == 2 {
        PyValueError::new_err(e.to_string())
    } else {
        PyRuntimeError::new_err(e.to_string())
    }
}

fn arena_err(e: ArenaError) -> PyErr {
    py_err(crate::Error::Arena(e))
}

/// A JSON value as the Python object `json.loads` would give.
fn to_py<'py>(py: Python<'py>, v: &Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => b.into_pyobject(py)?.to_owned().into_any(),
        Value::Number(n) => match (n.as_u64(), n.as_i64(), n.as_f64()) {
            (Some(u), _, _) => u.into_pyobject(py)?.into_any(),
            (_, Some(i), _) => i.into_pyobject(py)?.into_any(),
            (_, _, Some(f)) => f.into_pyobject(py)?.into_any(),
            _ => py.None().into_bound(py),
        },
        Value::String(s) => s.into_pyobject(py)?.into_any(),
        Value::Array(a) => {
            let list = PyList::empty(py);
            for x in a {
                list.append(to_py(py, x)?)?;
            }
            list.into_any()
        }
        Value::Object(m) => {
            let d = PyDict::new(py);
            for (k, x) in m {
                d.set_item(k, to_py(py, x)?)?;
            }
            d.into_any()
        }
    })
}

fn serialize<T: serde::Serialize + ?Sized>(v: &T) -> PyResult<Value> {
    serde_json::to_value(v).map_err(|e| PyRuntimeError::new_err(e.to_string()))
}

/// `T`'s defaults with the keys of the dict `overrides` replaced (through Python's
/// `json.dumps`); an unknown key or a wrong type is a `ValueError`.
fn with_overrides<T>(what: &str, overrides: Option<&Bound<'_, PyAny>>) -> PyResult<T>
where
    T: Default + serde::Serialize + serde::de::DeserializeOwned,
{
    let mut value = serialize(&T::default())?;
    if let Some(obj) = overrides {
        let text: String = obj
            .py()
            .import("json")?
            .call_method1("dumps", (obj,))
            .map_err(|e| PyValueError::new_err(format!("{what}: {e}")))?
            .extract()?;
        let given: Value = serde_json::from_str(&text)
            .map_err(|e| PyValueError::new_err(format!("{what}: {e}")))?;
        let Value::Object(given) = given else {
            return Err(PyValueError::new_err(format!("{what} must be a dict")));
        };
        let Value::Object(map) = &mut value else {
            return Err(PyRuntimeError::new_err(format!("{what}: not an object")));
        };
        for (k, v) in given {
            if !map.contains_key(&k) {
                let known: Vec<&String> = map.keys().collect();
                return Err(PyValueError::new_err(format!(
                    "{what}: unknown key {k:?} (known: {known:?})"
                )));
            }
            map.insert(k, v);
        }
    }
    serde_json::from_value(value).map_err(|e| PyValueError::new_err(format!("{what}: {e}")))
}

fn load_arena(path: &str) -> PyResult<Arena> {
    Arena::load(path).map_err(arena_err)
}

/// The SPARK inputs (front, left, right, phase), each scaled to [−1, 1], as the SPARK
/// controller reads them ([`SparkController::inputs`]).
fn inputs_f32(obs: &Observation) -> [f32; 4] {
    SparkController::inputs(obs).map(|v| v as f32)
}

/// The arena world ([`crate::sim::World`]): `World(arena_file, seed=0, params=None)`, params a
/// dict of [`WorldParams`] fields to change (e.g. `{"contact": "slide"}`).
#[pyclass(module = "spark_rover._native")]
pub struct World {
    world: SimWorld,
}

#[pymethods]
impl World {
    #[new]
    #[pyo3(signature = (arena, seed = 0, params = None))]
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

/// A tiny rasteriser of an arena: the solid shapes drawn once, the targets and the rover per
/// frame.
struct Raster {
    width: usize,
    height: usize,
    margin: f32,
    background: Vec<u8>,
}

impl Raster {
    fn new(arena: &Arena) -> Self {
        let margin = arena.border_thickness_px.max(0.0).ceil();
        let w = (arena.size_px.0 + 2.0 * margin).clamp(1.0, 4096.0) as usize;
        let h = (arena.size_px.1 + 2.0 * margin).clamp(1.0, 4096.0) as usize;
        let shapes: Vec<(Pose, SharedShape, u32)> = arena.solid_shapes_with_attributes();
        let mut background = vec![255u8; w * h * 3];
        for row in 0..h {
            for col in 0..w {
                let p = Self::centre(margin, h, row, col);
                if shapes.iter().any(|(pose, s, _)| s.contains_point(pose, p)) {
                    let i = (row * w + col) * 3;
                    background[i..i + 3].copy_from_slice(&[90, 90, 90]);
                }
            }
        }
        Self {
            width: w,
            height: h,
            margin,
            background,
        }
    }

    /// The arena point at the centre of pixel (row, col); row 0 is the top (largest y).
    fn centre(margin: f32, h: usize, row: usize, col: usize) -> Vector {
        Vector::new(
            col as f32 + 0.5 - margin,
            (h - 1 - row) as f32 + 0.5 - margin,
        )
    }

    fn disc(&self, img: &mut [u8], c: (f32, f32), r: f32, rgb: [u8; 3]) {
        let (w, h, m) = (self.width, self.height, self.margin);
        let col0 = ((c.0 - r + m).floor().max(0.0) as usize).min(w);
        let col1 = ((c.0 + r + m).ceil().max(0.0) as usize).min(w);
        let row_of = |y: f32| (h as f32 - 1.0 - (y + m)).max(0.0);
        let row0 = (row_of(c.1 + r).floor() as usize).min(h);
        let row1 = ((row_of(c.1 - r).ceil() as usize) + 1).min(h);
        for row in row0..row1 {
            for col in col0..col1 {
                let p = Self::centre(m, h, row, col);
                if (p.x - c.0).powi(2) + (p.y - c.1).powi(2) <= r * r {
                    let i = (row * w + col) * 3;
                    img[i..i + 3].copy_from_slice(&rgb);
                }
            }
        }
    }

    fn draw<'py>(&self, py: Python<'py>, world: &SimWorld) -> PyResult<Bound<'py, PyAny>> {
        let mut img = self.background.clone();
        for t in world.targets() {
            let rgb = if t.enabled {
                [40, 170, 60]
            } else {
                [190, 220, 190]
            };
            self.disc(&mut img, t.position_px, t.reach_radius_px.max(2.0), rgb);
        }
        let pose = world.pose();
        let r = world.arena().rover.radius_px.max(1.5);
        self.disc(&mut img, (pose.x_px, pose.y_px), r, [30, 80, 200]);
        let (s, c) = pose.heading_rad.sin_cos();
        let nose = (pose.x_px + c * r * 0.7, pose.y_px + s * r * 0.7);
        self.disc(&mut img, nose, (r * 0.35).max(1.0), [230, 60, 40]);
        let arr = PyArray1::from_vec(py, img);
        Ok(arr.reshape([self.height, self.width, 3])?.into_any())
    }
}

/// Settle the RD-CNN from first-layer initial states `x1` (row-major, rows × cols) and
/// second-layer `x2` (zeros when omitted); returns a dict with the pattern's `code` (7.6), the
/// first-layer outputs `y1`, the final states `x1`, `x2`, whether every cell `saturated`,
/// whether it `converged`, the simulated `time` and integration `steps`.
#[pyfunction]
#[pyo3(signature = (x1, x2 = None, gamma = 20.0, rows = 4, cols = 4))]
fn settle<'py>(
    py: Python<'py>,
    x1: Vec<f64>,
    x2: Option<Vec<f64>>,
    gamma: f64,
    rows: usize,
    cols: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let params = RdCnnParams {
        rows,
        cols,
        ..RdCnnParams::with_gamma(gamma)
    };
    let cnn = RdCnn::new(params).map_err(py_err)?;
    let x2 = x2.unwrap_or_else(|| vec![0.0; cnn.cells()]);
    let settled = py.detach(|| cnn.settle(&x1, &x2)).map_err(py_err)?;
    let d = PyDict::new(py);
    d.set_item("code", settled.pattern.code)?;
    d.set_item("y1", settled.y1())?;
    d.set_item("x1", settled.x1().to_vec())?;
    d.set_item("x2", settled.x2().to_vec())?;
    d.set_item("saturated", settled.saturated)?;
    d.set_item("converged", settled.converged)?;
    d.set_item("time", settled.time)?;
    d.set_item("steps", settled.steps)?;
    Ok(d)
}

/// The pattern code (7.6) of first-layer outputs `y1` (row-major rows × cols; bit c set where
/// y1[c] > 0).
#[pyfunction]
#[pyo3(signature = (y1, rows = 4, cols = 4))]
fn pattern_code(y1: Vec<f64>, rows: usize, cols: usize) -> PyResult<u64> {
    if rows == 0 || cols == 0 || rows * cols != y1.len() || rows * cols > 64 {
        return Err(PyValueError::new_err(format!(
            "y1 has {} values, not rows × cols = {rows} × {cols} (≤ 64 cells)",
            y1.len()
        )));
    }
    Ok(crate::cnn::Pattern::from_outputs(&y1, rows, cols).code)
}

/// The SPARK cell map (SPEC §2): 16 first-layer initial states from `[front, left, right,
/// phase]`.
#[pyfunction]
fn spark_cell_map(sn: [f64; 4]) -> Vec<f64> {
    SparkController::cell_map(sn).to_vec()
}

/// The SPARK reward RF (7.17) with the default gains.
#[pyfunction]
fn reward_rf(previous_turn_rad: f64, front: f64, left: f64, right: f64, phase: f64) -> f64 {
    reward_spark(
        previous_turn_rad,
        front,
        left,
        right,
        phase,
        &SparkRewardGains::default(),
    )
}

/// Parse `argv` (without the program name) as the CLI parses the experiment's arguments.
fn parse_args<A: clap::Args + clap::FromArgMatches>(
    name: &'static str,
    argv: Vec<String>,
) -> PyResult<A> {
    let cmd = A::augment_args(clap::Command::new(name).no_binary_name(true));
    let matches = cmd
        .try_get_matches_from(argv)
        .map_err(|e| PyValueError::new_err(e.render().to_string()))?;
    A::from_arg_matches(&matches).map_err(|e| PyValueError::new_err(e.render().to_string()))
}

/// `spark-rover experiment spark ARGV…`: the report as its `--json` prints it, as a JSON
/// text (the Python wrapper `spark_rover.experiment_spark` builds ARGV from keywords and
/// parses the text).
#[pyfunction]
fn experiment_spark_json(py: Python<'_>, argv: Vec<String>) -> PyResult<String> {
    let mut args: crate::cli::experiment::SparkArgs = parse_args("spark", argv)?;
    args.json = true;
    py.detach(|| crate::cli::experiment::spark::execute(args).and_then(|o| o.json_text()))
        .map_err(py_err)
}

/// `spark-rover experiment representation ARGV…`, as [`experiment_spark_json`].
#[pyfunction]
fn experiment_representation_json(py: Python<'_>, argv: Vec<String>) -> PyResult<String> {
    let mut args: crate::cli::experiment::RepresentationArgs = parse_args("representation", argv)?;
    if args.print_params {
        return Err(PyValueError::new_err(
            "print_params is the CLI's; it runs nothing",
        ));
    }
    args.json = true;
    py.detach(|| crate::cli::experiment::representation::execute(args).and_then(|o| o.json_text()))
        .map_err(py_err)
}

/// One headless episode, as `spark-rover run --arena ARENA --controller NAME --seed S`
/// (`--ticks N` or `--targets K`; neither: 10 000 ticks; a fresh, learning brain for
/// `representation` and `spark`); returns the episode's summary as a dict (ticks,
/// targets_found, collisions, actions_per_target, collisions_per_target, per_target, …).
#[pyfunction]
#[pyo3(signature = (arena, controller = "basic", seed = 0, ticks = None, targets = None))]
fn run_episode<'py>(
    py: Python<'py>,
    arena: &str,
    controller: &str,
    seed: u64,
    ticks: Option<u64>,
    targets: Option<u64>,
) -> PyResult<Bound<'py, PyAny>> {
    use crate::control::{controller_by_name, Episode, EpisodeLimits};
    let limits = match (ticks, targets) {
        (Some(_), Some(_)) => {
            return Err(PyValueError::new_err("give ticks or targets, not both"));
        }
        (Some(0), _) => return Err(PyValueError::new_err("ticks must be ≥ 1")),
        (_, Some(0)) => return Err(PyValueError::new_err("targets must be ≥ 1")),
        (Some(n), None) => EpisodeLimits::ticks(n),
        (None, Some(k)) => EpisodeLimits::targets(k),
        (None, None) => EpisodeLimits::ticks(10_000),
    };
    let arena = load_arena(arena)?;
    let mut world = SimWorld::new(&arena, seed).map_err(arena_err)?;
    let summary = py
        .detach(|| {
            let mut c = controller_by_name(controller, seed)?;
            Episode::run(&mut world, c.as_mut(), limits, &mut ())
        })
        .map_err(py_err)?;
    to_py(py, &serialize(&summary)?)
}

/// An arena file as a dict (the shipped `arenas/NAME.ron` load from any folder).
#[pyfunction]
fn arena_dict<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyAny>> {
    let arena = Arena::load(&path).map_err(arena_err)?;
    to_py(py, &serialize(&arena)?)
}

/// The native part of the `spark_rover` package.
#[pymodule]
#[pyo3(name = "_native")]
fn native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<World>()?;
    m.add_class::<SparkEnvCore>()?;
    m.add_function(wrap_pyfunction!(settle, m)?)?;
    m.add_function(wrap_pyfunction!(pattern_code, m)?)?;
    m.add_function(wrap_pyfunction!(spark_cell_map, m)?)?;
    m.add_function(wrap_pyfunction!(reward_rf, m)?)?;
    m.add_function(wrap_pyfunction!(experiment_spark_json, m)?)?;
    m.add_function(wrap_pyfunction!(experiment_representation_json, m)?)?;
    m.add_function(wrap_pyfunction!(arena_dict, m)?)?;
    m.add_function(wrap_pyfunction!(run_episode, m)?)?;
    Ok(())
}
