//! The 4 × 4 settle as a hand-written AVX2 + FMA kernel: each layer's 16 cells are two 8-lane
//! registers (cells 0–7 and 8–15).
//!
//! It does exactly what [`RdCnn::settle_core`](super::RdCnn) does for `N = 16`, operation for
//! operation (the same fused multiply-adds in the same order, see `acc4`, the same clamps,
//! products and comparisons), as the AVX-512 kernel (`avx512.rs`) does with one register per
//! layer, so its results are bit-identical to the portable path's; a test checks it. Only the
//! decisions are taken with lane masks instead of loops.

use std::arch::x86_64::{
    __m256, _mm256_add_ps, _mm256_andnot_ps, _mm256_cmp_ps, _mm256_cvtss_f32, _mm256_loadu_ps,
    _mm256_max_ps, _mm256_min_ps, _mm256_movemask_ps, _mm256_mul_ps, _mm256_permute2f128_ps,
    _mm256_permute_ps, _mm256_set1_ps, _mm256_setzero_ps, _mm256_store_ps, _mm256_storeu_ps,
    _mm256_sub_ps, _CMP_GE_OQ, _CMP_GT_OQ, _CMP_LT_OQ,
};

use super::arith::{widen, F};
use super::packed::Matrix16;
use super::snap::Snap;
use super::{RdCnn, Settled, MAX_SETTLE_ATTEMPTS};

/// 16 cells as two registers: cells 0–7, cells 8–15.
#[derive(Clone, Copy)]
struct V16([__m256; 2]);

/// Lane-wise `f` on both halves.
#[inline(always)]
fn map2(a: V16, b: V16, f: impl Fn(__m256, __m256) -> __m256) -> V16 {
    V16([f(a.0[0], b.0[0]), f(a.0[1], b.0[1])])
}

impl V16 {
    #[inline]
    #[target_feature(enable = "avx2,fma")]
    fn splat(x: F) -> Self {
        V16([_mm256_set1_ps(x); 2])
    }

    #[inline]
    #[target_feature(enable = "avx2,fma")]
    fn to_array(self) -> [F; 16] {
        let mut out = [0.0 as F; 16];
        // SAFETY: `out` holds 16 floats; unaligned stores.
        unsafe {
            _mm256_storeu_ps(out.as_mut_ptr(), self.0[0]);
            _mm256_storeu_ps(out.as_mut_ptr().add(8), self.0[1]);
        }
        out
    }

    #[inline]
    #[target_feature(enable = "avx2,fma")]
    fn from_array(x: &[F; 16]) -> Self {
        // SAFETY: `x` holds 16 floats; unaligned loads.
        unsafe {
            V16([
                _mm256_loadu_ps(x.as_ptr()),
                _mm256_loadu_ps(x.as_ptr().add(8)),
            ])
        }
    }

    /// |x| (clears the sign bit, as `f32::abs`).
    #[inline]
    #[target_feature(enable = "avx2,fma")]
    fn abs(self) -> Self {
        let sign = _mm256_set1_ps(-0.0);
        V16([
            _mm256_andnot_ps(sign, self.0[0]),
            _mm256_andnot_ps(sign, self.0[1]),
        ])
    }

    /// The 16-bit lane mask of `self <op> b` (cell c is bit c).
    #[inline]
    #[target_feature(enable = "avx2,fma")]
    fn mask<const OP: i32>(self, b: __m256) -> u32 {
        let lo = _mm256_movemask_ps(_mm256_cmp_ps::<OP>(self.0[0], b)) as u32;
        let hi = _mm256_movemask_ps(_mm256_cmp_ps::<OP>(self.0[1], b)) as u32;
        lo | (hi << 8)
    }

    /// The largest lane (the lanes are finite and ≥ 0 where this is used, so the order of
    /// the comparisons does not matter).
    #[inline]
    #[target_feature(enable = "avx2,fma")]
    fn max_lane(self) -> F {
        // In registers (halves, then 128-bit lanes, pairs, neighbours): a max is exact, so
        // this gives the portable fold's value.
        let m = _mm256_max_ps(self.0[0], self.0[1]);
        let m = _mm256_max_ps(m, _mm256_permute2f128_ps::<1>(m, m));
        let m = _mm256_max_ps(m, _mm256_permute_ps::<0b0100_1110>(m));
        let m = _mm256_max_ps(m, _mm256_permute_ps::<0b1011_0001>(m));
        _mm256_cvtss_f32(m)
    }
}

/// 16 floats, 32-byte aligned: a vector stored for [`acc4`]'s broadcasts from memory.
#[derive(Clone, Copy)]
#[repr(C, align(32))]
struct Lanes([F; 16]);

impl Lanes {
    #[inline]
    #[target_feature(enable = "avx2,fma")]
    fn store(v: V16) -> Self {
        let mut out = Lanes([0.0; 16]);
        // SAFETY: `out` holds 16 floats and is 32-byte aligned, as `vmovaps` requires.
        unsafe {
            _mm256_store_ps(out.0.as_mut_ptr(), v.0[0]);
            _mm256_store_ps(out.0.as_mut_ptr().add(8), v.0[1]);
        }
        out
    }
}

/// `acc[k] += column(j)·x[j]` for the columns j ≡ k (mod 4), in column order: `acc4` of the
/// portable path, each term one `vfmadd` per half with `x[j]` broadcast.
///
/// Inline assembly, as the AVX-512 kernel's: each `x[j]` is broadcast by a load
/// (`vbroadcastss` from memory, a load-port µop) and each column half is the fused
/// multiply-add's memory operand. Left to itself the compiler keeps `x` in registers and
/// broadcasts lane j with two shuffles, which made the shuffle port the kernel's bottleneck
/// (96 broadcasts a step).
#[inline]
#[target_feature(enable = "avx2,fma")]
fn acc4(m: &Matrix16, x: &Lanes, acc: &mut [V16; 4]) {
    let [V16([mut lo0, mut hi0]), V16([mut lo1, mut hi1]), V16([mut lo2, mut hi2]), V16([mut lo3, mut hi3])] =
        *acc;
    // SAFETY: `m` is 256 floats, 64-byte aligned (`Matrix16`), read at offsets 0..1024;
    // `x` is 16 floats, read at offsets 0..64. Only the named registers are written.
    unsafe {
        std::arch::asm!(
            "vbroadcastss {b0}, dword ptr [{x} + 0]",
            "vfmadd231ps {lo0}, {b0}, ymmword ptr [{m} + 0]",
            "vfmadd231ps {hi0}, {b0}, ymmword ptr [{m} + 32]",
            "vbroadcastss {b1}, dword ptr [{x} + 4]",
            "vfmadd231ps {lo1}, {b1}, ymmword ptr [{m} + 64]",
            "vfmadd231ps {hi1}, {b1}, ymmword ptr [{m} + 96]",
            "vbroadcastss {b0}, dword ptr [{x} + 8]",
            "vfmadd231ps {lo2}, {b0}, ymmword ptr [{m} + 128]",
            "vfmadd231ps {hi2}, {b0}, ymmword ptr [{m} + 160]",
            "vbroadcastss {b1}, dword ptr [{x} + 12]",
            "vfmadd231ps {lo3}, {b1}, ymmword ptr [{m} + 192]",
            "vfmadd231ps {hi3}, {b1}, ymmword ptr [{m} + 224]",
            "vbroadcastss {b0}, dword ptr [{x} + 16]",
            "vfmadd231ps {lo0}, {b0}, ymmword ptr [{m} + 256]",
            "vfmadd231ps {hi0}, {b0}, ymmword ptr [{m} + 288]",
            "vbroadcastss {b1}, dword ptr [{x} + 20]",
            "vfmadd231ps {lo1}, {b1}, ymmword ptr [{m} + 320]",
            "vfmadd231ps {hi1}, {b1}, ymmword ptr [{m} + 352]",
            "vbroadcastss {b0}, dword ptr [{x} + 24]",
            "vfmadd231ps {lo2}, {b0}, ymmword ptr [{m} + 384]",
            "vfmadd231ps {hi2}, {b0}, ymmword ptr [{m} + 416]",
            "vbroadcastss {b1}, dword ptr [{x} + 28]",
            "vfmadd231ps {lo3}, {b1}, ymmword ptr [{m} + 448]",
            "vfmadd231ps {hi3}, {b1}, ymmword ptr [{m} + 480]",
            "vbroadcastss {b0}, dword ptr [{x} + 32]",
            "vfmadd231ps {lo0}, {b0}, ymmword ptr [{m} + 512]",
            "vfmadd231ps {hi0}, {b0}, ymmword ptr [{m} + 544]",
            "vbroadcastss {b1}, dword ptr [{x} + 36]",
            "vfmadd231ps {lo1}, {b1}, ymmword ptr [{m} + 576]",
            "vfmadd231ps {hi1}, {b1}, ymmword ptr [{m} + 608]",
            "vbroadcastss {b0}, dword ptr [{x} + 40]",
            "vfmadd231ps {lo2}, {b0}, ymmword ptr [{m} + 640]",
            "vfmadd231ps {hi2}, {b0}, ymmword ptr [{m} + 672]",
            "vbroadcastss {b1}, dword ptr [{x} + 44]",
            "vfmadd231ps {lo3}, {b1}, ymmword ptr [{m} + 704]",
            "vfmadd231ps {hi3}, {b1}, ymmword ptr [{m} + 736]",
            "vbroadcastss {b0}, dword ptr [{x} + 48]",
            "vfmadd231ps {lo0}, {b0}, ymmword ptr [{m} + 768]",
            "vfmadd231ps {hi0}, {b0}, ymmword ptr [{m} + 800]",
            "vbroadcastss {b1}, dword ptr [{x} + 52]",
            "vfmadd231ps {lo1}, {b1}, ymmword ptr [{m} + 832]",
            "vfmadd231ps {hi1}, {b1}, ymmword ptr [{m} + 864]",
            "vbroadcastss {b0}, dword ptr [{x} + 56]",
            "vfmadd231ps {lo2}, {b0}, ymmword ptr [{m} + 896]",
            "vfmadd231ps {hi2}, {b0}, ymmword ptr [{m} + 928]",
            "vbroadcastss {b1}, dword ptr [{x} + 60]",
            "vfmadd231ps {lo3}, {b1}, ymmword ptr [{m} + 960]",
            "vfmadd231ps {hi3}, {b1}, ymmword ptr [{m} + 992]",
            m = in(reg) m.0.as_ptr(),
            x = in(reg) x.0.as_ptr(),
            lo0 = inout(ymm_reg) lo0,
            hi0 = inout(ymm_reg) hi0,
            lo1 = inout(ymm_reg) lo1,
            hi1 = inout(ymm_reg) hi1,
            lo2 = inout(ymm_reg) lo2,
            hi2 = inout(ymm_reg) hi2,
            lo3 = inout(ymm_reg) lo3,
            hi3 = inout(ymm_reg) hi3,
            b0 = out(ymm_reg) _,
            b1 = out(ymm_reg) _,
            options(pure, readonly, nostack, preserves_flags),
        );
    }
    *acc = [
        V16([lo0, hi0]),
        V16([lo1, hi1]),
        V16([lo2, hi2]),
        V16([lo3, hi3]),
    ];
}

/// `(acc0 + acc1) + (acc2 + acc3)`, as `matvec_sum`.
#[inline]
#[target_feature(enable = "avx2,fma")]
fn reduce(acc: [V16; 4]) -> V16 {
    let add = |a: V16, b: V16| map2(a, b, |x, y| _mm256_add_ps(x, y));
    add(add(acc[0], acc[1]), add(acc[2], acc[3]))
}

impl RdCnn {
    /// [`settle_core::<16>`](RdCnn::settle_core) with every 16-cell vector in two registers.
    #[target_feature(enable = "avx2,fma")]
    pub(super) fn settle_16_avx2_kernel(&self, x1: &[f64], x2: &[f64]) -> Settled {
        let p = &self.params;
        let a1 = V16::splat((1.0 + p.mu + p.epsilon) as F);
        let a2 = V16::splat((1.0 + p.mu - p.epsilon) as F);
        let s = V16::splat(p.s as F);
        let (one, zero) = (_mm256_set1_ps(1.0), _mm256_setzero_ps());
        let minus_one = _mm256_set1_ps(-1.0);
        // clamp(x, −1, 1) for finite x, as `f32::clamp`.
        let clamp = |x: V16| {
            V16([
                _mm256_min_ps(_mm256_max_ps(x.0[0], minus_one), one),
                _mm256_min_ps(_mm256_max_ps(x.0[1], minus_one), one),
            ])
        };
        let mul = |a: V16, b: V16| map2(a, b, |x, y| _mm256_mul_ps(x, y));
        let add = |a: V16, b: V16| map2(a, b, |x, y| _mm256_add_ps(x, y));
        let sub = |a: V16, b: V16| map2(a, b, |x, y| _mm256_sub_ps(x, y));
        // N1 = a1·y1 − s·y2, N2 = s·y1 + a2·y2, as `reaction_n`.
        let reaction = |u: V16, v: V16| {
            let (y1, y2) = (clamp(u), clamp(v));
            (sub(mul(a1, y1), mul(s, y2)), add(mul(s, y1), mul(a2, y2)))
        };
        let load = |x: &[f64]| {
            let mut l = [0.0 as F; 16];
            for (o, &xi) in l.iter_mut().zip(x) {
                *o = xi as F;
            }
            V16::from_array(&l)
        };
        let (mut u, mut v) = (load(x1), load(x2));
        let mut snap = Snap::<16>::new();
        let mut level = 0usize;
        let mut steps = 0u32;
        let mut attempts = 0u32;
        let mut t = 0.0;
        let zero16 = V16([zero; 2]);
        loop {
            // 1. Inside "layer 1 saturated, layer 2 linear"? Then try the exact equilibrium.
            let saturated1 = u.abs().mask::<_CMP_GE_OQ>(one);
            let linear2 = v.abs().mask::<_CMP_LT_OQ>(one);
            if saturated1 == 0xFFFF && linear2 == 0xFFFF {
                let signs = u64::from(u.mask::<_CMP_GT_OQ>(zero));
                let (ul, vl) = (u.to_array(), v.to_array());
                if snap.try_jump(self, 16, &ul, &vl, signs) {
                    return snap.finish(self, 16, t, steps);
                }
            }
            if t >= p.time_cap || attempts >= MAX_SETTLE_ATTEMPTS {
                let (w1, w2) = widen::<16>(&u.to_array(), &v.to_array());
                return self.finish(&w1, &w2, t, steps, false);
            }
            attempts += 1;
            // 2. One ETD2RK step, as in `settle_core`.
            let h = self.steps_h[level];
            let tol_step = p.step_tolerance as F;
            let m = &self.packed16[level];
            let (r1, r2) = reaction(u, v);
            let (ul, vl, r1l, r2l) = (
                Lanes::store(u),
                Lanes::store(v),
                Lanes::store(r1),
                Lanes::store(r2),
            );
            // One layer at a time: its eight accumulators (and the two column halves) fit in
            // the sixteen ymm registers; the layers' sums are independent, so the order
            // between them changes no bit.
            let mut acc1 = [zero16; 4];
            acc4(&m.exp1, &ul, &mut acc1);
            acc4(&m.phi1_1, &r1l, &mut acc1);
            let old1 = reduce(acc1);
            let mut acc2 = [zero16; 4];
            acc4(&m.exp2, &vl, &mut acc2);
            acc4(&m.phi1_2, &r2l, &mut acc2);
            let old2 = reduce(acc2);
            let (n1, n2) = reaction(old1, old2);
            let (d1, d2) = (Lanes::store(sub(n1, r1)), Lanes::store(sub(n2, r2)));
            let mut acc1 = [zero16; 4];
            acc4(&m.phi2_1, &d1, &mut acc1);
            let c1 = reduce(acc1);
            let mut acc2 = [zero16; 4];
            acc4(&m.phi2_2, &d2, &mut acc2);
            let c2 = reduce(acc2);
            let err = map2(c1.abs(), c2.abs(), |x, y| _mm256_max_ps(x, y)).max_lane();
            if err > tol_step && level > 0 {
                level -= 1;
                continue;
            }
            let (nu, nv) = (add(old1, c1), add(old2, c2));
            let moved = map2(sub(nu, u).abs(), sub(nv, v).abs(), |x, y| {
                _mm256_max_ps(x, y)
            })
            .max_lane();
            u = nu;
            v = nv;
            steps += 1;
            t += h;
            if err < 0.25 * tol_step && level + 1 < self.max_level(t) {
                level += 1;
            }
            if moved as f64 / h < p.tolerance {
                let (w1, w2) = widen::<16>(&u.to_array(), &v.to_array());
                if let Some(done) = self.finish_if_steady(&w1, &w2, t, steps) {
                    return done;
                }
            }
        }
    }
}
