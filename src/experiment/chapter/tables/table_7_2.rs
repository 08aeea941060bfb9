//! Table 7.2, the representation layer (§7.4): its run over the budget's seeds and its
//! section of the report, written in named steps (the table, the paired context comparison,
//! and the verdict's three sentences).

use crate::control::RepresentationBrain;
use crate::error::Result;
use crate::experiment::chapter::{arena_path, Budget, TABLE_7_2};
use crate::experiment::report::{markdown_table, Figure, Section};
use crate::experiment::representation::{
    cycles_per_seed, run_seeds as run_repr_seeds, ArmComparison, ContextComparison, PairedDiff,
    PhaseRun, PhaseStats, ReprArenas, ReprExperimentParams, ReprReport,
};

/// Table 7.2's run: the arenas and its report (the protocol and every seed's result in it).
pub struct ReprRun {
    pub budget: Budget,
    pub arenas: ReprArenas,
    pub report: ReprReport,
}

/// Seeds of Table 7.2's section in a full reproduction (at least; more when the budget has
/// more): the paired context comparison needs them (`quick` keeps the budget's).
pub const REPR_SEEDS: u64 = 32;

/// Table 7.2's protocol: shortened when `quick`.
fn repr_params(b: Budget) -> ReprExperimentParams {
    if b.quick {
        ReprExperimentParams {
            learning_cycles: 150,
            test_cycles: 20,
            basin_res: 31,
            ..ReprExperimentParams::default()
        }
    } else {
        ReprExperimentParams::default()
    }
}

/// Table 7.2's seeds: 1..=max(budget.seeds, 32), the budget's when `quick`.
fn repr_seeds(b: Budget) -> Vec<u64> {
    let n = if b.quick {
        b.seeds
    } else {
        b.seeds.max(REPR_SEEDS)
    };
    (1..=n).collect()
}

/// Table 7.2's units of progress: the cycles of all its seeds (learning and every test arm).
pub fn representation_cycles(b: Budget) -> u64 {
    cycles_per_seed(&repr_params(b), true) * repr_seeds(b).len() as u64
}

/// Run Table 7.2's protocol (shortened when `quick`) for seeds 1..=max(budget.seeds, 32)
/// (the budget's seeds when `quick`). `progress` is called after every cycle.
pub fn representation(b: Budget, progress: &(dyn Fn() + Sync)) -> Result<ReprRun> {
    let arenas = ReprArenas::load(
        &arena_path("representation-learning.ron"),
        &arena_path("representation-unknown.ron"),
    )?;
    let params = repr_params(b);
    let seeds = repr_seeds(b);
    let report = run_repr_seeds(&arenas, &params, &seeds, None, progress)?;
    Ok(ReprRun {
        budget: b,
        arenas,
        report,
    })
}

/// The share of a phase's iterations spent in cycles cut at the cap, pooled over seeds.
fn capped_share(runs: &[&PhaseRun]) -> f64 {
    let (mut capped, mut all) = (0u64, 0u64);
    for r in runs {
        for c in &r.cycles {
            all += c.iterations;
            if c.capped {
                capped += c.iterations;
            }
        }
    }
    if all == 0 {
        0.0
    } else {
        capped as f64 / all as f64
    }
}

impl ReprRun {
    /// The section, with `figures` (Figs. 7.13–7.17), and the first seed's learned brain.
    pub fn section(self, figures: Vec<Figure>) -> (Section, Option<RepresentationBrain>) {
        let brain = self.report.per_seed.first().and_then(|r| r.brain.clone());
        let r = self.report;
        let capped3 = capped_share(
            &r.per_seed
                .iter()
                .map(|s| &s.phase3_no_context)
                .collect::<Vec<_>>(),
        );
        let ours = ours(&r, self.budget, capped3);
        let claim = claim_sentence(&r);
        let cause = cause_sentence(&r, capped3);
        let learning_sentence = learning_sentence(&r);
        let verdict = format!("{claim} {cause} {learning_sentence}");
        (
            Section {
                title:
                    "Table 7.2 — the representation layer drives the action (§7.4, Figs. 7.13–7.17)"
                        .into(),
                seeds: if r.seeds.len() as u64 == self.budget.seeds {
                    r.seeds.len().to_string()
                } else {
                    format!(
                        "{}, not {}: the paired context comparison needs them",
                        r.seeds.len(),
                        self.budget.seeds
                    )
                },
                chapter: "Phase 2 Nsteps 97.2 / 92.7 and Pnew 0.013 / 0 without / with the \
                          contextual layer; phase 3 (unknown arena) 176.0 / 135.0 and 0.026 / \
                          0.015; new patterns per cycle fall below 0.1 after 200 cycles; 39 \
                          basins become 15."
                    .into(),
                ours,
                figures,
                verdict,
                command: format!(
                    "spark-rover experiment representation --seeds {} --out figs",
                    r.seeds.len()
                ),
            },
            brain,
        )
    }
}

/// Table 7.2's rows: the chapter's and our Nsteps and Pnew per phase and arm, and the capped
/// cycles (a placebo row when the placebo ran).
fn table_rows(r: &ReprReport) -> Vec<Vec<String>> {
    let t = &r.table_7_2;
    let cell = |p: &PhaseStats| {
        (
            format!("{:.1}", p.nsteps),
            format!("{:.3}", p.pnew),
            p.failures,
        )
    };
    let c = &TABLE_7_2;
    let cols = [
        (
            "phase 2, no context",
            cell(&t.phase2.no_context),
            c.phase2_no_context,
        ),
        (
            "phase 2, context",
            cell(&t.phase2.context),
            c.phase2_context,
        ),
        (
            "phase 3, no context",
            cell(&t.phase3.no_context),
            c.phase3_no_context,
        ),
        (
            "phase 3, context",
            cell(&t.phase3.context),
            c.phase3_context,
        ),
    ];
    let mut rows: Vec<Vec<String>> = cols
        .iter()
        .map(|(name, (n, p, f), theirs)| {
            vec![
                name.to_string(),
                theirs.nsteps.to_string(),
                n.clone(),
                theirs.pnew.to_string(),
                p.clone(),
                f.to_string(),
            ]
        })
        .collect();
    if let Some(p) = &r.phase3_placebo {
        let (n, pn, f) = cell(p);
        rows.push(vec![
            "phase 3, placebo".into(),
            "—".into(),
            n,
            "—".into(),
            pn,
            f.to_string(),
        ]);
    }
    rows
}

/// The world the run used, as the section says it.
fn world_phrase(params: &ReprExperimentParams) -> &'static str {
    let slide = params.world.contact == crate::sim::ContactResponse::Slide;
    if slide {
        "the rover slides along what it touches (the world the chapter's phase-2 numbers \
         call for: with a step that stops where it touches, phase 2 takes about 147 steps; \
         `--contact stop`)"
    } else {
        "a step stops where it touches (no sliding)"
    }
}

/// The paired comparison's table: per arm (context, placebo), the paired differences of
/// Nsteps over all cycles, over reached cycles only, and of capped cycles.
fn paired_table(e: &ContextComparison) -> String {
    let diff_row = |name: &str, what: &str, d: &PairedDiff| {
        vec![
            name.to_string(),
            what.to_string(),
            format!("{:.1}", d.without),
            format!("{:.1}", d.with),
            format!("{:+.1} ± {:.1}", d.diff.mean, d.diff.ci95),
            format!("{} of {}", d.lower, d.diff.n),
        ]
    };
    let mut paired_rows = Vec::new();
    let mut arm = |name: &str, a: &ArmComparison| {
        paired_rows.push(diff_row(name, "Nsteps, all cycles", &a.paired_nsteps));
        paired_rows.push(diff_row(
            name,
            "Nsteps, reached cycles only",
            &a.paired_reached_nsteps,
        ));
        paired_rows.push(diff_row(
            name,
            "capped cycles per seed",
            &a.paired_capped_cycles,
        ));
    };
    arm("context", &e.paired_context);
    if let Some(p) = &e.placebo {
        arm("placebo", p);
    }
    markdown_table(
        &[
            "arm",
            "phase 3",
            "without context",
            "with the arm",
            "difference (arm − without), mean ± 95 % CI",
            "seeds lower",
        ],
        &paired_rows,
    )
}

/// The seeds phrase that opens the section: how many ran and, when not the report's, why.
fn seeds_phrase(r: &ReprReport, b: Budget) -> String {
    let n = r.seeds.len();
    if n as u64 == b.seeds {
        format!("{n} seeds (1–{n}), the report's")
    } else {
        format!(
            "{n} seeds (1–{n}), not the report's {}: the paired context comparison below \
             compares each seed with itself, and its intervals are wide (the capped cycles), so \
             a full reproduction runs at least {REPR_SEEDS} seeds here",
            b.seeds
        )
    }
}

/// The section's "ours": the protocol, Table 7.2 against the chapter, the measures beside it,
/// and the paired context comparison with its rule.
fn ours(r: &ReprReport, b: Budget, capped3: f64) -> String {
    let params = &r.params;
    let t = &r.table_7_2;
    let rows = table_rows(r);
    let world = world_phrase(params);
    let e = &r.context_effect;
    let paired_table = paired_table(e);
    let v = &e.verdict;
    format!(
        "{}; {} learning cycles, {} test cycles per phase; {world}; mean ± 95 % CI \
         over seeds. A cycle is the run from one target to the next; Nsteps is the mean \
         number of steps per cycle and Pnew the mean number of new Turing patterns per \
         cycle (patterns the robot had never seen). A cycle with no target after {} steps \
         is cut there (a capped cycle), counted at {} steps, and the rover restarts from \
         its start pose.\n\n{}\n\
         Untrained baseline (random actions): Nsteps {:.1} in phase 2, {:.1} in phase 3. \
         New patterns per cycle: first 50 cycles {}, last 200 {}. Basins of the Right × Left \
         sweep: {:.1} before learning, {:.1} after (the chapter: 39 → 15). Pinned steps \
         (a step of at least 1 px that moved the rover less than 1 px, against a wall or an \
         obstacle): {:.0} % of the phase-2 random-search steps, {:.0} % of the phase-3 \
         pattern- and memory-driven steps; with the contextual layer the memory drives \
         {:.1} % of the phase-2 and {:.1} % of the phase-3 iterations; capped cycles hold \
         {:.0} % of the phase-3 steps without context.\n\n\
         **The context effect, seed by seed.** Each seed tests its learned robot in the \
         unknown arena three times from the same start: without the contextual layer, \
         with it, and with a placebo — the contextual layer decides when to act as usual, \
         but a random action is executed instead of the remembered one. The rule, fixed \
         before the runs: the effect is claimed only if the 95 % interval of the paired \
         difference (with − without) lies below zero, the placebo's contains zero, and the \
         mean difference is negative in both halves of the seeds (1–{h} and {}–{}).\n\n{}\n\
         Halves of the seeds: {:+.1} ± {:.1} and {:+.1} ± {:.1}. Claimed: {}.",
        seeds_phrase(r, b),
        params.learning_cycles,
        params.test_cycles,
        params.cycle_cap,
        params.cycle_cap,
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
        r.baseline.phase2.nsteps,
        r.baseline.phase3.nsteps,
        r.learning
            .as_ref()
            .map_or("—".into(), |l| format!("{:.2}", l.pnew_first_50)),
        r.learning
            .as_ref()
            .map_or("—".into(), |l| format!("{:.3}", l.pnew_last_200)),
        r.basins.before,
        r.basins.after,
        100.0 * t.phase2.no_context.pinned_search,
        100.0 * t.phase3.no_context.pinned_driven,
        100.0 * t.phase2.context.from_memory,
        100.0 * t.phase3.context.from_memory,
        100.0 * capped3,
        e.paired_first_half.diff.n + 1,
        r.seeds.len(),
        paired_table,
        e.paired_first_half.diff.mean,
        e.paired_first_half.diff.ci95,
        e.paired_second_half.diff.mean,
        e.paired_second_half.diff.ci95,
        if v.claimed { "yes" } else { "no" },
        h = e.paired_first_half.diff.n,
    )
}

/// Why the rule did (not) claim the context effect, from the verdict's own flags.
fn why_not_claimed(e: &ContextComparison) -> Vec<String> {
    let v = &e.verdict;
    let (h1, h2) = (
        e.paired_first_half.diff.mean,
        e.paired_second_half.diff.mean,
    );
    let mut why_not = Vec::new();
    if v.paired_ci_above_zero {
        why_not.push(
            "the difference's 95 % interval lies above zero: the memory makes it worse".to_string(),
        );
    } else if !v.paired_ci_below_zero {
        why_not.push("the difference's 95 % interval contains zero".to_string());
    }
    if !v.holds_in_both_halves {
        why_not.push(format!(
            "the difference is not negative in both halves of the seeds ({h1:+.1} and {h2:+.1})"
        ));
    }
    if e.placebo.is_none() {
        why_not.push("no placebo ran to compare it with".to_string());
    } else if !v.placebo_ci_contains_zero {
        why_not.push("the placebo's interval does not contain zero either".to_string());
    }
    if !v.enough_seeds {
        why_not.push("too few seeds".to_string());
    }
    why_not
}

/// The verdict's first sentence: the chapter's context effect against ours, with the placebo's
/// and, when not claimed, why not.
fn claim_sentence(r: &ReprReport) -> String {
    let e = &r.context_effect;
    let v = &e.verdict;
    let p = &e.paired_context.paired_nsteps;
    let why_not = why_not_claimed(e);
    let placebo = e.placebo.as_ref().map_or(String::new(), |pl| {
        format!(
            "; random actions at the same moments (a placebo) make {:+.1} ± {:.1}",
            pl.paired_nsteps.diff.mean, pl.paired_nsteps.diff.ci95
        )
    });
    format!(
        "{}: in the chapter the contextual layer (a memory of step sequences that once led \
         to a target, followed when the robot recognises the situation) cuts the steps per \
         target in an unknown arena from {} to {}; here it changes them from {:.1} to \
         {:.1}, a difference of {:+.1} ± {:.1} (mean ± 95 % interval over the paired \
         seeds, lower in {} of {}){placebo}{}",
        if v.claimed {
            "Reproduced"
        } else {
            "Not reproduced"
        },
        TABLE_7_2.phase3_no_context.nsteps,
        TABLE_7_2.phase3_context.nsteps,
        p.without,
        p.with,
        p.diff.mean,
        p.diff.ci95,
        p.lower,
        p.diff.n,
        if v.claimed {
            ", below zero in both halves of the seeds.".to_string()
        } else {
            format!(", so no effect is claimed: {}.", why_not.join(", "))
        },
    )
}

/// The verdict's second sentence: what the capped cycles and the memory's replays measure.
fn cause_sentence(r: &ReprReport, capped3: f64) -> String {
    let params = &r.params;
    let t = &r.table_7_2;
    let v = &r.context_effect.verdict;
    let (replays, reached) = r.per_seed.iter().fold((0u64, 0u64), |(a, b), s| {
        (
            a + s.phase3_context.memory.replays,
            b + s.phase3_context.memory.replay_successes,
        )
    });
    format!(
        "{}: without the memory {:.0} % of the unknown arena's steps are spent in cycles \
         cut at the {}-step limit, where the learned policy circles the pillars round a \
         target or stands against them ({:.0} % of its steps there are pinned), and these \
         cycles make the means and their wide intervals; the memory drives only {:.1} % of \
         the iterations there, and {} of the {} sequences it starts to follow reach a \
         target.",
        if v.claimed {
            "Measured"
        } else {
            "Why, as measured"
        },
        100.0 * capped3,
        params.cycle_cap,
        100.0 * t.phase3.no_context.pinned_driven,
        100.0 * t.phase3.context.from_memory,
        reached,
        replays,
    )
}

/// The verdict's third sentence: whether learning works as in the chapter (phase 2's steps,
/// the new patterns per cycle, the basins).
fn learning_sentence(r: &ReprReport) -> String {
    let t = &r.table_7_2;
    let base2 = r.baseline.phase2.nsteps;
    let ratio = t.phase2.no_context.nsteps.mean / base2.mean;
    let learning = r.learning.as_ref();
    let falls = learning.map(|l| (l.pnew_first_50.mean, l.pnew_last_200.mean));
    let learns = falls.is_some_and(|(a, z)| z <= a / 5.0)
        && r.basins.after < r.basins.before
        && ratio <= 0.5;
    format!(
        "{} phase 2 (the learning arena) takes {:.1} steps per target (the chapter: 97.2) \
         with {:.3} / {:.3} new patterns per cycle without / with the memory (the chapter: \
         0.013 / 0), new patterns per cycle go from {} to {} during learning and the \
         basins from {:.1} to {:.1} (the chapter: 39 → 15).",
        if learns {
            "Learning works as in the chapter:"
        } else {
            "Learning falls short of the chapter:"
        },
        t.phase2.no_context.nsteps.mean,
        t.phase2.no_context.pnew.mean,
        t.phase2.context.pnew.mean,
        falls.map_or("—".into(), |f| format!("{:.2}", f.0)),
        falls.map_or("—".into(), |f| format!("{:.3}", f.1)),
        r.basins.before,
        r.basins.after,
    )
}
