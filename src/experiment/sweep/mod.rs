//! Multi-seed sweeps that scale out: seeds run in parallel on this machine (rayon, in the
//! experiments), and `--shard I/N` runs only every N-th seed and writes its per-seed results as
//! JSON lines, so a job-array engine (a Slurm array, a Kubernetes indexed Job) can spread a
//! sweep over machines; `spark-rover merge` reads the lines back and computes the report from
//! them with the same function as the unsharded run, so the statistics are identical.
//!
//! Each line records the shard I/N that wrote it and the seeds of the whole sweep
//! ([`SeedRange`]), so that [`read_sweep`] can prove a set of files complete and from one sweep
//! ([`Coverage`]): every file one shard of one sweep, every seed in the shard that runs it,
//! no seed twice, and which seeds and shards are missing.

use crate::error::Error;

mod coverage;
mod line;
mod merge;
mod seeds;

pub use coverage::Coverage;
pub use line::{experiment_of, write_lines, write_shard_lines, Line};
pub use merge::{read_sweep, Sweep};
pub use seeds::{SeedRange, Shard, ShardOf};

/// The most seeds one sweep runs (`--seeds N`) and the most shards it is split into
/// (`--shard I/N`, and the I/N a shard file's line may record): each seed is a whole protocol,
/// so far more than any sweep needs, and a bound on what `--seeds`, `--shard` and `merge`
/// allocate.
pub const MAX_SEEDS: u64 = 100_000;

/// The largest shard file `merge` reads, in bytes (1 GiB). A larger file, or one that is not a
/// regular file (a folder, a FIFO, `/dev/zero`), is refused before it is opened.
pub const MAX_SHARD_FILE_BYTES: u64 = 1 << 30;

/// The longest line of a shard file `merge` reads, in bytes (64 MiB; one seed's results).
pub const MAX_LINE_BYTES: usize = 64 << 20;

/// A refusal of what a shard file or a merge's files hold (bad input).
fn bad(msg: String) -> Error {
    Error::InvalidParam(msg)
}

#[cfg(test)]
mod tests;
