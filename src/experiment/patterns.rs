//! Pattern statistics over seeds: Table 7.1's share of each pattern and Fig. 7.8's count of
//! basins, as mean ± 95 % CI over seeds (`turing table --seeds`, `turing basins --seeds` and
//! the reproduction report).

use serde::Serialize;

use crate::cnn::trials::{self, Histogram};
use crate::cnn::RdCnn;
use crate::error::Result;

use super::{mean_ci95, MeanCi};

/// Table 7.1's histogram of `trials` random trials for each seed 1..=`seeds`.
pub fn histograms(cnn: &RdCnn, trials: usize, seeds: u64) -> Result<Vec<Histogram>> {
    let cells = cnn.params().cells();
    (1..=seeds)
        .map(|seed| trials::histogram(cnn, &trials::random_trials(cells, trials, seed)?))
        .collect()
}

/// The fraction of `h`'s trials that settled to pattern `code` (0 if none did).
pub fn share(h: &Histogram, code: u64) -> f64 {
    h.patterns
        .iter()
        .find(|p| p.code == code)
        .map_or(0.0, |p| p.fraction)
}

/// One pattern's share of the trials over seeds.
#[derive(Debug, Clone, Serialize)]
pub struct Share {
    /// The pattern code.
    pub code: u64,
    /// Its share (%), mean ± 95 % CI over seeds.
    pub percent: MeanCi,
}

/// Every pattern's share over the seeds' histograms, in the order of their pooled count (ties
/// by code).
pub fn shares(hists: &[Histogram]) -> Vec<Share> {
    let mut pooled: std::collections::BTreeMap<u64, usize> = Default::default();
    for h in hists {
        for q in &h.patterns {
            *pooled.entry(q.code).or_default() += q.count;
        }
    }
    let mut codes: Vec<(u64, usize)> = pooled.into_iter().collect();
    codes.sort_by(|x, y| y.1.cmp(&x.1).then(x.0.cmp(&y.0)));
    codes
        .iter()
        .map(|&(code, _)| Share {
            code,
            percent: mean_ci95(
                &hists
                    .iter()
                    .map(|h| 100.0 * share(h, code))
                    .collect::<Vec<_>>(),
            ),
        })
        .collect()
}

/// Fig. 7.8's distinct patterns over second-layer noise seeds.
#[derive(Debug, Clone)]
pub struct BasinCounts {
    /// Each seed's count, seeds 1, 2, ….
    pub per_seed: Vec<f64>,
    /// Their mean ± 95 % CI.
    pub mean: MeanCi,
}

/// The distinct patterns of Fig. 7.8's sweep (`res` samples per axis) for each second-layer
/// noise seed 1..=`seeds`.
pub fn basin_counts(cnn: &RdCnn, res: usize, seeds: u64) -> Result<BasinCounts> {
    let per_seed: Vec<f64> = (1..=seeds)
        .map(|seed| trials::basins(cnn, res, seed).map(|m| m.distinct() as f64))
        .collect::<Result<_>>()?;
    Ok(BasinCounts {
        mean: mean_ci95(&per_seed),
        per_seed,
    })
}
