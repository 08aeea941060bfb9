//! Settling the RD-CNN (7.1) from initial conditions to its steady state (§7.2).
//!
//! The diffusion term is stiff (D2 = 60 at γ = 5, eigenvalues of D2·∇² down to ≈ −410), so a
//! plain explicit Euler needs dt ≈ 0.004 and thousands of steps. [`RdCnn::settle`] instead:
//!
//! 1. steps a second-order exponential integrator (ETD2RK, Cox & Matthews 2002): per layer the
//!    linear part `L = −I + D·∇²` is integrated exactly with precomputed matrices `e^{hL}`,
//!    `φ1(hL)` and `φ2(hL)` (from the eigen-decomposition of ∇²), the reaction
//!    `(1+µ±ε)·y ∓ s·y` to second order. The gap between its first (ETD1) and second stage is
//!    the local error estimate: a step above [`RdCnnParams::step_tolerance`] is rejected and
//!    halved, one below a quarter of it doubles the next, on a ladder dt, 2dt, … dt_max;
//! 2. as soon as the state lies in the region where every first-layer cell is saturated and every
//!    second-layer cell is linear, the system there is linear, and its unique equilibrium is
//!    `x2* = −s((µ−ε)I + D2∇²)⁻¹·y1`, `x1* = (I − D1∇²)⁻¹((1+µ+ε)·y1 − s·x2*)` (two
//!    precomputed matrix–vector products). If that equilibrium lies inside the same region and
//!    the current state is close enough that the flow provably cannot leave the region before
//!    reaching it (a bound on the linear flow there, see `snap_gain`), the settle jumps there.
//!    The result is an exact steady state (ẋ = 0 up to rounding), checked against the tolerance.
//!
//! Anything else (slow, non-saturated steady states) is integrated until max |ẋ| < tolerance or
//! the time cap. The loop itself is bounded in work: it stops, not converged, after
//! [`MAX_SETTLE_ATTEMPTS`] step attempts, a cap that valid parameters never reach before the
//! time cap (so it changes no result), but that holds whatever the arithmetic does.
//! [`RdCnn::settle_euler`] is the plain explicit-Euler reference, bounded the same way.
//!
//! The hot loop is single precision, its matrix–vector products fused multiply-adds in a fixed
//! order (see `acc4`). A 4 × 4 grid runs, by CPU, a hand-written AVX-512 kernel (each layer one
//! register, `settle/avx512.rs`), a hand-written AVX2 + FMA kernel (each layer two registers,
//! `settle/avx2.rs`), or the portable loop as is; other grids the portable loop compiled for
//! AVX2 + FMA, or as is. All give bit-identical results, and a test checks it;
//! [`KERNEL_ENV`] or [`RdCnn::with_kernel`] force a path.

mod arith;
#[cfg(target_arch = "x86_64")]
mod avx2;
#[cfg(target_arch = "x86_64")]
mod avx512;
mod build;
mod etd;
mod integrator;
mod kernel;
#[cfg(target_arch = "x86_64")]
mod packed;
mod snap;

pub use kernel::{Kernel, KernelPath, KERNEL_ENV};

use super::laplacian::Laplacian;
use super::params::{RdCnnParams, MAX_CELLS};
use super::pattern::Pattern;
use etd::EtdMatrices;

/// The settle's work cap: step attempts (accepted or rejected) after which it stops, not
/// converged. Valid parameters keep time_cap / dt ≤
/// [`MAX_TIME_CAP_STEPS`](super::params::MAX_TIME_CAP_STEPS) = 2^18; every
/// accepted step advances time by at least dt, and every rejection undoes one doubling of the
/// step (at most one per accepted step), so the time cap stops a settle after at most
/// 2·(2^18 + 1) + 1 attempts, below this cap: it never changes a result, it bounds the loop.
pub const MAX_SETTLE_ATTEMPTS: u32 = 1 << 20;

/// The explicit-Euler reference's work cap: steps after which it stops, not converged (the
/// Table 7.1 comparison at dt = 0.004 takes at most 125 000).
pub const MAX_EULER_STEPS: u32 = 1 << 24;

/// The largest magnitude of an initial state: far beyond any sensing level or Table 7.1
/// trial, far below where single precision overflows.
pub const MAX_INITIAL_STATE: f64 = 1e6;

/// See [`RdCnn::max_level`]: the time after which the step ladder loses a rung, in time units.
pub const LATE_SETTLE_TIME: f64 = 40.0;

/// The piecewise-linear output y = ½(|x+1| − |x−1|) of (7.1).
#[inline(always)]
pub fn output(x: f64) -> f64 {
    x.clamp(-1.0, 1.0)
}

/// A settled RD-CNN: the steady state and how it was reached.
#[derive(Debug, Clone)]
pub struct Settled {
    n: usize,
    x1: [f64; MAX_CELLS],
    x2: [f64; MAX_CELLS],
    /// The pattern code (7.6) of the first layer's output.
    pub pattern: Pattern,
    /// Every first-layer cell saturated (|y1| = 1).
    pub saturated: bool,
    /// Simulated time (units of 7.1) to the steady state.
    pub time: f64,
    /// Integration steps taken.
    pub steps: u32,
    /// max |ẋ| < tolerance was reached before the time cap.
    pub converged: bool,
}

impl Settled {
    /// First-layer state x1, row-major.
    pub fn x1(&self) -> &[f64] {
        &self.x1[..self.n]
    }
    /// Second-layer state x2, row-major.
    pub fn x2(&self) -> &[f64] {
        &self.x2[..self.n]
    }
    /// First-layer output y1, row-major.
    pub fn y1(&self) -> Vec<f64> {
        self.x1().iter().map(|&x| output(x)).collect()
    }
}

/// An RD-CNN ready to settle: the parameters and the matrices precomputed from them.
#[derive(Debug, Clone)]
pub struct RdCnn {
    params: RdCnnParams,
    n: usize,
    lap: Laplacian,
    /// The ladder of integrator steps h: dt, 2·dt, 4·dt, … up to dt_max.
    steps_h: Vec<f64>,
    /// Per rung of the ladder and per layer: e^{hL}, φ1 = L⁻¹(e^{hL} − I) and
    /// φ2 = L⁻²(e^{hL} − I − hL)/h for L = −I + D·∇², column-major.
    step1: Vec<EtdMatrices>,
    /// The same for the second layer.
    step2: Vec<EtdMatrices>,
    /// The settle loop this CPU runs, chosen once in [`RdCnn::new`] / [`RdCnn::with_kernel`].
    kernel: Kernel,
    /// Both layers' matrices per rung, aligned for the AVX-512 kernel (4 × 4 grids only).
    #[cfg(target_arch = "x86_64")]
    packed16: Vec<Box<packed::Packed16>>,
    /// x1* = eq1·y1 in the region "layer 1 saturated, layer 2 linear", column-major.
    eq1: Vec<f64>,
    /// x2* = eq2·y1 in that region, column-major.
    eq2: Vec<f64>,
    /// Bound on how far a second-layer error can push the first layer in that region (∞-norm):
    /// s·max_t (e^{−t} − e^{(µ−ε)t})/(−1−(µ−ε)). Infinite where the bound does not hold
    /// (µ − ε ≥ 0): then the settle never jumps.
    snap_gain: f64,
}

#[cfg(test)]
mod tests;
