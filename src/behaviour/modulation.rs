//! The modulation of N basic behaviours: a point of the N-simplex (7.15) and the weighted sum
//! of the proposed rotations (7.16).

use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::perception::{project_to_simplex, Simplex};

/// Modulation parameters `(k_1, …, k_N)`, one per behaviour of a set, non-negative and summing
/// to 1 (7.15); for the chapter's set `(k_o, k_a, k_p)`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Modulation(Vec<f32>);

impl Modulation {
    /// The centre of the simplex, every weight `1/N` (N ≥ 1): the fixed mix, for the chapter's
    /// set `(1/3, 1/3, 1/3)` (Table 7.3).
    pub fn uniform(n: usize) -> Self {
        let n = n.max(1);
        Self(vec![1.0 / n as f32; n])
    }

    /// A checked modulation: at least one weight, each finite and ≥ 0, summing to 1 within
    /// 1e-4.
    pub fn new(k: Vec<f32>) -> Result<Self> {
        let bad = k.is_empty()
            || k.iter().any(|v| !v.is_finite() || *v < 0.0)
            || (sum_in_order(&k) - 1.0).abs() > 1e-4;
        if bad {
            return Err(Error::InvalidParam(format!(
                "modulation {k:?} must have at least one weight, each ≥ 0, summing to 1"
            )));
        }
        Ok(Self(k))
    }

    /// `n` weights drawn uniformly on the simplex (7.15), by [`Simplex::uniform`] (the one
    /// simplex implementation, shared with the action network).
    pub fn sample<R: Rng + ?Sized>(n: usize, rng: &mut R) -> Self {
        Self::from(Simplex::uniform(n, rng))
    }

    /// The Euclidean projection of any weights onto the simplex (used after the Appendix II
    /// exploration step), by [`project_to_simplex`]. Non-finite inputs give the uniform
    /// modulation.
    pub fn project(k: &[f32]) -> Self {
        let mut k: Vec<f64> = k.iter().map(|&v| f64::from(v)).collect();
        project_to_simplex(&mut k);
        Self::from(Simplex(k))
    }

    /// The weights, in the set's order.
    pub fn weights(&self) -> &[f32] {
        &self.0
    }

    /// N, the number of weights.
    pub fn len(&self) -> usize {
        self.0.len()
    }

    /// Never for a checked modulation.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// As a point of the action network's simplex.
    pub fn to_simplex(&self) -> Simplex {
        Simplex(self.0.iter().map(|&v| f64::from(v)).collect())
    }

    /// `AF = Σ_i k_i·A_i` (7.16), unclamped, summed in the set's order (for the chapter's set
    /// `k_o·Ao + k_a·Aa + k_p·Ap`); a missing proposal counts 0.
    pub fn combine(&self, proposals: &[f32]) -> f32 {
        let mut terms = self.0.iter().zip(proposals).map(|(k, a)| k * a);
        let first = terms.next().unwrap_or(0.0);
        terms.fold(first, |s, t| s + t)
    }
}

/// `Σ v` in order, starting from the first term (so no `0.0 +` changes the sign of a −0).
fn sum_in_order(v: &[f32]) -> f32 {
    let mut it = v.iter().copied();
    let first = it.next().unwrap_or(0.0);
    it.fold(first, |s, t| s + t)
}

impl From<Simplex> for Modulation {
    /// The weights of a simplex point, renormalised in f32 (a point whose weights sum to 0
    /// gives the uniform modulation).
    fn from(s: Simplex) -> Self {
        let k: Vec<f64> =
            s.0.iter()
                .map(|&v| if v.is_finite() { v.max(0.0) } else { 0.0 })
                .collect();
        let sum: f64 = k.iter().sum();
        if !(sum > 0.0) {
            return Self::uniform(k.len());
        }
        Self(k.iter().map(|v| (v / sum) as f32).collect())
    }
}

impl From<Modulation> for Simplex {
    fn from(m: Modulation) -> Self {
        m.to_simplex()
    }
}
