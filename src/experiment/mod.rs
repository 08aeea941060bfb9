//! The chapter's experimental protocols and multi-seed statistics: the representation layer's
//! Table 7.2 (§7.4) and SPARK's Table 7.3 (§7.7); the chapter's printed numbers and the
//! reproduction report's sections ([`chapter`]).

pub mod chapter;
pub mod patterns;
pub mod recording;
pub mod regress;
pub mod report;
pub mod repr_figures;
pub mod representation;
pub mod shards;
pub mod spark;
mod stats;
pub mod suite;
pub mod sweep;

pub use stats::{mean_ci95, MeanCi};
