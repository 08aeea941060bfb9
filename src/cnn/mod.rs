//! The two-layer Reaction-Diffusion Cellular Nonlinear Network (§7.2, Appendix I): pure maths,
//! no physics or I/O.
//!
//! - [`RdCnnParams`]: µ, ε, s, d, γ, grid, tolerance, time cap (7.1–7.3).
//! - [`RdCnn::settle`]: initial conditions → steady state and its [`Pattern`] code (7.6).
//! - [`turing`]: the conditions (7.4), spatial (7.30) and temporal (7.35) eigenvalues, the
//!   dispersion curve (7.38), the unstable modes.
//! - [`trials`]: the chapter's pattern statistics (Table 7.1, Figs. 7.6 and 7.8).

mod laplacian;
mod params;
mod pattern;
mod settle;
pub mod trials;
pub mod turing;

pub use laplacian::Laplacian;
pub use params::{RdCnnParams, GAMMA_PATTERNS, GAMMA_ROBOT, MAX_CELLS, MAX_TIME_CAP_STEPS};
pub use pattern::Pattern;
pub use settle::{
    output, Kernel, KernelPath, RdCnn, Settled, KERNEL_ENV, MAX_INITIAL_STATE, MAX_SETTLE_ATTEMPTS,
};
pub use turing::{Spectrum, TuringConditions};
