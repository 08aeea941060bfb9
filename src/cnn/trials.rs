//! The chapter's pattern statistics (§7.2): Table 7.1 (random trials), Fig. 7.6 (corner subsets)
//! and Fig. 7.8 (basins of attraction when two corner inputs sweep [−1, 1]²).
//!
//! Initial conditions are drawn sequentially from one ChaCha8 stream seeded by the caller, then
//! settled in parallel: the histogram is the same for any number of threads.

use std::collections::HashMap;

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::Serialize;

use super::settle::RdCnn;
use crate::error::{Error, Result};

/// Half-width of the second layer's random initial states, U[−0.005, 0.005] (§7.2).
pub const X2_NOISE: f64 = 0.005;

/// The first-layer values of the trials of Table 7.1: negative saturation, linear, positive.
pub const X1_LEVELS: [f64; 3] = [-3.0, 0.0, 3.0];

/// One initial condition: first and second layer, row-major.
#[derive(Debug, Clone, PartialEq)]
pub struct Initial {
    pub x1: Vec<f64>,
    pub x2: Vec<f64>,
}

/// How often one pattern emerged.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PatternCount {
    /// The code (7.6).
    pub code: u64,
    /// Trials that settled to it.
    pub count: usize,
    /// count / trials.
    pub fraction: f64,
    /// Every trial that settled to it had every first-layer cell saturated.
    pub saturated: bool,
}

/// The histogram of steady-state patterns over a set of trials, most frequent first.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Histogram {
    pub trials: usize,
    pub converged: usize,
    pub patterns: Vec<PatternCount>,
}

/// The most trials one histogram takes (memory for the initial conditions grows with it).
pub const MAX_TRIALS: usize = 10_000_000;

/// The largest basin-map resolution (res² settles).
pub const MAX_RES: usize = 2001;

fn check_trials(trials: usize) -> Result<()> {
    if trials == 0 {
        return Err(Error::InvalidParam("trials must be at least 1".into()));
    }
    if trials > MAX_TRIALS {
        return Err(Error::InvalidParam(format!(
            "at most {MAX_TRIALS} trials (got {trials})"
        )));
    }
    Ok(())
}

fn x2_noise(rng: &mut ChaCha8Rng, n: usize) -> Vec<f64> {
    (0..n)
        .map(|_| rng.random_range(-X2_NOISE..=X2_NOISE))
        .collect()
}

/// Table 7.1's trials: every x1 from {−3, 0, 3}, every x2 from U[−0.005, 0.005].
pub fn random_trials(cells: usize, trials: usize, seed: u64) -> Result<Vec<Initial>> {
    check_trials(trials)?;
    let mut rng = crate::rng::rng_stream(seed, crate::rng::STREAM_TRIALS);
    Ok((0..trials)
        .map(|_| {
            let x1 = (0..cells)
                .map(|_| X1_LEVELS[rng.random_range(0..3)])
                .collect();
            Initial {
                x1,
                x2: x2_noise(&mut rng, cells),
            }
        })
        .collect())
}

/// The corners of Fig. 7.6's subsets: (1,1), (1,4), (4,1), (4,4) for subsets 1..=4, and the
/// pattern each makes dominant.
pub const SUBSETS: [([f64; 4], u64); 4] = [
    ([3.0, -3.0, 3.0, -3.0], 13107),
    ([-3.0, 3.0, -3.0, 3.0], 52428),
    ([-3.0, -3.0, 3.0, 3.0], 65280),
    ([3.0, 3.0, -3.0, -3.0], 255),
];

/// Cell indices of the corners (1,1), (1,M), (N,1), (M,N) of a grid.
pub fn corner_cells(rows: usize, cols: usize) -> [usize; 4] {
    [0, cols - 1, (rows - 1) * cols, rows * cols - 1]
}

/// Fig. 7.6's trials for subset `subset` (1..=4): the corners fixed, the other x1 from {−3, 0, 3}.
pub fn subset_trials(
    rows: usize,
    cols: usize,
    subset: usize,
    trials: usize,
    seed: u64,
) -> Result<Vec<Initial>> {
    if !(1..=4).contains(&subset) {
        return Err(Error::InvalidParam(format!(
            "subset must be 1..=4 (got {subset})"
        )));
    }
    let corners = corner_cells(rows, cols);
    let values = SUBSETS[subset - 1].0;
    let mut out = random_trials(rows * cols, trials, seed)?;
    for init in &mut out {
        for (c, v) in corners.iter().zip(values) {
            init.x1[*c] = v;
        }
    }
    Ok(out)
}

/// Settle every trial (in parallel) and count the patterns, most frequent first (ties by code).
pub fn histogram(cnn: &RdCnn, trials: &[Initial]) -> Result<Histogram> {
    Ok(count(&settle_all(cnn, trials)?))
}

/// Settle every trial in parallel: (code, saturated, converged) in trial order.
fn settle_all(cnn: &RdCnn, trials: &[Initial]) -> Result<Vec<(u64, bool, bool)>> {
    check_trials(trials.len())?;
    trials
        .par_iter()
        .map(|t| {
            cnn.settle(&t.x1, &t.x2)
                .map(|s| (s.pattern.code, s.saturated, s.converged))
        })
        .collect()
}

/// The histogram of settled trials, most frequent first (ties by code).
fn count(settled: &[(u64, bool, bool)]) -> Histogram {
    let mut counts: HashMap<u64, (usize, bool)> = HashMap::new();
    let mut converged = 0;
    for &(code, saturated, conv) in settled {
        converged += conv as usize;
        let e = counts.entry(code).or_insert((0, true));
        e.0 += 1;
        e.1 &= saturated;
    }
    let total = settled.len();
    let mut patterns: Vec<_> = counts
        .into_iter()
        .map(|(code, (count, saturated))| PatternCount {
            code,
            count,
            fraction: count as f64 / total as f64,
            saturated,
        })
        .collect();
    patterns.sort_by(|a, b| b.count.cmp(&a.count).then(a.code.cmp(&b.code)));
    Histogram {
        trials: total,
        converged,
        patterns,
    }
}

/// Fig. 7.8's basin map: x1 of C(1,N) (horizontal) and C(M,1) (vertical) swept over [−1, 1]² on
/// a `res × res` grid, every other x1 = 0, one x2 draw from U[−0.005, 0.005] shared by the whole
/// map (so the map depends on the two swept inputs only).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BasinMap {
    pub res: usize,
    /// Pattern code at (row r, column c): C(M,1) = 1 − 2r/(res−1) (top = +1), C(1,N) = −1 + 2c/(res−1).
    pub codes: Vec<u64>,
    /// The histogram of the map's patterns.
    pub histogram: Histogram,
}

impl BasinMap {
    /// Number of distinct patterns.
    pub fn distinct(&self) -> usize {
        self.histogram.patterns.len()
    }
}

/// The swept value of sample `i` of `res` over [−1, 1].
pub fn sweep_value(i: usize, res: usize) -> f64 {
    if res == 1 {
        0.0
    } else {
        -1.0 + 2.0 * i as f64 / (res - 1) as f64
    }
}

/// Compute Fig. 7.8's basin map.
pub fn basins(cnn: &RdCnn, res: usize, seed: u64) -> Result<BasinMap> {
    let p = cnn.params();
    let (rows, cols) = (p.rows, p.cols);
    if rows < 2 || cols < 2 {
        return Err(Error::InvalidParam(
            "basins need at least 2 rows and 2 columns".into(),
        ));
    }
    let corners = corner_cells(rows, cols);
    let (right, left) = (corners[1], corners[2]);
    basins_with(cnn, res, seed, |r, l| {
        let mut x1 = vec![0.0; rows * cols];
        x1[right] = r;
        x1[left] = l;
        x1
    })
}

/// A basin map like [`basins`], but with the first-layer state of each sample given by
/// `x1_of(right, left)` for the swept (Right, Left) inputs in [−1, 1]² (Fig. 7.15: the inputs
/// pass through learned sensing neurons). Same layout and shared x2 draw as [`basins`].
pub fn basins_with<F>(cnn: &RdCnn, res: usize, seed: u64, x1_of: F) -> Result<BasinMap>
where
    F: Fn(f64, f64) -> Vec<f64>,
{
    if !(2..=MAX_RES).contains(&res) {
        return Err(Error::InvalidParam(format!(
            "res must be between 2 and {MAX_RES} (got {res})"
        )));
    }
    let cells = cnn.cells();
    let mut rng = crate::rng::rng_stream(seed, crate::rng::STREAM_TRIALS);
    let x2 = x2_noise(&mut rng, cells);
    let mut trials = Vec::with_capacity(res * res);
    for r in 0..res {
        for c in 0..res {
            let x1 = x1_of(sweep_value(c, res), -sweep_value(r, res));
            if x1.len() != cells {
                return Err(Error::InvalidParam(format!(
                    "x1 has {} cells, the grid {cells}",
                    x1.len()
                )));
            }
            trials.push(Initial { x1, x2: x2.clone() });
        }
    }
    // Settle once: the map's codes and its histogram come from the same results.
    let settled = settle_all(cnn, &trials)?;
    Ok(BasinMap {
        res,
        codes: settled.iter().map(|s| s.0).collect(),
        histogram: count(&settled),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cnn::RdCnnParams;

    #[test]
    fn table_7_1_four_patterns_dominate() {
        // A shortened Table 7.1 (1000 trials, fixed seed) with the acceptance bounds.
        let cnn = RdCnn::new(RdCnnParams::default()).unwrap();
        let h = histogram(&cnn, &random_trials(16, 1000, 1).unwrap()).unwrap();
        assert_eq!(h.converged, h.trials);
        let top: Vec<u64> = h.patterns.iter().take(4).map(|p| p.code).collect();
        for code in [255, 13107, 52428, 65280] {
            assert!(top.contains(&code), "{code} not in top four {top:?}");
        }
        let four: f64 = h.patterns.iter().take(4).map(|p| p.fraction).sum();
        assert!(four >= 0.88, "{four}");
        assert!(h
            .patterns
            .iter()
            .take(4)
            .all(|p| (0.20..=0.28).contains(&p.fraction)));
        // The others are listed too: some slow non-saturated steady states.
        assert!(h.patterns.len() > 4);
        assert!(h.patterns[4..].iter().any(|p| !p.saturated));
    }

    #[test]
    fn same_seed_same_histogram_other_seed_other_trials() {
        let cnn = RdCnn::new(RdCnnParams::default()).unwrap();
        let a = histogram(&cnn, &random_trials(16, 200, 9).unwrap()).unwrap();
        let b = histogram(&cnn, &random_trials(16, 200, 9).unwrap()).unwrap();
        assert_eq!(a, b);
        assert_ne!(
            random_trials(16, 5, 9).unwrap(),
            random_trials(16, 5, 10).unwrap()
        );
        assert!(random_trials(16, 0, 9).is_err());
    }

    #[test]
    fn each_subset_makes_its_pattern_dominant() {
        let cnn = RdCnn::new(RdCnnParams::default()).unwrap();
        for (i, (_, code)) in SUBSETS.iter().enumerate() {
            let h = histogram(&cnn, &subset_trials(4, 4, i + 1, 300, 4).unwrap()).unwrap();
            assert_eq!(h.patterns[0].code, *code, "subset {}", i + 1);
            assert!(
                h.patterns[0].fraction >= 0.75,
                "subset {}: {:?}",
                i + 1,
                h.patterns[0]
            );
        }
        assert!(subset_trials(4, 4, 5, 10, 1).is_err());
    }

    #[test]
    fn basins_at_gamma_20_are_many_and_complementary_about_the_origin() {
        let cnn = RdCnn::new(RdCnnParams::with_gamma(20.0)).unwrap();
        let map = basins(&cnn, 41, 1).unwrap();
        assert_eq!(map.codes.len(), 41 * 41);
        assert!((10..=90).contains(&map.distinct()), "{}", map.distinct());
        // Point-symmetric samples mostly carry complementary patterns (x2 noise breaks a few).
        let mut comp = 0;
        let mut total = 0;
        for r in 0..41 {
            for c in 0..41 {
                let a = map.codes[r * 41 + c];
                let b = map.codes[(40 - r) * 41 + (40 - c)];
                total += 1;
                comp += (a ^ b == 0xFFFF) as usize;
            }
        }
        assert!(comp * 10 >= total * 7, "{comp}/{total} complementary");
    }

    #[test]
    fn basins_with_the_raw_corners_is_fig_7_8() {
        let cnn = RdCnn::new(RdCnnParams::with_gamma(20.0)).unwrap();
        let raw = basins(&cnn, 21, 3).unwrap();
        let via = basins_with(&cnn, 21, 3, |right, left| {
            let mut x1 = vec![0.0; 16];
            x1[3] = right;
            x1[12] = left;
            x1
        })
        .unwrap();
        assert_eq!(raw, via);
        // A constant map (flat sensing neurons) gives one input state everywhere.
        let flat = basins_with(&cnn, 21, 3, |_, _| vec![0.0; 16]).unwrap();
        assert_eq!(flat.distinct(), 1);
        assert!(basins_with(&cnn, 21, 3, |_, _| vec![0.0; 3]).is_err());
    }
}
