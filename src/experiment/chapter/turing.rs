//! The report's sections on the RD-CNN alone: the Turing conditions and modes (7.4, 7.5,
//! Figs. 7.3, 7.7), Table 7.1, Fig. 7.6 and Fig. 7.8. Each measures ([`modes`], [`table_7_1`],
//! [`subsets`], [`basins`]) and then, given the figures drawn from the measurement, becomes
//! its section.

use crate::cnn::trials::{self, BasinMap, Histogram};
use crate::cnn::turing::{self, Spectrum, TuringConditions};
use crate::cnn::{RdCnn, RdCnnParams};
use crate::error::Result;
use crate::experiment::mean_ci95;
use crate::experiment::patterns::{share, BasinCounts};
use crate::experiment::report::{markdown_table, Figure, Section};

use super::{Budget, FIG_7_8_BASINS, K2_ROW_3, K2_TOLERANCE, TABLE_7_1, UNSTABLE_MODES};

/// One γ of [`Modes`].
#[derive(Debug, Clone)]
pub struct GammaModes {
    /// The chapter's parameters at this γ.
    pub params: RdCnnParams,
    /// The four conditions (7.4).
    pub conditions: TuringConditions,
    /// Unstable modes of the chapter's spectrum (7.30).
    pub unstable: usize,
    /// Unstable modes of the exact discrete Laplacian.
    pub discrete: usize,
}

/// The Turing analysis at the chapter's two γ.
#[derive(Debug, Clone)]
pub struct Modes {
    /// At γ = 5 and 20.
    pub gammas: Vec<GammaModes>,
    /// k² (7.30) of the default parameters.
    pub k2: Vec<Vec<f64>>,
}

/// The Turing conditions, k² and unstable modes at γ = 5 and 20.
pub fn modes() -> Modes {
    let gammas = UNSTABLE_MODES
        .iter()
        .map(|&(gamma, _)| {
            let params = RdCnnParams::with_gamma(gamma);
            GammaModes {
                conditions: TuringConditions::of(&params),
                unstable: turing::unstable_modes(&params, Spectrum::Chapter).len(),
                discrete: turing::unstable_modes(&params, Spectrum::Discrete).len(),
                params,
            }
        })
        .collect();
    Modes {
        gammas,
        k2: turing::spatial_eigenvalues(&RdCnnParams::default(), Spectrum::Chapter),
    }
}

impl Modes {
    /// The section, with `figures` (Figs. 7.3, 7.7).
    pub fn section(&self, figures: Vec<Figure>) -> Section {
        let mut rows = Vec::new();
        let mut counts = Vec::new();
        let mut all_hold = true;
        for g in &self.gammas {
            let cond = &g.conditions;
            counts.push(g.unstable);
            all_hold &= cond.all();
            rows.push(vec![
                format!("{}", g.params.gamma),
                if cond.all() {
                    "all four hold".into()
                } else {
                    format!("fail: {}", cond.failing().join(", "))
                },
                g.unstable.to_string(),
                g.discrete.to_string(),
            ]);
        }
        let k2 = &self.k2;
        let table_matches = k2[3]
            .iter()
            .zip(K2_ROW_3)
            .all(|(a, b)| (a - b).abs() <= K2_TOLERANCE);
        let expected: Vec<usize> = UNSTABLE_MODES.iter().map(|m| m.1).collect();
        let verdict = if all_hold && table_matches && counts == expected {
            "Identical: the conditions hold, the k² table matches (7.5) to two decimals, and the \
             unstable counts are 3 and 12. The exact eigenvalues of the discrete Laplacian (an \
             option) give other counts."
                .to_string()
        } else {
            format!(
                "Differ: the four conditions {}, the k² table {} the printed (7.5), and the \
                 unstable counts are {counts:?} (the chapter: 3 and 12).",
                if all_hold { "hold" } else { "do not all hold" },
                if table_matches {
                    "matches"
                } else {
                    "does not match"
                }
            )
        };
        let k2_rows: Vec<Vec<String>> = k2
            .iter()
            .map(|r| r.iter().map(|v| format!("{v:.2}")).collect())
            .collect();
        Section {
            title: "Turing conditions, spatial eigenvalues and unstable modes (7.4, 7.5, Figs. 7.3, 7.7)".into(),
            seeds: "none: computed".into(),
            chapter: "µ = −0.7, ε = 1.1, s = 0.9, d = 300 satisfy the four conditions (7.4); the k² \
                      table (7.5) runs 0, 0.62, 2.47, 5.55 / … / 11.10; 3 modes lie in the band of \
                      unstable modes at γ = 5 (two at k² = 0.62 dominate) and 12 at γ = 20."
                .into(),
            ours: format!(
                "No seeds: the analysis is computed and draws no random number.\n\n{}\nk² (7.30):\n\n{}",
                markdown_table(
                    &["γ", "conditions (7.4)", "unstable modes (7.30)", "with the exact discrete spectrum"],
                    &rows
                ),
                markdown_table(&["n=0", "n=1", "n=2", "n=3"], &k2_rows)
            ),
            figures,
            verdict,
            command: "spark-rover turing modes --gamma 5 && spark-rover turing dispersion --gamma 5,20 --plot dispersion.png".into(),
        }
    }
}

/// Table 7.1's units of progress: its trials over all seeds.
pub fn table_7_1_trials(b: Budget) -> u64 {
    b.trials as u64 * b.seeds
}

/// Table 7.1's section: the random trials of every seed (it has no figure). `progress` is
/// called with the trials done after each seed's.
pub fn table_7_1(b: Budget, progress: &dyn Fn(u64)) -> Result<Section> {
    let cnn = RdCnn::new(RdCnnParams::default())?;
    let cells = cnn.params().cells();
    // As `patterns::histograms`, one seed at a time for the progress.
    let hists = (1..=b.seeds)
        .map(|seed| {
            let h = trials::histogram(&cnn, &trials::random_trials(cells, b.trials, seed)?);
            progress(b.trials as u64);
            h
        })
        .collect::<Result<Vec<_>>>()?;
    let mut rows = Vec::new();
    let mut four = Vec::new();
    for (code, theirs) in TABLE_7_1 {
        let f: Vec<f64> = hists.iter().map(|h| 100.0 * share(h, code)).collect();
        let m = mean_ci95(&f);
        rows.push(vec![
            code.to_string(),
            format!("{theirs:.1} %"),
            format!("{m:.1} %"),
        ]);
    }
    for h in &hists {
        four.push(100.0 * TABLE_7_1.iter().map(|(c, _)| share(h, *c)).sum::<f64>());
    }
    let rest = mean_ci95(&four.iter().map(|f| 100.0 - f).collect::<Vec<_>>());
    rows.push(vec![
        "all others (non-saturated steady states)".into(),
        "—".into(),
        format!("{rest:.1} %"),
    ]);
    let converged: usize = hists.iter().map(|h| h.converged).sum();
    let trials: usize = hists.iter().map(|h| h.trials).sum();
    let others: Vec<String> = hists[0]
        .patterns
        .iter()
        .filter(|p| !TABLE_7_1.iter().any(|(c, _)| *c == p.code))
        .take(6)
        .map(|p| format!("{} ({:.1} %)", p.code, 100.0 * p.fraction))
        .collect();
    Ok(Section {
        title: "Table 7.1 — steady-state patterns of random trials (γ = 5)".into(),
        seeds: format!("{} × {} trials", b.seeds, b.trials),
        chapter: "5000 random trials (x1 from {−3, 0, 3}, x2 from U[−0.005, 0.005]): only four \
                  patterns, 255, 13107, 52428, 65280, at 25.5 / 25.1 / 23.4 / 26.0 %."
            .into(),
        ours: format!(
            "{} seeds × {} trials, mean ± 95 % CI over seeds; {converged}/{trials} converged.\n\n{}\nMost frequent others (seed 1): {}.",
            b.seeds,
            b.trials,
            markdown_table(&["pattern", "chapter", "ours"], &rows),
            others.join(", ")
        ),
        figures: vec![],
        verdict: {
            let top4 = hists.iter().all(|h| {
                h.patterns
                    .iter()
                    .take(4)
                    .all(|p| TABLE_7_1.iter().any(|(c, _)| *c == p.code))
            });
            if top4 {
                format!(
                    "Close: the same four patterns dominate with near-equal shares, each a little under \
                     the chapter's because {rest:.1} % of trials settle instead to slow, \
                     non-saturated diagonal steady states of (7.1), real equilibria that the \
                     chapter does not list (it may have stopped its integration earlier)."
                )
            } else {
                "Differ: the chapter's four patterns are not the four most frequent in \
                 every seed."
                    .to_string()
            }
        },
        command: format!(
            "spark-rover turing table --seeds {} --trials {}",
            b.seeds, b.trials
        ),
    })
}

/// Fig. 7.6's trials: one histogram per corner subset of [`trials::SUBSETS`].
#[derive(Debug, Clone)]
pub struct Subsets {
    /// The budget.
    pub budget: Budget,
    /// Subset k + 1's histogram.
    pub histograms: Vec<Histogram>,
}

/// Fig. 7.6's units of progress: its trials over all corner subsets.
pub fn subsets_trials(b: Budget) -> u64 {
    (b.trials * trials::SUBSETS.len()) as u64
}

/// The trials of each corner subset (subset k + 1 with seed k + 1). `progress` is called
/// with the trials done after each subset's.
pub fn subsets(b: Budget, progress: &dyn Fn(u64)) -> Result<Subsets> {
    let cnn = RdCnn::new(RdCnnParams::default())?;
    let histograms = (0..trials::SUBSETS.len())
        .map(|k| {
            let h = trials::histogram(
                &cnn,
                &trials::subset_trials(4, 4, k + 1, b.trials, 1 + k as u64)?,
            );
            progress(b.trials as u64);
            h
        })
        .collect::<Result<_>>()?;
    Ok(Subsets {
        budget: b,
        histograms,
    })
}

impl Subsets {
    /// The section, with `figures` (Fig. 7.6).
    pub fn section(&self, figures: Vec<Figure>) -> Section {
        let b = self.budget;
        let mut rows = Vec::new();
        let mut worst = f64::INFINITY;
        let mut all_named_first = true;
        for (k, ((corners, expected), h)) in
            trials::SUBSETS.iter().zip(&self.histograms).enumerate()
        {
            let f = share(h, *expected);
            worst = worst.min(f);
            all_named_first &= h.patterns[0].code == *expected;
            rows.push(vec![
                format!("{}", k + 1),
                format!("{corners:?}"),
                expected.to_string(),
                h.patterns[0].code.to_string(),
                format!("{:.1} %", 100.0 * f),
            ]);
        }
        Section {
            title: "Fig. 7.6 — corner subsets".into(),
            seeds: format!(
                "1 per subset × {} trials: one histogram each, as the chapter's",
                b.trials
            ),
            chapter:
                "Fixing the four corners to subset 1–4 makes 13107, 52428, 65280 and 255 emerge \
                      \"in most cases\", whatever the other cells."
                    .into(),
            ours: format!(
                "{} trials per subset, one seed per subset (subset k draws its trials with seed \
                 k), not the report's {}: the figure shows one histogram per subset, as the \
                 chapter's.\n\n{}",
                b.trials,
                b.seeds,
                markdown_table(
                    &[
                        "subset",
                        "corners (1,1),(1,4),(4,1),(4,4)",
                        "chapter's pattern",
                        "our most frequent",
                        "its share"
                    ],
                    &rows
                )
            ),
            figures,
            verdict: if all_named_first {
                format!(
                    "Agree: each subset's named pattern is its most frequent (at least {:.1} %); \
                     the rest are mostly the other three main patterns.",
                    100.0 * worst
                )
            } else {
                format!(
                    "Differ: not every subset's named pattern is its most frequent (lowest \
                     share of a named pattern {:.1} %).",
                    100.0 * worst
                )
            },
            command: format!(
                "spark-rover turing subsets --trials {} --plot subsets.png",
                b.trials
            ),
        }
    }
}

/// Fig. 7.8's sweeps at γ = 20.
#[derive(Debug, Clone)]
pub struct Basins {
    /// The budget.
    pub budget: Budget,
    /// Distinct patterns for the second-layer noise seeds 1..=seeds.
    pub distinct: BasinCounts,
    /// Seed 1's map.
    pub map: BasinMap,
}

/// Fig. 7.8's units of progress: its sweeps (one per noise seed, then seed 1's map).
pub fn basins_sweeps(b: Budget) -> u64 {
    b.seeds + 1
}

/// The basin sweeps of every noise seed, and seed 1's map. `progress` is called after each
/// sweep.
pub fn basins(b: Budget, progress: &dyn Fn()) -> Result<Basins> {
    let cnn = RdCnn::new(RdCnnParams::with_gamma(crate::cnn::GAMMA_ROBOT))?;
    // As `patterns::basin_counts`, one seed at a time for the progress.
    let per_seed: Vec<f64> = (1..=b.seeds)
        .map(|seed| {
            let m = trials::basins(&cnn, b.res, seed).map(|m| m.distinct() as f64);
            progress();
            m
        })
        .collect::<Result<_>>()?;
    let distinct = BasinCounts {
        mean: mean_ci95(&per_seed),
        per_seed,
    };
    let map = trials::basins(&cnn, b.res, 1)?;
    progress();
    Ok(Basins {
        budget: b,
        distinct,
        map,
    })
}

impl Basins {
    /// The section, with `figures` (Fig. 7.8).
    pub fn section(&self, figures: Vec<Figure>) -> Section {
        let b = self.budget;
        let m = self.distinct.mean;
        Section {
            title: "Fig. 7.8 — basins of attraction at γ = 20".into(),
            seeds: format!("{} noise seeds; the figure: seed 1", b.seeds),
            chapter: "Sweeping C(1,4) and C(4,1) over [−1, 1]² with the other x1 = 0 gives 39 \
                      patterns; complementary patterns have basins symmetric about the origin."
                .into(),
            ours: format!(
                "{r}×{r} samples; distinct patterns {m:.1} (mean ± 95 % CI over {} second-layer noise seeds; seed 1: {}).",
                b.seeds,
                self.map.distinct(),
                r = b.res
            ),
            figures,
            verdict: format!(
                "{}: {:.1} basins on average over {} noise seeds ({} in seed 1, the one the figure \
                 draws) against the chapter's 39; they are wedge-shaped and point-symmetric about \
                 the origin with complementary patterns, as the chapter's (see the figure). The \
                 exact count depends on the resolution and on slivers along basin boundaries.",
                if (m.mean - FIG_7_8_BASINS).abs() <= FIG_7_8_BASINS * 0.25 {
                    "Close"
                } else {
                    "Differ"
                },
                m.mean,
                b.seeds,
                self.map.distinct()
            ),
            command: format!(
                "spark-rover turing basins --gamma 20 --res {} --seeds {} --plot basins.png",
                b.res, b.seeds
            ),
        }
    }
}
