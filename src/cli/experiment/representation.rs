//! `spark-rover experiment representation`: Table 7.2 (§7.4) over seeds, with Figs. 7.13–7.17.

use std::path::{Path, PathBuf};

use clap::Args;

use crate::control::{RepresentationBrain, RepresentationParams, SearchStep};
use crate::error::{Error, Result};
use crate::experiment::chapter;
use crate::experiment::recording::RecordPlan;
use crate::experiment::repr_figures::ReprFigures;
use crate::experiment::representation::{
    cycles_per_seed, run_seeds, ReprArenas, ReprExperimentParams, ReprReport,
};
use crate::experiment::shards;
use crate::experiment::sweep::ShardOf;
use crate::perception::{Consult, Follow, MatchMetric};
use crate::plot;

use super::finish::SharedPlan;

/// Seeds run without `--seed` or `--seeds`.
const DEFAULT_SEEDS: u64 = 8;

/// The most cycles `--cycles` and `--test-cycles` take (each cycle's log is kept, and the
/// progress counts all of them).
pub const MAX_CYCLES: usize = 1_000_000;

/// The largest `--cycle-cap`, iterations.
pub const MAX_CYCLE_CAP: u64 = 1_000_000;

/// The basin maps' resolutions `--basin-res` takes: [`crate::cnn::trials::MAX_RES`] at most.
const BASIN_RES: std::ops::RangeInclusive<usize> = 2..=crate::cnn::trials::MAX_RES;

/// Arguments of `experiment representation`.
#[derive(Debug, Args)]
#[command(after_help = concat!("\
Examples:
  spark-rover experiment representation --seeds 8 --out figs
  spark-rover experiment representation --seed 3 --cycles 200 --json
  spark-rover experiment representation --seed 1 --save-brain brain.ron
  spark-rover experiment representation --seeds 8 --load-brain brain.ron   # phases 2-3 only
  spark-rover experiment representation --seed 1 --record-dir recordings/ --record-every 50
  spark-rover experiment representation --seed 1 --live   # watch it in Foxglove (FOXGLOVE.md)

Phase 1 learns for --cycles cycles; phases 2 and 3 and the untrained baseline run --test-cycles
cycles each. A cycle longer than --cycle-cap iterations is cut, counted as a failure and enters
Nsteps at the cap. --seeds N runs seeds 1..=N (without --seed or --seeds: 1..=8), in parallel.
The table's `pinned` row is the share of the random-search / pattern- and memory-driven steps
that moved the rover less than 1 px (it stood against a wall or an obstacle); --json gives them
per seed and phase (pinned_search, pinned_driven) beside search, patterns_emerged and
from_memory (docs/table-7-2.md).

Phase 3 also runs a placebo arm (--no-placebo skips it): the contextual layer acts at the same
moments but executes random actions. The report compares, seed by seed, phase-3 Nsteps with the
contextual layer (and with the placebo) against without it: mean difference, 95 % CI, seeds
lower; the effect is claimed only if that CI lies below 0, the placebo's contains 0 and the
difference is negative in both halves of the seeds (context_effect in --json).

--record-dir writes, per seed S, representation-learning-representation-seedS.mcap (phase 1),
representation-PHASE-representation-seedS.mcap for each PHASE of phase2, phase2-context,
phase3, phase3-context and phase3-placebo, and
representation-baseline-{phase2,phase3}-random-motor-seedS.mcap.

", crate::output::policy_help!()))]
pub struct RepresentationArgs {
    #[command(flatten)]
    pub seeds: super::args::SeedArgs,
    /// Learning cycles (phase 1), 1 to 1000000.
    #[arg(long, value_name = "N", default_value_t = ReprExperimentParams::default().learning_cycles)]
    pub cycles: usize,
    /// Cycles of each test run (phases 2, 3 and the baseline), 1 to 1000000.
    #[arg(long, value_name = "N", default_value_t = ReprExperimentParams::default().test_cycles)]
    pub test_cycles: usize,
    /// Iterations after which a cycle is cut and counted as a failure, 1 to 1000000.
    #[arg(long, value_name = "N", default_value_t = ReprExperimentParams::default().cycle_cap)]
    pub cycle_cap: u64,
    /// After a capped cycle keep going from where the rover is (default: restart from the start
    /// pose).
    #[arg(long)]
    pub no_restart: bool,
    /// Samples per axis of the basin maps, 2 to 2001 (N² settles per map).
    #[arg(long, value_name = "N", default_value_t = ReprExperimentParams::default().basin_res)]
    pub basin_res: usize,
    /// The learning arena (phases 1, 2).
    #[arg(
        long,
        value_name = "FILE",
        default_value = "arenas/representation-learning.ron"
    )]
    pub learning_arena: PathBuf,
    /// The unknown arena (phase 3).
    #[arg(
        long,
        value_name = "FILE",
        default_value = "arenas/representation-unknown.ron"
    )]
    pub unknown_arena: PathBuf,
    /// Write Figs. 7.8, 7.13–7.17 (PNG) into this folder.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Save the learned brain (RON); with several seeds, one file per seed (`NAME-seedS.ron`).
    #[arg(long, value_name = "FILE.ron", conflicts_with = "load_brain")]
    pub save_brain: Option<PathBuf>,
    /// Skip phase 1 and test this brain (RON) for every seed.
    #[arg(long, value_name = "FILE.ron")]
    pub load_brain: Option<PathBuf>,
    /// The controller's constants as a RON `RepresentationParams` (fields not given keep their
    /// defaults is not supported: give the whole struct; see `--print-params`).
    #[arg(long, value_name = "FILE.ron")]
    pub params: Option<PathBuf>,
    /// Print the default controller constants as RON and exit.
    #[arg(long)]
    pub print_params: bool,
    /// The random search's step with no target visible (overrides the params).
    #[arg(long, value_enum, value_name = "STEP")]
    pub search: Option<SearchStep>,
    /// What a step does at a wall or obstacle: slide (the solver slides the disc along it;
    /// default here, the world Table 7.2's printed phase-2 numbers call for) | stop (where it
    /// touches, no sliding; the SPARK experiment's world). docs/table-7-2.md.
    #[arg(long, value_enum, value_name = "RESPONSE", hide_possible_values = true)]
    pub contact: Option<crate::sim::ContactResponse>,
    /// How the memory compares object sets (overrides the params).
    #[arg(long, value_enum, value_name = "METRIC")]
    pub match_metric: Option<MatchMetric>,
    /// When the memory is consulted (overrides the params).
    #[arg(long, value_enum, value_name = "WHEN")]
    pub consult: Option<Consult>,
    /// What a followed sequence executes (overrides the params).
    #[arg(long, value_enum, value_name = "WHAT")]
    pub follow: Option<Follow>,
    /// Bound of the sensing neurons' levels, a number > 0 or `none` (overrides the params).
    #[arg(long, value_name = "B|none", value_parser = parse_bound)]
    pub sensing_bound: Option<SensingBound>,
    /// After an action that did not raise the reward (DRF ≤ 0), the test phases: none (no
    /// random action; default) | random-on-drf (the next pattern-driven action is a random one,
    /// the memory's exempt; docs/table-7-2.md). Overrides the params.
    #[arg(long, value_enum, value_name = "RULE", hide_possible_values = true)]
    pub test_escape: Option<crate::control::TestEscape>,
    /// What an obstacle's attribute names: per-class (the arenas' own, one per kind of
    /// obstacle; default) | per-object (each obstacle its own, so the memory can tell single
    /// objects apart).
    #[arg(long, value_enum, value_name = "READING", hide_possible_values = true)]
    pub attributes: Option<crate::experiment::representation::Attributes>,
    /// Skip phase 3's placebo arm (the contextual layer's actions replaced by random ones, the
    /// control of the context comparison).
    #[arg(long)]
    pub no_placebo: bool,
    /// Every target's visibility radius in both arenas, px (default: each arena's own).
    #[arg(long, value_name = "PX", value_parser = parse_radius)]
    pub visibility_radius: Option<f32>,
    /// Print one JSON document.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub output: super::args::OutputArgs,
}

/// `--sensing-bound`'s value: a bound, or none.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensingBound(pub Option<f64>);

fn parse_bound(s: &str) -> std::result::Result<SensingBound, String> {
    if s.eq_ignore_ascii_case("none") {
        return Ok(SensingBound(None));
    }
    match s.parse::<f64>() {
        Ok(b) if b.is_finite() && b > 0.0 => Ok(SensingBound(Some(b))),
        _ => Err(format!("expected a number > 0 or `none`, got {s:?}")),
    }
}

fn parse_radius(s: &str) -> std::result::Result<f32, String> {
    match s.parse::<f32>() {
        Ok(r) if r.is_finite() && r > 0.0 => Ok(r),
        _ => Err(format!("expected a radius > 0 px, got {s:?}")),
    }
}

fn brain_path(base: &Path, seed: u64, many: bool) -> PathBuf {
    if !many {
        return base.to_path_buf();
    }
    let stem = base
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "brain".into());
    base.with_file_name(format!("{stem}-seed{seed}.ron"))
}

/// Print a report as a table.
pub fn print_report(r: &ReprReport) {
    print_table(r)
}

/// Run the experiment and print its report (a table, or JSON with `--json`).
pub fn run(a: RepresentationArgs) -> Result<()> {
    if a.print_params {
        let text = ron::ser::to_string_pretty(
            &RepresentationParams::default(),
            ron::ser::PrettyConfig::default(),
        )
        .map_err(|e| Error::InvalidParam(e.to_string()))?;
        outln!("{text}");
        return Ok(());
    }
    let plan = ReprPlan::new(a)?;
    execute_plan(&plan)?.print(plan.json, print_table)
}

/// Run the experiment: every output it writes (figures, brains, shard lines, recordings), and
/// the report, not printed ([`super::finish::Outcome::print`] prints it as `run` does,
/// [`super::finish::Outcome::json_text`] gives its `--json`). `--print-params` is `run`'s alone.
pub fn execute(a: RepresentationArgs) -> Result<super::finish::Outcome<ReprReport>> {
    execute_plan(&ReprPlan::new(a)?)
}

/// `experiment representation` as one typed plan, built and validated once from
/// [`RepresentationArgs`] before anything is read or written; the run uses only the plan.
#[derive(Debug, Clone)]
pub struct ReprPlan {
    /// The seeds, the recordings, the live stream and the figures folder.
    pub shared: SharedPlan,
    /// The protocol's and the controller's constants, validated.
    pub params: ReprExperimentParams,
    /// `--learning-arena`.
    pub learning_arena: PathBuf,
    /// `--unknown-arena`.
    pub unknown_arena: PathBuf,
    /// `--load-brain`.
    pub load_brain: Option<PathBuf>,
    /// `--save-brain`.
    pub save_brain: Option<PathBuf>,
    /// `--params`: the file the controller's constants came from.
    pub params_file: Option<PathBuf>,
    /// `--json`.
    pub json: bool,
}

impl ReprPlan {
    /// The plan of `a`: its seeds (by default 1..=8) and its constants, the defaults
    /// ([`ReprExperimentParams::default`], the controller's from `--params`) with what the
    /// flags give over them, validated.
    pub fn new(a: RepresentationArgs) -> Result<Self> {
        let seeds = a.seeds.plan(DEFAULT_SEEDS)?;
        check_counts(&a)?;
        let mut params = ReprExperimentParams {
            controller: controller_params(&a)?,
            ..ReprExperimentParams::default()
        };
        params.learning_cycles = a.cycles;
        params.test_cycles = a.test_cycles;
        params.cycle_cap = a.cycle_cap;
        params.basin_res = a.basin_res;
        if a.no_restart {
            params.restart_on_cap = false;
        }
        if let Some(r) = a.visibility_radius {
            params.visibility_radius_px = Some(r);
        }
        if let Some(c) = a.contact {
            params.world.contact = c;
        }
        if let Some(v) = a.attributes {
            params.attributes = v;
        }
        if a.no_placebo {
            params.placebo = false;
        }
        // Bad parameters are refused before any output is prepared: the protocol's and the
        // controller's (which the brains would refuse only once the seeds run).
        params.validate(a.load_brain.is_none())?;
        params.controller.validate()?;
        Ok(Self {
            shared: SharedPlan {
                seeds,
                output: a.output,
                out: a.out,
            },
            params,
            learning_arena: a.learning_arena,
            unknown_arena: a.unknown_arena,
            load_brain: a.load_brain,
            save_brain: a.save_brain,
            params_file: a.params,
            json: a.json,
        })
    }

    /// The seeds to run.
    pub fn seeds(&self) -> &[u64] {
        &self.shared.seeds.seeds
    }

    /// Where seed `seed`'s learned brain goes (`--save-brain`; one file per seed with
    /// several).
    fn brain_path(&self, seed: u64) -> Option<PathBuf> {
        let many = self.seeds().len() > 1;
        self.save_brain
            .as_deref()
            .map(|base| brain_path(base, seed, many))
    }
}

/// The counts against their bounds (zero cycles are the protocol's own check).
fn check_counts(a: &RepresentationArgs) -> Result<()> {
    let above = |flag: &str, max: u64, got: u64| {
        Error::InvalidParam(format!("{flag} must be at most {max}, got {got}"))
    };
    if a.cycles > MAX_CYCLES {
        return Err(above("--cycles", MAX_CYCLES as u64, a.cycles as u64));
    }
    if a.test_cycles > MAX_CYCLES {
        return Err(above(
            "--test-cycles",
            MAX_CYCLES as u64,
            a.test_cycles as u64,
        ));
    }
    if a.cycle_cap > MAX_CYCLE_CAP {
        return Err(above("--cycle-cap", MAX_CYCLE_CAP, a.cycle_cap));
    }
    if !BASIN_RES.contains(&a.basin_res) {
        return Err(Error::InvalidParam(format!(
            "--basin-res must be between {} and {}, got {}",
            BASIN_RES.start(),
            BASIN_RES.end(),
            a.basin_res
        )));
    }
    Ok(())
}

/// The controller's constants: `--params` (or the defaults), then the flags that override
/// them.
fn controller_params(a: &RepresentationArgs) -> Result<RepresentationParams> {
    let mut controller = match &a.params {
        Some(p) => {
            let text = crate::input::read_text(p).map_err(|source| Error::Unreadable {
                path: p.clone(),
                source,
            })?;
            ron::from_str(&text)
                .map_err(|e| Error::InvalidParam(format!("params {}: {e}", p.display())))?
        }
        None => RepresentationParams::default(),
    };
    if let Some(v) = a.search {
        controller.search = v;
    }
    if let Some(v) = a.match_metric {
        controller.memory.metric = v;
    }
    if let Some(v) = a.consult {
        controller.memory.consult = v;
    }
    if let Some(v) = a.follow {
        controller.memory.follow = v;
    }
    if let Some(SensingBound(b)) = a.sensing_bound {
        controller.sensing_bound = b;
    }
    if let Some(v) = a.test_escape {
        controller.test_escape = v;
    }
    Ok(controller)
}

fn execute_plan(plan: &ReprPlan) -> Result<super::finish::Outcome<ReprReport>> {
    let out = plan.shared.out.as_deref();
    // Every output checked before any work (crate::output).
    let mut outputs = crate::output::Outputs::new(plan.shared.output.force)
        .input(Some(&plan.learning_arena))
        .input(Some(&plan.unknown_arena))
        .input(plan.load_brain.as_deref())
        .input(plan.params_file.as_deref())
        .file(plan.shared.seeds.shard_out.as_deref())
        .dir(out);
    for &s in plan.seeds() {
        outputs = outputs.file(plan.brain_path(s).as_deref());
    }
    if let Some(dir) = out {
        outputs = outputs.files_in(dir, plot::repr::FIGURES.iter().map(|(f, _)| f.to_string()));
    }
    outputs.check()?;
    let mut table = Table72 {
        arenas: ReprArenas::load(&plan.learning_arena, &plan.unknown_arena)?,
        loaded: plan
            .load_brain
            .as_deref()
            .map(RepresentationBrain::load)
            .transpose()?,
        plan,
    };
    super::finish::execute(&plan.shared, &mut table)
}

/// Table 7.2's part of the shared run ([`super::finish::execute`]).
struct Table72<'a> {
    plan: &'a ReprPlan,
    arenas: ReprArenas,
    loaded: Option<RepresentationBrain>,
}

impl super::finish::Experiment for Table72<'_> {
    type Report = ReprReport;
    const RECORDINGS: &'static str = "representation-";

    fn progress(&self, seeds: usize) -> (u64, &'static str) {
        let per_seed = cycles_per_seed(&self.plan.params, self.loaded.is_none());
        (per_seed * seeds as u64, "cycles")
    }

    fn run(
        &mut self,
        seeds: &[u64],
        record: Option<RecordPlan>,
        progress: &(dyn Fn() + Sync),
    ) -> Result<ReprReport> {
        self.arenas.record = record;
        let p = &self.plan.params;
        run_seeds(&self.arenas, p, seeds, self.loaded.as_ref(), progress)
    }

    fn save_brains(&self, report: &ReprReport, force: bool, interrupted: bool) -> Result<()> {
        let Some(base) = &self.plan.save_brain else {
            return Ok(());
        };
        for r in &report.per_seed {
            if let Some(b) = &r.brain {
                let path = brain_path(base, r.seed, report.per_seed.len() > 1);
                crate::cli::emit::save_brain(&path, force, interrupted, |p, f| b.save(p, f))?;
            }
        }
        Ok(())
    }

    fn draw_figures(&self, dir: &Path, report: &ReprReport) -> Result<()> {
        plot::repr::figures(
            dir,
            &self.arenas.learning,
            &ReprFigures::of(&self.plan.params, &report.per_seed)?,
        )
    }

    fn write_shard(
        &self,
        path: &Path,
        part: Option<ShardOf>,
        report: &ReprReport,
        force: bool,
    ) -> Result<usize> {
        shards::write_representation(path, &self.plan.params, part, &report.per_seed, force)
    }
}

fn print_table(r: &ReprReport) {
    let t = &r.table_7_2;
    outln!(
        "Table 7.2 — {} seed(s) {:?}, mean ± 95 % CI (the chapter: {})",
        r.seeds.len(),
        r.seeds,
        chapter::TABLE_7_2.summary()
    );
    outln!(
        "  {:<10} {:>18} {:>18} {:>18} {:>18}",
        "",
        "ph.2 no cont.",
        "ph.2 + cont.",
        "ph.3 no cont.",
        "ph.3 + cont."
    );
    let cols = [
        &t.phase2.no_context,
        &t.phase2.context,
        &t.phase3.no_context,
        &t.phase3.context,
    ];
    let row = |name: &str, f: &dyn Fn(&crate::experiment::representation::PhaseStats) -> String| {
        let cells: Vec<String> = cols.iter().map(|c| format!("{:>18}", f(c))).collect();
        outln!("  {:<10} {}", name, cells.join(" "));
    };
    row("Nsteps", &|c| format!("{:.1}", c.nsteps));
    row("Pnew", &|c| format!("{:.3}", c.pnew));
    row("failures", &|c| c.failures.to_string());
    row("pinned", &|c| {
        format!(
            "{:.0} % / {:.0} %",
            100.0 * c.pinned_search,
            100.0 * c.pinned_driven
        )
    });
    outln!(
        "  (pinned: the share of the random-search / pattern- and memory-driven steps that moved the rover less than {} px)",
        crate::experiment::representation::PIN_STEP_PX
    );
    let windows = |c: &crate::experiment::representation::PhaseStats| {
        c.pnew_per_window
            .iter()
            .map(|w| format!("{:.3}", w.mean))
            .collect::<Vec<_>>()
            .join(" / ")
    };
    outln!(
        "  Pnew per {}-cycle window, phase 3 without context: {}; with: {}",
        crate::experiment::representation::PNEW_WINDOW_CYCLES,
        windows(&t.phase3.no_context),
        windows(&t.phase3.context)
    );
    outln!(
        "  untrained baseline Nsteps: phase 2 {:.1} ({} failures), phase 3 {:.1} ({} failures)",
        r.baseline.phase2.nsteps,
        r.baseline.phase2.failures,
        r.baseline.phase3.nsteps,
        r.baseline.phase3.failures
    );
    if let Some(l) = &r.learning {
        outln!(
            "Learning (phase 1): Nsteps {:.1}, failures {}, new patterns per cycle: first 50 cycles {:.3}, last 200 {:.3}; {:.2} s and {:.0} iterations per seed",
            l.nsteps, l.failures, l.pnew_first_50, l.pnew_last_200, l.seconds, l.iterations.mean
        );
    }
    outln!(
        "Basins (distinct patterns of the Right × Left sweep): before {:.1} (Fig. 7.8), after {:.1} (Fig. 7.15; the chapter {} → {})",
        r.basins.before,
        r.basins.after,
        chapter::FIG_7_8_BASINS,
        chapter::FIG_7_15_BASINS
    );
    outln!("{}", r.acceptance);
    print_context_effect(r);
}

/// The paired comparison of phase 3 with its placebo control, and the verdict.
fn print_context_effect(r: &ReprReport) {
    let c = &r.context_effect;
    outln!("Context effect, phase 3, paired per seed (arm − without context), mean ± 95 % CI:");
    let arm = |name: &str, a: &crate::experiment::representation::ArmComparison| {
        outln!("  {name:<8} Nsteps          {}", a.paired_nsteps);
        outln!("  {:<8} reached cycles  {}", "", a.paired_reached_nsteps);
        outln!("  {:<8} capped cycles   {}", "", a.paired_capped_cycles);
    };
    arm("context", &c.paired_context);
    if let Some(p) = &c.placebo {
        arm("placebo", p);
    }
    outln!(
        "  halves of the seeds: {} | {}",
        c.paired_first_half,
        c.paired_second_half
    );
    outln!("  {}", c.sentence());
}
