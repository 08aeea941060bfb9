//! The report's behaviour-set section: does learning find the useful behaviours? The SPARK
//! protocol with the chapter's three plus a harmful one (`anti-phonotaxis`) and plus a useless
//! one (`wander`), each behaviour's learned weight in the tests against the fixed mix's 1/N,
//! with the verdicts of [`WEIGHT_RULE`](crate::experiment::spark::WEIGHT_RULE).

use crate::error::Result;
use crate::experiment::chapter::Budget;
use crate::experiment::report::{markdown_table, Figure, Section};
use crate::experiment::spark::{run_seeds, SparkProtocolParams, SparkReport, Table73};

/// The sets the section runs, each the chapter's three plus one behaviour.
pub const BEHAVIOUR_SETS: [&str; 2] = [
    "optomotor,avoidance,phonotaxis,anti-phonotaxis",
    "optomotor,avoidance,phonotaxis,wander",
];

/// The protocol of each set: Table 7.3's (shortened when `quick`, as that section's).
fn params(b: Budget, set: &str) -> Result<SparkProtocolParams> {
    let mut p = super::tables::spark_params(b);
    p.spark.behaviour_set = crate::behaviour::BehaviourSet::parse(set)?;
    Ok(p)
}

/// The section's units of progress: the learning targets of every set's seeds (at most).
pub fn behaviour_sets_targets(b: Budget) -> u64 {
    params(b, BEHAVIOUR_SETS[0]).map_or(0, |p| p.max_targets)
        * b.seeds
        * BEHAVIOUR_SETS.len() as u64
}

/// Run the SPARK protocol of every set of [`BEHAVIOUR_SETS`] for seeds 1..=budget.seeds, in
/// the shipped arenas; `progress` is called after every learning target.
pub fn behaviour_sets(b: Budget, progress: &(dyn Fn() + Sync)) -> Result<Vec<SparkReport>> {
    let arenas = super::tables::shipped_arenas()?;
    let seeds: Vec<u64> = (1..=b.seeds).collect();
    BEHAVIOUR_SETS
        .iter()
        .map(|set| run_seeds(&arenas, &params(b, set)?, None, &seeds, progress))
        .collect()
}

/// The section of the SPARK reports `runs` (one per set of [`BEHAVIOUR_SETS`], each with its
/// behaviour weights), against `chapter_set`, the Table 7.3 section's run of the chapter's
/// three over `seeds` seeds.
pub fn behaviours_section(
    chapter_set: &Table73,
    seeds: usize,
    runs: &[SparkReport],
    figures: Vec<Figure>,
) -> Section {
    let cell = |t: &Table73| {
        [
            format!("{:.1}", t.fixed.actions),
            format!("{:.1}", t.learned.actions),
            format!("{:.2}", t.learned.collisions),
        ]
    };
    let mut rows = vec![{
        let [f, l, c] = cell(chapter_set);
        vec!["optomotor,avoidance,phonotaxis".into(), f, l, c, "—".into()]
    }];
    let mut verdicts = Vec::new();
    let mut weights = Vec::new();
    for r in runs {
        let Some(w) = &r.behaviours else { continue };
        let [f, l, c] = cell(&r.table_7_3);
        rows.push(vec![
            w.set.to_string(),
            f,
            l,
            c,
            if w.learned_below_fixed_actions {
                "yes"
            } else {
                "no"
            }
            .into(),
        ]);
        for b in &w.behaviours {
            weights.push(vec![
                w.set.to_string(),
                b.name.clone(),
                format!("{:.3}", w.fixed_weight),
                format!("{:.3}", b.learned),
                b.verdict.as_str().into(),
            ]);
        }
        if let Some(extra) = w.behaviours.last() {
            let t = &r.table_7_3;
            let mix = if w.learned_below_fixed_actions {
                "the learned mix beats the fixed mix in actions per target, the intervals apart"
            } else if t.learned.actions.mean < t.fixed.actions.mean {
                "the learned mix's mean is below the fixed mix's in actions per target but the \
                 intervals overlap (too few seeds to conclude)"
            } else {
                "the learned mix does not beat the fixed mix in actions per target"
            };
            verdicts.push(format!(
                "{} {}, its learned weight is {:.3} against the fixed 1/{} ({}), and {mix}",
                if verdicts.is_empty() { "With" } else { "with" },
                extra.name,
                extra.learned,
                w.behaviours.len(),
                extra.verdict.as_str(),
            ));
        }
    }
    let rule = runs
        .iter()
        .find_map(|r| r.behaviours.as_ref().map(|w| w.rule.clone()))
        .unwrap_or_default();
    let ours = format!(
        "{} seeds per set. Per target, mean ± 95 % CI; \"learned < fixed\": the learned mix \
         below the fixed mix of the same set (1/N each) in actions, the intervals apart.\n\n{}\n\
         Each behaviour's mean weight in the learned mix's final tests (each seed's weight \
         averaged over its test actions), mean ± 95 % CI over the seeds. The rule, fixed \
         before the run: {rule}\n\n{}\nThe command below regenerates the first set; the \
         second: `spark-rover experiment spark --behaviours {} --seeds {seeds} --out figs`.",
        seeds,
        markdown_table(
            &[
                "behaviours",
                "fixed actions",
                "learned actions",
                "learned collisions",
                "learned < fixed",
            ],
            &rows
        ),
        markdown_table(
            &["set", "behaviour", "fixed", "learned", "verdict"],
            &weights
        ),
        BEHAVIOUR_SETS[1],
    );
    Section {
        title: "Behaviour sets — does learning find the useful behaviours?".into(),
        chapter: "SPARK is a framework of parallel basic behaviours whose mix the \
                  representation layer learns to modulate (§7.5); the chapter runs three."
            .into(),
        ours,
        figures,
        seeds: format!("{seeds} per behaviour set"),
        verdict: if verdicts.is_empty() {
            "No behaviour set ran.".into()
        } else {
            format!("{}.", verdicts.join("; "))
        },
        command: format!(
            "spark-rover experiment spark --behaviours {} --seeds {} --out figs",
            BEHAVIOUR_SETS[0], seeds
        ),
    }
}
