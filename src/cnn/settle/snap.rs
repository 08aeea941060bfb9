//! The equilibrium jump of [`RdCnn::settle`](super::RdCnn::settle) (step 2 of the module's
//! description): the bound on the linear flow in the region "layer 1 saturated, layer 2
//! linear", and the jump itself.

use super::arith::{fmax, matvec64, F};
use super::{RdCnn, Settled};

/// In the region "layer 1 saturated, layer 2 linear" the errors from the equilibrium obey
/// δx2' = ((µ−ε)I + D2∇²)δx2 and δx1' = (−I + D1∇²)δx1 − s·δx2. Both matrices are Metzler with
/// constant row sums (µ−ε and −1), so ‖e^{tM}‖∞ = e^{t·rowsum}; hence ‖δx2(t)‖ ≤ ‖δx2(0)‖ and
/// ‖δx1(t)‖ ≤ ‖δx1(0)‖ + s·max_t (e^{−t} − e^{bt})/(−1 − b)·‖δx2(0)‖ with b = µ−ε < 0.
pub(super) fn snap_gain(s: f64, b: f64) -> f64 {
    if !(b < 0.0) {
        return f64::INFINITY;
    }
    if (b + 1.0).abs() < 1e-9 {
        // lim (e^{−t} − e^{bt})/(−1−b) = t·e^{−t}, maximal at t = 1.
        return s.abs() / std::f64::consts::E;
    }
    // (e^{−t} − e^{bt})/(−1−b) is maximal where e^{−t} = −b·e^{bt}: t = −ln(−b)/(1+b).
    let t = -(-b).ln() / (1.0 + b);
    s.abs() * ((-t).exp() - (b * t).exp()) / (-1.0 - b)
}

/// The equilibrium jump of [`RdCnn::settle`]: the last region's equilibrium and margins.
pub(super) struct Snap<const N: usize> {
    /// The region whose equilibrium was last computed (sign bits of x1), and its margins.
    cand: Option<(u64, f64, f64)>,
    e1: [f64; N],
    e2: [f64; N],
}

impl<const N: usize> Snap<N> {
    pub(super) fn new() -> Self {
        Self {
            cand: None,
            e1: [0.0; N],
            e2: [0.0; N],
        }
    }

    /// With the state (u, v) in the region "layer 1 saturated (signs `signs`), layer 2 linear":
    /// may the settle jump to that region's equilibrium (now in `e1`, `e2`)?
    #[inline(never)]
    pub(super) fn try_jump(&mut self, cnn: &RdCnn, n: usize, u: &[F], v: &[F], signs: u64) -> bool {
        if !cnn.snap_gain.is_finite() {
            return false;
        }
        if self.cand.map(|(s, _, _)| s) != Some(signs) {
            let mut sign1 = [0.0f64; N];
            for (sc, &uc) in sign1.iter_mut().zip(u) {
                *sc = if uc > 0.0 { 1.0 } else { -1.0 };
            }
            matvec64(&cnn.eq1, &sign1[..n], &mut self.e1[..n]);
            matvec64(&cnn.eq2, &sign1[..n], &mut self.e2[..n]);
            let (mut m1, mut m2) = (f64::INFINITY, f64::INFINITY);
            for ((&e1, &e2), &sc) in self.e1.iter().zip(&self.e2).zip(&sign1).take(n) {
                m1 = m1.min(e1 * sc - 1.0);
                m2 = m2.min(1.0 - e2.abs());
            }
            self.cand = Some((signs, m1, m2));
        }
        let Some((_, m1, m2)) = self.cand else {
            return false;
        };
        let (mut dist1, mut dist2) = (0.0f64, 0.0f64);
        for c in 0..n {
            dist1 = fmax(dist1, (u[c] as f64 - self.e1[c]).abs());
            dist2 = fmax(dist2, (v[c] as f64 - self.e2[c]).abs());
        }
        // The flow there keeps |δx2(t)| ≤ |δx2(0)| and |δx1(t)| ≤ |δx1(0)| + gain·|δx2(0)|
        // (see `snap_gain`).
        m1 > 0.0 && m2 > 0.0 && dist2 < m2 && dist1 + cnn.snap_gain * dist2 < m1
    }

    /// The settled result at the equilibrium [`try_jump`](Self::try_jump) accepted.
    pub(super) fn finish(&self, cnn: &RdCnn, n: usize, t: f64, steps: u32) -> Settled {
        let (mut f1, mut f2) = ([0.0; N], [0.0; N]);
        let (e1, e2) = (&self.e1[..n], &self.e2[..n]);
        let res = cnn.derivative(e1, e2, &mut f1[..n], &mut f2[..n]);
        cnn.finish(e1, e2, t, steps, res < cnn.params.tolerance)
    }
}
