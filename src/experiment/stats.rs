//! Mean and 95 % confidence interval over seeds (Student's t).

use serde::{Deserialize, Serialize};
use statrs::distribution::{ContinuousCDF, StudentsT};

/// A mean with the half-width of its 95 % confidence interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MeanCi {
    /// The sample mean.
    pub mean: f64,
    /// Half-width of the 95 % CI: t(0.975, n−1)·s/√n; 0 for a single sample.
    pub ci95: f64,
    /// Number of samples.
    pub n: usize,
}

impl std::fmt::Display for MeanCi {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let p = f.precision().unwrap_or(2);
        if self.n <= 1 {
            // One sample has no spread to show.
            return write!(f, "{:.p$}", self.mean);
        }
        write!(f, "{:.p$} ± {:.p$}", self.mean, self.ci95)
    }
}

/// Mean and 95 % CI of `xs` (NaN mean for an empty slice).
pub fn mean_ci95(xs: &[f64]) -> MeanCi {
    let n = xs.len();
    if n == 0 {
        return MeanCi {
            mean: f64::NAN,
            ci95: f64::NAN,
            n,
        };
    }
    let mean = xs.iter().sum::<f64>() / n as f64;
    if n == 1 {
        return MeanCi { mean, ci95: 0.0, n };
    }
    let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
    let t = StudentsT::new(0.0, 1.0, (n - 1) as f64)
        .map(|d| d.inverse_cdf(0.975))
        .unwrap_or(1.96);
    MeanCi {
        mean,
        ci95: t * (var / n as f64).sqrt(),
        n,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_values() {
        let m = mean_ci95(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0]);
        assert!((m.mean - 4.5).abs() < 1e-12);
        // s = 2.449, t(0.975, 7) = 2.3646 → 2.3646·2.449/√8 = 2.048.
        assert!((m.ci95 - 2.0478).abs() < 1e-3, "{}", m.ci95);
        assert_eq!(mean_ci95(&[3.0]).ci95, 0.0);
        assert!(mean_ci95(&[]).mean.is_nan());
    }
}
