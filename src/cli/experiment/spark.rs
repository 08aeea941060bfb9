//! `spark-rover experiment spark`: the SPARK protocol and Table 7.3 (§7.7).

use std::path::Path;

use crate::control::SparkBrain;
use crate::error::Result;
use crate::experiment::chapter;
use crate::experiment::recording::RecordPlan;
use crate::experiment::shards;
use crate::experiment::spark::{run_seeds, SparkArenas, SparkReport, StoppedBy};
use crate::experiment::sweep::ShardOf;

use super::spark_args::{SparkArgs, SparkPlan};

/// Print a report as a table.
pub fn print_report(r: &SparkReport) {
    print_table(r)
}

/// Run the experiment and print its report (a table, or JSON with `--json`).
pub fn run(args: SparkArgs) -> Result<()> {
    let plan = SparkPlan::new(args)?;
    execute_plan(&plan)?.print(plan.json, print_table)
}

/// Run the experiment: every output it writes (figures, brain, shard lines, recordings), and
/// the report, not printed ([`super::finish::Outcome::print`] prints it as `run` does,
/// [`super::finish::Outcome::json_text`] gives its `--json`).
pub fn execute(args: SparkArgs) -> Result<super::finish::Outcome<SparkReport>> {
    execute_plan(&SparkPlan::new(args)?)
}

fn execute_plan(plan: &SparkPlan) -> Result<super::finish::Outcome<SparkReport>> {
    let out = plan.shared.out.as_deref();
    // Every output checked before any work (crate::output).
    let figure_paths = out.map(crate::plot::spark::FigurePaths::in_dir);
    // A set other than the chapter's also draws its behaviour weights.
    let weights_figure = out
        .filter(|_| !plan.params.spark.behaviour_set.is_chapter() || plan.load_brain.is_some())
        .map(|d| d.join(crate::plot::behaviours::FIGURE.0));
    crate::output::Outputs::new(plan.shared.output.force)
        .input(Some(&plan.learning_arena))
        .input(Some(&plan.testing_arena))
        .input(plan.load_brain.as_deref())
        .file(plan.save_brain.as_deref())
        .file(plan.shared.seeds.shard_out.as_deref())
        .file(figure_paths.as_ref().map(|p| p.modulation.as_path()))
        .file(figure_paths.as_ref().map(|p| p.trajectories.as_path()))
        .file(figure_paths.as_ref().map(|p| p.test_curve.as_path()))
        .file(weights_figure.as_deref())
        .dir(out)
        .check()?;
    let mut table = Table73 {
        initial: plan.initial_brain()?,
        arenas: plan.arenas()?,
        plan,
    };
    super::finish::execute(&plan.shared, &mut table)
}

/// Table 7.3's part of the shared run ([`super::finish::execute`]).
struct Table73<'a> {
    plan: &'a SparkPlan,
    arenas: SparkArenas,
    initial: Option<SparkBrain>,
}

impl super::finish::Experiment for Table73<'_> {
    type Report = SparkReport;
    const RECORDINGS: &'static str = "spark-";

    fn progress(&self, seeds: usize) -> (u64, &'static str) {
        (
            self.plan.params.max_targets * seeds as u64,
            "learning targets",
        )
    }

    fn run(
        &mut self,
        seeds: &[u64],
        record: Option<RecordPlan>,
        progress: &(dyn Fn() + Sync),
    ) -> Result<SparkReport> {
        self.arenas.record = record;
        let p = &self.plan.params;
        run_seeds(&self.arenas, p, self.initial.as_ref(), seeds, progress)
    }

    fn save_brains(&self, report: &SparkReport, force: bool, interrupted: bool) -> Result<()> {
        if let (Some(path), Some(brain)) = (
            &self.plan.save_brain,
            report.per_seed.first().and_then(|r| r.brain.as_ref()),
        ) {
            crate::cli::emit::save_brain(path, force, interrupted, |p, f| brain.save(p, f))?;
        }
        Ok(())
    }

    /// The loaded brain's set, else `--behaviours`'.
    fn behaviours(&self) -> Option<&crate::behaviour::BehaviourSet> {
        let set = self
            .initial
            .as_ref()
            .map_or(&self.plan.params.spark.behaviour_set, |b| {
                &b.params.behaviour_set
            });
        Some(set)
    }

    fn draw_figures(&self, dir: &Path, report: &SparkReport) -> Result<()> {
        // The three figures as one unit (fig_7_20, fig_7_21 and the test curve).
        let paths = crate::plot::spark::FigurePaths::in_dir(dir);
        crate::plot::spark::draw_all(&paths, report, &self.arenas.testing)?;
        if let Some(w) = &report.behaviours {
            let path = dir.join(crate::plot::behaviours::FIGURE.0);
            crate::plot::behaviours::draw(&path, w, report.seeds.len())?;
        }
        Ok(())
    }

    fn write_shard(
        &self,
        path: &Path,
        part: Option<ShardOf>,
        report: &SparkReport,
        force: bool,
    ) -> Result<usize> {
        shards::write_spark(path, &self.plan.params, part, &report.per_seed, force)
    }
}

fn print_table(r: &SparkReport) {
    let t = &r.table_7_3;
    outln!(
        "Table 7.3 over {} seed(s) {:?} (per target, mean ± 95 % CI):",
        r.seeds.len(),
        r.seeds
    );
    outln!(
        "{:<10} {:>20} {:>20} {:>9}",
        "",
        "actions",
        "collisions",
        "capped"
    );
    for (name, c) in [
        ("fixed", t.fixed),
        ("random", t.random),
        ("learned", t.learned),
    ] {
        outln!(
            "{name:<10} {:>20} {:>20} {:>9}",
            format!("{:.1}", c.actions),
            format!("{:.2}", c.collisions),
            c.failures
        );
    }
    outln!("(chapter: {})", chapter::TABLE_7_3.summary());
    let l = &r.learning;
    outln!(
        "learning: {:.0} actions, {:.0} targets; stopped by {}",
        l.actions,
        l.targets,
        StoppedBy::summary(&l.stopped_by)
    );
    outln!("test curve (after actions: actions/target, collisions/target, n):");
    for p in &r.tests {
        outln!(
            "  {:>8}: {:>16} {:>14} n={}",
            p.after_actions,
            format!("{:.1}", p.actions),
            format!("{:.2}", p.collisions),
            p.actions.n
        );
    }
    let a = &r.acceptance;
    let (actions, collisions) = chapter::TABLE_7_3.learned_over_fixed();
    outln!(
        "learned / fixed: actions {:.3} (chapter {actions:.2}), collisions {:.3} (chapter {collisions:.2})",
        a.actions_ratio, a.collisions_ratio
    );
    outln!(
        "learned below random, the two 95 % intervals apart: in actions {}, in collisions {}; seeds with a capped learned test target: {}",
        if a.below_random_actions { "yes" } else { "no" },
        if a.below_random_collisions { "yes" } else { "no" },
        a.seeds_with_capped_learned_target
    );
    if let Some(w) = &r.behaviours {
        out!("{}", crate::experiment::spark::weights_table(w));
    }
    // A merged sweep has no wall time of its own (its shards ran apart): `merge` reports 0.
    if r.elapsed_s > 0.0 {
        outln!("elapsed {:.1} s", r.elapsed_s);
    }
}
