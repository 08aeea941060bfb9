//! The report's sections on the robot: Table 7.2 (the representation layer, §7.4) and Table 7.3
//! (SPARK, §7.7). Each runs its protocol over the budget's seeds ([`representation`],
//! [`spark`]) and then, given the figures drawn from the run, becomes its section and hands on
//! the first seed's learned brain for the recordings.

mod table_7_2;
mod table_7_3;

pub use table_7_2::{representation, representation_cycles, ReprRun};
pub(crate) use table_7_3::{shipped_arenas, spark_params};
pub use table_7_3::{spark, spark_targets, SparkRun};
