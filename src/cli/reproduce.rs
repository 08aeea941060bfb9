//! `spark-rover reproduce`: every result of the chapter in one command, written to
//! `DIR/REPORT.md` with its figures, the chapter's numbers beside ours (issue 7).

use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};

use crate::cnn::trials::{self, Histogram};
use crate::cnn::turing::{self, Spectrum, TuringConditions};
use crate::cnn::{RdCnn, RdCnnParams};
use crate::error::{Error, Result};
use crate::experiment::report::{markdown_table, Report, Section};
use crate::experiment::{mean_ci95, MeanCi};
use crate::plot;

/// Arguments of `spark-rover reproduce`.
#[derive(Debug, Args)]
#[command(after_help = "\
Examples:
  spark-rover reproduce                       # everything, into ./reproduction
  spark-rover reproduce --quick --out /tmp/r  # fewer trials and seeds, under a minute

Writes DIR/REPORT.md (one section per result: the chapter's numbers beside ours, the figure,
a sentence on where they agree, the command that regenerates the section) and the figures.")]
pub struct ReproduceArgs {
    /// Output folder (created if missing).
    #[arg(long, value_name = "DIR", default_value = "reproduction")]
    pub out: PathBuf,
    /// Seeds for the results that are averaged over seeds.
    #[arg(long, value_name = "N", default_value_t = 8)]
    pub seeds: u64,
    /// Fewer trials and seeds: a smoke test in under a minute.
    #[arg(long)]
    pub quick: bool,
}

/// The sizes of one reproduction.
#[derive(Debug, Clone, Copy)]
pub struct Budget {
    /// Seeds for seed-averaged results.
    pub seeds: u64,
    /// Trials per seed for Table 7.1 and per subset for Fig. 7.6.
    pub trials: usize,
    /// Samples per axis of Fig. 7.8.
    pub res: usize,
}

impl Budget {
    fn of(args: &ReproduceArgs) -> Result<Self> {
        if args.seeds == 0 {
            return Err(Error::InvalidParam("--seeds must be at least 1".into()));
        }
        Ok(if args.quick {
            Budget {
                seeds: args.seeds.min(3),
                trials: 400,
                res: 51,
            }
        } else {
            Budget {
                seeds: args.seeds,
                trials: 1000,
                res: 101,
            }
        })
    }
}

fn progress(len: u64) -> ProgressBar {
    if !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(len);
    bar.set_style(
        ProgressStyle::with_template("{spinner} [{elapsed_precise}] {bar:30} {pos}/{len} {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar
}

fn prepare_out(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| Error::Unwritable {
        path: dir.to_path_buf(),
        reason: e.to_string(),
    })?;
    plot::check_output(&dir.join("probe.png")).map(|_| ())
}

/// Run the reproduction.
pub fn run(args: ReproduceArgs) -> Result<()> {
    let budget = Budget::of(&args)?;
    prepare_out(&args.out)?;
    let bar = progress(4);
    let mut report = Report {
        preamble: vec![
            format!(
                "Made by `spark-rover reproduce{}` (spark-rover {}), {} seeds.",
                if args.quick { " --quick" } else { "" },
                env!("CARGO_PKG_VERSION"),
                budget.seeds
            ),
            "Every number below is computed by this run; the chapter's are quoted beside them."
                .into(),
        ],
        ..Report::default()
    };
    bar.set_message("Turing analysis");
    report.sections.push(modes_section(&args.out)?);
    bar.inc(1);
    bar.set_message("Table 7.1");
    report.sections.push(table_section(budget)?);
    bar.inc(1);
    bar.set_message("Fig. 7.6");
    report.sections.push(subsets_section(&args.out, budget)?);
    bar.inc(1);
    bar.set_message("Fig. 7.8");
    report.sections.push(basins_section(&args.out, budget)?);
    bar.inc(1);
    bar.finish_and_clear();
    report.write(&args.out)?;
    for s in &report.sections {
        println!("== {}\n{}\n", s.title, s.ours);
    }
    println!("report written to {}", args.out.join("REPORT.md").display());
    Ok(())
}

fn modes_section(out: &Path) -> Result<Section> {
    let mut rows = Vec::new();
    let mut curves = Vec::new();
    let mut counts = Vec::new();
    let mut all_hold = true;
    for gamma in [5.0, 20.0] {
        let p = RdCnnParams::with_gamma(gamma);
        let cond = TuringConditions::of(&p);
        let unstable = turing::unstable_modes(&p, Spectrum::Chapter);
        let discrete = turing::unstable_modes(&p, Spectrum::Discrete);
        counts.push(unstable.len());
        all_hold &= cond.all();
        rows.push(vec![
            format!("{gamma}"),
            if cond.all() {
                "all four hold".into()
            } else {
                format!("fail: {}", cond.failing().join(", "))
            },
            unstable.len().to_string(),
            discrete.len().to_string(),
        ]);
        let modes = turing::modes(&p, Spectrum::Chapter);
        let k2_max = modes.iter().map(|m| m.k2).fold(0.0, f64::max) * 1.05;
        curves.push(plot::DispersionCurve {
            gamma,
            curve: (0..=400)
                .map(|i| {
                    let k2 = k2_max * i as f64 / 400.0;
                    (k2, turing::dispersion(&p, k2))
                })
                .collect(),
            modes,
        });
    }
    plot::dispersion(&out.join("fig_7_3_7_7_dispersion.png"), &curves)?;
    let k2 = turing::spatial_eigenvalues(&RdCnnParams::default(), Spectrum::Chapter);
    let printed = [5.55, 6.17, 8.02, 11.10];
    let table_matches = k2[3]
        .iter()
        .zip(printed)
        .all(|(a, b)| (a - b).abs() <= 0.006);
    let verdict = if all_hold && table_matches && counts == [3, 12] {
        "Identical: the conditions hold, the k² table matches (7.5) to two decimals, and the \
         unstable counts are 3 and 12. The exact eigenvalues of the discrete Laplacian (an \
         option) give other counts."
            .to_string()
    } else {
        format!(
            "They differ: conditions hold: {all_hold}, k² table as printed: {table_matches}, \
             unstable counts {counts:?} (chapter: 3, 12)."
        )
    };
    let k2_rows: Vec<Vec<String>> = k2
        .iter()
        .map(|r| r.iter().map(|v| format!("{v:.2}")).collect())
        .collect();
    Ok(Section {
        title: "Turing conditions, spatial eigenvalues and unstable modes (7.4, 7.5, Figs. 7.3, 7.7)".into(),
        chapter: "µ = −0.7, ε = 1.1, s = 0.9, d = 300 satisfy the four conditions (7.4); the k² \
                  table (7.5) runs 0, 0.62, 2.47, 5.55 / … / 11.10; 3 modes lie in the band of \
                  unstable modes at γ = 5 (two at k² = 0.62 dominate) and 12 at γ = 20."
            .into(),
        ours: format!(
            "{}\nk² (7.30):\n\n{}",
            markdown_table(
                &["γ", "conditions (7.4)", "unstable modes (7.30)", "with the exact discrete spectrum"],
                &rows
            ),
            markdown_table(&["n=0", "n=1", "n=2", "n=3"], &k2_rows)
        ),
        figures: vec!["fig_7_3_7_7_dispersion.png".into()],
        verdict,
        command: "spark-rover turing modes --gamma 5 && spark-rover turing dispersion --gamma 5,20 --plot dispersion.png".into(),
    })
}

fn fraction_of(h: &Histogram, code: u64) -> f64 {
    h.patterns
        .iter()
        .find(|p| p.code == code)
        .map_or(0.0, |p| p.fraction)
}

fn table_section(b: Budget) -> Result<Section> {
    let cnn = RdCnn::new(RdCnnParams::default())?;
    let hists: Vec<Histogram> = (1..=b.seeds)
        .map(|seed| trials::histogram(&cnn, &trials::random_trials(16, b.trials, seed)?))
        .collect::<Result<_>>()?;
    let chapter = [(255u64, 25.5), (13107, 25.1), (52428, 23.4), (65280, 26.0)];
    let mut rows = Vec::new();
    let mut four = Vec::new();
    for (code, theirs) in chapter {
        let f: Vec<f64> = hists.iter().map(|h| 100.0 * fraction_of(h, code)).collect();
        let m = mean_ci95(&f);
        rows.push(vec![
            code.to_string(),
            format!("{theirs:.1} %"),
            format!("{m:.1} %"),
        ]);
    }
    for h in &hists {
        four.push(100.0 * chapter.iter().map(|(c, _)| fraction_of(h, *c)).sum::<f64>());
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
        .filter(|p| !chapter.iter().any(|(c, _)| *c == p.code))
        .take(6)
        .map(|p| format!("{} ({:.1} %)", p.code, 100.0 * p.fraction))
        .collect();
    Ok(Section {
        title: "Table 7.1 — steady-state patterns of random trials (γ = 5)".into(),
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
                    .all(|p| chapter.iter().any(|(c, _)| *c == p.code))
            });
            if top4 {
                format!(
                    "The same four patterns dominate with near-equal shares, each a little under \
                     the chapter's because {rest:.1} % of trials settle instead to slow, \
                     non-saturated diagonal steady states of (7.1), real equilibria that the \
                     chapter does not list (it may have stopped its integration earlier)."
                )
            } else {
                "They differ: the chapter's four patterns are not the four most frequent in \
                 every seed."
                    .to_string()
            }
        },
        command: "spark-rover turing table --trials 5000 --seed 1".into(),
    })
}

fn subsets_section(out: &Path, b: Budget) -> Result<Section> {
    let cnn = RdCnn::new(RdCnnParams::default())?;
    let mut rows = Vec::new();
    let mut panels = Vec::new();
    let mut worst = f64::INFINITY;
    let mut all_named_first = true;
    for (k, (corners, expected)) in trials::SUBSETS.iter().enumerate() {
        let h = trials::histogram(
            &cnn,
            &trials::subset_trials(4, 4, k + 1, b.trials, 1 + k as u64)?,
        )?;
        let f = fraction_of(&h, *expected);
        worst = worst.min(f);
        all_named_first &= h.patterns[0].code == *expected;
        rows.push(vec![
            format!("{}", k + 1),
            format!("{corners:?}"),
            expected.to_string(),
            h.patterns[0].code.to_string(),
            format!("{:.1} %", 100.0 * f),
        ]);
        panels.push(plot::SubsetBars {
            title: format!("Subset {} (corners {:?}) → {}", k + 1, corners, expected),
            bars: h
                .patterns
                .iter()
                .take(6)
                .map(|p| (p.code, p.fraction))
                .collect(),
        });
    }
    plot::subset_bars(&out.join("fig_7_6_subsets.png"), &panels)?;
    Ok(Section {
        title: "Fig. 7.6 — corner subsets".into(),
        chapter: "Fixing the four corners to subset 1–4 makes 13107, 52428, 65280 and 255 emerge \
                  \"in most cases\", whatever the other cells."
            .into(),
        ours: format!(
            "{} trials per subset.\n\n{}",
            b.trials,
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
        figures: vec!["fig_7_6_subsets.png".into()],
        verdict: if all_named_first {
            format!(
                "Agree: each subset's named pattern is its most frequent (at least {:.0} %); \
                 the rest are mostly the other three main patterns.",
                100.0 * worst
            )
        } else {
            format!(
                "They differ: not every subset's named pattern is its most frequent (lowest \
                 share of a named pattern {:.0} %).",
                100.0 * worst
            )
        },
        command: "spark-rover turing subsets --trials 2000".into(),
    })
}

fn basins_section(out: &Path, b: Budget) -> Result<Section> {
    let cnn = RdCnn::new(RdCnnParams::with_gamma(20.0))?;
    let distinct: Vec<f64> = (1..=b.seeds)
        .map(|seed| trials::basins(&cnn, b.res, seed).map(|m| m.distinct() as f64))
        .collect::<Result<_>>()?;
    let map = trials::basins(&cnn, b.res, 1)?;
    plot::basin_map(
        &out.join("fig_7_8_basins.png"),
        &map,
        &format!(
            "Basins of attraction (Fig. 7.8), γ = 20, {}×{}",
            b.res, b.res
        ),
    )?;
    let m: MeanCi = mean_ci95(&distinct);
    Ok(Section {
        title: "Fig. 7.8 — basins of attraction at γ = 20".into(),
        chapter: "Sweeping C(1,4) and C(4,1) over [−1, 1]² with the other x1 = 0 gives 39 \
                  patterns; complementary patterns have basins symmetric about the origin."
            .into(),
        ours: format!(
            "{r}×{r} samples; distinct patterns {m:.1} (mean ± 95 % CI over {} second-layer noise seeds; seed 1: {}).",
            b.seeds,
            map.distinct(),
            r = b.res
        ),
        figures: vec!["fig_7_8_basins.png".into()],
        verdict: format!(
            "{}: {:.0} basins against the chapter's 39 (wedge-shaped, point-symmetric about the \
             origin with complementary patterns: see the figure); the exact count depends on the \
             resolution and on slivers along basin boundaries.",
            if (m.mean - 39.0).abs() <= 39.0 * 0.25 { "Close" } else { "Different" },
            m.mean
        ),
        command: "spark-rover turing basins --gamma 20 --res 101 --plot basins.png".into(),
    })
}
