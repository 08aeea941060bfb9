//! The two experiments' shard files (`--shard I/N --shard-out FILE`, in [`super::sweep`]'s
//! format): each experiment's name and settings in them, and the merge of a set of shards into
//! the report the unsharded run computes.

use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::error::{Error, Result};

use super::representation::{self, ReprExperimentParams, ReprReport, SeedResult};
use super::spark::{self, SeedRun, SparkProtocolParams, SparkReport};
use super::sweep::{self, Shard};

/// The SPARK experiment's name in shard files.
pub const SPARK: &str = "spark";

/// The representation experiment's name in shard files.
pub const REPRESENTATION: &str = "representation";

/// The settings a shard file records (every one that changes a seed's result).
fn config<T: Serialize>(params: &T) -> Result<String> {
    serde_json::to_string(params).map_err(|e| Error::Io(std::io::Error::other(e)))
}

/// Write the SPARK runs of `shard` to `path`; returns the lines written.
pub fn write_spark(
    path: &Path,
    params: &SparkProtocolParams,
    shard: Option<Shard>,
    runs: &[SeedRun],
    force: bool,
) -> Result<usize> {
    let lines: Vec<(u64, &SeedRun)> = runs.iter().map(|r| (r.seed, r)).collect();
    sweep::write_shard_lines(path, SPARK, &config(params)?, shard, &lines, force)?;
    Ok(lines.len())
}

/// Write the representation results of `shard` to `path`; returns the lines written.
pub fn write_representation(
    path: &Path,
    params: &ReprExperimentParams,
    shard: Option<Shard>,
    results: &[SeedResult],
    force: bool,
) -> Result<usize> {
    let lines: Vec<(u64, &SeedResult)> = results.iter().map(|r| (r.seed, r)).collect();
    sweep::write_shard_lines(path, REPRESENTATION, &config(params)?, shard, &lines, force)?;
    Ok(lines.len())
}

/// The SPARK report of a sharded sweep, from its shard files: the same statistics as the
/// unsharded run (only `elapsed_s` is 0).
pub fn merge_spark(files: &[PathBuf]) -> Result<SparkReport> {
    let (config, lines) = sweep::read_lines::<SeedRun>(files, SPARK)?;
    let params: SparkProtocolParams = serde_json::from_str(&config)
        .map_err(|e| Error::InvalidParam(format!("shard settings: {e}")))?;
    let runs = lines.into_iter().map(|l| l.result).collect();
    Ok(spark::report(runs, params.test_every_actions, 0.0))
}

/// The representation report of a sharded sweep, from its shard files: the same statistics
/// as the unsharded run.
pub fn merge_representation(files: &[PathBuf]) -> Result<ReprReport> {
    let (config, lines) = sweep::read_lines::<SeedResult>(files, REPRESENTATION)?;
    let params: ReprExperimentParams = serde_json::from_str(&config)
        .map_err(|e| Error::InvalidParam(format!("shard settings: {e}")))?;
    Ok(representation::report(
        &params,
        lines.into_iter().map(|l| l.result).collect(),
    ))
}

/// A set of shard files, checked: the experiment they ran, and, when an incomplete set is
/// allowed, what is missing.
#[derive(Debug, Clone)]
pub struct ShardSet {
    /// The experiment of the first file's first line.
    pub experiment: String,
    /// With `allow_partial`: why the set is incomplete (the shards missing, or why that cannot
    /// be told).
    pub incomplete: Option<String>,
}

/// Check that `files` are shards of one sweep and, unless `allow_partial`, all of them.
pub fn check(files: &[PathBuf], allow_partial: bool) -> Result<ShardSet> {
    let first = files
        .first()
        .ok_or_else(|| Error::InvalidParam("give at least one file".into()))?;
    let experiment = sweep::experiment_of(first)?;
    let (_, lines) = sweep::read_lines::<serde::de::IgnoredAny>(files, &experiment)?;
    let incomplete = match (sweep::missing_shards(&lines), allow_partial) {
        (Ok(missing), _) if missing.is_empty() => None,
        (Ok(missing), allow) => {
            let n = lines.first().and_then(|l| l.shard).map_or(0, |s| s.count);
            let named = missing
                .iter()
                .map(|i| format!("{i}/{n}"))
                .collect::<Vec<_>>()
                .join(", ");
            if !allow {
                return Err(Error::InvalidParam(format!(
                    "incomplete set of shards: {named} missing (merge them too, or pass \
                     --allow-partial for the statistics of the shards given)"
                )));
            }
            Some(format!(
                "shards {named} missing; the statistics cover the others"
            ))
        }
        (Err(e), false) => return Err(e),
        (Err(e), true) => Some(e.to_string()),
    };
    Ok(ShardSet {
        experiment,
        incomplete,
    })
}

/// A merged report.
#[derive(Debug)]
pub enum Merged {
    Spark(Box<SparkReport>),
    Representation(Box<ReprReport>),
}

/// Merge the shard files of `set` into their experiment's report.
pub fn merge(files: &[PathBuf], set: &ShardSet) -> Result<Merged> {
    match set.experiment.as_str() {
        SPARK => merge_spark(files).map(|r| Merged::Spark(Box::new(r))),
        REPRESENTATION => merge_representation(files).map(|r| Merged::Representation(Box::new(r))),
        other => Err(Error::InvalidParam(format!(
            "{}: unknown experiment {other:?}",
            files
                .first()
                .map_or_else(String::new, |f| f.display().to_string())
        ))),
    }
}
