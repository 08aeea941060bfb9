//! The command a controller gives the world each tick.

use serde::{Deserialize, Serialize};

/// One action (§7.6): rotate by `turn_rad`, then step `step_px` forward.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Command {
    /// Rotation, rad (positive = counter-clockwise / left).
    pub turn_rad: f32,
    /// Forward step, px (negative backs up).
    pub step_px: f32,
}
