//! `spark-rover experiment spark --noise-sweep`: the robustness table
//! ([`crate::experiment::spark::robustness`]) and its figure.

use crate::error::Result;
use crate::experiment::spark::robustness::{
    condition_name, interval_factor, min_conclusive_seeds, run_sweep, RobustnessReport, Verdict,
    RULE,
};

use super::spark_args::{SparkArgs, SparkPlan};

/// Run the sweep and print it (a table, or JSON with `--json`); `--out` draws
/// `robustness.png`.
pub fn run(args: SparkArgs) -> Result<()> {
    let plan = SparkPlan::new(args)?;
    let out = plan.shared.out.as_deref();
    let force = plan.shared.output.force;
    let figure = out.map(|d| d.join(crate::plot::robustness::FIGURE.0));
    crate::output::Outputs::new(force)
        .input(Some(&plan.learning_arena))
        .input(Some(&plan.testing_arena))
        .input(plan.load_brain.as_deref())
        .file(figure.as_deref())
        .dir(out)
        .check()?;
    let initial = plan.initial_brain()?;
    let arenas = plan.arenas()?;
    let (seeds, params) = (plan.seeds(), &plan.params);
    if let Some(why) = too_few_seeds(seeds.len()) {
        eprintln!("spark-rover: warning: {why}");
    }
    let bar = crate::cli::progress::Progress::counted(
        params.max_targets * seeds.len() as u64,
        "learning targets",
    );
    bar.set_message(format!("{} seed(s), then the noisy tests", seeds.len()));
    let progress = || bar.inc(1);
    let report = run_sweep(&arenas, params, initial.as_ref(), seeds, None, &progress)?;
    bar.finish();
    if crate::interrupt::interrupted() {
        return Err(crate::Error::Interrupted(
            "the sweep stopped; nothing was written".into(),
        ));
    }
    if let (Some(dir), Some(path)) = (out, &figure) {
        crate::cli::emit::prepare_dir(dir)?;
        crate::cli::emit::write_figure(path, force, |p| crate::plot::robustness::draw(p, &report))?;
    }
    if plan.json {
        return crate::cli::emit::print_json(&report);
    }
    print_table(&report);
    Ok(())
}

/// Why `n` seeds are too few for the sweep's rule to conclude, or `None` from
/// [`min_conclusive_seeds`] on.
fn too_few_seeds(n: usize) -> Option<String> {
    let min = min_conclusive_seeds();
    if n >= min {
        return None;
    }
    let width = match interval_factor(n) {
        Some(k) => format!(
            "at {n} seeds a mean's 95 % interval is ± {k:.2} seed-to-seed standard deviations"
        ),
        None => "1 seed has no interval at all".to_string(),
    };
    Some(format!(
        "{n} seed(s) are too few to conclude whether learned wins (its 95 % interval below \
         fixed's and random's): {width}; from {min} seeds it is under one. Rows whose intervals \
         overlap will read \"too few seeds to conclude\"; run --seeds {min} or more."
    ))
}

fn print_table(r: &RobustnessReport) {
    outln!(
        "Robustness over {} seed(s) {:?}: actions per target (collisions), mean ± 95 % CI; \
         learned clean, tested noisy:",
        r.seeds.len(),
        r.seeds
    );
    outln!(
        "{:<22} {:>26} {:>26} {:>26}",
        "condition",
        "fixed",
        "random",
        "learned"
    );
    let cell = |c: &crate::experiment::spark::TableCell| {
        format!("{:.1} ({:.1})", c.actions, c.collisions.mean)
    };
    for row in r.rows.iter().chain(std::iter::once(&r.generated)) {
        let name = if std::ptr::eq(row, &r.generated) {
            "generated arenas".to_string()
        } else {
            condition_name(&row.condition)
        };
        outln!(
            "{name:<22} {:>26} {:>26} {:>26}{}",
            cell(&row.table.fixed),
            cell(&row.table.random),
            cell(&row.table.learned),
            match row.verdict() {
                Verdict::Wins => String::new(),
                Verdict::DoesNotWin => "  (learned does not win)".into(),
                Verdict::TooFewSeeds {
                    seeds_needed: Some(k),
                } => format!("  (too few seeds to conclude: ~{k} at this spread)"),
                Verdict::TooFewSeeds { seeds_needed: None } => {
                    "  (too few seeds to conclude: 1 seed has no interval)".into()
                }
            }
        );
    }
    outln!("Rule: {RULE}.");
    let loses = r.conditions_where(|v| *v == Verdict::DoesNotWin);
    let open = r.conditions_where(|v| matches!(v, Verdict::TooFewSeeds { .. }));
    if loses.is_empty() && open.is_empty() {
        outln!("learned wins (below fixed and random, intervals apart) in every condition");
    }
    if !loses.is_empty() {
        outln!("learned does not win in: {}", loses.join(", "));
    }
    if !open.is_empty() {
        outln!(
            "too few seeds to conclude in: {} (learned's mean is below both, the intervals \
             overlap)",
            open.join(", ")
        );
    }
    if let Some(why) = too_few_seeds(r.seeds.len()) {
        outln!("note: {why}");
    }
    outln!("elapsed {:.1} s", r.elapsed_s);
}
