use serde::{Deserialize, Serialize};

use super::phases::{PhaseRun, ReprExperimentParams, SeedResult};
use crate::experiment::{mean_ci95, MeanCi};

/// The width, in cycles, of the windows of [`PhaseStats::pnew_per_window`].
pub const PNEW_WINDOW_CYCLES: usize = 50;

/// Nsteps and Pnew over seeds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PhaseStats {
    /// Mean iterations per cycle.
    pub nsteps: MeanCi,
    /// Mean new patterns per cycle.
    pub pnew: MeanCi,
    /// Mean new patterns per cycle in each window of [`PNEW_WINDOW_CYCLES`] cycles (the last
    /// may be shorter), so that a transient shows.
    #[serde(default)]
    pub pnew_per_window: Vec<MeanCi>,
    /// Cycles cut at the cap, summed over seeds.
    pub failures: u64,
    /// The share of the random-search iterations that were pinned (a step that moved the
    /// rover less than [`super::PIN_STEP_PX`]), pooled over seeds.
    #[serde(default)]
    pub pinned_search: f64,
    /// The share of the pattern- and memory-driven iterations that were pinned, pooled.
    #[serde(default)]
    pub pinned_driven: f64,
    /// The share of all iterations that the memory block drove, pooled over seeds.
    #[serde(default)]
    pub from_memory: f64,
}

/// `part` over `whole`, 0 when `whole` is 0.
fn share(part: u64, whole: u64) -> f64 {
    if whole == 0 {
        0.0
    } else {
        part as f64 / whole as f64
    }
}

fn stats(runs: &[&PhaseRun]) -> PhaseStats {
    let v =
        |f: &dyn Fn(&PhaseRun) -> f64| mean_ci95(&runs.iter().map(|r| f(r)).collect::<Vec<_>>());
    let n = runs.iter().map(|r| r.cycles.len()).min().unwrap_or(0);
    let windows = n.div_ceil(PNEW_WINDOW_CYCLES);
    PhaseStats {
        nsteps: v(&|r| r.nsteps),
        pnew: v(&|r| r.pnew),
        pnew_per_window: (0..windows)
            .map(|w| {
                let from = w * PNEW_WINDOW_CYCLES;
                v(&|r| pnew_over(r, from..(from + PNEW_WINDOW_CYCLES).min(n)))
            })
            .collect(),
        failures: runs.iter().map(|r| r.failures).sum(),
        pinned_search: share(
            runs.iter().map(|r| r.pinned_search).sum(),
            runs.iter().map(|r| r.search).sum(),
        ),
        pinned_driven: share(
            runs.iter().map(|r| r.pinned_driven).sum(),
            runs.iter()
                .map(|r| r.patterns_emerged + r.from_memory)
                .sum(),
        ),
        from_memory: share(
            runs.iter().map(|r| r.from_memory).sum(),
            runs.iter()
                .flat_map(|r| &r.cycles)
                .map(|c| c.iterations)
                .sum(),
        ),
    }
}

/// The checks of the Table 7.2 report, computed from it (each `bool` is one check).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ReprAcceptance {
    /// Phase-3 Nsteps without minus with the contextual layer.
    pub phase3_context_gain: f64,
    /// Half the sum of the two phase-3 95 % CIs.
    pub phase3_half_ci_sum: f64,
    /// The gain exceeds half the CI sum.
    pub phase3_context_lowers: bool,
    /// Seeds whose phase-3 Nsteps is lower with the contextual layer (paired).
    pub phase3_paired_lower: usize,
    /// Seeds run.
    pub seeds: usize,
    /// At least 3/4 of the seeds are lower (12 of 16).
    pub phase3_paired_ok: bool,
    /// Phase-2 Nsteps with and without context agree within their CIs (the intervals
    /// overlap).
    pub phase2_context_within_ci: bool,
    /// Phase-2 Nsteps without context is within 97 ± 30 (the chapter: 97.2).
    pub phase2_near_chapter: bool,
    /// Phase-3 Nsteps is above phase 2's, without and with context.
    pub phase3_above_phase2: bool,
    /// Phase-2 Pnew is at most 0.03, without and with context.
    pub phase2_pnew_low: bool,
    /// Fewer basins after learning than before (Figs. 7.8, 7.15).
    pub basins_fall: bool,
    /// Every check above.
    pub all: bool,
}

/// The report's band for phase-2 Nsteps without context: the chapter's 97.2, ± 30.
pub const PHASE2_NSTEPS_BAND: (f64, f64) = (97.0, 30.0);
/// The report's bound on phase-2 Pnew, with and without context (the chapter: 0.013 / 0).
pub const PHASE2_PNEW_MAX: f64 = 0.03;
/// The report's share of seeds that must be lower with context in phase 3 (paired): 3/4.
pub const PHASE3_PAIRED_SHARE: (usize, usize) = (3, 4);

/// The report's checks for a Table 7.2 and its seeds.
pub fn acceptance(t: &Table72, basins: &BasinStats, results: &[SeedResult]) -> ReprAcceptance {
    let (p2, p3) = (&t.phase2, &t.phase3);
    let gain = p3.no_context.nsteps.mean - p3.context.nsteps.mean;
    let half = 0.5 * (p3.no_context.nsteps.ci95 + p3.context.nsteps.ci95);
    let lower = results
        .iter()
        .filter(|r| r.phase3_context.nsteps < r.phase3_no_context.nsteps)
        .count();
    let seeds = results.len();
    let phase3_context_lowers = gain > half;
    let (num, den) = PHASE3_PAIRED_SHARE;
    let phase3_paired_ok = seeds > 0 && den * lower >= num * seeds;
    let phase2_context_within_ci = (p2.context.nsteps.mean - p2.no_context.nsteps.mean).abs()
        <= p2.context.nsteps.ci95 + p2.no_context.nsteps.ci95;
    let (centre, half_width) = PHASE2_NSTEPS_BAND;
    let phase2_near_chapter = (p2.no_context.nsteps.mean - centre).abs() <= half_width;
    let phase3_above_phase2 = p3.no_context.nsteps.mean > p2.no_context.nsteps.mean
        && p3.context.nsteps.mean > p2.context.nsteps.mean;
    let phase2_pnew_low =
        p2.no_context.pnew.mean <= PHASE2_PNEW_MAX && p2.context.pnew.mean <= PHASE2_PNEW_MAX;
    let basins_fall = basins.after < basins.before;
    ReprAcceptance {
        phase3_context_gain: gain,
        phase3_half_ci_sum: half,
        phase3_context_lowers,
        phase3_paired_lower: lower,
        seeds,
        phase3_paired_ok,
        phase2_context_within_ci,
        phase2_near_chapter,
        phase3_above_phase2,
        phase2_pnew_low,
        basins_fall,
        all: phase3_context_lowers
            && phase3_paired_ok
            && phase2_context_within_ci
            && phase2_near_chapter
            && phase3_above_phase2
            && phase2_pnew_low
            && basins_fall,
    }
}

impl std::fmt::Display for ReprAcceptance {
    /// The checks in words, as `experiment representation` prints them.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let ok = |b: bool| if b { "yes" } else { "NO" };
        let (num, den) = PHASE3_PAIRED_SHARE;
        let (centre, half_width) = PHASE2_NSTEPS_BAND;
        write!(
            f,
            "Acceptance checks: phase-3 gain {:.1} > half the CI sum {:.1}: {}; lower in {} of {} seeds (≥ {num}/{den}): {};\n  phase 2 with/without context within CIs: {}; phase 2 within {centre} ± {half_width}: {}; phase 3 above phase 2: {};\n  phase-2 Pnew ≤ {PHASE2_PNEW_MAX}: {}; basins fall: {}; all: {}",
            self.phase3_context_gain,
            self.phase3_half_ci_sum,
            ok(self.phase3_context_lowers),
            self.phase3_paired_lower,
            self.seeds,
            ok(self.phase3_paired_ok),
            ok(self.phase2_context_within_ci),
            ok(self.phase2_near_chapter),
            ok(self.phase3_above_phase2),
            ok(self.phase2_pnew_low),
            ok(self.basins_fall),
            ok(self.all)
        )
    }
}

/// Without and with the contextual layer.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ContextPair {
    /// Contextual layer off.
    pub no_context: PhaseStats,
    /// Contextual layer on.
    pub context: PhaseStats,
}

/// Table 7.2.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Table72 {
    /// Test in the learning arena.
    pub phase2: ContextPair,
    /// Test in the unknown arena.
    pub phase3: ContextPair,
}

/// The baseline's Nsteps.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BaselineStats {
    /// Learning arena.
    pub phase2: PhaseStats,
    /// Unknown arena.
    pub phase3: PhaseStats,
}

/// Fig. 7.13's series and the learning-phase summary.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LearningStats {
    /// Mean over seeds of the new patterns per cycle in each 5-cycle interval.
    pub pnew_per_5_cycles: Vec<f64>,
    /// Mean new patterns per cycle over the first 50 cycles (mean ± CI over seeds).
    pub pnew_first_50: MeanCi,
    /// … over the last 200 cycles.
    pub pnew_last_200: MeanCi,
    /// Nsteps of phase 1.
    pub nsteps: MeanCi,
    /// Cycles cut at the cap, summed over seeds.
    pub failures: u64,
    /// Wall-clock seconds of phase 1 per seed (mean ± CI).
    pub seconds: MeanCi,
    /// Iterations per seed of phase 1 (mean).
    pub iterations: MeanCi,
}

/// Basin counts (mean over seeds, and each seed's).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BasinStats {
    /// Fig. 7.8's count (the same map for every seed up to the x2 draw).
    pub before: f64,
    /// Fig. 7.15's count, mean over seeds.
    pub after: f64,
    /// Each seed's (before, after).
    pub per_seed: Vec<(usize, usize)>,
}

/// The `--json` document.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ReprReport {
    /// The seeds run.
    pub seeds: Vec<u64>,
    /// The protocol.
    pub params: ReprExperimentParams,
    /// Table 7.2.
    pub table_7_2: Table72,
    /// The untrained baseline.
    pub baseline: BaselineStats,
    /// Phase 3's placebo arm (absent when it did not run).
    #[serde(default)]
    pub phase3_placebo: Option<PhaseStats>,
    /// Phase 1 (absent with a loaded brain).
    pub learning: Option<LearningStats>,
    /// Basin counts.
    pub basins: BasinStats,
    /// The report's checks (Table 7.2, basins).
    pub acceptance: ReprAcceptance,
    /// The context effect as a paired comparison with its placebo control, and its verdict.
    pub context_effect: super::ContextComparison,
    /// Per-seed results.
    pub per_seed: Vec<SeedResult>,
}

/// Mean new patterns per cycle over cycles `range` of a run.
fn pnew_over(run: &PhaseRun, range: std::ops::Range<usize>) -> f64 {
    let c = &run.cycles[range.start.min(run.cycles.len())..range.end.min(run.cycles.len())];
    if c.is_empty() {
        return f64::NAN;
    }
    c.iter().map(|c| c.new_patterns as f64).sum::<f64>() / c.len() as f64
}

/// Summarise the seeds into the report.
pub fn report(params: &ReprExperimentParams, results: Vec<SeedResult>) -> ReprReport {
    let pick = |f: fn(&SeedResult) -> &PhaseRun| stats(&results.iter().map(f).collect::<Vec<_>>());
    let learning = {
        let runs: Vec<&PhaseRun> = results.iter().filter_map(|r| r.learning.as_ref()).collect();
        (!runs.is_empty()).then(|| {
            let n = runs.iter().map(|r| r.cycles.len()).min().unwrap_or(0);
            let intervals = n / 5;
            let pnew_per_5_cycles = (0..intervals)
                .map(|i| {
                    runs.iter()
                        .map(|r| pnew_over(r, 5 * i..5 * i + 5))
                        .sum::<f64>()
                        / runs.len() as f64
                })
                .collect();
            let each = |f: &dyn Fn(&PhaseRun) -> f64| {
                mean_ci95(&runs.iter().map(|r| f(r)).collect::<Vec<_>>())
            };
            LearningStats {
                pnew_per_5_cycles,
                pnew_first_50: each(&|r| pnew_over(r, 0..50)),
                pnew_last_200: each(&|r| {
                    pnew_over(r, r.cycles.len().saturating_sub(200)..r.cycles.len())
                }),
                nsteps: each(&|r| r.nsteps),
                failures: runs.iter().map(|r| r.failures).sum(),
                seconds: each(&|r| r.seconds),
                iterations: each(&|r| r.cycles.iter().map(|c| c.iterations as f64).sum()),
            }
        })
    };
    let per_seed: Vec<(usize, usize)> = results
        .iter()
        .map(|r| (r.basins_before, r.basins_after))
        .collect();
    let n = per_seed.len().max(1) as f64;
    let table_7_2 = Table72 {
        phase2: ContextPair {
            no_context: pick(|r| &r.phase2_no_context),
            context: pick(|r| &r.phase2_context),
        },
        phase3: ContextPair {
            no_context: pick(|r| &r.phase3_no_context),
            context: pick(|r| &r.phase3_context),
        },
    };
    let basins = BasinStats {
        before: per_seed.iter().map(|p| p.0 as f64).sum::<f64>() / n,
        after: per_seed.iter().map(|p| p.1 as f64).sum::<f64>() / n,
        per_seed,
    };
    ReprReport {
        seeds: results.iter().map(|r| r.seed).collect(),
        params: params.clone(),
        acceptance: acceptance(&table_7_2, &basins, &results),
        context_effect: super::compare(&results),
        table_7_2,
        baseline: BaselineStats {
            phase2: pick(|r| &r.baseline_phase2),
            phase3: pick(|r| &r.baseline_phase3),
        },
        phase3_placebo: results
            .iter()
            .map(|r| r.phase3_placebo.as_ref())
            .collect::<Option<Vec<_>>>()
            .filter(|v| !v.is_empty())
            .map(|v| stats(&v)),
        learning,
        basins,
        per_seed: results,
    }
}
