//! The two experiments' shard files (`--shard I/N --shard-out FILE`, in [`super::sweep`]'s
//! format): each experiment's name and settings in them, and the merge of a set of shards into
//! the report the unsharded run computes, once the set is proved complete and from one sweep.

use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;
use serde::Serialize;

use crate::error::{Error, Result};

use super::representation::{self, ReprExperimentParams, ReprReport, SeedResult};
use super::spark::{self, SeedRun, SparkProtocolParams, SparkReport};
use super::sweep::{self, Coverage, ShardOf};

/// The SPARK experiment's name in shard files.
pub const SPARK: &str = "spark";

/// The representation experiment's name in shard files.
pub const REPRESENTATION: &str = "representation";

/// The settings a shard file records (every one that changes a seed's result).
fn config<T: Serialize>(params: &T) -> Result<String> {
    serde_json::to_string(params).map_err(|e| Error::Io(std::io::Error::other(e)))
}

/// Write the SPARK runs of shard `part` to `path`; returns the lines written.
pub fn write_spark(
    path: &Path,
    params: &SparkProtocolParams,
    part: Option<ShardOf>,
    runs: &[SeedRun],
    force: bool,
) -> Result<usize> {
    let lines: Vec<(u64, &SeedRun)> = runs.iter().map(|r| (r.seed, r)).collect();
    sweep::write_shard_lines(path, SPARK, &config(params)?, part, &lines, force)?;
    Ok(lines.len())
}

/// Write the representation results of shard `part` to `path`; returns the lines written.
pub fn write_representation(
    path: &Path,
    params: &ReprExperimentParams,
    part: Option<ShardOf>,
    results: &[SeedResult],
    force: bool,
) -> Result<usize> {
    let lines: Vec<(u64, &SeedResult)> = results.iter().map(|r| (r.seed, r)).collect();
    sweep::write_shard_lines(path, REPRESENTATION, &config(params)?, part, &lines, force)?;
    Ok(lines.len())
}

/// Read the shard files of one sweep of `experiment` ([`sweep::read_sweep`]) and, unless
/// `allow_partial`, refuse a set not proved complete, naming what is missing; returns the
/// settings, the results sorted by seed and what they cover. `seed_of` is a result's own seed
/// (checked equal to its line's).
fn read<T: DeserializeOwned, P: DeserializeOwned>(
    files: &[PathBuf],
    experiment: &str,
    seed_of: fn(&T) -> u64,
    allow_partial: bool,
) -> Result<(P, Vec<T>, Coverage)> {
    let read = sweep::read_sweep::<T>(files, experiment, |r| Some(seed_of(r)))?;
    if let (Some(why), false) = (read.coverage.incomplete(), allow_partial) {
        return Err(Error::InvalidParam(format!(
            "{why} (merge every shard of the sweep, or pass --allow-partial for the statistics \
             of the seeds given)"
        )));
    }
    let params: P = serde_json::from_str(&read.config)
        .map_err(|e| Error::InvalidParam(format!("shard settings: {e}")))?;
    let results = read.lines.into_iter().map(|l| l.result).collect();
    Ok((params, results, read.coverage))
}

/// The SPARK report of a sharded sweep, from its shard files: the same statistics as the
/// unsharded run (only `elapsed_s` is 0), with what the files cover of the sweep.
pub fn merge_spark(files: &[PathBuf], allow_partial: bool) -> Result<(SparkReport, Coverage)> {
    let (params, runs, coverage) =
        read::<SeedRun, SparkProtocolParams>(files, SPARK, |r| r.seed, allow_partial)?;
    Ok((
        spark::report(runs, params.test_every_actions, 0.0),
        coverage,
    ))
}

/// The representation report of a sharded sweep, from its shard files: the same statistics
/// as the unsharded run, with what the files cover of the sweep.
pub fn merge_representation(
    files: &[PathBuf],
    allow_partial: bool,
) -> Result<(ReprReport, Coverage)> {
    let (params, results, coverage) =
        read::<SeedResult, ReprExperimentParams>(files, REPRESENTATION, |r| r.seed, allow_partial)?;
    Ok((representation::report(&params, results), coverage))
}

/// A merged report.
#[derive(Debug)]
pub enum Merged {
    Spark(Box<SparkReport>),
    Representation(Box<ReprReport>),
}

/// Merge shard files into their experiment's report (the experiment most files name, the
/// first file's on a tie; the files of another are refused by name): every check of
/// [`sweep::read_sweep`], and, unless `allow_partial`, the set proved complete. Returns the
/// report and what the files cover of the sweep ([`Coverage::incomplete`] says what is
/// missing, with `allow_partial`).
pub fn merge(files: &[PathBuf], allow_partial: bool) -> Result<(Merged, Coverage)> {
    let first = files
        .first()
        .ok_or_else(|| Error::InvalidParam("give at least one file".into()))?;
    let mut named: Vec<(String, usize)> = Vec::new();
    for f in files {
        let e = sweep::experiment_of(f)?;
        match named.iter_mut().find(|(n, _)| *n == e) {
            Some((_, count)) => *count += 1,
            None => named.push((e, 1)),
        }
    }
    // The first of the most named: `max_by_key` keeps the last of equals, so reversed.
    let (experiment, _) = named
        .iter()
        .rev()
        .max_by_key(|(_, count)| *count)
        .expect("at least one file");
    match experiment.as_str() {
        SPARK => merge_spark(files, allow_partial).map(|(r, c)| (Merged::Spark(Box::new(r)), c)),
        REPRESENTATION => merge_representation(files, allow_partial)
            .map(|(r, c)| (Merged::Representation(Box::new(r)), c)),
        other => Err(Error::InvalidParam(format!(
            "{}: unknown experiment {other:?}",
            first.display()
        ))),
    }
}
