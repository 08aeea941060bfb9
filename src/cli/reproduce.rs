//! `spark-rover reproduce`: every result of the chapter in one command, written to
//! `DIR/REPORT.md` with its figures, the chapter's numbers beside ours.

use std::path::PathBuf;

use clap::Args;

use crate::error::{Error, Result};
use crate::experiment::chapter::{self, Budget};
use crate::experiment::report::{existing, Report};
use crate::experiment::repr_figures::ReprFigures;
use crate::plot;

/// Arguments of `spark-rover reproduce`.
#[derive(Debug, Args)]
#[command(after_help = concat!("\
Examples:
  spark-rover reproduce                       # everything, into ./reproduction
  spark-rover reproduce --quick --out /tmp/r  # fewer trials and seeds, under a minute

Writes DIR/REPORT.md (one section per result: the chapter's numbers beside ours, the figure,
a sentence on where they agree, the command that regenerates the section), the figures, the
recordings and the viewers' layouts (foxglove-layout.json, lichtblick-layout.json).
", crate::output::policy_help!()))]
pub struct ReproduceArgs {
    /// Output folder (created if missing).
    #[arg(long, value_name = "DIR", default_value = "reproduction")]
    pub out: PathBuf,
    /// Seeds for the results that are averaged over seeds.
    #[arg(long, value_name = "N", default_value_t = 8)]
    pub seeds: u64,
    /// Fewer trials and seeds: a smoke test in under a minute.
    #[arg(long)]
    pub quick: bool,
    /// Replace an earlier reproduction in --out (its REPORT.md, figures and recordings).
    #[arg(long)]
    pub force: bool,
}

/// [`Error::Interrupted`] once SIGINT or SIGTERM arrived: the reproduction stops between
/// sections (the experiments' episodes stop at their next tick, their recordings closed).
fn stop_if_interrupted() -> Result<()> {
    if crate::interrupt::interrupted() {
        return Err(Error::Interrupted(
            "the reproduction stopped; REPORT.md was not written".into(),
        ));
    }
    Ok(())
}

/// Run the reproduction: each section measures (`experiment::chapter`), its figures are
/// drawn from the measurement (`plot`), and the section is written with the figures beside it.
pub fn run(args: ReproduceArgs) -> Result<()> {
    let budget = Budget::new(args.seeds, args.quick)?;
    // An earlier reproduction is kept unless --force (crate::output).
    crate::output::check_dir(&args.out, args.force, |name| {
        name == "REPORT.md"
            || name == crate::experiment::report::README_RESULTS_FILE
            || name.ends_with(".png")
            || name.ends_with(".mcap")
            || name.ends_with("-layout.json")
    })?;
    // A reproduction is one unit: every file is written into a staging folder inside --out
    // (which creating it proves writable) and moved onto its final name only once all of
    // them are complete; an interrupted or failed run deletes the staging folder and leaves
    // the earlier reproduction as it was.
    let staged = crate::output::Staged::new(&args.out, args.force)?;
    let out = staged.path();
    // A bar on a terminal, a line when a section starts, at least every 10 s and when it
    // ends on a pipe; the same section numbers, units done, share and ETA in both
    // (crate::cli::progress). Each section counts its own units of work.
    let bar = super::progress::Progress::staged(9);
    let step = || bar.inc(1);
    let steps = |n: u64| bar.inc(n);
    let mut report = Report {
        preamble: budget.preamble(),
        ..Report::default()
    };
    bar.stage(1, "Turing analysis", 1, "analysis");
    let modes = chapter::modes();
    report
        .sections
        .push(modes.section(plot::chapter::modes(out, &modes)?));
    step();
    stop_if_interrupted()?;
    bar.stage(2, "Table 7.1", chapter::table_7_1_trials(budget), "trials");
    report.sections.push(chapter::table_7_1(budget, &steps)?);
    stop_if_interrupted()?;
    bar.stage(3, "Fig. 7.6", chapter::subsets_trials(budget), "trials");
    let subsets = chapter::subsets(budget, &steps)?;
    report
        .sections
        .push(subsets.section(plot::chapter::subsets(out, &subsets)?));
    stop_if_interrupted()?;
    bar.stage(4, "Fig. 7.8", chapter::basins_sweeps(budget), "sweeps");
    let basins = chapter::basins(budget, &step)?;
    report
        .sections
        .push(basins.section(plot::chapter::basins(out, &basins)?));
    stop_if_interrupted()?;
    bar.stage(
        5,
        "Table 7.2 (representation layer)",
        chapter::representation_cycles(budget),
        "cycles",
    );
    let repr = chapter::representation(budget, &step)?;
    plot::repr::figures(
        out,
        &repr.arenas.learning,
        &ReprFigures::of(&repr.report.params, &repr.report.per_seed)?,
    )?;
    let (section, repr_brain) = repr.section(existing(out, &plot::repr::FIGURES));
    report.sections.push(section);
    stop_if_interrupted()?;
    bar.stage(
        6,
        "Table 7.3 (SPARK)",
        chapter::spark_targets(budget),
        "learning targets",
    );
    let spark = chapter::spark(budget, &step)?;
    // Every seed's learned brain and the arenas, for the robustness section.
    let spark_brains: Vec<_> = spark
        .report
        .per_seed
        .iter()
        .filter_map(|s| s.brain.clone())
        .collect();
    let spark_arenas = spark.arenas.clone();
    let paths = plot::spark::FigurePaths::in_dir(out);
    plot::spark::draw_all(&paths, &spark.report, &spark.arenas.testing)?;
    let chapter_table = spark.report.table_7_3;
    let (section, spark_brain) = spark.section(existing(out, &plot::spark::FIGURES));
    report.sections.push(section);
    stop_if_interrupted()?;
    bar.stage(
        7,
        "robustness (noise, generated arenas)",
        spark_brains.len() as u64,
        "seeds tested",
    );
    // Tests only (the brains learned above): the protocol's default test constants.
    let robust = chapter::robustness(
        budget,
        &spark_arenas,
        &crate::experiment::spark::SparkProtocolParams::default(),
        &spark_brains,
        &step,
    )?;
    plot::robustness::draw(&out.join(plot::robustness::FIGURE.0), &robust.report)?;
    report
        .sections
        .push(robust.section(existing(out, &[plot::robustness::FIGURE])));
    stop_if_interrupted()?;
    bar.stage(
        8,
        "behaviour sets (anti-phonotaxis, wander)",
        chapter::behaviour_sets_targets(budget),
        "learning targets",
    );
    let sets = chapter::behaviour_sets(budget, &step)?;
    let figures = plot::behaviours::draw_sets(out, &sets)?;
    report.sections.push(chapter::behaviours_section(
        &chapter_table,
        budget.seeds as usize,
        &sets,
        figures,
    ));
    stop_if_interrupted()?;
    bar.stage(
        9,
        "recordings",
        chapter::recorded_episodes(repr_brain.is_some(), spark_brain.is_some()),
        "episodes",
    );
    let recordings = chapter::record_episodes(out, repr_brain, spark_brain, &step)?;
    chapter::write_layouts(out)?;
    report.preamble.push(chapter::recordings_line(&recordings));
    bar.finish();
    // An interrupted reproduction writes no REPORT.md: its sections would be cut short.
    stop_if_interrupted()?;
    report.write(out)?;
    staged.commit(&[crate::experiment::report::README_RESULTS_FILE, "REPORT.md"])?;
    for s in &report.sections {
        outln!("== {}\n{}\n", s.title, s.ours);
    }
    outln!("report written to {}", args.out.join("REPORT.md").display());
    Ok(())
}
