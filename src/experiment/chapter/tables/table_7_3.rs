//! Table 7.3, SPARK behaviour modulation (§7.7): its run over the budget's seeds and its
//! section of the report.

use crate::control::SparkBrain;
use crate::error::Result;
use crate::experiment::chapter::{arena_path, Budget, TABLE_7_3};
use crate::experiment::mean_ci95;
use crate::experiment::report::{markdown_table, Figure, Section};
use crate::experiment::spark::{
    readings_table, run_seeds as run_spark_seeds, SparkArenas, SparkProtocolParams, SparkReport,
    StoppedBy,
};
use crate::sim::Arena;

/// Table 7.3's run: the arenas and the report over seeds.
pub struct SparkRun {
    pub budget: Budget,
    pub arenas: SparkArenas,
    pub report: SparkReport,
}

/// Table 7.3's protocol: shortened when `quick` (the behaviour-set section runs it too).
pub(crate) fn spark_params(b: Budget) -> SparkProtocolParams {
    if b.quick {
        SparkProtocolParams {
            max_targets: 300,
            test_every_actions: 10_000,
            ..SparkProtocolParams::default()
        }
    } else {
        SparkProtocolParams::default()
    }
}

/// The shipped SPARK arenas, learning (Fig. 7.19a) and testing (Fig. 7.19b), not recorded.
pub(crate) fn shipped_arenas() -> Result<SparkArenas> {
    Ok(SparkArenas {
        learning: Arena::load(arena_path("spark-learning.ron"))?,
        testing: Arena::load(arena_path("spark-testing.ron"))?,
        record: None,
    })
}

/// Table 7.3's units of progress: the learning targets of all its seeds (at most; a seed's
/// learning may stop before its last target).
pub fn spark_targets(b: Budget) -> u64 {
    spark_params(b).max_targets * b.seeds
}

/// Run Table 7.3's protocol (shortened when `quick`) for seeds 1..=budget.seeds. `progress`
/// is called after every learning target.
pub fn spark(b: Budget, progress: &(dyn Fn() + Sync)) -> Result<SparkRun> {
    let arenas = shipped_arenas()?;
    let params = spark_params(b);
    let seeds: Vec<u64> = (1..=b.seeds).collect();
    let report = run_spark_seeds(&arenas, &params, None, &seeds, progress)?;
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
            "{} seeds (1–{}), the report's; learning {:.0} actions, {:.0} targets, stopped by {}; per target, mean ± 95 % CI.\n\n{}\n\
             Test curve (actions learned: actions per target): {}.\n\nThe task's readings \
             (docs/readings.md has each one's measured effect):\n\n{}",
            r.seeds.len(),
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
                seeds: r.seeds.len().to_string(),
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
