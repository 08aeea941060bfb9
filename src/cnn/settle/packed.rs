//! The 4 × 4 kernels' matrices: each rung's ETD matrices of both layers, copied into 64-byte
//! aligned 16 × 16 blocks that the AVX-512 and AVX2 kernels read column by column.

use super::arith::F;
use super::etd::EtdMatrices;

/// One 16 × 16 matrix, column-major, 64-byte aligned: `acc4` reads each column with
/// `vmovaps`, which faults on an address that is not a multiple of 64, so the alignment is
/// part of the type rather than a property of where the matrix happens to sit.
#[derive(Debug, Clone)]
#[repr(C, align(64))]
pub(super) struct Matrix16(pub(super) [F; 256]);

/// One rung's ETD matrices for both layers (read by this kernel and the AVX2 one).
#[derive(Debug, Clone)]
pub(super) struct Packed16 {
    pub(super) exp1: Matrix16,
    pub(super) phi1_1: Matrix16,
    pub(super) phi2_1: Matrix16,
    pub(super) exp2: Matrix16,
    pub(super) phi1_2: Matrix16,
    pub(super) phi2_2: Matrix16,
}

impl Packed16 {
    pub(super) fn new(l1: &EtdMatrices, l2: &EtdMatrices) -> Box<Self> {
        let copy = |m: &[F]| -> Matrix16 { Matrix16(m.try_into().expect("a 16 × 16 matrix")) };
        Box::new(Self {
            exp1: copy(&l1.exp),
            phi1_1: copy(&l1.phi1),
            phi2_1: copy(&l1.phi2),
            exp2: copy(&l2.exp),
            phi1_2: copy(&l2.phi1),
            phi2_2: copy(&l2.phi2),
        })
    }
}
