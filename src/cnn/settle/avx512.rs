//! The 4 × 4 settle as a hand-written AVX-512 kernel: each layer's 16 cells are one register.
//!
//! It does exactly what [`RdCnn::settle_core`](super::RdCnn) does for `N = 16`, operation for
//! operation (the same fused multiply-adds in the same order, see `acc4`, the same clamps,
//! products and comparisons), so its results are bit-identical to the portable path's; a test
//! checks it. Only the decisions are taken with lane masks instead of loops.

use std::arch::x86_64::{
    __m512, _mm512_abs_ps, _mm512_add_ps, _mm512_cmp_ps_mask, _mm512_load_ps, _mm512_max_ps,
    _mm512_mul_ps, _mm512_range_ps, _mm512_reduce_max_ps, _mm512_set1_ps, _mm512_setzero_ps,
    _mm512_store_ps, _mm512_sub_ps, _CMP_GE_OQ, _CMP_GT_OQ, _CMP_LT_OQ,
};

use super::arith::{widen, F};
use super::packed::Matrix16;
use super::snap::Snap;
use super::{RdCnn, Settled, MAX_SETTLE_ATTEMPTS};

/// 16 floats, aligned for one register load or store.
#[derive(Clone, Copy)]
#[repr(C, align(64))]
struct Lanes([F; 16]);

impl Lanes {
    #[inline]
    #[target_feature(enable = "avx512f")]
    fn store(v: __m512) -> Self {
        let mut out = Lanes([0.0; 16]);
        // SAFETY: `out` is 64-byte aligned and holds 16 floats.
        unsafe { _mm512_store_ps(out.0.as_mut_ptr(), v) };
        out
    }
}

/// `acc[k] += column(j)·x[j]` for the columns j ≡ k (mod 4), in column order: `acc4` of the
/// portable path, each term one `vfmadd231ps` with `x[j]` broadcast from memory. (Written as
/// assembly because the compiler otherwise turns the broadcasts into register shuffles and
/// spills, which costs more than the multiply-adds.)
#[inline]
#[target_feature(enable = "avx512f")]
fn acc4(m: &Matrix16, x: &Lanes, acc: &mut [__m512; 4]) {
    let [mut a0, mut a1, mut a2, mut a3] = *acc;
    // SAFETY: the caller's CPU has AVX-512F (`target_feature`, checked once when the kernel
    // was chosen, see `Kernel`). The asm reads the 256 floats of `m` (16 columns of 64 bytes
    // at offsets 0..960) and the 16 of `x`, all in bounds; every `vmovaps` address is
    // `m + 64·k`, 64-byte aligned because `Matrix16` is `align(64)`; the broadcasts need no
    // alignment. No stack use, no flags changed.
    unsafe {
        std::arch::asm!(
            "vmovaps {t0}, zmmword ptr [{m} + 0]",
            "vfmadd231ps {a0}, {t0}, dword ptr [{x} + 0]{{1to16}}",
            "vmovaps {t1}, zmmword ptr [{m} + 64]",
            "vfmadd231ps {a1}, {t1}, dword ptr [{x} + 4]{{1to16}}",
            "vmovaps {t2}, zmmword ptr [{m} + 128]",
            "vfmadd231ps {a2}, {t2}, dword ptr [{x} + 8]{{1to16}}",
            "vmovaps {t3}, zmmword ptr [{m} + 192]",
            "vfmadd231ps {a3}, {t3}, dword ptr [{x} + 12]{{1to16}}",
            "vmovaps {t0}, zmmword ptr [{m} + 256]",
            "vfmadd231ps {a0}, {t0}, dword ptr [{x} + 16]{{1to16}}",
            "vmovaps {t1}, zmmword ptr [{m} + 320]",
            "vfmadd231ps {a1}, {t1}, dword ptr [{x} + 20]{{1to16}}",
            "vmovaps {t2}, zmmword ptr [{m} + 384]",
            "vfmadd231ps {a2}, {t2}, dword ptr [{x} + 24]{{1to16}}",
            "vmovaps {t3}, zmmword ptr [{m} + 448]",
            "vfmadd231ps {a3}, {t3}, dword ptr [{x} + 28]{{1to16}}",
            "vmovaps {t0}, zmmword ptr [{m} + 512]",
            "vfmadd231ps {a0}, {t0}, dword ptr [{x} + 32]{{1to16}}",
            "vmovaps {t1}, zmmword ptr [{m} + 576]",
            "vfmadd231ps {a1}, {t1}, dword ptr [{x} + 36]{{1to16}}",
            "vmovaps {t2}, zmmword ptr [{m} + 640]",
            "vfmadd231ps {a2}, {t2}, dword ptr [{x} + 40]{{1to16}}",
            "vmovaps {t3}, zmmword ptr [{m} + 704]",
            "vfmadd231ps {a3}, {t3}, dword ptr [{x} + 44]{{1to16}}",
            "vmovaps {t0}, zmmword ptr [{m} + 768]",
            "vfmadd231ps {a0}, {t0}, dword ptr [{x} + 48]{{1to16}}",
            "vmovaps {t1}, zmmword ptr [{m} + 832]",
            "vfmadd231ps {a1}, {t1}, dword ptr [{x} + 52]{{1to16}}",
            "vmovaps {t2}, zmmword ptr [{m} + 896]",
            "vfmadd231ps {a2}, {t2}, dword ptr [{x} + 56]{{1to16}}",
            "vmovaps {t3}, zmmword ptr [{m} + 960]",
            "vfmadd231ps {a3}, {t3}, dword ptr [{x} + 60]{{1to16}}",
            m = in(reg) m.0.as_ptr(),
            x = in(reg) x.0.as_ptr(),
            a0 = inout(zmm_reg) a0,
            a1 = inout(zmm_reg) a1,
            a2 = inout(zmm_reg) a2,
            a3 = inout(zmm_reg) a3,
            t0 = out(zmm_reg) _,
            t1 = out(zmm_reg) _,
            t2 = out(zmm_reg) _,
            t3 = out(zmm_reg) _,
            options(pure, readonly, nostack, preserves_flags),
        );
    }
    *acc = [a0, a1, a2, a3];
}

#[inline]
#[target_feature(enable = "avx512f")]
fn reduce(acc: [__m512; 4]) -> __m512 {
    _mm512_add_ps(_mm512_add_ps(acc[0], acc[1]), _mm512_add_ps(acc[2], acc[3]))
}

impl RdCnn {
    /// [`settle_core::<16>`](RdCnn::settle_core) with every 16-cell vector in one register.
    #[target_feature(enable = "avx512f,avx512dq")]
    pub(super) fn settle_16_avx512(&self, x1: &[f64], x2: &[f64]) -> Settled {
        let p = &self.params;
        let a1 = _mm512_set1_ps((1.0 + p.mu + p.epsilon) as F);
        let a2 = _mm512_set1_ps((1.0 + p.mu - p.epsilon) as F);
        let s = _mm512_set1_ps(p.s as F);
        let (one, zero) = (_mm512_set1_ps(1.0), _mm512_setzero_ps());
        // clamp(x, −1, 1) in one instruction: the smaller magnitude of x and 1, with x's sign.
        let clamp = |x: __m512| _mm512_range_ps::<0b0010>(x, one);
        // N1 = a1·y1 − s·y2, N2 = s·y1 + a2·y2, as `reaction_n`.
        let reaction = |u: __m512, v: __m512| {
            let (y1, y2) = (clamp(u), clamp(v));
            (
                _mm512_sub_ps(_mm512_mul_ps(a1, y1), _mm512_mul_ps(s, y2)),
                _mm512_add_ps(_mm512_mul_ps(s, y1), _mm512_mul_ps(a2, y2)),
            )
        };
        let load = |x: &[f64]| {
            let mut l = Lanes([0.0; 16]);
            for (o, &xi) in l.0.iter_mut().zip(x) {
                *o = xi as F;
            }
            // SAFETY: `l` is 64-byte aligned and holds 16 floats.
            unsafe { _mm512_load_ps(l.0.as_ptr()) }
        };
        let (mut u, mut v) = (load(x1), load(x2));
        let mut snap = Snap::<16>::new();
        let mut level = 0usize;
        let mut steps = 0u32;
        let mut attempts = 0u32;
        let mut t = 0.0;
        loop {
            // 1. Inside "layer 1 saturated, layer 2 linear"? Then try the exact equilibrium.
            let saturated1 = _mm512_cmp_ps_mask::<_CMP_GE_OQ>(_mm512_abs_ps(u), one);
            let linear2 = _mm512_cmp_ps_mask::<_CMP_LT_OQ>(_mm512_abs_ps(v), one);
            if saturated1 == 0xFFFF && linear2 == 0xFFFF {
                let signs = u64::from(_mm512_cmp_ps_mask::<_CMP_GT_OQ>(u, zero));
                let (ul, vl) = (Lanes::store(u), Lanes::store(v));
                if snap.try_jump(self, 16, &ul.0, &vl.0, signs) {
                    return snap.finish(self, 16, t, steps);
                }
            }
            if t >= p.time_cap || attempts >= MAX_SETTLE_ATTEMPTS {
                let (w1, w2) = widen::<16>(&Lanes::store(u).0, &Lanes::store(v).0);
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
            let (mut acc1, mut acc2) = ([zero; 4], [zero; 4]);
            acc4(&m.exp1, &ul, &mut acc1);
            acc4(&m.exp2, &vl, &mut acc2);
            acc4(&m.phi1_1, &r1l, &mut acc1);
            acc4(&m.phi1_2, &r2l, &mut acc2);
            let (old1, old2) = (reduce(acc1), reduce(acc2));
            let (n1, n2) = reaction(old1, old2);
            let (d1, d2) = (
                Lanes::store(_mm512_sub_ps(n1, r1)),
                Lanes::store(_mm512_sub_ps(n2, r2)),
            );
            let (mut acc1, mut acc2) = ([zero; 4], [zero; 4]);
            acc4(&m.phi2_1, &d1, &mut acc1);
            acc4(&m.phi2_2, &d2, &mut acc2);
            let (c1, c2) = (reduce(acc1), reduce(acc2));
            let err = _mm512_reduce_max_ps(_mm512_max_ps(_mm512_abs_ps(c1), _mm512_abs_ps(c2)));
            if err > tol_step && level > 0 {
                level -= 1;
                continue;
            }
            let (nu, nv) = (_mm512_add_ps(old1, c1), _mm512_add_ps(old2, c2));
            let moved = _mm512_reduce_max_ps(_mm512_max_ps(
                _mm512_abs_ps(_mm512_sub_ps(nu, u)),
                _mm512_abs_ps(_mm512_sub_ps(nv, v)),
            ));
            u = nu;
            v = nv;
            steps += 1;
            t += h;
            if err < 0.25 * tol_step && level + 1 < self.max_level(t) {
                level += 1;
            }
            if moved as f64 / h < p.tolerance {
                let (w1, w2) = widen::<16>(&Lanes::store(u).0, &Lanes::store(v).0);
                if let Some(done) = self.finish_if_steady(&w1, &w2, t, steps) {
                    return done;
                }
            }
        }
    }
}
