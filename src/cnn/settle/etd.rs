//! The exponential-integrator (ETD2RK) matrices of one layer, built once per step size in
//! [`RdCnn::new`](super::RdCnn::new).

use nalgebra::DMatrix;

use super::arith::F;

/// The exponential-integrator matrices of one layer at one step h.
#[derive(Debug, Clone)]
pub(super) struct EtdMatrices {
    pub(super) exp: Vec<F>,
    pub(super) phi1: Vec<F>,
    pub(super) phi2: Vec<F>,
}

impl EtdMatrices {
    /// For L = −I + diffusion·∇², from the eigen-decomposition ∇² = V·diag(κ)·Vᵀ.
    pub(super) fn new(
        eig: &nalgebra::SymmetricEigen<f64, nalgebra::Dyn>,
        diffusion: f64,
        h: f64,
    ) -> Self {
        let v = &eig.eigenvectors;
        let build = |f: &dyn Fn(f64) -> f64| {
            let d = DMatrix::from_diagonal(&eig.eigenvalues.map(|k| f(-1.0 + diffusion * k)));
            to_col_major(&(v * d * v.transpose()))
                .into_iter()
                .map(|x| x as F)
                .collect()
        };
        // l ≤ −1 for every mode: no division by zero.
        Self {
            exp: build(&|l| (h * l).exp()),
            phi1: build(&|l| ((h * l).exp() - 1.0) / l),
            phi2: build(&|l| ((h * l).exp() - 1.0 - h * l) / (l * l * h)),
        }
    }
}

pub(super) fn to_col_major(m: &DMatrix<f64>) -> Vec<f64> {
    // nalgebra stores column-major already.
    m.as_slice().to_vec()
}
