//! The integrator's portable arithmetic: single-precision matrix–vector products as fused
//! multiply-adds in one fixed order (the order every path keeps, so that all give
//! bit-identical results), the reaction term, and the conversions to double precision.

/// The float type of the integrator's hot loop. The matrices and states are held in single
/// precision (twice the SIMD width); the equilibrium jump, the final derivative test and
/// everything returned are double precision. Rounding (≈ 1e-7 relative) stays far below the
/// steady-state tolerance.
pub(super) type F = f32;

/// max without NaN bookkeeping (the states are finite): compiles to one `maxps`.
#[inline(always)]
pub(super) fn fmax<T: PartialOrd>(a: T, b: T) -> T {
    if a > b {
        a
    } else {
        b
    }
}

/// `out = m·x` for a column-major `n × n` matrix in double precision (the equilibrium jump;
/// not in the hot loop).
#[inline(always)]
pub(super) fn matvec64(m: &[f64], x: &[f64], out: &mut [f64]) {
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
pub(super) const PORTABLE_HW_FMA: bool = cfg!(any(target_feature = "fma", target_arch = "aarch64"));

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
pub(super) fn sum_via_f64(a: F, b: F, c: F) -> (f64, bool) {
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
pub(super) fn fma_via_f64(a: F, b: F, c: F) -> F {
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
pub(super) fn fma_column<const N: usize, const HW: bool>(
    n: usize,
    col: &[F],
    xj: F,
    acc: &mut [F; N],
) {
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
pub(super) fn acc4<const N: usize, const HW: bool>(
    n: usize,
    m: &[F],
    x: &[F],
    acc: &mut [[F; N]; 4],
) {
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
pub(super) fn matvec_sum<const N: usize, const HW: bool>(
    n: usize,
    terms: &[(&[F], &[F])],
    out: &mut [F],
) {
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
pub(super) fn reaction_n(a1: F, a2: F, s: F, u: &[F], v: &[F], n1: &mut [F], n2: &mut [F]) {
    for c in 0..u.len() {
        let (y1, y2) = (u[c].clamp(-1.0, 1.0), v[c].clamp(-1.0, 1.0));
        n1[c] = a1 * y1 - s * y2;
        n2[c] = s * y1 + a2 * y2;
    }
}

/// The integrator's single-precision state as double precision.
#[inline(always)]
pub(super) fn widen<const N: usize>(u: &[F; N], v: &[F; N]) -> ([f64; N], [f64; N]) {
    (u.map(f64::from), v.map(f64::from))
}
