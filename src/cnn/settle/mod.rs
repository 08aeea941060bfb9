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

use nalgebra::DMatrix;

use super::laplacian::Laplacian;
use super::params::{RdCnnParams, MAX_CELLS};
use super::pattern::Pattern;
use crate::error::{Error, Result};

#[cfg(target_arch = "x86_64")]
mod avx2;
#[cfg(target_arch = "x86_64")]
mod avx512;
mod etd;
mod snap;

use etd::{to_col_major, EtdMatrices};
use snap::{snap_gain, Snap};

/// The settle loops, by CPU and grid; all give bit-identical results (a test checks it).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kernel {
    /// 4 × 4 grid, the hand-written AVX-512 kernel (AVX-512F and DQ).
    #[cfg(target_arch = "x86_64")]
    Avx512x16,
    /// 4 × 4 grid, the hand-written AVX2 + FMA kernel (`settle/avx2.rs`: each layer two
    /// 8-lane registers).
    #[cfg(target_arch = "x86_64")]
    Avx2x16,
    /// Any grid, the portable loop compiled for AVX2 and FMA.
    #[cfg(target_arch = "x86_64")]
    Avx2Any,
    /// 4 × 4 grid, the portable loop.
    Portable16,
    /// Any grid, the portable loop.
    PortableAny,
}

/// The name of the environment variable that forces the settle's path for every [`RdCnn::new`]
/// of the process (read once): `portable`, `avx2` or `avx512`. Unset or empty: the CPU's
/// fastest path. A value that is not one of these, or a path this CPU cannot run, makes
/// [`RdCnn::new`] return [`Error::InvalidParam`] naming the variable (never a silent fallback).
pub const KERNEL_ENV: &str = "SPARK_ROVER_KERNEL";

/// A settle path to force, by instruction set ([`RdCnn::with_kernel`], [`KERNEL_ENV`]).
///
/// The hand-written AVX-512 kernel covers 4 × 4 grids only: [`KernelPath::Avx512`] runs it there
/// and, on other grids, the AVX2 + FMA loop (the fastest loop for them on an AVX-512 CPU).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum KernelPath {
    /// The portable loop, compiled for the build's baseline target (no runtime features).
    Portable,
    /// The portable loop compiled for AVX2 and FMA (x86-64 CPUs with both).
    Avx2,
    /// The hand-written AVX-512 kernel (x86-64 CPUs with AVX-512F and DQ).
    Avx512,
}

impl KernelPath {
    /// Every path, portable first.
    pub const ALL: [KernelPath; 3] = [KernelPath::Portable, KernelPath::Avx2, KernelPath::Avx512];

    /// The name [`KERNEL_ENV`] takes: `portable`, `avx2`, `avx512`.
    pub fn name(self) -> &'static str {
        match self {
            KernelPath::Portable => "portable",
            KernelPath::Avx2 => "avx2",
            KernelPath::Avx512 => "avx512",
        }
    }

    /// The path named `name` (as [`KernelPath::name`] spells it, case-insensitive).
    pub fn parse(name: &str) -> Option<Self> {
        Self::ALL
            .into_iter()
            .find(|p| p.name().eq_ignore_ascii_case(name.trim()))
    }

    /// Whether this CPU can run the path.
    pub fn available(self) -> bool {
        match self {
            KernelPath::Portable => true,
            #[cfg(target_arch = "x86_64")]
            KernelPath::Avx2 => {
                std::arch::is_x86_feature_detected!("avx2")
                    && std::arch::is_x86_feature_detected!("fma")
            }
            #[cfg(target_arch = "x86_64")]
            KernelPath::Avx512 => {
                std::arch::is_x86_feature_detected!("avx512f")
                    && std::arch::is_x86_feature_detected!("avx512dq")
            }
            #[cfg(not(target_arch = "x86_64"))]
            _ => false,
        }
    }

    /// The paths this CPU can run, portable first.
    pub fn available_paths() -> Vec<KernelPath> {
        Self::ALL.into_iter().filter(|p| p.available()).collect()
    }

    /// The path [`KERNEL_ENV`] forces, read once per process: `Ok(None)` if unset or empty.
    pub fn from_env() -> Result<Option<KernelPath>> {
        static FORCED: std::sync::OnceLock<std::result::Result<Option<KernelPath>, String>> =
            std::sync::OnceLock::new();
        FORCED
            .get_or_init(|| match std::env::var(KERNEL_ENV) {
                Err(std::env::VarError::NotPresent) => Ok(None),
                Err(std::env::VarError::NotUnicode(v)) => Err(format!(
                    "{KERNEL_ENV}={v:?} is not one of portable, avx2, avx512"
                )),
                Ok(v) if v.trim().is_empty() => Ok(None),
                Ok(v) => match KernelPath::parse(&v) {
                    Some(p) => Ok(Some(p)),
                    None => Err(format!(
                        "{KERNEL_ENV}={v:?} is not one of portable, avx2, avx512"
                    )),
                },
            })
            .clone()
            .map_err(Error::InvalidParam)
    }
}

impl Kernel {
    /// The fastest loop this CPU supports for an `n`-cell grid.
    fn detect(n: usize) -> Self {
        let path = if KernelPath::Avx512.available() {
            KernelPath::Avx512
        } else if KernelPath::Avx2.available() {
            KernelPath::Avx2
        } else {
            KernelPath::Portable
        };
        Self::for_path(path, n).expect("an available path")
    }

    /// The loop of `path` for an `n`-cell grid; an error if this CPU cannot run it.
    fn for_path(path: KernelPath, n: usize) -> Result<Self> {
        if !path.available() {
            return Err(Error::InvalidParam(format!(
                "settle path {} is not available on this CPU (available: {})",
                path.name(),
                KernelPath::available_paths()
                    .iter()
                    .map(|p| p.name())
                    .collect::<Vec<_>>()
                    .join(", ")
            )));
        }
        Ok(match (path, n == 16) {
            #[cfg(target_arch = "x86_64")]
            (KernelPath::Avx512, true) => Kernel::Avx512x16,
            #[cfg(target_arch = "x86_64")]
            (KernelPath::Avx2, true) => Kernel::Avx2x16,
            // An AVX-512 CPU has AVX2 and FMA: the hand-written kernel is 4 × 4 only.
            #[cfg(target_arch = "x86_64")]
            (KernelPath::Avx2 | KernelPath::Avx512, false) => Kernel::Avx2Any,
            (_, true) => Kernel::Portable16,
            (_, false) => Kernel::PortableAny,
        })
    }

    /// The instruction-set path this loop belongs to.
    pub fn path(self) -> KernelPath {
        match self {
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx512x16 => KernelPath::Avx512,
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx2x16 | Kernel::Avx2Any => KernelPath::Avx2,
            Kernel::Portable16 | Kernel::PortableAny => KernelPath::Portable,
        }
    }
}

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
    packed16: Vec<Box<avx512::Packed16>>,
    /// x1* = eq1·y1 in the region "layer 1 saturated, layer 2 linear", column-major.
    eq1: Vec<f64>,
    /// x2* = eq2·y1 in that region, column-major.
    eq2: Vec<f64>,
    /// Bound on how far a second-layer error can push the first layer in that region (∞-norm):
    /// s·max_t (e^{−t} − e^{(µ−ε)t})/(−1−(µ−ε)). Infinite where the bound does not hold
    /// (µ − ε ≥ 0): then the settle never jumps.
    snap_gain: f64,
}

/// The float type of the integrator's hot loop. The matrices and states are held in single
/// precision (twice the SIMD width); the equilibrium jump, the final derivative test and
/// everything returned are double precision. Rounding (≈ 1e-7 relative) stays far below the
/// steady-state tolerance.
type F = f32;

/// max without NaN bookkeeping (the states are finite): compiles to one `maxps`.
#[inline(always)]
fn fmax<T: PartialOrd>(a: T, b: T) -> T {
    if a > b {
        a
    } else {
        b
    }
}

/// `out = m·x` for a column-major `n × n` matrix in double precision (the equilibrium jump;
/// not in the hot loop).
#[inline(always)]
fn matvec64(m: &[f64], x: &[f64], out: &mut [f64]) {
    let n = x.len();
    out.fill(0.0);
    for (col, &xj) in m.chunks_exact(n).zip(x) {
        for (o, &a) in out.iter_mut().zip(col) {
            *o += a * xj;
        }
    }
}

/// Whether the portable loop's `f32::mul_add` is an instruction on the build's target (any
/// x86-64 build with FMA enabled, every aarch64). Otherwise (the baseline x86-64 target) it is a
/// call to the `fmaf` routine, and [`fma_column`] takes an exact road without calls.
const PORTABLE_HW_FMA: bool = cfg!(any(target_feature = "fma", target_arch = "aarch64"));

/// `r = a·b + c` in double precision, and whether `r` rounded to f32 is the fused
/// multiply-add's result (bit for bit).
///
/// The product of two floats is exact in f64 (24 + 24 bits < 53), so `r` is the exact sum
/// rounded once, and rounding `r` to f32 gives the fused result unless `r` lies exactly halfway
/// between two floats (where the first rounding may have decided the second) or below the
/// floats' normal range (where their spacing is coarser than the halfway test assumes); those
/// rare cases, and NaN, are `false` (take `f32::mul_add`, the exact routine). Tested against it on
/// random and constructed halfway cases, and through the settle's bit-identity test.
#[inline(always)]
fn sum_via_f64(a: F, b: F, c: F) -> (f64, bool) {
    let r = f64::from(a) * f64::from(b) + f64::from(c);
    // The 29 bits f64 keeps below an f32's last bit: exactly 1 then 28 zeros is halfway.
    let halfway = r.to_bits() & 0x1fff_ffff == 0x1000_0000;
    // Non-short-circuit operators, so that a column of these vectorises.
    (
        r,
        !halfway & ((r.abs() >= f64::from(F::MIN_POSITIVE)) | (r == 0.0)),
    )
}

/// A fused multiply-add through [`sum_via_f64`] (the scalar form of [`fma_column`]'s).
#[cfg(test)]
fn fma_via_f64(a: F, b: F, c: F) -> F {
    match sum_via_f64(a, b, c) {
        (r, true) => r as F,
        _ => a.mul_add(b, c),
    }
}

/// `acc[i] = col[i]·xj + acc[i]` for the first `n` cells, each one fused multiply-add.
///
/// `HW`: `f32::mul_add` (an instruction where the target has one). Otherwise the column in
/// double precision ([`sum_via_f64`]), and if any cell of it is one of the rare cases, the
/// column again with `f32::mul_add`: one branch a column, and no call in the common case.
#[inline(always)]
fn fma_column<const N: usize, const HW: bool>(n: usize, col: &[F], xj: F, acc: &mut [F; N]) {
    if !HW {
        let mut r = [0.0f64; N];
        let mut ok = true;
        for i in 0..n {
            let (ri, oki) = sum_via_f64(col[i], xj, acc[i]);
            r[i] = ri;
            ok &= oki;
        }
        if ok {
            for i in 0..n {
                acc[i] = r[i] as F;
            }
            return;
        }
    }
    for i in 0..n {
        acc[i] = col[i].mul_add(xj, acc[i]);
    }
}

/// Four partial sums of `m·x` for a column-major `n × n` matrix: column `j` goes to
/// `acc[j mod 4]` (counted within this matrix), each as one fused multiply-add, in column order.
///
/// This order is the contract every path keeps (the portable one, its AVX2 instance, and the
/// hand-written AVX-512 kernel), so that their results are bit-identical; four independent sums
/// also keep the multiply-add latency off the critical path.
#[inline(always)]
fn acc4<const N: usize, const HW: bool>(n: usize, m: &[F], x: &[F], acc: &mut [[F; N]; 4]) {
    let mut j = 0;
    while j + 4 <= n {
        for (k, a) in acc.iter_mut().enumerate() {
            let col = &m[(j + k) * n..(j + k + 1) * n];
            fma_column::<N, HW>(n, col, x[j + k], a);
        }
        j += 4;
    }
    for (k, a) in acc.iter_mut().enumerate().take(n - j) {
        let col = &m[(j + k) * n..(j + k + 1) * n];
        fma_column::<N, HW>(n, col, x[j + k], a);
    }
}

/// `out = Σ m·x` over `terms`, summed as [`acc4`] describes, then `(acc0 + acc1) + (acc2 + acc3)`.
#[inline(always)]
fn matvec_sum<const N: usize, const HW: bool>(n: usize, terms: &[(&[F], &[F])], out: &mut [F]) {
    let mut acc = [[0.0 as F; N]; 4];
    for &(m, x) in terms {
        acc4::<N, HW>(n, m, x, &mut acc);
    }
    for i in 0..n {
        out[i] = (acc[0][i] + acc[1][i]) + (acc[2][i] + acc[3][i]);
    }
}

/// The reaction of (7.1) without the −x: N1 = a1·y1 − s·y2, N2 = s·y1 + a2·y2.
#[inline(always)]
fn reaction_n(a1: F, a2: F, s: F, u: &[F], v: &[F], n1: &mut [F], n2: &mut [F]) {
    for c in 0..u.len() {
        let (y1, y2) = (u[c].clamp(-1.0, 1.0), v[c].clamp(-1.0, 1.0));
        n1[c] = a1 * y1 - s * y2;
        n2[c] = s * y1 + a2 * y2;
    }
}

/// The integrator's single-precision state as double precision.
#[inline(always)]
fn widen<const N: usize>(u: &[F; N], v: &[F; N]) -> ([f64; N], [f64; N]) {
    (u.map(f64::from), v.map(f64::from))
}

impl RdCnn {
    /// Validate `params` and precompute the integrator's matrices. The settle runs the
    /// CPU's fastest path, or the one [`KERNEL_ENV`] forces: an unknown value of it, or a path
    /// this CPU cannot run, is an [`Error::InvalidParam`] (see [`KernelPath::from_env`]).
    pub fn new(params: RdCnnParams) -> Result<Self> {
        Self::build(params, KernelPath::from_env()?)
    }

    /// As [`RdCnn::new`], but running `path` whatever [`KERNEL_ENV`] says (for tests and
    /// benches comparing paths in one process); an [`Error::InvalidParam`] if this CPU cannot
    /// run it ([`KernelPath::available`]).
    pub fn with_kernel(params: RdCnnParams, path: KernelPath) -> Result<Self> {
        Self::build(params, Some(path))
    }

    fn build(params: RdCnnParams, path: Option<KernelPath>) -> Result<Self> {
        params.validate()?;
        let kernel = match path {
            Some(p) => Kernel::for_path(p, params.cells())?,
            None => Kernel::detect(params.cells()),
        };
        let n = params.cells();
        let lap = Laplacian::new(params.rows, params.cols);
        let l = DMatrix::from_row_slice(n, n, &lap.dense());
        let eye = DMatrix::<f64>::identity(n, n);
        let inv = |m: DMatrix<f64>, what: &str| {
            m.try_inverse()
                .ok_or_else(|| Error::InvalidParam(format!("{what} is singular for {params:?}")))
        };
        let mut steps_h = vec![params.dt];
        let ratio = 2.0;
        while steps_h.len() < 32
            && *steps_h.last().unwrap() * ratio <= params.dt_max * (1.0 + 1e-12)
        {
            steps_h.push(steps_h.last().unwrap() * ratio);
        }
        let eig = l.clone().symmetric_eigen();
        let step1: Vec<_> = steps_h
            .iter()
            .map(|&h| EtdMatrices::new(&eig, params.d1(), h))
            .collect();
        let step2: Vec<_> = steps_h
            .iter()
            .map(|&h| EtdMatrices::new(&eig, params.d2(), h))
            .collect();
        #[cfg(target_arch = "x86_64")]
        let packed16 = if n == 16 {
            step1
                .iter()
                .zip(&step2)
                .map(|(l1, l2)| avx512::Packed16::new(l1, l2))
                .collect()
        } else {
            Vec::new()
        };
        // Equilibrium of the region "layer 1 saturated, layer 2 linear".
        let a2 = inv(
            &eye * (params.mu - params.epsilon) + &l * params.d2(),
            "(µ−ε)I + D2∇²",
        )?;
        let g2 = a2 * (-params.s);
        let a1 = inv(&eye - &l * params.d1(), "I − D1∇²")?;
        let g1 = &a1 * (&eye * (1.0 + params.mu + params.epsilon) - &g2 * params.s);
        Ok(Self {
            params,
            kernel,
            n,
            lap,
            steps_h,
            step1,
            step2,
            #[cfg(target_arch = "x86_64")]
            packed16,
            eq1: to_col_major(&g1),
            eq2: to_col_major(&g2),
            snap_gain: snap_gain(params.s, params.mu - params.epsilon),
        })
    }

    /// How many rungs of the step ladder may be used at time `t`. With the reaction explicit, a
    /// large step can make a slow, non-saturated steady state numerically unstable, so that the
    /// settle circles it instead of converging; a settle still running after
    /// [`LATE_SETTLE_TIME`] time units (most have settled by then) climbs one rung less for
    /// each further such interval, down to the first rung.
    #[inline(always)]
    fn max_level(&self, t: f64) -> usize {
        let late = (t / LATE_SETTLE_TIME) as usize;
        self.steps_h.len().saturating_sub(late).max(1)
    }

    /// The parameters.
    pub fn params(&self) -> &RdCnnParams {
        &self.params
    }

    /// Number of cells.
    pub fn cells(&self) -> usize {
        self.n
    }

    fn check_input(&self, x1: &[f64], x2: &[f64]) -> Result<()> {
        if x1.len() != self.n || x2.len() != self.n {
            return Err(Error::InvalidParam(format!(
                "initial conditions must have {} cells per layer (got {} and {})",
                self.n,
                x1.len(),
                x2.len()
            )));
        }
        if x1.iter().chain(x2).any(|v| !v.is_finite()) {
            return Err(Error::InvalidParam(
                "initial conditions must be finite".into(),
            ));
        }
        if x1.iter().chain(x2).any(|v| v.abs() > MAX_INITIAL_STATE) {
            return Err(Error::InvalidParam(format!(
                "initial conditions must be within ±{MAX_INITIAL_STATE}"
            )));
        }
        Ok(())
    }

    /// ẋ of (7.1) at (x1, x2), and max |ẋ|.
    fn derivative(&self, x1: &[f64], x2: &[f64], f1: &mut [f64], f2: &mut [f64]) -> f64 {
        let p = &self.params;
        let (a1, a2) = (1.0 + p.mu + p.epsilon, 1.0 + p.mu - p.epsilon);
        self.lap.apply(x1, f1);
        self.lap.apply(x2, f2);
        let (d1, d2) = (p.d1(), p.d2());
        let mut worst = 0.0f64;
        for c in 0..self.n {
            let (y1, y2) = (output(x1[c]), output(x2[c]));
            f1[c] = -x1[c] + a1 * y1 - p.s * y2 + d1 * f1[c];
            f2[c] = -x2[c] + p.s * y1 + a2 * y2 + d2 * f2[c];
            worst = worst.max(f1[c].abs()).max(f2[c].abs());
        }
        worst
    }

    fn finish(&self, x1: &[f64], x2: &[f64], time: f64, steps: u32, converged: bool) -> Settled {
        let mut s = Settled {
            n: self.n,
            x1: [0.0; MAX_CELLS],
            x2: [0.0; MAX_CELLS],
            pattern: Pattern::from_outputs(x1, self.params.rows, self.params.cols),
            saturated: x1.iter().all(|v| v.abs() >= 1.0),
            time,
            steps,
            converged,
        };
        s.x1[..self.n].copy_from_slice(x1);
        s.x2[..self.n].copy_from_slice(x2);
        s
    }

    /// Settle from first-layer states `x1` and second-layer states `x2` (row-major, M·N each).
    pub fn settle(&self, x1: &[f64], x2: &[f64]) -> Result<Settled> {
        self.check_input(x1, x2)?;
        Ok(match self.kernel {
            // SAFETY (all three): `Kernel::for_path` chose the variant only after checking that
            // this CPU has the features its function is compiled for, and `kernel` is private
            // and never changed after `new`.
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx512x16 => unsafe { self.settle_16_avx512(x1, x2) },
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx2x16 => unsafe { self.settle_16_avx2_kernel(x1, x2) },
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx2Any => unsafe { self.settle_any_avx2(x1, x2) },
            Kernel::Portable16 => self.settle_core::<16, PORTABLE_HW_FMA>(x1, x2),
            Kernel::PortableAny => self.settle_core::<MAX_CELLS, PORTABLE_HW_FMA>(x1, x2),
        })
    }

    /// The settle loop this network runs (chosen once, when it was built).
    pub fn kernel(&self) -> Kernel {
        self.kernel
    }

    /// Any grid, compiled for AVX2 and FMA (the fused multiply-adds in hardware, not libm).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn settle_any_avx2(&self, x1: &[f64], x2: &[f64]) -> Settled {
        self.settle_core::<MAX_CELLS, true>(x1, x2)
    }

    /// The 4×4 case of the portable loop compiled for AVX2 and FMA (the default before the
    /// hand-written kernel; now compared in the bit-identity test only). The arithmetic is the
    /// same as the portable path's (no reordering; the same fused multiply-adds), so the
    /// results are bit-identical.
    #[cfg(all(test, target_arch = "x86_64"))]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn settle_16_avx2(&self, x1: &[f64], x2: &[f64]) -> Settled {
        self.settle_core::<16, true>(x1, x2)
    }

    /// The settle loop. `N` is the grid size when it is known at compile time (16), or
    /// [`MAX_CELLS`] for any grid, with the real size read from `self`.
    #[inline(always)]
    fn settle_core<const N: usize, const HW: bool>(&self, x1: &[f64], x2: &[f64]) -> Settled {
        let n = if N == MAX_CELLS { self.n } else { N };
        let p = &self.params;
        let (a1, a2) = ((1.0 + p.mu + p.epsilon) as F, (1.0 + p.mu - p.epsilon) as F);
        // The reaction term N(x) of (7.1) without the −x (which the exponential takes).
        let s_ = p.s as F;
        let reaction =
            |u: &[F], v: &[F], n1: &mut [F], n2: &mut [F]| reaction_n(a1, a2, s_, u, v, n1, n2);
        let mut u = [0.0 as F; N];
        let mut v = [0.0 as F; N];
        for c in 0..n {
            u[c] = x1[c] as F;
            v[c] = x2[c] as F;
        }
        let (mut r1, mut r2) = ([0.0 as F; N], [0.0 as F; N]);
        let (mut old1, mut old2) = ([0.0 as F; N], [0.0 as F; N]);
        // Change of the reaction over a step (ETD2's correction).
        let (mut d1, mut d2) = ([0.0 as F; N], [0.0 as F; N]);
        let mut snap = Snap::<N>::new();
        let mut level = 0usize;
        let mut steps = 0u32;
        let mut attempts = 0u32;
        let mut t = 0.0;
        loop {
            // 1. Inside "layer 1 saturated, layer 2 linear"? Then try the exact equilibrium.
            let mut in_region = true;
            let mut signs = 0u64;
            for c in 0..n {
                in_region &= u[c].abs() >= 1.0 && v[c].abs() < 1.0;
                signs |= ((u[c] > 0.0) as u64) << c;
            }
            if in_region && snap.try_jump(self, n, &u[..n], &v[..n], signs) {
                return snap.finish(self, n, t, steps);
            }
            // The work cap: never reached before the time cap for valid parameters (see
            // `MAX_SETTLE_ATTEMPTS`), it bounds the loop whatever the arithmetic does.
            if t >= p.time_cap || attempts >= MAX_SETTLE_ATTEMPTS {
                let (w1, w2) = widen::<N>(&u, &v);
                return self.finish(&w1[..n], &w2[..n], t, steps, false);
            }
            attempts += 1;
            // 2. One ETD2RK step (Cox & Matthews): the linear part −x + D∇²x exactly, the
            //    reaction to second order. Its first stage is ETD1, and their difference is
            //    the local error estimate: reject and halve above `step_tolerance`, double
            //    below a quarter of it.
            let h = self.steps_h[level];
            let tol_step = p.step_tolerance as F;
            let (m1, m2) = (&self.step1[level], &self.step2[level]);
            reaction(&u[..n], &v[..n], &mut r1[..n], &mut r2[..n]);
            matvec_sum::<N, HW>(
                n,
                &[(&m1.exp, &u[..n]), (&m1.phi1, &r1[..n])],
                &mut old1[..n],
            );
            matvec_sum::<N, HW>(
                n,
                &[(&m2.exp, &v[..n]), (&m2.phi1, &r2[..n])],
                &mut old2[..n],
            );
            reaction(&old1[..n], &old2[..n], &mut d1[..n], &mut d2[..n]);
            for c in 0..n {
                d1[c] -= r1[c];
                d2[c] -= r2[c];
            }
            matvec_sum::<N, HW>(n, &[(&m1.phi2, &d1[..n])], &mut r1[..n]);
            matvec_sum::<N, HW>(n, &[(&m2.phi2, &d2[..n])], &mut r2[..n]);
            let mut err: F = 0.0;
            for c in 0..n {
                err = fmax(fmax(err, r1[c].abs()), r2[c].abs());
            }
            if err > tol_step && level > 0 {
                level -= 1;
                continue;
            }
            let mut moved: F = 0.0;
            for c in 0..n {
                let (nu, nv) = (old1[c] + r1[c], old2[c] + r2[c]);
                moved = fmax(fmax(moved, (nu - u[c]).abs()), (nv - v[c]).abs());
                u[c] = nu;
                v[c] = nv;
            }
            steps += 1;
            t += h;
            if err < 0.25 * tol_step && level + 1 < self.max_level(t) {
                level += 1;
            }
            if moved as f64 / h < p.tolerance {
                let (w1, w2) = widen::<N>(&u, &v);
                if let Some(done) = self.finish_if_steady(&w1[..n], &w2[..n], t, steps) {
                    return done;
                }
            }
        }
    }

    /// The settled result at (x1, x2) if max |ẋ| < tolerance there.
    #[inline(never)]
    fn finish_if_steady(&self, x1: &[f64], x2: &[f64], t: f64, steps: u32) -> Option<Settled> {
        let (mut f1, mut f2) = ([0.0; MAX_CELLS], [0.0; MAX_CELLS]);
        let n = self.n;
        (self.derivative(x1, x2, &mut f1[..n], &mut f2[..n]) < self.params.tolerance)
            .then(|| self.finish(x1, x2, t, steps, true))
    }

    /// The plain reference: explicit Euler at step `dt` until max |ẋ| < tolerance or the time cap.
    pub fn settle_euler(&self, x1: &[f64], x2: &[f64], dt: f64) -> Result<Settled> {
        self.check_input(x1, x2)?;
        if !(dt > 0.0 && dt.is_finite()) {
            return Err(Error::InvalidParam(format!("dt must be > 0 (got {dt})")));
        }
        if !(self.params.time_cap / dt <= f64::from(MAX_EULER_STEPS)) {
            return Err(Error::InvalidParam(format!(
                "the reference needs time_cap / dt ≤ {MAX_EULER_STEPS} (got dt = {dt})"
            )));
        }
        let n = self.n;
        let mut u = x1.to_vec();
        let mut v = x2.to_vec();
        let (mut f1, mut f2) = (vec![0.0; n], vec![0.0; n]);
        let mut steps = 0u32;
        let mut t = 0.0;
        loop {
            let worst = self.derivative(&u, &v, &mut f1, &mut f2);
            if worst < self.params.tolerance {
                return Ok(self.finish(&u, &v, t, steps, true));
            }
            if t >= self.params.time_cap || steps >= MAX_EULER_STEPS {
                return Ok(self.finish(&u, &v, t, steps, false));
            }
            for c in 0..n {
                u[c] += dt * f1[c];
                v[c] += dt * f2[c];
            }
            steps += 1;
            t += dt;
        }
    }
}

#[cfg(test)]
mod tests;
