//! The module's functions: settle, pattern codes, the reward, the experiments, episodes.

use std::path::PathBuf;

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::cnn::{RdCnn, RdCnnParams};
use crate::control::SparkController;
use crate::perception::{reward_spark, SparkRewardGains};
use crate::sim::{Arena, World as SimWorld};

use super::convert::{arena_err, load_arena, py_err, serialize, to_py};

/// Settle the RD-CNN from first-layer initial states `x1` (row-major, rows × cols) and
/// second-layer `x2` (zeros when omitted); returns a dict with the pattern's `code` (7.6), the
/// first-layer outputs `y1`, the final states `x1`, `x2`, whether every cell `saturated`,
/// whether it `converged`, the simulated `time` and integration `steps`.
#[pyfunction]
#[pyo3(signature = (x1, x2 = None, gamma = 20.0, rows = 4, cols = 4))]
pub(super) fn settle<'py>(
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
pub(super) fn pattern_code(y1: Vec<f64>, rows: usize, cols: usize) -> PyResult<u64> {
    if rows == 0 || cols == 0 || rows * cols != y1.len() || rows * cols > 64 {
        return Err(PyValueError::new_err(format!(
            "y1 has {} values, not rows × cols = {rows} × {cols} (≤ 64 cells)",
            y1.len()
        )));
    }
    Ok(crate::cnn::Pattern::from_outputs(&y1, rows, cols).code)
}

/// The SPARK cell map (§7.3.2, §7.6): 16 first-layer initial states from `[front, left, right,
/// phase]`.
#[pyfunction]
pub(super) fn spark_cell_map(sn: [f64; 4]) -> Vec<f64> {
    SparkController::cell_map(sn).to_vec()
}

/// The SPARK reward RF (7.17) with the default gains.
#[pyfunction]
pub(super) fn reward_rf(
    previous_turn_rad: f64,
    front: f64,
    left: f64,
    right: f64,
    phase: f64,
) -> f64 {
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
pub(super) fn parse_args<A: clap::Args + clap::FromArgMatches>(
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
pub(super) fn experiment_spark_json(py: Python<'_>, argv: Vec<String>) -> PyResult<String> {
    let mut args: crate::cli::experiment::SparkArgs = parse_args("spark", argv)?;
    args.json = true;
    py.detach(|| crate::cli::experiment::spark::execute(args).and_then(|o| o.json_text()))
        .map_err(py_err)
}

/// `spark-rover experiment representation ARGV…`, as [`experiment_spark_json`].
#[pyfunction]
pub(super) fn experiment_representation_json(
    py: Python<'_>,
    argv: Vec<String>,
) -> PyResult<String> {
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
#[pyo3(signature = (arena, controller = "basic", seed = 1, ticks = None, targets = None))]
pub(super) fn run_episode<'py>(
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
pub(super) fn arena_dict<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyAny>> {
    let arena = Arena::load(&path).map_err(arena_err)?;
    to_py(py, &serialize(&arena)?)
}
