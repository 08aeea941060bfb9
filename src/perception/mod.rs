//! The representation layer's learning blocks, shared by both architectures (§7.3, §7.6.2,
//! Appendix II): sensing neurons (7.9–7.11), the pattern vector (§7.3.2), the action selection
//! network (7.44–7.46) over any action space, and the reward functions (7.8, 7.17).
//!
//! One implementation, two uses: the representation controller learns a motor action
//! (step, turn) per pattern, the SPARK controller a modulation of the basic behaviours.

mod action;
mod memory;
mod pattern_vector;
mod reward;
mod sensing;

pub use action::{
    project_to_simplex, ActionElement, ActionParams, ActionSpace, FailurePolicy, MotorAction,
    MotorConfig, Simplex, SimplexConfig, SimplexSpace, AMPLITUDE_LIMIT,
};
pub use memory::{
    object_difference, objects_difference, objects_max_difference, Consult, Follow, MatchMetric,
    Memory, MemoryEntry, MemoryParams, MemoryStats, Replay, ReplayMode, SensedObject,
    StoredSequence, VALID_TOLERANCE,
};
pub use pattern_vector::{PatternSlot, PatternVector};
pub use reward::{drf, reward_representation, reward_spark, SparkRewardGains};
pub use sensing::{SensingNeuron, H_LIMIT, LEVEL_LIMIT, SENSING_LEVELS};
