//! Experiment 1 (§7.4, Table 7.2): the representation layer drives the action.
//!
//! Per seed: phase 1 learns for `learning_cycles` cycles (a cycle = the iterations between two
//! target findings) in the learning arena; phase 2 tests in the same arena with exploration and
//! learning frozen; phase 3 tests in the unknown arena. Phases 2 and 3 each start from a copy of
//! the same learned brain, once without and once with the contextual layer (§7.3.5); an untrained
//! baseline (a random action every iteration, nothing learned) runs in both for scale. Every
//! cycle ends: one that reaches `cycle_cap` iterations is cut there, counted as a failure, and
//! enters Nsteps at the cap (so Nsteps is a lower bound when failures occur); the rover then
//! restarts from the arena's start pose (`restart_on_cap`).
//!
//! The basins of Fig. 7.15 are counted by sweeping the Right and Left inputs over [−1, 1]²
//! through the learned sensing neurons, the other inputs fixed at F = B = +1 (nothing seen),
//! T = 0 (half the visibility radius), O = 0 (target ahead); "before" is Fig. 7.8's map of the
//! raw corner inputs (with flat newborn neurons every input would map to the same zero state).

mod paired;
mod phases;
mod protocol;
mod report;

pub use paired::{
    compare, reached_nsteps, ArmComparison, ContextComparison, ContextVerdict, PairedDiff,
    MIN_SEEDS,
};
pub use phases::{
    Attributes, CycleLog, PhaseRecording, PhaseRun, ReprExperimentParams, SeedResult,
    TrajectoryPoint, PIN_STEP_PX,
};
pub use protocol::{
    baseline, cycles_per_seed, learn, learned_basins, run_seed, run_seeds, sweep_inputs, test,
    test_arm, ReprArenas, TestArm, OBJECT_ATTRIBUTE_BASE,
};
pub use report::{
    acceptance, report, BaselineStats, BasinStats, ContextPair, LearningStats, PhaseStats,
    ReprAcceptance, ReprReport, Table72, PNEW_WINDOW_CYCLES,
};
