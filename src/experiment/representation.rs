//! Experiment 1 (§7.4, Table 7.2): the representation layer drives the action. (Issue 4.)
