//! What a set of shard files covers of its sweep ([`Coverage`]), and why it is incomplete.

use std::collections::BTreeMap;
use std::path::PathBuf;

use serde::Serialize;

use super::seeds::SeedRange;

/// What a set of shard files covers of its sweep.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct Coverage {
    /// The sweep's seeds, as the lines record them (`None` for files of older versions that
    /// wrote no sweep seeds, whose completeness cannot be proved).
    pub sweep: Option<SeedRange>,
    /// The sweep's number of shards (`None` for files of older versions that wrote no shard).
    pub shards: Option<u64>,
    /// The shards (their I of N) that no file holds.
    pub missing_shards: Vec<u64>,
    /// The sweep's seeds that no line holds (`None` when the sweep is not recorded).
    pub missing_seeds: Option<Vec<u64>>,
    /// The file that holds each shard given, by its I.
    #[serde(skip)]
    pub files: BTreeMap<u64, PathBuf>,
}

/// At most `max` of `items`, comma-separated, saying how many more there are.
pub(super) fn some_of(items: &[String], max: usize) -> String {
    let mut s = items[..items.len().min(max)].join(", ");
    if items.len() > max {
        s.push_str(&format!(", … ({} more)", items.len() - max));
    }
    s
}

/// "seed 3" or "seeds 3, 7, …".
fn seeds_named(seeds: &[u64]) -> String {
    let named: Vec<String> = seeds.iter().map(u64::to_string).collect();
    match seeds.len() {
        1 => format!("seed {}", named[0]),
        _ => format!("seeds {}", some_of(&named, 12)),
    }
}

impl Coverage {
    /// Whether the lines are proved to hold every seed of their sweep.
    pub fn is_complete(&self) -> bool {
        self.incomplete().is_none()
    }

    /// Why the lines are not proved complete (`None` when they are): the seeds missing, by
    /// shard, with the file of each shard given; or that the files do not record their sweep.
    pub fn incomplete(&self) -> Option<String> {
        let (Some(sweep), Some(n), Some(missing)) = (self.sweep, self.shards, &self.missing_seeds)
        else {
            let mut why = "the shard files do not record their sweep's seeds (written by an \
                           older spark-rover), so the set cannot be proved complete"
                .to_string();
            if let Some(n) = self.shards {
                if !self.missing_shards.is_empty() {
                    let named: Vec<String> = self
                        .missing_shards
                        .iter()
                        .map(|i| format!("{i}/{n}"))
                        .collect();
                    why.push_str(&format!("; shards {} missing", some_of(&named, 20)));
                }
            }
            return Some(why);
        };
        if missing.is_empty() {
            return None;
        }
        let mut by_shard: BTreeMap<u64, Vec<u64>> = BTreeMap::new();
        for &s in missing {
            if let Some(i) = sweep.shard_of(s, n) {
                by_shard.entry(i).or_default().push(s);
            }
        }
        let parts: Vec<String> = by_shard
            .iter()
            .map(|(i, seeds)| match self.files.get(i) {
                Some(file) => format!(
                    "{} missing from shard {i}/{n} ({})",
                    seeds_named(seeds),
                    file.display()
                ),
                None => format!(
                    "shard {i}/{n} missing ({}, no file given)",
                    seeds_named(seeds)
                ),
            })
            .collect();
        Some(format!(
            "incomplete sweep of {sweep} in {n} shard(s), {} of {} seed(s) missing: {}",
            missing.len(),
            sweep.count,
            some_of(&parts, 20)
        ))
    }
}
