//! The context effect as a pre-registered paired comparison (Table 7.2's claim: the contextual
//! layer lowers phase-3 Nsteps, 176 → 135).
//!
//! Every seed runs phase 3 from the same learned brain and the same world seed three times:
//! without the contextual layer, with it, and with its placebo (the layer matches and follows
//! its sequences as it would, but executes a random action wherever it would drive one). Per
//! seed the difference "arm − without" is taken for
//!
//! - Nsteps over all cycles (capped cycles enter at the cap),
//! - Nsteps over the reached cycles only (a seed with no reached cycle in either arm drops out),
//! - the number of capped cycles;
//!
//! each with its mean, 95 % CI (Student t over seeds) and the seeds lower / higher.
//!
//! **The rule, fixed before any run was scored.** The effect is claimed only if (1) the paired
//! CI of phase-3 Nsteps (context − without) lies wholly below 0, (2) the placebo's CI (placebo
//! − without) contains 0, (3) the mean paired difference is below 0 in both halves of the seed
//! list (the first ⌈n/2⌉ seeds and the rest), and (4) at least [`MIN_SEEDS`] seeds ran.

use serde::{Deserialize, Serialize};

use super::phases::{PhaseRun, SeedResult};
use crate::experiment::{mean_ci95, MeanCi};

/// Fewer seeds than this never claim the effect.
pub const MIN_SEEDS: usize = 4;

/// Per-seed paired differences of one quantity, arm minus the run without context.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PairedDiff {
    /// Mean and 95 % CI over the seeds that have the quantity in both runs.
    pub diff: MeanCi,
    /// The mean of the run without context over the same seeds.
    pub without: f64,
    /// The mean of the arm over the same seeds.
    pub with: f64,
    /// Seeds where the arm is lower.
    pub lower: usize,
    /// Seeds where the arm is higher.
    pub higher: usize,
    /// Each seed's difference (NaN where the seed has no value), in seed order.
    pub per_seed: Vec<f64>,
}

impl PairedDiff {
    /// Paired differences of `pairs` (without, arm); pairs with a NaN are left out of the
    /// statistics.
    pub fn of(pairs: &[(f64, f64)]) -> Self {
        let per_seed: Vec<f64> = pairs.iter().map(|(a, b)| b - a).collect();
        let ok: Vec<&(f64, f64)> = pairs
            .iter()
            .filter(|(a, b)| a.is_finite() && b.is_finite())
            .collect();
        let n = ok.len().max(1) as f64;
        Self {
            diff: mean_ci95(&ok.iter().map(|(a, b)| b - a).collect::<Vec<_>>()),
            without: ok.iter().map(|p| p.0).sum::<f64>() / n,
            with: ok.iter().map(|p| p.1).sum::<f64>() / n,
            lower: ok.iter().filter(|(a, b)| b < a).count(),
            higher: ok.iter().filter(|(a, b)| b > a).count(),
            per_seed,
        }
    }

    /// The CI lies wholly below 0.
    pub fn below_zero(&self) -> bool {
        self.diff.n >= 2 && self.diff.mean + self.diff.ci95 < 0.0
    }

    /// The CI lies wholly above 0.
    pub fn above_zero(&self) -> bool {
        self.diff.n >= 2 && self.diff.mean - self.diff.ci95 > 0.0
    }

    /// The CI contains 0.
    pub fn contains_zero(&self) -> bool {
        !self.below_zero() && !self.above_zero()
    }
}

impl std::fmt::Display for PairedDiff {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{:.1} → {:.1}, Δ {:+.1} ± {:.1}, lower in {} of {}",
            self.without, self.with, self.diff.mean, self.diff.ci95, self.lower, self.diff.n
        )
    }
}

/// One arm against the run without context: the three quantities.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ArmComparison {
    /// Phase-3 Nsteps, all cycles.
    pub paired_nsteps: PairedDiff,
    /// Phase-3 Nsteps over the reached cycles only.
    pub paired_reached_nsteps: PairedDiff,
    /// Capped cycles per seed.
    pub paired_capped_cycles: PairedDiff,
}

impl ArmComparison {
    /// `pairs` of (without, arm) runs, in seed order.
    pub fn of(pairs: &[(&PhaseRun, &PhaseRun)]) -> Self {
        let q = |f: fn(&PhaseRun) -> f64| {
            PairedDiff::of(&pairs.iter().map(|(a, b)| (f(a), f(b))).collect::<Vec<_>>())
        };
        Self {
            paired_nsteps: q(|r| r.nsteps),
            paired_reached_nsteps: q(reached_nsteps),
            paired_capped_cycles: q(|r| r.failures as f64),
        }
    }
}

/// Mean iterations over the cycles that reached a target (NaN when none did).
pub fn reached_nsteps(r: &PhaseRun) -> f64 {
    let reached: Vec<f64> = r
        .cycles
        .iter()
        .filter(|c| !c.capped)
        .map(|c| c.iterations as f64)
        .collect();
    if reached.is_empty() {
        f64::NAN
    } else {
        reached.iter().sum::<f64>() / reached.len() as f64
    }
}

/// The computed verdict on the context effect (the rule in the module doc).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct ContextVerdict {
    /// (1) The paired CI of phase-3 Nsteps (context − without) lies below 0.
    pub paired_ci_below_zero: bool,
    /// The paired CI lies above 0: the contextual layer raises phase-3 Nsteps.
    pub paired_ci_above_zero: bool,
    /// (2) The placebo's paired CI contains 0 (false when no placebo ran).
    pub placebo_ci_contains_zero: bool,
    /// (3) The mean paired difference is below 0 in both seed halves.
    pub holds_in_both_halves: bool,
    /// (4) At least [`MIN_SEEDS`] seeds.
    pub enough_seeds: bool,
    /// All four: the effect is claimed.
    pub claimed: bool,
}

/// The context comparison the experiment computes and reports.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ContextComparison {
    /// With the contextual layer − without, phase 3.
    pub paired_context: ArmComparison,
    /// The placebo arm − without, phase 3 (absent when it did not run).
    pub placebo: Option<ArmComparison>,
    /// Context − without over the first ⌈n/2⌉ seeds.
    pub paired_first_half: PairedDiff,
    /// … over the remaining seeds.
    pub paired_second_half: PairedDiff,
    /// The verdict.
    pub verdict: ContextVerdict,
}

impl ContextComparison {
    /// The comparison from each seed's (without, with, placebo) phase-3 runs, in seed order.
    pub fn of(arms: &[(&PhaseRun, &PhaseRun, Option<&PhaseRun>)]) -> Self {
        let context: Vec<(&PhaseRun, &PhaseRun)> = arms.iter().map(|a| (a.0, a.1)).collect();
        let placebo: Option<Vec<(&PhaseRun, &PhaseRun)>> =
            arms.iter().map(|a| a.2.map(|p| (a.0, p))).collect();
        let paired_context = ArmComparison::of(&context);
        let placebo = placebo
            .filter(|p| !p.is_empty())
            .map(|p| ArmComparison::of(&p));
        let nsteps: Vec<(f64, f64)> = context.iter().map(|(a, b)| (a.nsteps, b.nsteps)).collect();
        let half = nsteps.len().div_ceil(2);
        let paired_first_half = PairedDiff::of(&nsteps[..half]);
        let paired_second_half = PairedDiff::of(&nsteps[half..]);
        let p = &paired_context.paired_nsteps;
        let paired_ci_below_zero = p.below_zero();
        let placebo_ci_contains_zero = placebo
            .as_ref()
            .is_some_and(|pl| pl.paired_nsteps.contains_zero());
        let holds_in_both_halves = paired_first_half.diff.mean < 0.0
            && paired_second_half.diff.mean < 0.0
            && paired_second_half.diff.n > 0;
        let enough_seeds = p.diff.n >= MIN_SEEDS;
        let verdict = ContextVerdict {
            paired_ci_below_zero,
            paired_ci_above_zero: p.above_zero(),
            placebo_ci_contains_zero,
            holds_in_both_halves,
            enough_seeds,
            claimed: paired_ci_below_zero
                && placebo_ci_contains_zero
                && holds_in_both_halves
                && enough_seeds,
        };
        Self {
            paired_context,
            placebo,
            paired_first_half,
            paired_second_half,
            verdict,
        }
    }

    /// The verdict in one plain sentence.
    pub fn sentence(&self) -> String {
        let p = &self.paired_context.paired_nsteps;
        let dir = if p.diff.mean < 0.0 { "fell" } else { "rose" };
        let mut s = format!(
            "With the contextual layer phase-3 Nsteps {dir} from {:.1} to {:.1} (paired \
             difference {:+.1} ± {:.1}, lower in {} of {} seeds)",
            p.without, p.with, p.diff.mean, p.diff.ci95, p.lower, p.diff.n
        );
        if let Some(pl) = &self.placebo {
            let q = &pl.paired_nsteps;
            s += &format!(
                "; random actions at the same moments (the placebo) give {:+.1} ± {:.1}",
                q.diff.mean, q.diff.ci95
            );
        }
        s += &format!(
            "; the halves of the seeds give {:+.1} and {:+.1}. ",
            self.paired_first_half.diff.mean, self.paired_second_half.diff.mean
        );
        let v = &self.verdict;
        s += if v.claimed {
            "The effect is reproduced: the difference is below zero with 95 % confidence, the placebo's is not, and it holds in both halves."
        } else if v.paired_ci_above_zero {
            "Not reproduced: the contextual layer raises Nsteps with 95 % confidence."
        } else if !v.paired_ci_below_zero {
            "Not reproduced: the 95 % interval of the difference contains zero."
        } else if !v.placebo_ci_contains_zero {
            "Not reproduced: the placebo's difference is not zero either, so the change is not the memory's."
        } else if !v.holds_in_both_halves {
            "Not reproduced: the difference does not hold in both halves of the seeds."
        } else {
            "Not reproduced: too few seeds to claim it."
        };
        s
    }
}

/// The comparison of a report's seeds.
pub fn compare(results: &[SeedResult]) -> ContextComparison {
    ContextComparison::of(
        &results
            .iter()
            .map(|r| {
                (
                    &r.phase3_no_context,
                    &r.phase3_context,
                    r.phase3_placebo.as_ref(),
                )
            })
            .collect::<Vec<_>>(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::representation::CycleLog;

    fn run(iters: &[u64], cap: u64) -> PhaseRun {
        let cycles: Vec<CycleLog> = iters
            .iter()
            .map(|&i| CycleLog {
                iterations: i,
                new_patterns: 0,
                capped: i >= cap,
            })
            .collect();
        PhaseRun {
            nsteps: iters.iter().sum::<u64>() as f64 / iters.len() as f64,
            pnew: 0.0,
            failures: cycles.iter().filter(|c| c.capped).count() as u64,
            collisions: 0,
            from_memory: 0,
            search: 0,
            patterns_emerged: 0,
            escapes: 0,
            pinned_search: 0,
            pinned_driven: 0,
            memory: Default::default(),
            seconds: 0.0,
            cycles,
            trajectories: vec![],
            interrupted: false,
        }
    }

    #[test]
    fn a_consistent_drop_with_a_null_placebo_is_claimed_and_noise_is_not() {
        let without: Vec<PhaseRun> = (0..8).map(|k| run(&[100 + 10 * k, 2000], 2000)).collect();
        let lower: Vec<PhaseRun> = (0..8).map(|k| run(&[60 + 10 * k, 1500], 2000)).collect();
        // The placebo: ± 5 alternating.
        let placebo: Vec<PhaseRun> = (0..8)
            .map(|k| run(&[if k % 2 == 0 { 105 } else { 95 } + 10 * k, 2000], 2000))
            .collect();
        let arms: Vec<_> = (0..8)
            .map(|k| (&without[k], &lower[k], Some(&placebo[k])))
            .collect();
        let c = ContextComparison::of(&arms);
        assert!(c.verdict.claimed, "{c:?}");
        assert_eq!(c.paired_context.paired_nsteps.lower, 8);
        assert_eq!(c.paired_context.paired_capped_cycles.lower, 8);
        // The reached cycles only: a capped cycle that now reaches (1500) lengthens them, by
        // 680 − 5k for seed k, 662.5 on average.
        assert!((c.paired_context.paired_reached_nsteps.diff.mean - 662.5).abs() < 1e-9);
        // Without the placebo there is no control: not claimed.
        let arms: Vec<_> = (0..8).map(|k| (&without[k], &lower[k], None)).collect();
        assert!(!ContextComparison::of(&arms).verdict.claimed);
        // The placebo itself as the arm: its CI contains 0.
        let arms: Vec<_> = (0..8)
            .map(|k| (&without[k], &placebo[k], Some(&placebo[k])))
            .collect();
        let c = ContextComparison::of(&arms);
        assert!(!c.verdict.claimed && !c.verdict.paired_ci_below_zero);
        // An effect in the first half only does not hold in both halves.
        let half: Vec<PhaseRun> = (0..8)
            .map(|k| {
                if k < 4 {
                    run(&[10, 100], 2000)
                } else {
                    run(&[100 + 10 * k + 3, 2000], 2000)
                }
            })
            .collect();
        let arms: Vec<_> = (0..8)
            .map(|k| (&without[k], &half[k], Some(&placebo[k])))
            .collect();
        let c = ContextComparison::of(&arms);
        assert!(
            !c.verdict.holds_in_both_halves && !c.verdict.claimed,
            "{c:?}"
        );
    }
}
