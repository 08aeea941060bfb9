//! The integrator: the portable settle loop (ETD2RK steps on a step ladder, the equilibrium
//! jump, the steady-state test) and the explicit-Euler reference.

use super::arith::{fmax, matvec_sum, reaction_n, widen, F};
use super::snap::Snap;
use super::MAX_SETTLE_ATTEMPTS;
use super::{output, RdCnn, Settled, LATE_SETTLE_TIME, MAX_EULER_STEPS, MAX_INITIAL_STATE};
use crate::cnn::params::MAX_CELLS;
use crate::cnn::pattern::Pattern;
use crate::error::{Error, Result};

impl RdCnn {
    /// How many rungs of the step ladder may be used at time `t`. With the reaction explicit, a
    /// large step can make a slow, non-saturated steady state numerically unstable, so that the
    /// settle circles it instead of converging; a settle still running after
    /// [`LATE_SETTLE_TIME`] time units (most have settled by then) climbs one rung less for
    /// each further such interval, down to the first rung.
    #[inline(always)]
    pub(super) fn max_level(&self, t: f64) -> usize {
        let late = (t / LATE_SETTLE_TIME) as usize;
        self.steps_h.len().saturating_sub(late).max(1)
    }

    pub(super) fn check_input(&self, x1: &[f64], x2: &[f64]) -> Result<()> {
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
    pub(super) fn derivative(&self, x1: &[f64], x2: &[f64], f1: &mut [f64], f2: &mut [f64]) -> f64 {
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

    pub(super) fn finish(
        &self,
        x1: &[f64],
        x2: &[f64],
        time: f64,
        steps: u32,
        converged: bool,
    ) -> Settled {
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

    /// The settle loop. `N` is the grid size when it is known at compile time (16), or
    /// [`MAX_CELLS`] for any grid, with the real size read from `self`.
    #[inline(always)]
    pub(super) fn settle_core<const N: usize, const HW: bool>(
        &self,
        x1: &[f64],
        x2: &[f64],
    ) -> Settled {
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
    pub(super) fn finish_if_steady(
        &self,
        x1: &[f64],
        x2: &[f64],
        t: f64,
        steps: u32,
    ) -> Option<Settled> {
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
