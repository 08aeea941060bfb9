//! # spark-rover
//!
//! A reference implementation of *action-oriented perception with Turing patterns*, after
//! Arena, Lombardo and Patanè, "Complex systems and perception" (chapter 7).
//!
//! - [`cnn`]: the two-layer Reaction-Diffusion Cellular Nonlinear Network (§7.2, Appendix I):
//!   settling to a Turing pattern, pattern codes (7.6), and the linear Turing analysis
//!   (conditions 7.4, spatial eigenvalues 7.30, dispersion 7.35/7.38).
//! - [`perception`]: sensing neurons, pattern vector, action network, rewards (§7.3, App. II).
//! - [`sim`]: the Rapier2d arena world, the wheeled rover and its sensors (§7.4, §7.7).
//! - [`behaviour`]: the SPARK basic behaviours (§7.6.1).
//! - [`control`]: the per-tick [`control::Controller`] plugin and the controllers.
//! - [`experiment`]: the chapter's protocols and multi-seed statistics.
//! - [`cli`]: the `spark-rover` command line.
//!
//! The RD-CNN is pure maths with no physics or I/O; the world never knows which controller
//! drives it; observers only read.

// `!(x > 0.0)` is how the validators reject NaN along with non-positive values.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod behaviour;
pub mod cli;
pub mod cnn;
pub mod control;
pub mod error;
pub mod experiment;
pub mod input;
pub mod interrupt;
pub mod output;
pub mod perception;
pub mod plot;
pub mod record;
pub mod rng;
pub mod ronfile;
pub mod sim;

#[cfg(feature = "python")]
pub mod python;

pub use error::Error;

/// The types one episode needs, for `use spark_rover::prelude::*`:
///
/// ```
/// use spark_rover::prelude::*;
///
/// let arena = Arena::load(concat!(env!("CARGO_MANIFEST_DIR"), "/arenas/spark-learning.ron"))?;
/// let mut world = World::new(&arena, 1)?;
/// let mut controller = controller_by_name("basic", 1)?;
/// let summary = Episode::run(&mut world, &mut *controller, EpisodeLimits::targets(2), &mut ())?;
/// assert_eq!(summary.targets_found, 2);
///
/// // The RD-CNN alone: settle from initial conditions to a Turing pattern.
/// let params = RdCnnParams::default();
/// let x1: Vec<f64> = (0..params.cells()).map(|i| if i % 3 == 0 { 0.5 } else { -0.5 }).collect();
/// let settled = RdCnn::new(params)?.settle(&x1, &vec![0.0; x1.len()])?;
/// assert!(settled.converged);
/// let _code: &Pattern = &settled.pattern;
/// # Ok::<(), Error>(())
/// ```
pub mod prelude {
    pub use crate::cnn::{Pattern, RdCnn, RdCnnParams};
    pub use crate::control::{
        controller_by_name, Controller, Episode, EpisodeLimits, EpisodeObserver, EpisodeSummary,
        TickLoop, TickRecord,
    };
    pub use crate::error::{Error, Result};
    pub use crate::sim::{Arena, Command, Observation, StepOutcome, World, WorldParams};
}
