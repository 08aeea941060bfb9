//! Regression suites: a RON file names arenas, controllers (with brain or parameter
//! files), seeds and limits; [`bless_suite`] runs every arena × controller × seed episode and
//! writes its ticks, targets and collisions to a golden JSON file, [`check_suite`] runs them
//! again (in parallel) and lists every count that changed. `spark-rover regress bless|check
//! --suite FILE.ron` is these two functions; the crate's own `tests/sim_golden.rs` runs its
//! episodes through the same [`Suite::run`].
//!
//! A suite file (paths relative to the suite's folder; `docs/usage.md` has the whole schema):
//!
//! ```text
//! (
//!     arenas: ["arenas/mine.ron", "arenas/other.ron"],
//!     controllers: [
//!         (controller: "basic"),
//!         (controller: "random"),
//!         (controller: "spark", brain: "brains/spark.ron", label: "spark-learned"),
//!     ],
//!     seeds: [1, 2, 3],
//!     targets: 10,        // stop each episode after 10 targets … [default 10]
//!     max_ticks: 50000,   // … or 50000 ticks [default 50000]
//!     golden: "mine.golden.json", // [default: the suite's name with .golden.json, beside it]
//! )
//! ```
//!
//! From `cargo test` in your own crate:
//!
//! ```
//! use spark_rover::experiment::suite::{bless_suite, check_suite};
//!
//! let dir = tempfile::tempdir()?;
//! let suite = dir.path().join("collisions.ron");
//! // `arenas/NAME.ron` of a shipped arena is built in when no such file exists.
//! std::fs::write(
//!     &suite,
//!     r#"(
//!         arenas: ["arenas/spark-testing.ron"],
//!         controllers: [(controller: "basic"), (controller: "random")],
//!         seeds: [1, 2],
//!         targets: 3,
//!     )"#,
//! )?;
//! let blessed = bless_suite(&suite)?; // once, and after a deliberate change
//! assert_eq!(blessed.episodes, 4);
//! assert!(blessed.golden.ends_with("collisions.golden.json"));
//!
//! let check = check_suite(&suite)?; // in the test
//! assert!(check.passed(), "{check}");
//! assert_eq!(check.to_string(), "4 episodes match");
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod check;
mod load;
mod types;

pub use check::{bless_suite, check_suite, differences, load_golden};
pub use load::relative_to;
pub use types::{
    Blessed, Counts, Difference, Suite, SuiteCheck, SuiteController, SuiteGolden,
    DEFAULT_MAX_TICKS, DEFAULT_TARGETS,
};
