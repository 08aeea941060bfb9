//! `spark-rover experiment spark --noise-sweep`: the robustness table
//! ([`crate::experiment::spark::robustness`]) and its figure.

use crate::error::Result;
use crate::experiment::spark::robustness::{condition_name, run_sweep, RobustnessReport};
use crate::experiment::spark::SparkArenas;
use crate::sim::Arena;

use super::spark_args::{protocol_params, SparkArgs};

/// Seeds of the sweep without `--seed` or `--seeds`.
pub const DEFAULT_SWEEP_SEEDS: u64 = 16;

/// Run the sweep and print it (a table, or JSON with `--json`); `--out` draws
/// `robustness.png`.
pub fn run(args: SparkArgs) -> Result<()> {
    let seeds = args.seeds.resolve(DEFAULT_SWEEP_SEEDS)?;
    let params = protocol_params(&args)?;
    let figure = args
        .out
        .as_deref()
        .map(|d| d.join(crate::plot::robustness::FIGURE.0));
    crate::output::Outputs::new(args.output.force)
        .input(Some(&args.learning_arena))
        .input(Some(&args.testing_arena))
        .input(args.load_brain.as_deref())
        .file(figure.as_deref())
        .dir(args.out.as_deref())
        .check()?;
    let initial = match &args.load_brain {
        Some(path) => Some(crate::control::SparkBrain::load(path)?),
        None => None,
    };
    let arenas = SparkArenas {
        learning: Arena::load(&args.learning_arena)?,
        testing: Arena::load(&args.testing_arena)?,
        record: None,
    };
    let bar = crate::cli::progress::Progress::counted(
        params.max_targets * seeds.len() as u64,
        "learning targets",
    );
    bar.set_message(format!("{} seed(s), then the noisy tests", seeds.len()));
    let progress = || bar.inc(1);
    let report = run_sweep(&arenas, &params, initial.as_ref(), &seeds, None, &progress)?;
    bar.finish();
    if crate::interrupt::interrupted() {
        return Err(crate::Error::Interrupted(
            "the sweep stopped; nothing was written".into(),
        ));
    }
    if let (Some(dir), Some(path)) = (&args.out, &figure) {
        crate::cli::prepare_dir(dir)?;
        crate::cli::write_figure(path, args.output.force, |p| {
            crate::plot::robustness::draw(p, &report)
        })?;
    }
    if args.json {
        return crate::cli::print_json(&report);
    }
    print_table(&report);
    Ok(())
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
            if row.learned_wins {
                ""
            } else {
                "  (learned does not win)"
            }
        );
    }
    let stops = r.where_learned_stops_winning();
    if stops.is_empty() {
        outln!("learned wins (below fixed and random, intervals apart) in every condition");
    } else {
        outln!("learned does not win in: {}", stops.join(", "));
    }
    outln!("elapsed {:.1} s", r.elapsed_s);
}
