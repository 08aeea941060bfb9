//! The discrete Laplacian ∇² of an M×N grid with zero-flux borders (§7.3.2): a border cell's
//! missing neighbours are virtual cells equal to itself, so they carry no flux.

/// The 5-point zero-flux Laplacian on a `rows × cols` grid, cells row-major.
#[derive(Debug, Clone)]
pub struct Laplacian {
    rows: usize,
    cols: usize,
}

impl Laplacian {
    /// The Laplacian of a `rows × cols` grid.
    pub fn new(rows: usize, cols: usize) -> Self {
        Self { rows, cols }
    }

    /// `out = ∇² x`.
    #[inline]
    pub fn apply(&self, x: &[f64], out: &mut [f64]) {
        let (r, c) = (self.rows, self.cols);
        for i in 0..r {
            for j in 0..c {
                let k = i * c + j;
                let v = x[k];
                let up = if i > 0 { x[k - c] } else { v };
                let down = if i + 1 < r { x[k + c] } else { v };
                let left = if j > 0 { x[k - 1] } else { v };
                let right = if j + 1 < c { x[k + 1] } else { v };
                out[k] = up + down + left + right - 4.0 * v;
            }
        }
    }

    /// The Laplacian as a dense row-major `n × n` matrix, n = rows·cols.
    pub fn dense(&self) -> Vec<f64> {
        let n = self.rows * self.cols;
        let mut m = vec![0.0; n * n];
        let mut e = vec![0.0; n];
        let mut col = vec![0.0; n];
        for j in 0..n {
            e.iter_mut().for_each(|v| *v = 0.0);
            e[j] = 1.0;
            self.apply(&e, &mut col);
            for i in 0..n {
                m[i * n + j] = col[i];
            }
        }
        m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zero_flux_borders_conserve_the_sum_and_kill_constants() {
        let l = Laplacian::new(4, 4);
        let x: Vec<f64> = (0..16).map(|i| (i as f64 * 0.7).sin()).collect();
        let mut out = vec![0.0; 16];
        l.apply(&x, &mut out);
        // No flux through the border: the total is conserved.
        assert!(out.iter().sum::<f64>().abs() < 1e-12);
        l.apply(&[2.5; 16], &mut out);
        assert!(out.iter().all(|v| v.abs() < 1e-12));
    }

    #[test]
    fn a_corner_has_two_neighbours_an_inner_cell_four() {
        let l = Laplacian::new(4, 4);
        let mut e = [0.0; 16];
        let mut out = [0.0; 16];
        e[0] = 1.0;
        l.apply(&e, &mut out);
        assert_eq!(out[0], -2.0);
        assert_eq!((out[1], out[4]), (1.0, 1.0));
        e[0] = 0.0;
        e[5] = 1.0;
        l.apply(&e, &mut out);
        assert_eq!(out[5], -4.0);
        let d = l.dense();
        // Symmetric.
        for i in 0..16 {
            for j in 0..16 {
                assert_eq!(d[i * 16 + j], d[j * 16 + i]);
            }
        }
    }
}
