//! Linear Turing analysis of the RD-CNN (Appendix I): the conditions (7.4), spatial eigenvalues
//! (7.30), temporal eigenvalues (7.35) and the dispersion curve (7.38).

use serde::Serialize;

use super::params::RdCnnParams;

/// Which spatial spectrum to use for the modes of an M×N grid.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Spectrum {
    /// The chapter's continuous formula (7.30): k² = π²(m²/M² + n²/N²).
    #[default]
    Chapter,
    /// The exact eigenvalues of the discrete zero-flux Laplacian: 4sin²(πm/2M) + 4sin²(πn/2N).
    Discrete,
}

/// The Jacobian entries of the reaction term in the linear region (Appendix I, 7.22).
#[derive(Debug, Clone, Copy)]
pub struct Jacobian {
    pub fu: f64,
    pub fv: f64,
    pub gu: f64,
    pub gv: f64,
}

impl Jacobian {
    /// fu = µ+ε, fv = −s, gu = s, gv = µ−ε.
    pub fn of(p: &RdCnnParams) -> Self {
        Self {
            fu: p.mu + p.epsilon,
            fv: -p.s,
            gu: p.s,
            gv: p.mu - p.epsilon,
        }
    }
    /// tr A = fu + gv (7.24).
    pub fn trace(&self) -> f64 {
        self.fu + self.gv
    }
    /// |A| = fu·gv − fv·gu (7.25).
    pub fn det(&self) -> f64 {
        self.fu * self.gv - self.fv * self.gu
    }
}

/// The four Turing conditions (7.4), by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct TuringConditions {
    /// µ < 0: the homogeneous state is stable without diffusion (tr A < 0, 7.24).
    pub mu_negative: bool,
    /// µ² + s² > ε²: |A| > 0 (7.25, as used in 7.4).
    pub det_positive: bool,
    /// ε > −µ(d+1)/(d−1): d·fu + gv > 0 (7.36, first line).
    pub diffusion_destabilises: bool,
    /// [d(µ+ε)+(µ−ε)]²/(4d) > µ²−ε²+s²: min h(k²) < 0 (7.36, second line).
    pub band_exists: bool,
}

impl TuringConditions {
    /// Evaluate (7.4) for `p`.
    pub fn of(p: &RdCnnParams) -> Self {
        let (mu, eps, s, d) = (p.mu, p.epsilon, p.s, p.d);
        Self {
            mu_negative: mu < 0.0,
            det_positive: mu * mu + s * s > eps * eps,
            // For d > 1 this is ε > −µ(d+1)/(d−1); written as d·fu + gv > 0 it holds for any d.
            diffusion_destabilises: d * (mu + eps) + (mu - eps) > 0.0,
            band_exists: (d * (mu + eps) + (mu - eps)).powi(2) / (4.0 * d)
                > mu * mu - eps * eps + s * s,
        }
    }

    /// The conditions as (name, holds) pairs, in the chapter's order.
    pub fn named(&self) -> [(&'static str, bool); 4] {
        [
            ("mu_negative", self.mu_negative),
            ("det_positive", self.det_positive),
            ("diffusion_destabilises", self.diffusion_destabilises),
            ("band_exists", self.band_exists),
        ]
    }

    /// True when all four hold.
    pub fn all(&self) -> bool {
        self.named().iter().all(|(_, ok)| *ok)
    }

    /// The names of the conditions that fail.
    pub fn failing(&self) -> Vec<&'static str> {
        self.named()
            .iter()
            .filter(|(_, ok)| !ok)
            .map(|(n, _)| *n)
            .collect()
    }
}

/// Spatial eigenvalue k² of mode (m, n) on an M×N grid (7.30, or the discrete spectrum).
pub fn spatial_eigenvalue(m: usize, n: usize, rows: usize, cols: usize, spectrum: Spectrum) -> f64 {
    use std::f64::consts::PI;
    let (m, n, rows, cols) = (m as f64, n as f64, rows as f64, cols as f64);
    match spectrum {
        Spectrum::Chapter => PI * PI * (m * m / (rows * rows) + n * n / (cols * cols)),
        Spectrum::Discrete => {
            4.0 * (PI * m / (2.0 * rows)).sin().powi(2)
                + 4.0 * (PI * n / (2.0 * cols)).sin().powi(2)
        }
    }
}

/// The table of spatial eigenvalues k²(m, n), m < M, n < N (7.5 for the 4×4 grid).
pub fn spatial_eigenvalues(p: &RdCnnParams, spectrum: Spectrum) -> Vec<Vec<f64>> {
    (0..p.rows)
        .map(|m| {
            (0..p.cols)
                .map(|n| spatial_eigenvalue(m, n, p.rows, p.cols, spectrum))
                .collect()
        })
        .collect()
}

/// h(k²) = d·k⁴ − γ(d·fu + gv)·k² + γ²|A| (7.34).
pub fn h_of_k2(p: &RdCnnParams, k2: f64) -> f64 {
    let j = Jacobian::of(p);
    p.d * k2 * k2 - p.gamma * (p.d * j.fu + j.gv) * k2 + p.gamma * p.gamma * j.det()
}

/// The two temporal eigenvalues λ1,2(k²) of (7.35) as (re, im) pairs, λ1 the one with the
/// larger real part.
pub fn temporal_eigenvalues(p: &RdCnnParams, k2: f64) -> [(f64, f64); 2] {
    let j = Jacobian::of(p);
    let b = k2 * (1.0 + p.d) - p.gamma * j.trace();
    let disc = b * b - 4.0 * h_of_k2(p, k2);
    if disc >= 0.0 {
        let r = disc.sqrt();
        [(0.5 * (-b + r), 0.0), (0.5 * (-b - r), 0.0)]
    } else {
        let i = 0.5 * (-disc).sqrt();
        [(-0.5 * b, i), (-0.5 * b, -i)]
    }
}

/// The dispersion curve (7.38): the largest Re λ at k².
pub fn dispersion(p: &RdCnnParams, k2: f64) -> f64 {
    temporal_eigenvalues(p, k2)[0].0
}

/// A spatial mode (m, n) with its eigenvalue and growth rate.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Mode {
    pub m: usize,
    pub n: usize,
    pub k2: f64,
    pub re_lambda: f64,
}

impl Mode {
    /// (m, n) ≠ (0, 0) with Re λ > 0: inside the band Bu (7.37).
    pub fn unstable(&self) -> bool {
        (self.m, self.n) != (0, 0) && self.re_lambda > 0.0
    }
}

/// Every mode (m, n) of the grid with its k² and Re λ (7.38).
pub fn modes(p: &RdCnnParams, spectrum: Spectrum) -> Vec<Mode> {
    let mut out = Vec::with_capacity(p.cells());
    for m in 0..p.rows {
        for n in 0..p.cols {
            let k2 = spatial_eigenvalue(m, n, p.rows, p.cols, spectrum);
            out.push(Mode {
                m,
                n,
                k2,
                re_lambda: dispersion(p, k2),
            });
        }
    }
    out
}

/// The unstable modes: (m, n) ≠ (0, 0) with Re λ > 0, inside the band Bu (7.37).
pub fn unstable_modes(p: &RdCnnParams, spectrum: Spectrum) -> Vec<Mode> {
    modes(p, spectrum)
        .into_iter()
        .filter(Mode::unstable)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chapter_defaults_satisfy_all_four_conditions() {
        let c = TuringConditions::of(&RdCnnParams::default());
        assert!(c.all(), "{c:?}");
    }

    #[test]
    fn a_broken_condition_is_named() {
        let p = RdCnnParams {
            mu: 0.1,
            ..Default::default()
        };
        assert!(TuringConditions::of(&p).failing().contains(&"mu_negative"));
        let p = RdCnnParams {
            s: 0.5,
            ..Default::default()
        };
        assert_eq!(TuringConditions::of(&p).failing(), vec!["det_positive"]);
        let p = RdCnnParams {
            d: 1.0,
            ..Default::default()
        };
        assert!(TuringConditions::of(&p)
            .failing()
            .contains(&"diffusion_destabilises"));
    }

    #[test]
    fn spatial_eigenvalues_match_table_7_5_to_two_decimals() {
        // (7.5) as printed in the chapter.
        let printed = [
            [0.0, 0.62, 2.47, 5.55],
            [0.62, 1.23, 3.08, 6.17],
            [2.47, 3.08, 4.93, 8.02],
            [5.55, 6.17, 8.02, 11.10],
        ];
        let k2 = spatial_eigenvalues(&RdCnnParams::default(), Spectrum::Chapter);
        for (row, prow) in k2.iter().zip(printed) {
            for (v, pv) in row.iter().zip(prow) {
                assert!((v - pv).abs() <= 0.006, "{v} vs {pv}");
            }
        }
    }

    #[test]
    fn unstable_mode_counts_match_the_chapter() {
        let at = |g| unstable_modes(&RdCnnParams::with_gamma(g), Spectrum::Chapter).len();
        assert_eq!(at(5.0), 3);
        assert_eq!(at(20.0), 12);
        // At γ = 5 the two k² = 0.62 modes grow faster than the k² = 1.23 one (§7.2).
        let m = unstable_modes(&RdCnnParams::default(), Spectrum::Chapter);
        let fast: Vec<_> = m.iter().filter(|x| (x.k2 - 0.617).abs() < 0.01).collect();
        let slow = m.iter().find(|x| (x.k2 - 1.234).abs() < 0.01).unwrap();
        assert_eq!(fast.len(), 2);
        assert!(fast.iter().all(|f| f.re_lambda > slow.re_lambda));
    }

    #[test]
    fn discrete_spectrum_is_the_laplacian_spectrum() {
        // Eigenvalues of the zero-flux 5-point Laplacian on a 4×4 grid, compared with nalgebra.
        let p = RdCnnParams::default();
        let l = super::super::laplacian::Laplacian::new(p.rows, p.cols);
        let n = p.cells();
        let m = nalgebra::DMatrix::from_fn(n, n, |i, j| -l.dense()[i * n + j]);
        let mut eig: Vec<f64> = m.symmetric_eigenvalues().iter().copied().collect();
        eig.sort_by(f64::total_cmp);
        let mut k2: Vec<f64> = spatial_eigenvalues(&p, Spectrum::Discrete)
            .concat()
            .into_iter()
            .collect();
        k2.sort_by(f64::total_cmp);
        for (a, b) in eig.iter().zip(&k2) {
            assert!((a - b).abs() < 1e-9, "{a} vs {b}");
        }
    }

    #[test]
    fn dispersion_is_negative_at_zero_and_inside_band_positive() {
        let p = RdCnnParams::default();
        assert!(dispersion(&p, 0.0) < 0.0);
        assert!(dispersion(&p, 0.62) > 0.0);
        assert!(dispersion(&p, 5.0) < 0.0);
        // λ solves λ² + λ[k²(1+d) − γ tr] + h = 0 (7.33).
        for k2 in [0.1, 0.62, 3.0] {
            let j = Jacobian::of(&p);
            for (re, im) in temporal_eigenvalues(&p, k2) {
                assert_eq!(im, 0.0);
                let b = k2 * (1.0 + p.d) - p.gamma * j.trace();
                let r = re * re + re * b + h_of_k2(&p, k2);
                assert!(r.abs() < 1e-6 * (1.0 + re * re), "{r}");
            }
        }
    }
}
