//! The report's sections on the robot: Table 7.2 (the representation layer, §7.4) and Table 7.3
//! (SPARK, §7.7). Each runs its protocol over the budget's seeds ([`representation`],
//! [`spark`]) and then, given the figures drawn from the run, becomes its section and hands on
//! the first seed's learned brain for the recordings.

use crate::control::{RepresentationBrain, SparkBrain};
use crate::error::Result;
use crate::experiment::mean_ci95;
use crate::experiment::report::{markdown_table, Figure, Section};
use crate::experiment::representation::{
    run_seeds as run_repr_seeds, PhaseStats, ReprArenas, ReprExperimentParams, ReprReport,
};
use crate::experiment::spark::{
    readings_table, run_seeds as run_spark_seeds, SparkArenas, SparkProtocolParams, SparkReport,
    StoppedBy,
};
use crate::sim::Arena;

use super::{arena_path, Budget, TABLE_7_2, TABLE_7_3};

/// Table 7.2's run: the arenas and its report (the protocol and every seed's result in it).
pub struct ReprRun {
    pub budget: Budget,
    pub arenas: ReprArenas,
    pub report: ReprReport,
}

/// Run Table 7.2's protocol (shortened when `quick`) for seeds 1..=budget.seeds.
pub fn representation(b: Budget) -> Result<ReprRun> {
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
    let seeds: Vec<u64> = (1..=b.seeds).collect();
    let report = run_repr_seeds(&arenas, &params, &seeds, None, &|| {})?;
    Ok(ReprRun {
        budget: b,
        arenas,
        report,
    })
}

impl ReprRun {
    /// The section, with `figures` (Figs. 7.13–7.17), and the first seed's learned brain.
    pub fn section(self, figures: Vec<Figure>) -> (Section, Option<RepresentationBrain>) {
        let b = self.budget;
        let brain = self.report.per_seed.first().and_then(|r| r.brain.clone());
        let r = self.report;
        let params = &r.params;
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
        let rows: Vec<Vec<String>> = cols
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
             sweep: {:.1} before learning, {:.1} after (the chapter: 39 → 15). Pinned steps \
             (a step of at least 1 px that moved the rover less than 1 px, against a wall or an \
             obstacle): {:.0} % of the phase-2 random-search steps, {:.0} % of the phase-3 \
             pattern- and memory-driven steps; with the contextual layer the memory drives \
             {:.1} % of the phase-2 and {:.1} % of the phase-3 iterations.",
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
            100.0 * t.phase2.no_context.pinned_search,
            100.0 * t.phase3.no_context.pinned_driven,
            100.0 * t.phase2.context.from_memory,
            100.0 * t.phase3.context.from_memory,
        );
        let learns = falls.is_some_and(|(a, z)| z <= a / 5.0)
            && r.basins.after < r.basins.before
            && ratio <= 0.5;
        let verdict = format!(
            "{}: new patterns per cycle go from {} to {} (first 50 vs last 200 cycles), the \
             basins from {:.0} to {:.0}, and phase-2 Nsteps is {:.2} of the untrained baseline's. \
             Our Nsteps are {:.1}× the chapter's in phase 2, and the contextual layer {} phase-3 \
             Nsteps ({:.1} → {:.1}, lower in {} of {} seeds), where the chapter found 176 → 135: \
             {:.0} % of our phase-2 search steps are pinned against a wall or an obstacle, and in phase 3 the \
             memory drives only {:.1} % of the iterations.",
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
            t.phase2.no_context.nsteps.mean / c.phase2_no_context.nsteps.value,
            if context_helps {
                "lowers"
            } else {
                "does not significantly lower"
            },
            t.phase3.no_context.nsteps.mean,
            t.phase3.context.nsteps.mean,
            acc.phase3_paired_lower,
            acc.seeds,
            100.0 * t.phase2.no_context.pinned_search,
            100.0 * t.phase3.context.from_memory,
        );
        (
            Section {
                title:
                    "Table 7.2 — the representation layer drives the action (§7.4, Figs. 7.13–7.17)"
                        .into(),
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
                    b.seeds
                ),
            },
            brain,
        )
    }
}

/// Table 7.3's run: the arenas and the report over seeds.
pub struct SparkRun {
    pub budget: Budget,
    pub arenas: SparkArenas,
    pub report: SparkReport,
}

/// Run Table 7.3's protocol (shortened when `quick`) for seeds 1..=budget.seeds.
pub fn spark(b: Budget) -> Result<SparkRun> {
    let arenas = SparkArenas {
        learning: Arena::load(arena_path("spark-learning.ron"))?,
        testing: Arena::load(arena_path("spark-testing.ron"))?,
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
    let report = run_spark_seeds(&arenas, &params, None, &seeds, &|| {})?;
    Ok(SparkRun {
        budget: b,
        arenas,
        report,
    })
}

impl SparkRun {
    /// The section, with `figures` (Figs. 7.20, 7.21, the test curve), and the first seed's
    /// learned brain.
    pub fn section(self, figures: Vec<Figure>) -> (Section, Option<SparkBrain>) {
        let b = self.budget;
        let r = self.report;
        let t = &r.table_7_3;
        let c = &TABLE_7_3;
        let rows: Vec<Vec<String>> = [
            ("fixed (1/3 each)", t.fixed, c.fixed),
            ("random", t.random, c.random),
            ("learned", t.learned, c.learned),
        ]
        .iter()
        .map(|(n, ours, theirs)| {
            vec![
                n.to_string(),
                theirs.actions.to_string(),
                format!("{:.1}", ours.actions),
                theirs.collisions.to_string(),
                format!("{:.2}", ours.collisions),
                ours.failures.to_string(),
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
            StoppedBy::summary(&r.learning.stopped_by),
            markdown_table(
                &["modulation", "chapter actions", "ours actions", "chapter collisions", "ours collisions", "capped targets"],
                &rows
            ),
            curve.join(", "),
            readings_table()
        );
        let same_fixed_test = r.per_seed.windows(2).all(|w| {
            w[0].fixed.actions_per_target == w[1].fixed.actions_per_target
                && w[0].fixed.collisions_per_target == w[1].fixed.collisions_per_target
        });
        let ours = if same_fixed_test && r.per_seed.len() > 1 {
            format!(
                "{ours}\n\nThe fixed mix shows ± 0.0: it draws no random number, so every seed ran \
                 the same test."
            )
        } else {
            ours
        };
        let verdict = format!(
            "{} {} {} The task follows the chapter's: a 10 px step, a rover that stops where it \
             touches (no sliding), collisions counted as actions in contact (contact starts per \
             target: fixed {:.1}, random {:.1}, learned {:.2}), every behaviour within the 45° \
             turn limit, the random modulation drawn once per target (docs/readings.md).",
            spark_ratio_sentence(a),
            spark_random_sentence(t, a),
            spark_curve_sentence(&r.tests, a.seeds_with_capped_learned_target),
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
        let brain = r.per_seed.first().and_then(|s| s.brain.clone());
        (
            Section {
                title: "Table 7.3 — SPARK behaviour modulation (§7.7, Figs. 7.20, 7.21)".into(),
                chapter: "Actions per target 166.8 / 176.3 / 28 and collisions per target 95.4 / \
                          40.7 / 5 for fixed / random / learned modulation."
                    .into(),
                ours,
                figures,
                verdict,
                command: format!(
                    "spark-rover experiment spark --seeds {} --out figs",
                    b.seeds
                ),
            },
            brain,
        )
    }
}

/// Table 7.3's first sentence: the verdict and learned / fixed against the chapter and our bounds.
fn spark_ratio_sentence(a: &crate::experiment::spark::Acceptance) -> String {
    let agree =
        a.actions_ok && a.collisions_ok && a.below_random_actions && a.below_random_collisions;
    format!(
        "{}: the learned mix needs {:.2}× the actions of the fixed mix (the chapter: 0.17×; we \
         accept up to 0.35×) and {:.3}× its collisions (the chapter: 0.05×; we accept up to \
         0.25×){}.",
        if agree { "Agree" } else { "Differ" },
        a.actions_ratio,
        a.collisions_ratio,
        match (a.actions_ok, a.collisions_ok) {
            (true, true) => "",
            (false, true) => ", so its actions are outside the bound",
            (true, false) => ", so its collisions are outside the bound",
            (false, false) => ", so both are outside the bounds",
        }
    )
}

/// Table 7.3's second sentence: learned against random, with the direction of each difference
/// and whether the two 95 % intervals are apart.
fn spark_random_sentence(
    t: &crate::experiment::spark::Table73,
    a: &crate::experiment::spark::Acceptance,
) -> String {
    let part = |what: &str, l: f64, r: f64, apart: bool, digits: usize| {
        format!(
            "{} {what} than random ({l:.digits$} against {r:.digits$} per target; the 95 % \
             intervals {})",
            if l < r { "fewer" } else { "more" },
            if apart {
                "are apart"
            } else {
                "overlap, so more seeds are needed to tell"
            }
        )
    };
    format!(
        "Learned takes {} and has {}.",
        part(
            "actions",
            t.learned.actions.mean,
            t.random.actions.mean,
            a.below_random_actions,
            1
        ),
        part(
            "collisions",
            t.learned.collisions.mean,
            t.random.collisions.mean,
            a.below_random_collisions,
            2
        )
    )
}

/// Table 7.3's third sentence: the test curve's direction and the capped learned targets.
fn spark_curve_sentence(
    tests: &[crate::experiment::spark::CurvePoint],
    capped_seeds: usize,
) -> String {
    let curve = match (tests.first(), tests.last()) {
        (Some(f), Some(l)) if tests.len() > 1 => format!(
            "While it learned, the test's actions per target {} from {:.1} to {:.1}",
            if l.actions.mean < f.actions.mean {
                "fell"
            } else {
                "rose"
            },
            f.actions.mean,
            l.actions.mean
        ),
        _ => "Learning was too short for a second test, so the test curve has one point".into(),
    };
    format!(
        "{curve}; {} seed{} had a learned test target capped at the action limit.",
        capped_seeds,
        if capped_seeds == 1 { "" } else { "s" }
    )
}

/// Mean contact starts per target over the seeds, for one of the three final tests.
fn contact_starts_mean(v: impl Iterator<Item = f64>) -> f64 {
    mean_ci95(&v.collect::<Vec<_>>()).mean
}
