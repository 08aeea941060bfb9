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
use crate::experiment::report::{markdown_table, Figure, Report, Section};
use crate::experiment::{mean_ci95, MeanCi};
use crate::plot;

/// Arguments of `spark-rover reproduce`.
#[derive(Debug, Args)]
#[command(after_help = concat!("\
Examples:
  spark-rover reproduce                       # everything, into ./reproduction
  spark-rover reproduce --quick --out /tmp/r  # fewer trials and seeds, under a minute

Writes DIR/REPORT.md (one section per result: the chapter's numbers beside ours, the figure,
a sentence on where they agree, the command that regenerates the section) and the figures.
", crate::output::policy_help!()))]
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
    /// Replace an earlier reproduction in --out (its REPORT.md, figures and recordings).
    #[arg(long)]
    pub force: bool,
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
    /// Shortened experiment protocols (a smoke test).
    pub quick: bool,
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
                quick: true,
            }
        } else {
            Budget {
                seeds: args.seeds,
                trials: 1000,
                res: 101,
                quick: false,
            }
        })
    }
}

/// The reproduction's progress: a bar with a steady tick on a terminal, else one line per
/// section on stderr (Slurm, CI, a pipe), each with the elapsed time.
struct Progress {
    bar: ProgressBar,
    plain: bool,
    len: u64,
    start: std::time::Instant,
}

impl Progress {
    fn new(len: u64) -> Self {
        let plain = !std::io::stderr().is_terminal();
        let bar = if plain {
            ProgressBar::hidden()
        } else {
            let bar = ProgressBar::new(len);
            bar.set_style(
                ProgressStyle::with_template(
                    "{spinner} [{elapsed_precise}] {bar:30} {pos}/{len} {msg}",
                )
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
            );
            bar.enable_steady_tick(std::time::Duration::from_millis(200));
            bar
        };
        Self {
            bar,
            plain,
            len,
            start: std::time::Instant::now(),
        }
    }

    /// A section starts.
    fn set_message(&self, msg: &'static str) {
        if self.plain {
            eprintln!(
                "[{:>6.1} s] {}/{} {msg}",
                self.start.elapsed().as_secs_f64(),
                self.bar.position() + 1,
                self.len
            );
        }
        self.bar.set_message(msg);
    }

    fn inc(&self, n: u64) {
        self.bar.inc(n);
    }

    fn finish_and_clear(&self) {
        if self.plain {
            eprintln!("[{:>6.1} s] done", self.start.elapsed().as_secs_f64());
        }
        self.bar.finish_and_clear();
    }
}

/// [`Error::Interrupted`] once SIGINT or SIGTERM arrived: the reproduction stops between
/// sections (the experiments' episodes stop at their next tick, their recordings closed).
fn stop_if_interrupted() -> Result<()> {
    if crate::interrupt::interrupted() {
        return Err(Error::Interrupted(
            "the reproduction stopped; REPORT.md was not written".into(),
        ));
    }
    Ok(())
}

/// Run the reproduction.
pub fn run(args: ReproduceArgs) -> Result<()> {
    let budget = Budget::of(&args)?;
    // An earlier reproduction is kept unless --force (crate::output).
    crate::output::check_dir(&args.out, args.force, |name| {
        name == "REPORT.md"
            || name == crate::experiment::report::README_RESULTS_FILE
            || name.ends_with(".png")
            || name.ends_with(".mcap")
    })?;
    super::prepare_dir(&args.out)?;
    let bar = Progress::new(7);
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
    stop_if_interrupted()?;
    bar.set_message("Table 7.1");
    report.sections.push(table_section(budget)?);
    bar.inc(1);
    stop_if_interrupted()?;
    bar.set_message("Fig. 7.6");
    report.sections.push(subsets_section(&args.out, budget)?);
    bar.inc(1);
    stop_if_interrupted()?;
    bar.set_message("Fig. 7.8");
    report.sections.push(basins_section(&args.out, budget)?);
    bar.inc(1);
    stop_if_interrupted()?;
    bar.set_message("Table 7.2 (representation layer)");
    let repr = representation_section(&args.out, budget)?;
    report.sections.push(repr.0);
    bar.inc(1);
    stop_if_interrupted()?;
    bar.set_message("Table 7.3 (SPARK)");
    let spark = spark_section(&args.out, budget)?;
    report.sections.push(spark.0);
    bar.inc(1);
    stop_if_interrupted()?;
    bar.set_message("recordings");
    let recordings = record_episodes(&args.out, repr.1, spark.1)?;
    report.preamble.push(format!(
        "Recordings (open in Foxglove with `assets/foxglove-layout.json`): {}.",
        recordings
            .iter()
            .map(|r| format!("`{r}`"))
            .collect::<Vec<_>>()
            .join(", ")
    ));
    bar.finish_and_clear();
    // An interrupted reproduction writes no REPORT.md: its sections would be cut short.
    stop_if_interrupted()?;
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
        figures: vec![Figure::new(
            "fig_7_3_7_7_dispersion.png",
            "Figs. 7.3 and 7.7: Re λ(k²) at γ = 5 and 20 with the grid's modes, unstable ones filled",
        )],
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
        command: format!(
            "spark-rover turing table --seeds {} --trials {}",
            b.seeds, b.trials
        ),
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
        figures: vec![Figure::new(
            "fig_7_6_subsets.png",
            "Fig. 7.6: the most frequent patterns of each corner subset",
        )],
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
        command: format!(
            "spark-rover turing subsets --trials {} --plot subsets.png",
            b.trials
        ),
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
            "Basins of attraction (Fig. 7.8), γ = 20, {}×{} samples",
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
        figures: vec![Figure::new(
            "fig_7_8_basins.png",
            "Fig. 7.8: basins of attraction of C(1,4) × C(4,1) at γ = 20",
        )],
        verdict: format!(
            "{}: {:.0} basins against the chapter's 39 (wedge-shaped, point-symmetric about the \
             origin with complementary patterns: see the figure); the exact count depends on the \
             resolution and on slivers along basin boundaries.",
            if (m.mean - 39.0).abs() <= 39.0 * 0.25 { "Close" } else { "Different" },
            m.mean
        ),
        command: format!(
            "spark-rover turing basins --gamma 20 --res {} --seeds {} --plot basins.png",
            b.res, b.seeds
        ),
    })
}

/// An arena of the repository: `arenas/NAME` from the working folder, else from the crate's
/// own folder (so `reproduce` works from anywhere in a checkout).
fn arena_path(name: &str) -> PathBuf {
    let here = Path::new("arenas").join(name);
    if here.exists() {
        here
    } else {
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("arenas")
            .join(name)
    }
}

/// The figures of `list` (file, alt text) that exist in `out`, in the list's order.
fn existing(out: &Path, list: &[(&str, &str)]) -> Vec<Figure> {
    list.iter()
        .filter(|(f, _)| out.join(f).exists())
        .map(|(f, alt)| Figure::new(f, alt))
        .collect()
}

fn representation_section(
    out: &Path,
    b: Budget,
) -> Result<(Section, Option<crate::control::RepresentationBrain>)> {
    use crate::experiment::representation::{report, run_seeds, ReprArenas, ReprExperimentParams};
    let arenas = ReprArenas::load(
        &arena_path("representation-learning.ron"),
        &arena_path("representation-unknown.ron"),
    )?;
    let params = if b.quick {
        ReprExperimentParams {
            learning_cycles: 150,
            test_cycles: 20,
            basin_res: 31,
            ..ReprExperimentParams::default()
        }
    } else {
        ReprExperimentParams::default()
    };
    let seeds: Vec<u64> = (0..b.seeds).collect();
    let results = run_seeds(&arenas, &params, &seeds, None, None)?;
    plot::repr::figures(
        out,
        &arenas.learning,
        &crate::experiment::repr_figures::ReprFigures::of(&params, &results)?,
    )?;
    let brain = results.first().and_then(|r| r.brain.clone());
    let r = report(&params, results);
    let t = &r.table_7_2;
    let cell = |p: &crate::experiment::representation::PhaseStats| {
        (
            format!("{:.1}", p.nsteps),
            format!("{:.3}", p.pnew),
            p.failures,
        )
    };
    let cols = [
        (
            "phase 2, no context",
            cell(&t.phase2.no_context),
            "97.2",
            "0.013",
        ),
        ("phase 2, context", cell(&t.phase2.context), "92.7", "0"),
        (
            "phase 3, no context",
            cell(&t.phase3.no_context),
            "176.0",
            "0.026",
        ),
        (
            "phase 3, context",
            cell(&t.phase3.context),
            "135.0",
            "0.015",
        ),
    ];
    let rows: Vec<Vec<String>> = cols
        .iter()
        .map(|(name, (n, p, f), cn, cp)| {
            vec![
                name.to_string(),
                cn.to_string(),
                n.clone(),
                cp.to_string(),
                p.clone(),
                f.to_string(),
            ]
        })
        .collect();
    let base2 = r.baseline.phase2.nsteps;
    let ratio = t.phase2.no_context.nsteps.mean / base2.mean;
    let acc = r.acceptance;
    let context_helps = acc.phase3_context_lowers;
    let learning = r.learning.as_ref();
    let falls = learning.map(|l| (l.pnew_first_50.mean, l.pnew_last_200.mean));
    let ours = format!(
        "{} seeds, {} learning cycles, {} test cycles per phase; mean ± 95 % CI.\n\n{}\n\
         Untrained baseline (random actions): Nsteps {:.1} in phase 2, {:.1} in phase 3. \
         New patterns per cycle: first 50 cycles {}, last 200 {}. Basins of the Right × Left \
         sweep: {:.1} before learning, {:.1} after (the chapter: 39 → 15).",
        r.seeds.len(),
        params.learning_cycles,
        params.test_cycles,
        markdown_table(
            &[
                "",
                "chapter Nsteps",
                "ours Nsteps",
                "chapter Pnew",
                "ours Pnew",
                "capped cycles"
            ],
            &rows
        ),
        base2,
        r.baseline.phase3.nsteps,
        learning.map_or("—".into(), |l| format!("{:.2}", l.pnew_first_50)),
        learning.map_or("—".into(), |l| format!("{:.3}", l.pnew_last_200)),
        r.basins.before,
        r.basins.after,
    );
    let learns = falls.is_some_and(|(a, z)| z <= a / 5.0)
        && r.basins.after < r.basins.before
        && ratio <= 0.5;
    let verdict = format!(
        "{}: new patterns per cycle go from {} to {} (first 50 vs last 200 cycles), the \
         basins from {:.0} to {:.0}, and phase-2 Nsteps is {:.2} of the untrained baseline's. \
         Our Nsteps are {:.1}× the chapter's in phase 2, and the contextual layer {} phase-3 \
         Nsteps ({:.1} → {:.1}, lower in {} of {} seeds), where the chapter found 176 → 135.",
        if learns {
            "Learning works as in the chapter"
        } else {
            "Learning falls short of the chapter"
        },
        falls.map_or("—".into(), |f| format!("{:.2}", f.0)),
        falls.map_or("—".into(), |f| format!("{:.3}", f.1)),
        r.basins.before,
        r.basins.after,
        ratio,
        t.phase2.no_context.nsteps.mean / 97.2,
        if context_helps {
            "lowers"
        } else {
            "does not significantly lower"
        },
        t.phase3.no_context.nsteps.mean,
        t.phase3.context.nsteps.mean,
        acc.phase3_paired_lower,
        acc.seeds,
    );
    Ok((
        Section {
            title: "Table 7.2 — the representation layer drives the action (§7.4, Figs. 7.13–7.17)"
                .into(),
            chapter: "Phase 2 Nsteps 97.2 / 92.7 and Pnew 0.013 / 0 without / with the contextual \
                      layer; phase 3 (unknown arena) 176.0 / 135.0 and 0.026 / 0.015; new \
                      patterns per cycle fall below 0.1 after 200 cycles; 39 basins become 15."
                .into(),
            ours,
            figures: existing(out, &plot::repr::FIGURES),
            verdict,
            command: format!(
                "spark-rover experiment representation --seeds {} --out figs",
                b.seeds
            ),
        },
        brain,
    ))
}

fn spark_section(out: &Path, b: Budget) -> Result<(Section, Option<crate::control::SparkBrain>)> {
    use crate::experiment::spark::{run_seeds, SparkArenas, SparkProtocolParams};
    let arenas = SparkArenas {
        learning: crate::sim::Arena::load(arena_path("spark-learning.ron"))?,
        testing: crate::sim::Arena::load(arena_path("spark-testing.ron"))?,
        record: None,
    };
    let params = if b.quick {
        SparkProtocolParams {
            max_targets: 300,
            test_every_actions: 10_000,
            ..SparkProtocolParams::default()
        }
    } else {
        SparkProtocolParams::default()
    };
    let seeds: Vec<u64> = (1..=b.seeds).collect();
    let r = run_seeds(&arenas, &params, None, &seeds, &|_| {})?;
    let paths = crate::plot::spark::FigurePaths::in_dir(out);
    crate::plot::spark::draw_all(&paths, &r, &arenas.testing)?;
    let t = &r.table_7_3;
    let rows: Vec<Vec<String>> = [
        ("fixed (1/3 each)", t.fixed, "166.8", "95.4"),
        ("random", t.random, "176.3", "40.7"),
        ("learned", t.learned, "28", "5"),
    ]
    .iter()
    .map(|(n, c, ca, cc)| {
        vec![
            n.to_string(),
            ca.to_string(),
            format!("{:.1}", c.actions),
            cc.to_string(),
            format!("{:.2}", c.collisions),
            c.failures.to_string(),
        ]
    })
    .collect();
    let curve: Vec<String> = r
        .tests
        .iter()
        .map(|p| format!("{}: {:.1}", p.after_actions, p.actions.mean))
        .collect();
    let a = &r.acceptance;
    let ours = format!(
        "{} seeds; learning {:.0} actions, {:.0} targets, stopped by {}; per target, mean ± 95 % CI.\n\n{}\n\
         Test curve (actions learned: actions per target): {}.\n\nThe task's readings \
         (docs/readings.md has each one's measured effect):\n\n{}",
        r.seeds.len(),
        r.learning.actions.mean,
        r.learning.targets.mean,
        crate::experiment::spark::StoppedBy::summary(&r.learning.stopped_by),
        markdown_table(
            &["modulation", "chapter actions", "ours actions", "chapter collisions", "ours collisions", "capped targets"],
            &rows
        ),
        curve.join(", "),
        crate::experiment::spark::readings_table()
    );
    let yes_no = |b: bool| if b { "yes" } else { "no" };
    let verdict = format!(
        "{}. Learned needs {:.2}× the actions of the fixed mix (the chapter: 0.17×, the bound \
         0.35×) and collides {:.3}× as often (the chapter: 0.05×, the bound 0.25×); below random \
         with the 95 % CIs apart: actions {}, collisions {}; seeds with a capped learned test \
         target: {}; the test curve {} as learning proceeds. The task follows the chapter's: a \
         10 px step, a rover that stops where it touches (no sliding), collisions counted as \
         actions in contact (contact starts per target: fixed {:.1}, random {:.1}, learned \
         {:.2}), every behaviour within the 45° turn limit, the random modulation drawn once \
         per target (docs/readings.md).",
        if a.actions_ok && a.collisions_ok && a.below_random_actions && a.below_random_collisions {
            "They agree"
        } else {
            "They differ"
        },
        a.actions_ratio,
        a.collisions_ratio,
        yes_no(a.below_random_actions),
        yes_no(a.below_random_collisions),
        a.seeds_with_capped_learned_target,
        if a.curve_improves {
            "improves"
        } else {
            "does not improve"
        },
        contact_starts_mean(r.per_seed.iter().map(|s| s.fixed.contact_starts_per_target)),
        contact_starts_mean(
            r.per_seed
                .iter()
                .map(|s| s.random.contact_starts_per_target)
        ),
        contact_starts_mean(
            r.per_seed
                .iter()
                .map(|s| s.learned.contact_starts_per_target)
        ),
    );
    Ok((
        Section {
            title: "Table 7.3 — SPARK behaviour modulation (§7.7, Figs. 7.20, 7.21)".into(),
            chapter: "Actions per target 166.8 / 176.3 / 28 and collisions per target 95.4 / \
                      40.7 / 5 for fixed / random / learned modulation."
                .into(),
            ours,
            figures: existing(out, &crate::plot::spark::FIGURES),
            verdict,
            command: format!(
                "spark-rover experiment spark --seeds {} --out figs",
                b.seeds
            ),
        },
        r.per_seed.first().and_then(|s| s.brain.clone()),
    ))
}

/// One recording per controller on the testing arenas: basic, random and the learned SPARK
/// brain on `spark-testing.ron` (10 targets), the learned representation brain on
/// `representation-unknown.ron` (a fixed number of ticks).
fn record_episodes(
    out: &Path,
    repr: Option<crate::control::RepresentationBrain>,
    spark: Option<crate::control::SparkBrain>,
) -> Result<Vec<String>> {
    use crate::control::{
        controller_by_name, Controller, Episode, EpisodeLimits, ReprMode, RepresentationController,
        SparkController,
    };
    use crate::record::{McapObserver, RecordOptions, RunMetadata};
    use crate::sim::{Arena, World};
    let mut done = Vec::new();
    let mut episode = |file: &str,
                       arena_file: &str,
                       controller: &mut dyn Controller,
                       limits: EpisodeLimits|
     -> Result<()> {
        let arena = Arena::load(arena_path(arena_file))?;
        let mut world = World::new(&arena, 1)?;
        let meta = RunMetadata {
            arena: arena.name.clone(),
            controller: controller.name().to_string(),
            seed: 1,
            version: env!("CARGO_PKG_VERSION").to_string(),
            parameters: [("made_by".to_string(), "spark-rover reproduce".to_string())].into(),
        };
        let mut rec = McapObserver::create(
            &out.join(file),
            true,
            &meta,
            &arena,
            &world,
            RecordOptions::default(),
        )?;
        Episode::run(&mut world, controller, limits, &mut rec)?;
        done.push(file.to_string());
        Ok(())
    };
    for name in ["basic", "random"] {
        let mut c = controller_by_name(name, 1)?;
        episode(
            &format!("{name}-spark-testing.mcap"),
            "spark-testing.ron",
            c.as_mut(),
            EpisodeLimits::targets(10),
        )?;
    }
    if let Some(brain) = spark {
        let mut c = SparkController::from_brain(brain, 1)?;
        c.set_learning(false);
        episode(
            "spark-learned-spark-testing.mcap",
            "spark-testing.ron",
            &mut c,
            EpisodeLimits::targets(10),
        )?;
    }
    if let Some(brain) = repr {
        let mut c = RepresentationController::with_brain(brain, ReprMode::Frozen, 1)?;
        episode(
            "representation-learned-unknown.mcap",
            "representation-unknown.ron",
            &mut c,
            EpisodeLimits::ticks(3000),
        )?;
    }
    Ok(done)
}

/// Mean contact starts per target over the seeds, for one of the three final tests.
fn contact_starts_mean(v: impl Iterator<Item = f64>) -> f64 {
    mean_ci95(&v.collect::<Vec<_>>()).mean
}
