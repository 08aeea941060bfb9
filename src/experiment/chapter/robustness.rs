//! The report's robustness section: the SPARK section's learned brains (learned clean) tested
//! under sensor and actuation noise and on generated arenas, against the fixed and random
//! mixes ([`crate::experiment::spark::robustness`]).

use crate::control::SparkBrain;
use rayon::prelude::*;

use crate::error::{Error, Result};
use crate::experiment::report::{markdown_table, Figure, Section};
use crate::experiment::spark::robustness::{
    condition_name, report, test_seed, RobustnessReport, Verdict,
};
use crate::experiment::spark::{SparkArenas, SparkProtocolParams, TableCell};

use super::Budget;

/// The robustness run: its budget and report.
pub struct RobustnessRun {
    pub budget: Budget,
    pub report: RobustnessReport,
}

/// Test `brains` (one per seed 1..=n, as the SPARK section learned them with `params`) under
/// every condition: no learning here, only the tests. `progress` is called after each seed's
/// tests (one unit per brain).
pub fn robustness(
    b: Budget,
    arenas: &SparkArenas,
    params: &SparkProtocolParams,
    brains: &[SparkBrain],
    progress: &(dyn Fn() + Sync),
) -> Result<RobustnessRun> {
    params.validate()?;
    if brains.is_empty() {
        return Err(Error::InvalidParam("at least one seed".into()));
    }
    // As `run_sweep` with the brains given, each seed's tests reported as they end.
    let start = std::time::Instant::now();
    let per_seed: Result<Vec<_>> = brains
        .par_iter()
        .enumerate()
        .map(|(i, brain)| {
            let tests = test_seed(arenas, params, brain, i as u64 + 1);
            progress();
            tests
        })
        .collect();
    let report = report(per_seed?, start.elapsed().as_secs_f64());
    Ok(RobustnessRun { budget: b, report })
}

fn cell(c: &TableCell) -> String {
    // Collisions with Table 7.3's two decimals: the no-noise row is that table's test.
    format!("{:.1} ({:.2})", c.actions, c.collisions.mean)
}

impl RobustnessRun {
    /// The section, with its figure.
    pub fn section(self, figures: Vec<Figure>) -> Section {
        let r = &self.report;
        let mut rows: Vec<Vec<String>> = r
            .rows
            .iter()
            .map(|row| {
                vec![
                    condition_name(&row.condition),
                    cell(&row.table.fixed),
                    cell(&row.table.random),
                    cell(&row.table.learned),
                    if row.learned_wins { "yes" } else { "no" }.into(),
                ]
            })
            .collect();
        let g = &r.generated;
        rows.push(vec![
            format!("{} generated arenas, no noise", r.seeds.len()),
            cell(&g.table.fixed),
            cell(&g.table.random),
            cell(&g.table.learned),
            if g.learned_wins { "yes" } else { "no" }.into(),
        ]);
        let ours = format!(
            "{} seeds (1–{}), Table 7.3's; each seed's brain is the one the SPARK section learned (clean, in the \
             learning arena), frozen, then tested against the fixed and random mixes on a \
             fresh world of the same seed: in the testing arena at each noise level, and on \
             the generated arena of that seed (`spark-rover arena generate --seed S`), which \
             no brain saw. Sensor noise: Gaussian noise on each distance ray's hit, its std a \
             fraction of the sensor's range. Actuation noise: each turn and each step scaled \
             by 1 + σ·N(0, 1) (wheels slip). Per target: actions mean ± 95 % CI (collisions \
             mean in brackets). \"Learned wins\": below both fixed and random in actions, the \
             intervals apart.\n\n{}",
            r.seeds.len(),
            r.seeds.len(),
            markdown_table(
                &["condition", "fixed", "random", "learned", "learned wins"],
                &rows
            ),
        );
        let stops = r.where_learned_stops_winning();
        let clean = &r.rows[0].table;
        let worst = r
            .rows
            .iter()
            .max_by(|a, b| {
                (a.table.learned.actions.mean / clean.learned.actions.mean.max(1e-9)).total_cmp(
                    &(b.table.learned.actions.mean / clean.learned.actions.mean.max(1e-9)),
                )
            })
            .map(|row| {
                format!(
                    "its hardest condition is {} ({:.1} actions per target against {:.1} \
                     without noise)",
                    condition_name(&row.condition),
                    row.table.learned.actions.mean,
                    clean.learned.actions.mean
                )
            })
            .unwrap_or_default();
        let verdict = if stops.is_empty() {
            format!(
                "Learned wins in every condition, the generated arenas included: the brain \
                 learned without noise keeps below fixed and random; {worst}."
            )
        } else {
            // Where learned's interval is not below both baselines', the rule of `experiment
            // spark --noise-sweep` says why: its mean is not below (more seeds will not make
            // it win), or the intervals overlap (too few seeds to conclude).
            let loses = r.conditions_where(|v| *v == Verdict::DoesNotWin);
            let open = r.conditions_where(|v| matches!(v, Verdict::TooFewSeeds { .. }));
            let mut why = Vec::new();
            if !loses.is_empty() {
                why.push(format!(
                    "learned does not win (its mean not below both baselines') in: {}",
                    loses.join(", ")
                ));
            }
            if !open.is_empty() {
                why.push(format!(
                    "too few seeds to conclude (learned's mean below both, the intervals \
                     overlap) in: {}",
                    open.join(", ")
                ));
            }
            let mut why = why.join("; ");
            if let Some(first) = why.get_mut(..1) {
                first.make_ascii_uppercase();
            }
            format!(
                "{why}; {worst}. The chapter tests without noise only; its robot is to \"deal \
                 also with a dynamically changing environment\", and this table measures how \
                 far a brain learned clean carries."
            )
        };
        let verdict = if self.budget.seeds < 16 {
            format!(
                "{verdict} This section runs the report's {} seeds; `experiment spark \
                 --noise-sweep` runs 16 by default.",
                self.budget.seeds
            )
        } else {
            verdict
        };
        Section {
            title: "Robustness — sensor noise, actuation noise and generated arenas".into(),
            seeds: format!("{}: Table 7.3's brains", r.seeds.len()),
            chapter: "No noise study: the robot learns in one arena and is tested in another \
                      (§7.7.3); the chapter asks it to \"deal also with a dynamically \
                      changing environment\"."
                .into(),
            ours,
            figures,
            verdict,
            command: format!(
                "spark-rover experiment spark --noise-sweep --seeds {} --out figs",
                self.budget.seeds
            ),
        }
    }
}
