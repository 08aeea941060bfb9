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

mod convert;
mod env;
mod episode;
mod functions;
mod raster;
mod vector;
mod world;

use pyo3::prelude::*;

use env::SparkEnvCore;
use vector::SparkVecCore;
use world::World;

/// The native part of the `spark_rover` package.
#[pymodule]
#[pyo3(name = "_native")]
fn native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<World>()?;
    m.add_class::<SparkEnvCore>()?;
    m.add_class::<SparkVecCore>()?;
    m.add_function(wrap_pyfunction!(functions::settle, m)?)?;
    m.add_function(wrap_pyfunction!(functions::pattern_code, m)?)?;
    m.add_function(wrap_pyfunction!(functions::spark_cell_map, m)?)?;
    m.add_function(wrap_pyfunction!(functions::reward_rf, m)?)?;
    m.add_function(wrap_pyfunction!(functions::experiment_spark_json, m)?)?;
    m.add_function(wrap_pyfunction!(
        functions::experiment_representation_json,
        m
    )?)?;
    m.add_function(wrap_pyfunction!(functions::arena_dict, m)?)?;
    m.add_function(wrap_pyfunction!(functions::run_episode, m)?)?;
    Ok(())
}
