//! Building an [`RdCnn`]: validating its parameters, choosing its settle loop and
//! precomputing the integrator's matrices.

use nalgebra::DMatrix;

use super::etd::{to_col_major, EtdMatrices};
use super::kernel::{Kernel, KernelPath};
#[cfg(target_arch = "x86_64")]
use super::packed;
use super::snap::snap_gain;
use super::RdCnn;
use crate::cnn::laplacian::Laplacian;
use crate::cnn::params::RdCnnParams;
use crate::error::{Error, Result};

impl RdCnn {
    /// Validate `params` and precompute the integrator's matrices. The settle runs the
    /// CPU's fastest path, or the one [`KERNEL_ENV`](super::KERNEL_ENV) forces: an unknown
    /// value of it, or a path this CPU cannot run, is an [`Error::InvalidParam`] (see
    /// [`KernelPath::from_env`]).
    pub fn new(params: RdCnnParams) -> Result<Self> {
        Self::build(params, KernelPath::from_env()?)
    }

    /// As [`RdCnn::new`], but running `path` whatever [`KERNEL_ENV`](super::KERNEL_ENV) says
    /// (for tests and benches comparing paths in one process); an [`Error::InvalidParam`] if
    /// this CPU cannot run it ([`KernelPath::available`]).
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
                .map(|(l1, l2)| packed::Packed16::new(l1, l2))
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

    /// The parameters.
    pub fn params(&self) -> &RdCnnParams {
        &self.params
    }

    /// Number of cells.
    pub fn cells(&self) -> usize {
        self.n
    }
}
