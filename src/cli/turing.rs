//! `spark-rover turing …`: the RD-CNN's Turing analysis and pattern statistics (§7.2,
//! Appendix I): `modes`, `table` (Table 7.1), `subsets` (Fig. 7.6), `basins` (Fig. 7.8) and
//! `dispersion` (Figs. 7.3, 7.7).

use std::path::PathBuf;

use clap::{Args, Subcommand};
use serde::Serialize;

use super::emit::print_json;
use crate::cnn::trials::{self, Histogram};
use crate::cnn::turing::{self, Spectrum, TuringConditions};
use crate::cnn::{RdCnn, RdCnnParams};
use crate::error::{Error, Result};
use crate::experiment::patterns;
use crate::plot;

/// The Turing subcommands.
#[derive(Debug, Subcommand)]
pub enum TuringCommand {
    /// The four Turing conditions (7.4), the spatial eigenvalues k² (7.5) and the unstable modes.
    #[command(after_help = "Example:\n  spark-rover turing modes --gamma 20 --json")]
    Modes(ModesArgs),
    /// Table 7.1: the steady-state patterns of random trials (x1 from {−3, 0, 3}).
    #[command(after_help = "Example:\n  spark-rover turing table --trials 5000 --seed 1")]
    Table(TableArgs),
    /// Fig. 7.6: pattern frequencies when the four corners are fixed (subsets 1–4).
    #[command(after_help = "Example:\n  spark-rover turing subsets --trials 2000 --json")]
    Subsets(SubsetsArgs),
    /// Fig. 7.8: basins of attraction as C(1,4) and C(4,1) sweep [−1, 1]², other x1 = 0.
    #[command(
        after_help = "Example:\n  spark-rover turing basins --gamma 20 --res 101 --plot basins.png"
    )]
    Basins(BasinsArgs),
    /// Figs. 7.3 and 7.7: the dispersion curve Re λ(k²) with the grid's spatial eigenvalues.
    #[command(
        after_help = "Example:\n  spark-rover turing dispersion --gamma 5,20 --plot dispersion.png"
    )]
    Dispersion(DispersionArgs),
}

/// The RD-CNN's parameters on the command line (the chapter's defaults).
#[derive(Debug, Clone, Args)]
pub struct ModelArgs {
    /// µ of (7.1).
    #[arg(long, default_value_t = RdCnnParams::default().mu, allow_negative_numbers = true)]
    pub mu: f64,
    /// ε of (7.1).
    #[arg(long, default_value_t = RdCnnParams::default().epsilon, allow_negative_numbers = true)]
    pub epsilon: f64,
    /// s of (7.1).
    #[arg(long, default_value_t = RdCnnParams::default().s, allow_negative_numbers = true)]
    pub s: f64,
    /// d = D2/D1 (7.3).
    #[arg(long, default_value_t = RdCnnParams::default().d, allow_negative_numbers = true)]
    pub d: f64,
    /// Grid rows M (M·N ≤ 64).
    #[arg(long, default_value_t = RdCnnParams::default().rows)]
    pub rows: usize,
    /// Grid columns N (M·N ≤ 64).
    #[arg(long, default_value_t = RdCnnParams::default().cols)]
    pub cols: usize,
}

impl ModelArgs {
    fn params(&self, gamma: f64) -> Result<RdCnnParams> {
        let p = RdCnnParams {
            mu: self.mu,
            epsilon: self.epsilon,
            s: self.s,
            d: self.d,
            gamma,
            rows: self.rows,
            cols: self.cols,
            ..RdCnnParams::default()
        };
        p.validate()?;
        Ok(p)
    }
}

/// Arguments of `turing modes`.
#[derive(Debug, Args)]
pub struct ModesArgs {
    /// γ = 1/D1, the reaction strength.
    #[arg(long, default_value_t = crate::cnn::GAMMA_PATTERNS, allow_negative_numbers = true)]
    pub gamma: f64,
    /// Spatial spectrum: the chapter's formula (7.30) or the exact discrete Laplacian's.
    #[arg(long, value_enum, default_value_t = Spectrum::Chapter)]
    pub spectrum: Spectrum,
    #[command(flatten)]
    pub model: ModelArgs,
    /// Print one JSON document instead of tables.
    #[arg(long)]
    pub json: bool,
}

/// Arguments of `turing table`.
#[derive(Debug, Args)]
pub struct TableArgs {
    /// γ = 1/D1.
    #[arg(long, default_value_t = crate::cnn::GAMMA_PATTERNS, allow_negative_numbers = true)]
    pub gamma: f64,
    /// Number of random trials.
    #[arg(long, default_value_t = crate::experiment::chapter::TABLE_7_1_TRIALS)]
    pub trials: usize,
    /// Seed of the trials' ChaCha8 stream.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Run seeds 1..=N (--trials each) instead of --seed and print each pattern's share as
    /// mean ± 95 % CI over them (as `reproduce` reports Table 7.1).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..1000))]
    pub seeds: Option<u64>,
    #[command(flatten)]
    pub model: ModelArgs,
    /// Print one JSON document instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// Arguments of `turing subsets`.
#[derive(Debug, Args)]
pub struct SubsetsArgs {
    /// γ = 1/D1.
    #[arg(long, default_value_t = crate::cnn::GAMMA_PATTERNS, allow_negative_numbers = true)]
    pub gamma: f64,
    /// Trials per subset.
    #[arg(long, default_value_t = 2000)]
    pub trials: usize,
    /// Seed (subset k uses seed + k).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Draw the four subsets' most frequent patterns (Fig. 7.6) to this PNG or SVG file.
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
    /// Replace an existing --plot file.
    #[arg(long)]
    pub force: bool,
    #[command(flatten)]
    pub model: ModelArgs,
    /// Print one JSON document instead of tables.
    #[arg(long)]
    pub json: bool,
}

/// Arguments of `turing basins`.
#[derive(Debug, Args)]
pub struct BasinsArgs {
    /// γ = 1/D1.
    #[arg(long, default_value_t = crate::cnn::GAMMA_ROBOT, allow_negative_numbers = true)]
    pub gamma: f64,
    /// Samples per axis of the sweep over [−1, 1]².
    #[arg(long, default_value_t = 101)]
    pub res: usize,
    /// Seed of the second layer's initial noise.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Also count the distinct patterns for the second-layer noise seeds 1..=N and print
    /// their mean ± 95 % CI (as `reproduce` reports Fig. 7.8); the map and --plot stay those
    /// of --seed.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..1000))]
    pub seeds: Option<u64>,
    /// Draw the basin map to this PNG or SVG file.
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Replace an existing --plot file.
    #[arg(long)]
    pub force: bool,
    #[command(flatten)]
    pub model: ModelArgs,
    /// Print one JSON document instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// Arguments of `turing dispersion`.
#[derive(Debug, Args)]
pub struct DispersionArgs {
    /// Values of γ, comma-separated.
    #[arg(long, value_delimiter = ',', default_values_t = [crate::cnn::GAMMA_PATTERNS, crate::cnn::GAMMA_ROBOT], allow_negative_numbers = true)]
    pub gamma: Vec<f64>,
    /// Spatial spectrum for the marked modes.
    #[arg(long, value_enum, default_value_t = Spectrum::Chapter)]
    pub spectrum: Spectrum,
    /// The PNG or SVG file to draw.
    #[arg(long)]
    pub plot: PathBuf,
    /// Replace an existing --plot file.
    #[arg(long)]
    pub force: bool,
    #[command(flatten)]
    pub model: ModelArgs,
    /// Also print the curves' modes as one JSON document.
    #[arg(long)]
    pub json: bool,
}

/// Run a Turing subcommand.
pub fn run(cmd: TuringCommand) -> Result<()> {
    match cmd {
        TuringCommand::Modes(a) => modes(a),
        TuringCommand::Table(a) => table(a),
        TuringCommand::Subsets(a) => subsets(a),
        TuringCommand::Basins(a) => basins(a),
        TuringCommand::Dispersion(a) => dispersion(a),
    }
}

#[derive(Serialize)]
struct ModesReport {
    gamma: f64,
    spectrum: Spectrum,
    conditions: std::collections::BTreeMap<&'static str, bool>,
    failing: Vec<&'static str>,
    k2: Vec<Vec<f64>>,
    unstable: Vec<turing::Mode>,
    unstable_count: usize,
}

fn modes(a: ModesArgs) -> Result<()> {
    let p = a.model.params(a.gamma)?;
    let cond = TuringConditions::of(&p);
    let unstable = turing::unstable_modes(&p, a.spectrum);
    let report = ModesReport {
        gamma: p.gamma,
        spectrum: a.spectrum,
        conditions: cond.named().into_iter().collect(),
        failing: cond.failing(),
        k2: turing::spatial_eigenvalues(&p, a.spectrum),
        unstable_count: unstable.len(),
        unstable,
    };
    if a.json {
        return print_json(&report);
    }
    outln!(
        "Turing conditions (7.4) at µ = {}, ε = {}, s = {}, d = {}:",
        p.mu,
        p.epsilon,
        p.s,
        p.d
    );
    for (name, ok) in cond.named() {
        outln!("  {:<24} {}", name, if ok { "holds" } else { "FAILS" });
    }
    if !cond.all() {
        outln!(
            "  → no Turing patterns expected: {} fails",
            cond.failing().join(", ")
        );
    }
    outln!("\nSpatial eigenvalues k² ({:?} spectrum, 7.5):", a.spectrum);
    for row in &report.k2 {
        let cells: Vec<String> = row.iter().map(|v| format!("{v:6.2}")).collect();
        outln!("  {}", cells.join(" "));
    }
    outln!(
        "\nUnstable modes at γ = {} (Re λ > 0, 7.38): {}",
        p.gamma,
        report.unstable_count
    );
    outln!("  {:>2} {:>2} {:>7} {:>9}", "m", "n", "k²", "Re λ");
    for m in &report.unstable {
        outln!("  {:>2} {:>2} {:>7.3} {:>9.4}", m.m, m.n, m.k2, m.re_lambda);
    }
    Ok(())
}

fn print_histogram(h: &Histogram, limit: usize) {
    outln!(
        "  {:>20} {:>7} {:>8}  saturated",
        "pattern code",
        "count",
        "fraction"
    );
    for p in h.patterns.iter().take(limit) {
        outln!(
            "  {:>20} {:>7} {:>7.1}%  {}",
            p.code,
            p.count,
            100.0 * p.fraction,
            if p.saturated { "yes" } else { "no" }
        );
    }
    if h.patterns.len() > limit {
        let rest: usize = h.patterns[limit..].iter().map(|p| p.count).sum();
        outln!(
            "  … {} more patterns in {} trials (--json lists them all)",
            h.patterns.len() - limit,
            rest
        );
    }
}

#[derive(Serialize)]
struct TableReport {
    gamma: f64,
    trials: usize,
    seed: u64,
    converged: usize,
    patterns: Vec<trials::PatternCount>,
}

fn table(a: TableArgs) -> Result<()> {
    let p = a.model.params(a.gamma)?;
    let cnn = RdCnn::new(p)?;
    if let Some(n) = a.seeds {
        return table_over_seeds(&cnn, &a, n);
    }
    let h = trials::histogram(&cnn, &trials::random_trials(p.cells(), a.trials, a.seed)?)?;
    if a.json {
        return print_json(&TableReport {
            gamma: p.gamma,
            trials: h.trials,
            seed: a.seed,
            converged: h.converged,
            patterns: h.patterns,
        });
    }
    outln!(
        "Table 7.1 — {} trials (seed {}), γ = {}: x1 from {{−3, 0, 3}}, x2 from U[−0.005, 0.005]",
        h.trials,
        a.seed,
        p.gamma
    );
    outln!("  converged: {}/{}", h.converged, h.trials);
    print_histogram(&h, 16);
    Ok(())
}

/// `turing table --seeds N`: each pattern's share over seeds 1..=N.
fn table_over_seeds(cnn: &RdCnn, a: &TableArgs, n: u64) -> Result<()> {
    let shares = patterns::shares(&patterns::histograms(cnn, a.trials, n)?);
    if a.json {
        #[derive(Serialize)]
        struct Doc {
            gamma: f64,
            seeds: u64,
            trials_per_seed: usize,
            patterns: Vec<patterns::Share>,
        }
        return print_json(&Doc {
            gamma: cnn.params().gamma,
            seeds: n,
            trials_per_seed: a.trials,
            patterns: shares,
        });
    }
    outln!(
        "Table 7.1 — seeds 1..={n} × {} trials, γ = {}: share of each pattern, mean ± 95 % CI over seeds",
        a.trials,
        cnn.params().gamma
    );
    for s in shares.iter().take(16) {
        outln!("  {:>12} {:>16}", s.code, format!("{:.1} %", s.percent));
    }
    Ok(())
}

#[derive(Serialize)]
struct SubsetReport {
    subset: usize,
    corners: [f64; 4],
    expected: u64,
    trials: usize,
    converged: usize,
    patterns: Vec<trials::PatternCount>,
}

fn subsets(a: SubsetsArgs) -> Result<()> {
    let p = a.model.params(a.gamma)?;
    if let Some(path) = &a.plot {
        plot::check_output(path)?;
        crate::output::check_file(path, a.force)?;
    }
    let cnn = RdCnn::new(p)?;
    let mut out = Vec::new();
    for (k, (corners, expected)) in trials::SUBSETS.iter().enumerate() {
        let init = trials::subset_trials(p.rows, p.cols, k + 1, a.trials, a.seed + k as u64)?;
        let h = trials::histogram(&cnn, &init)?;
        out.push(SubsetReport {
            subset: k + 1,
            corners: *corners,
            expected: *expected,
            trials: h.trials,
            converged: h.converged,
            patterns: h.patterns,
        });
    }
    if let Some(path) = &a.plot {
        let panels: Vec<plot::SubsetBars> = out
            .iter()
            .map(|s| plot::SubsetBars::of(s.subset, &s.corners, s.expected, &s.patterns))
            .collect();
        super::emit::write_figure(path, a.force, |p| plot::subset_bars(p, &panels))?;
    }
    if a.json {
        #[derive(Serialize)]
        struct Doc {
            gamma: f64,
            seed: u64,
            subsets: Vec<SubsetReport>,
        }
        return print_json(&Doc {
            gamma: p.gamma,
            seed: a.seed,
            subsets: out,
        });
    }
    for s in &out {
        outln!(
            "Subset {} — corners (1,1),(1,{}),({},1),({},{}) = {:?}; the chapter's pattern {}",
            s.subset,
            p.cols,
            p.rows,
            p.rows,
            p.cols,
            s.corners,
            s.expected
        );
        print_histogram(
            &Histogram {
                trials: s.trials,
                converged: s.converged,
                patterns: s.patterns.clone(),
            },
            5,
        );
        outln!();
    }
    Ok(())
}

fn basins(a: BasinsArgs) -> Result<()> {
    let p = a.model.params(a.gamma)?;
    if p.rows < 2 || p.cols < 2 {
        return Err(Error::InvalidParam(
            "basins need at least 2 rows and 2 columns".into(),
        ));
    }
    if let Some(path) = &a.plot {
        plot::check_output(path)?;
        crate::output::check_file(path, a.force)?;
    }
    let cnn = RdCnn::new(p)?;
    let map = trials::basins(&cnn, a.res, a.seed)?;
    let over_seeds = match a.seeds {
        Some(n) => Some(patterns::basin_counts(&cnn, a.res, n)?),
        None => None,
    };
    if let Some(path) = &a.plot {
        let title = format!(
            "Basins of attraction (Fig. 7.8), γ = {}, {}×{} samples",
            p.gamma, a.res, a.res
        );
        super::emit::write_figure(path, a.force, |f| plot::basin_map(f, &map, &title))?;
    }
    if a.json {
        #[derive(Serialize)]
        struct Doc<'a> {
            gamma: f64,
            res: usize,
            seed: u64,
            distinct: usize,
            patterns: &'a [trials::PatternCount],
            #[serde(skip_serializing_if = "Option::is_none")]
            distinct_over_seeds: Option<crate::experiment::MeanCi>,
            #[serde(skip_serializing_if = "Option::is_none")]
            distinct_per_seed: Option<&'a [f64]>,
        }
        return print_json(&Doc {
            gamma: p.gamma,
            res: a.res,
            seed: a.seed,
            distinct: map.distinct(),
            patterns: &map.histogram.patterns,
            distinct_over_seeds: over_seeds.as_ref().map(|o| o.mean),
            distinct_per_seed: over_seeds.as_ref().map(|o| o.per_seed.as_slice()),
        });
    }
    outln!(
        "Fig. 7.8 — basins at γ = {}: C(1,{}) and C({},1) over [−1, 1]² ({}×{}), other x1 = 0",
        p.gamma,
        p.cols,
        p.rows,
        a.res,
        a.res
    );
    outln!("  distinct patterns: {} (seed {})", map.distinct(), a.seed);
    if let Some(patterns::BasinCounts {
        mean: m,
        per_seed: counts,
    }) = &over_seeds
    {
        outln!(
            "  over noise seeds 1..={}: {m:.1} (mean ± 95 % CI); per seed {:?}",
            counts.len(),
            counts
        );
    }
    print_histogram(&map.histogram, 12);
    if let Some(path) = &a.plot {
        outln!("  basin map written to {}", path.display());
    }
    Ok(())
}

fn dispersion(a: DispersionArgs) -> Result<()> {
    if a.gamma.is_empty() {
        return Err(Error::InvalidParam("give at least one --gamma".into()));
    }
    plot::check_output(&a.plot)?;
    crate::output::check_file(&a.plot, a.force)?;
    let mut curves = Vec::new();
    for &g in &a.gamma {
        curves.push(plot::DispersionCurve::of(&a.model.params(g)?, a.spectrum));
    }
    super::emit::write_figure(&a.plot, a.force, |p| plot::dispersion(p, &curves))?;
    if a.json {
        #[derive(Serialize)]
        struct C<'a> {
            gamma: f64,
            modes: &'a [turing::Mode],
        }
        let doc: Vec<C> = curves
            .iter()
            .map(|c| C {
                gamma: c.gamma,
                modes: &c.modes,
            })
            .collect();
        return print_json(&doc);
    }
    for c in &curves {
        let unstable = c.modes.iter().filter(|m| m.unstable()).count();
        outln!("γ = {}: {} unstable modes", c.gamma, unstable);
    }
    outln!("dispersion curves written to {}", a.plot.display());
    Ok(())
}
