//! Experiment 2 (§7.7, Table 7.3): SPARK behaviour modulation. (Issue 5.)
