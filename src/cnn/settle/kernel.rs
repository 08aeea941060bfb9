//! Which settle loop runs: the loops by CPU and grid ([`Kernel`]), the instruction-set path a
//! user may force ([`KernelPath`], [`KERNEL_ENV`]), and [`RdCnn::settle`], which runs the one
//! chosen when the network was built.

use super::arith::PORTABLE_HW_FMA;
use super::{RdCnn, Settled};
use crate::cnn::params::MAX_CELLS;
use crate::error::{Error, Result};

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
    pub(super) fn detect(n: usize) -> Self {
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
    pub(super) fn for_path(path: KernelPath, n: usize) -> Result<Self> {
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

impl RdCnn {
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
    pub(super) unsafe fn settle_16_avx2(&self, x1: &[f64], x2: &[f64]) -> Settled {
        self.settle_core::<16, true>(x1, x2)
    }
}
