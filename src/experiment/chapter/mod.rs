//! The chapter's printed numbers as data, and the sections of `spark-rover reproduce`'s report
//! that set ours beside them (the reproduction report): what each section measures, the
//! comparison and the verdict. The figures are drawn by the `plot` module (`plot::chapter`,
//! `plot::repr`, `plot::spark`), which this module may not use; the command line strings the
//! measurements, figures and sections together, each a call.

use std::fmt;
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};

mod behaviours;
mod recordings;
mod robustness;
mod tables;
mod turing;

pub use behaviours::{behaviour_sets, behaviour_sets_targets, behaviours_section, BEHAVIOUR_SETS};
pub use recordings::{record_episodes, recorded_episodes, recordings_line, write_layouts};
pub use robustness::{robustness, RobustnessRun};
pub use tables::{representation, representation_cycles, spark, spark_targets, ReprRun, SparkRun};
pub use turing::{
    basins, basins_sweeps, modes, subsets, subsets_trials, table_7_1, table_7_1_trials, Basins,
    GammaModes, Modes, Subsets,
};

/// A number as the chapter prints it: its value and its digits ("176.0", "28").
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Printed {
    /// The number.
    pub value: f64,
    /// Its digits as printed.
    pub text: &'static str,
}

impl fmt::Display for Printed {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.text)
    }
}

const fn printed(value: f64, text: &'static str) -> Printed {
    Printed { value, text }
}

/// (7.4), (7.5), Figs. 7.3, 7.7: at each γ, the number of unstable modes of the chapter's
/// spectrum (7.30).
pub const UNSTABLE_MODES: [(f64, usize); 2] = [(5.0, 3), (20.0, 12)];

/// The last row (n = 3) of the k² table (7.5), as printed (two decimals).
pub const K2_ROW_3: [f64; 4] = [5.55, 6.17, 8.02, 11.10];

/// How far a k² may lie from its printed two decimals.
pub const K2_TOLERANCE: f64 = 0.006;

/// Table 7.1's trials (§7.2: "a random set of 5000 out of all the possible combinations").
pub const TABLE_7_1_TRIALS: usize = 5000;

/// Table 7.1: the four patterns of the random trials and their shares (%).
pub const TABLE_7_1: [(u64, f64); 4] = [(255, 25.5), (13107, 25.1), (52428, 23.4), (65280, 26.0)];

/// Fig. 7.8: the distinct patterns of the raw C(1,4) × C(4,1) sweep at γ = 20.
pub const FIG_7_8_BASINS: f64 = 39.0;

/// Fig. 7.15: the distinct patterns of the sweep through the learned sensing neurons.
pub const FIG_7_15_BASINS: f64 = 15.0;

/// One column of Table 7.2: Nsteps and Pnew.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PrintedNstepsPnew {
    pub nsteps: Printed,
    pub pnew: Printed,
}

/// Table 7.2 as printed: phases 2 and 3, each without and with the contextual layer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PrintedTable72 {
    pub phase2_no_context: PrintedNstepsPnew,
    pub phase2_context: PrintedNstepsPnew,
    pub phase3_no_context: PrintedNstepsPnew,
    pub phase3_context: PrintedNstepsPnew,
}

/// Table 7.2 (§7.4).
pub const TABLE_7_2: PrintedTable72 = PrintedTable72 {
    phase2_no_context: PrintedNstepsPnew {
        nsteps: printed(97.2, "97.2"),
        pnew: printed(0.013, "0.013"),
    },
    phase2_context: PrintedNstepsPnew {
        nsteps: printed(92.7, "92.7"),
        pnew: printed(0.0, "0"),
    },
    phase3_no_context: PrintedNstepsPnew {
        nsteps: printed(176.0, "176.0"),
        pnew: printed(0.026, "0.026"),
    },
    phase3_context: PrintedNstepsPnew {
        nsteps: printed(135.0, "135.0"),
        pnew: printed(0.015, "0.015"),
    },
};

impl PrintedTable72 {
    /// The four columns in the table's order.
    pub fn columns(&self) -> [PrintedNstepsPnew; 4] {
        [
            self.phase2_no_context,
            self.phase2_context,
            self.phase3_no_context,
            self.phase3_context,
        ]
    }

    /// "Nsteps 97.2 / … , Pnew 0.013 / …".
    pub fn summary(&self) -> String {
        let c = self.columns();
        format!(
            "Nsteps {} / {} / {} / {}, Pnew {} / {} / {} / {}",
            c[0].nsteps,
            c[1].nsteps,
            c[2].nsteps,
            c[3].nsteps,
            c[0].pnew,
            c[1].pnew,
            c[2].pnew,
            c[3].pnew
        )
    }
}

/// One row of Table 7.3: actions and collisions per target.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PrintedPerTarget {
    pub actions: Printed,
    pub collisions: Printed,
}

/// Table 7.3 as printed: fixed, random and learned modulation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PrintedTable73 {
    pub fixed: PrintedPerTarget,
    pub random: PrintedPerTarget,
    pub learned: PrintedPerTarget,
}

/// Table 7.3 (§7.7).
pub const TABLE_7_3: PrintedTable73 = PrintedTable73 {
    fixed: PrintedPerTarget {
        actions: printed(166.8, "166.8"),
        collisions: printed(95.4, "95.4"),
    },
    random: PrintedPerTarget {
        actions: printed(176.3, "176.3"),
        collisions: printed(40.7, "40.7"),
    },
    learned: PrintedPerTarget {
        actions: printed(28.0, "28"),
        collisions: printed(5.0, "5"),
    },
};

impl PrintedTable73 {
    /// "actions 166.8 / 176.3 / 28, collisions 95.4 / 40.7 / 5".
    pub fn summary(&self) -> String {
        format!(
            "actions {} / {} / {}, collisions {} / {} / {}",
            self.fixed.actions,
            self.random.actions,
            self.learned.actions,
            self.fixed.collisions,
            self.random.collisions,
            self.learned.collisions
        )
    }

    /// Learned over fixed: (actions, collisions), ≈ 0.17 and 0.05.
    pub fn learned_over_fixed(&self) -> (f64, f64) {
        (
            self.learned.actions.value / self.fixed.actions.value,
            self.learned.collisions.value / self.fixed.collisions.value,
        )
    }
}

/// The sizes of one reproduction.
#[derive(Debug, Clone, Copy)]
pub struct Budget {
    /// Seeds for seed-averaged results.
    pub seeds: u64,
    /// Trials per seed for Table 7.1 and per subset for Fig. 7.6.
    pub trials: usize,
    /// Samples per axis of Fig. 7.8.
    pub res: usize,
    /// Shortened experiment protocols (a smoke test).
    pub quick: bool,
}

impl Budget {
    /// `seeds` seeds (at most 3 when `quick`), the full or the `quick` sizes.
    pub fn new(seeds: u64, quick: bool) -> Result<Self> {
        if seeds == 0 {
            return Err(Error::InvalidParam("--seeds must be at least 1".into()));
        }
        if seeds > 10_000 {
            return Err(Error::InvalidParam(format!(
                "--seeds must be at most 10000 (each seed runs both experiments), got {seeds}"
            )));
        }
        Ok(if quick {
            Budget {
                seeds: seeds.min(3),
                trials: 400,
                res: 51,
                quick: true,
            }
        } else {
            Budget {
                seeds,
                trials: 1000,
                res: 101,
                quick: false,
            }
        })
    }

    /// The report's opening lines: how it was made.
    pub fn preamble(&self) -> Vec<String> {
        vec![
            format!(
                "Made by `spark-rover reproduce{}` (spark-rover {}), {} seeds (`--seeds`); \
                 each section's own count, and why it differs, is in its *seeds* column.",
                if self.quick { " --quick" } else { "" },
                env!("CARGO_PKG_VERSION"),
                self.seeds
            ),
            "Every number below is computed by this run; the chapter's are quoted beside them."
                .into(),
        ]
    }
}

/// An arena of the repository: `arenas/NAME` from the working folder, else from the crate's
/// own folder (so `reproduce` works from anywhere in a checkout).
pub fn arena_path(name: &str) -> PathBuf {
    let here = Path::new("arenas").join(name);
    if here.exists() {
        here
    } else {
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("arenas")
            .join(name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn printed_digits_are_their_values() {
        let mut all: Vec<Printed> = TABLE_7_2
            .columns()
            .iter()
            .flat_map(|c| [c.nsteps, c.pnew])
            .collect();
        for r in [TABLE_7_3.fixed, TABLE_7_3.random, TABLE_7_3.learned] {
            all.extend([r.actions, r.collisions]);
        }
        for p in all {
            assert_eq!(p.text.parse::<f64>().unwrap(), p.value, "{}", p.text);
        }
    }

    #[test]
    fn summaries_quote_the_tables() {
        assert_eq!(
            TABLE_7_2.summary(),
            "Nsteps 97.2 / 92.7 / 176.0 / 135.0, Pnew 0.013 / 0 / 0.026 / 0.015"
        );
        assert_eq!(
            TABLE_7_3.summary(),
            "actions 166.8 / 176.3 / 28, collisions 95.4 / 40.7 / 5"
        );
        let (a, c) = TABLE_7_3.learned_over_fixed();
        assert_eq!(format!("{a:.2} {c:.2}"), "0.17 0.05");
    }
}
