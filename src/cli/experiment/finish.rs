//! The run-and-finish path both experiment commands share, generic over the report: the
//! recording folder and the live server, the progress, the run, the interrupted branch, the
//! staged figures and the shard line. What differs between the commands is an
//! [`Experiment`].

use std::path::{Path, PathBuf};

use crate::error::Result;
use crate::experiment::recording::RecordPlan;
use crate::experiment::sweep::ShardOf;

use super::args::{OutputArgs, SeedPlan};

/// What both experiment commands' plans hold: the seeds, where the episodes go, the figures
/// folder.
#[derive(Debug, Clone)]
pub struct SharedPlan {
    /// The seeds and the shard.
    pub seeds: SeedPlan,
    /// `--record-dir`, `--record-every`, `--live` and `--force`.
    pub output: OutputArgs,
    /// `--out`: the figures folder.
    pub out: Option<PathBuf>,
}

/// One experiment command's own part of [`execute`]: its run and its outputs.
pub trait Experiment {
    /// The report it makes.
    type Report: serde::Serialize;
    /// How its recordings' names in `--record-dir` start (`spark-`).
    const RECORDINGS: &'static str;
    /// The progress bar of `seeds` seeds: how many units they run, and the units' name.
    fn progress(&self, seeds: usize) -> (u64, &'static str);
    /// Run `seeds`, recording and streaming as `record` says, calling `progress` after each
    /// unit.
    fn run(
        &mut self,
        seeds: &[u64],
        record: Option<RecordPlan>,
        progress: &(dyn Fn() + Sync),
    ) -> Result<Self::Report>;
    /// Save the learned brains it was asked to (`interrupted`: beside their names).
    fn save_brains(&self, report: &Self::Report, force: bool, interrupted: bool) -> Result<()>;
    /// The basic behaviours its controllers modulate, for the live stream's schema; `None`
    /// (the default) for the chapter's three or none.
    fn behaviours(&self) -> Option<&crate::behaviour::BehaviourSet> {
        None
    }
    /// Draw its figures into `dir` (a staging folder).
    fn draw_figures(&self, dir: &Path, report: &Self::Report) -> Result<()>;
    /// Write the shard's lines to `path`; how many seeds were written.
    fn write_shard(
        &self,
        path: &Path,
        part: Option<ShardOf>,
        report: &Self::Report,
        force: bool,
    ) -> Result<usize>;
}

/// Run `experiment` as `plan` says, after its inputs were loaded and its outputs checked: the
/// recordings' folder is checked and prepared with the figures' folder, the live server
/// started, the seeds run under a progress bar; then the brains saved, and unless interrupted
/// the figures (as one unit, staged) and the shard lines written.
pub fn execute<E: Experiment>(plan: &SharedPlan, experiment: &mut E) -> Result<Outcome<E::Report>> {
    let (seeds, output) = (&plan.seeds.seeds, &plan.output);
    if let Some(dir) = &output.record_dir {
        let ours: Vec<String> = seeds.iter().map(|s| format!("-seed{s}.mcap")).collect();
        crate::output::check_dir(dir, output.force, |name| {
            name.starts_with(E::RECORDINGS) && ours.iter().any(|o| name.ends_with(o.as_str()))
        })?;
    }
    if let Some(dir) = &plan.out {
        crate::cli::emit::prepare_dir(dir)?;
    }
    if let Some(dir) = &output.record_dir {
        crate::cli::emit::prepare_dir(dir)?;
    }
    let live = output.live.start(None, experiment.behaviours())?;
    let record = RecordPlan::new(
        output.record_dir.clone(),
        output.record_every,
        live.clone(),
        seeds,
    );
    // A bar on a terminal, a line at least every 10 s on a pipe (crate::cli::progress).
    let (total, unit) = experiment.progress(seeds.len());
    let bar = crate::cli::progress::Progress::counted(total, unit);
    bar.set_message(format!("{} seed(s)", seeds.len()));
    let progress = || bar.inc(1);
    let report = experiment.run(seeds, record, &progress);
    // The end of the run, or Ctrl-C: close the live clients' connections.
    if let Some(server) = &live {
        server.shutdown();
    }
    let report = report?;
    bar.finish();
    let interrupted = crate::interrupt::interrupted();
    experiment.save_brains(&report, output.force, interrupted)?;
    if interrupted {
        // Cut-short results are not written as if complete (a merge would take them).
        if plan.out.is_some() || plan.seeds.shard_out.is_some() {
            eprintln!("spark-rover: interrupted: --out and --shard-out not written");
        }
        return Ok(Outcome {
            report,
            interrupted: true,
            shard_message: None,
        });
    }
    if let Some(dir) = &plan.out {
        // The figures as one unit: staged, then moved onto their names together.
        let staged = crate::output::Staged::new(dir, output.force)?;
        experiment.draw_figures(staged.path(), &report)?;
        staged.commit(&[])?;
    }
    let mut shard_message = None;
    if let Some(path) = &plan.seeds.shard_out {
        let n = experiment.write_shard(path, plan.seeds.part, &report, output.force)?;
        shard_message = Some(format!(
            "shard: {n} seed(s) {seeds:?} written to {}",
            path.display()
        ));
    }
    Ok(Outcome {
        report,
        interrupted: false,
        shard_message,
    })
}

/// What an experiment's `execute` produced, before anything is printed.
#[derive(Debug)]
pub struct Outcome<R> {
    /// The report (cut short when `interrupted`).
    pub report: R,
    /// Whether SIGINT or SIGTERM stopped the run (figures and shard lines were then not
    /// written).
    pub interrupted: bool,
    /// With `--shard-out`: the line saying what was written.
    pub shard_message: Option<String>,
}

impl<R: serde::Serialize> Outcome<R> {
    /// Print it as the command does: a table, or with `json` the report as JSON (with
    /// `"interrupted": true` when cut short); a shard run without `json` prints only its line.
    pub fn print(&self, json: bool, table: fn(&R)) -> Result<()> {
        if json {
            outln!("{}", self.json_text()?);
            return Ok(());
        }
        if let (false, Some(msg)) = (self.interrupted, &self.shard_message) {
            outln!("{msg}");
            return Ok(());
        }
        table(&self.report);
        if self.interrupted {
            outln!("INTERRUPTED (SIGINT or SIGTERM): the results above are cut short");
        }
        Ok(())
    }

    /// The report as the command's `--json` prints it (`"interrupted": true` added when cut
    /// short, the field exists only then).
    pub fn json_text(&self) -> Result<String> {
        let io = |e: serde_json::Error| crate::Error::Io(std::io::Error::other(e));
        if !self.interrupted {
            return serde_json::to_string_pretty(&self.report).map_err(io);
        }
        // Flattened, not through serde_json::Value: a Value holds f32 settings as f64 and
        // would print 0.1 as 0.10000000149011612.
        #[derive(serde::Serialize)]
        struct Interrupted<'a, R> {
            #[serde(flatten)]
            report: &'a R,
            interrupted: bool,
        }
        serde_json::to_string_pretty(&Interrupted {
            report: &self.report,
            interrupted: true,
        })
        .map_err(io)
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_interrupted_json_keeps_f32_settings_short() {
        #[derive(serde::Serialize)]
        struct Report {
            sigma: f32,
            n: u64,
        }
        let outcome = super::Outcome {
            report: Report { sigma: 0.1, n: 3 },
            interrupted: true,
            shard_message: None,
        };
        let text = outcome.json_text().unwrap();
        assert!(text.contains("\"sigma\": 0.1,"), "{text}");
        assert!(text.contains("\"interrupted\": true"), "{text}");
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert_eq!(v["n"], 3);
    }
}
