//! `spark-rover experiment spark`: the SPARK protocol and Table 7.3 (§7.7).

use crate::control::SparkBrain;
use crate::error::Result;
use crate::experiment::chapter;
use crate::experiment::recording::RecordPlan;
use crate::experiment::shards;
use crate::experiment::spark::{run_seeds, SparkArenas, SparkReport, StoppedBy};
use crate::sim::Arena;

use super::spark_args::{protocol_params, SparkArgs, DEFAULT_SEEDS};

/// Print a report as a table.
pub fn print_report(r: &SparkReport) {
    print_table(r)
}

/// Run the experiment and print its report (a table, or JSON with `--json`).
pub fn run(args: SparkArgs) -> Result<()> {
    let json = args.json;
    execute(args)?.print(json, print_table)
}

/// Run the experiment: every output it writes (figures, brain, shard lines, recordings), and
/// the report, not printed ([`super::Outcome::print`] prints it as `run` does,
/// [`super::Outcome::to_json`] gives its `--json`).
pub fn execute(args: SparkArgs) -> Result<super::Outcome<SparkReport>> {
    let seeds = args.seeds.resolve(DEFAULT_SEEDS)?;
    let params = protocol_params(&args)?;
    // Every output checked before any work (crate::output).
    let figure_paths = args
        .out
        .as_deref()
        .map(crate::plot::spark::FigurePaths::in_dir);
    crate::output::Outputs::new(args.output.force)
        .input(Some(&args.learning_arena))
        .input(Some(&args.testing_arena))
        .input(args.load_brain.as_deref())
        .file(args.save_brain.as_deref())
        .file(args.seeds.shard_out.as_deref())
        .file(figure_paths.as_ref().map(|p| p.modulation.as_path()))
        .file(figure_paths.as_ref().map(|p| p.trajectories.as_path()))
        .file(figure_paths.as_ref().map(|p| p.test_curve.as_path()))
        .dir(args.out.as_deref())
        .check()?;
    if let Some(dir) = &args.output.record_dir {
        let ours: Vec<String> = seeds.iter().map(|s| format!("-seed{s}.mcap")).collect();
        crate::output::check_dir(dir, args.output.force, |name| {
            name.starts_with("spark-") && ours.iter().any(|o| name.ends_with(o.as_str()))
        })?;
    }
    let initial = match &args.load_brain {
        Some(path) => Some(SparkBrain::load(path)?),
        None => None,
    };
    if let Some(dir) = &args.output.record_dir {
        crate::cli::prepare_dir(dir)?;
    }
    let live = args.output.live.start(None)?;
    let arenas = SparkArenas {
        record: RecordPlan::new(
            args.output.record_dir.clone(),
            args.output.record_every,
            live.clone(),
            &seeds,
        ),
        learning: Arena::load(&args.learning_arena)?,
        testing: Arena::load(&args.testing_arena)?,
    };
    let mut arenas = arenas;
    args.noise.apply(&mut arenas.learning);
    args.noise.apply(&mut arenas.testing);
    let figures = match &args.out {
        Some(dir) => {
            crate::cli::prepare_dir(dir)?;
            let paths = crate::plot::spark::FigurePaths::in_dir(dir);
            paths.check()?;
            Some(paths)
        }
        None => None,
    };
    // A bar on a terminal, a line at least every 10 s on a pipe (crate::cli::progress).
    let bar = crate::cli::progress::Progress::counted(
        params.max_targets * seeds.len() as u64,
        "learning targets",
    );
    bar.set_message(format!("{} seed(s)", seeds.len()));
    let progress = || bar.inc(1);
    let report = run_seeds(&arenas, &params, initial.as_ref(), &seeds, &progress);
    // The end of the run, or Ctrl-C: close the live clients' connections.
    if let Some(server) = &live {
        server.shutdown();
    }
    let report = report?;
    bar.finish();
    let interrupted = crate::interrupt::interrupted();
    if let (Some(path), Some(brain)) = (
        &args.save_brain,
        report.per_seed.first().and_then(|r| r.brain.as_ref()),
    ) {
        crate::cli::save_brain(path, args.output.force, interrupted, |p, f| {
            brain.save(p, f)
        })?;
    }
    if interrupted {
        // Cut-short results are not written as if complete (a merge would take them).
        if figures.is_some() || args.seeds.shard_out.is_some() {
            eprintln!("spark-rover: interrupted: --out and --shard-out not written");
        }
        return Ok(super::Outcome {
            report,
            interrupted: true,
            shard_message: None,
        });
    }
    if let (Some(dir), Some(_)) = (&args.out, &figures) {
        // The three figures as one unit: staged, then moved onto their names together.
        let staged = crate::output::Staged::new(dir, args.output.force)?;
        let paths = crate::plot::spark::FigurePaths::in_dir(staged.path());
        crate::plot::spark::draw_all(&paths, &report, &arenas.testing)?;
        staged.commit(&[])?;
    }
    let mut shard_message = None;
    if let Some(path) = &args.seeds.shard_out {
        let n = shards::write_spark(
            path,
            &params,
            args.seeds.part(DEFAULT_SEEDS)?,
            &report.per_seed,
            args.output.force,
        )?;
        shard_message = Some(format!(
            "shard: {n} seed(s) {:?} written to {}",
            report.seeds,
            path.display()
        ));
    }
    Ok(super::Outcome {
        report,
        interrupted: false,
        shard_message,
    })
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
    // A merged sweep has no wall time of its own (its shards ran apart): `merge` reports 0.
    if r.elapsed_s > 0.0 {
        outln!("elapsed {:.1} s", r.elapsed_s);
    }
}
