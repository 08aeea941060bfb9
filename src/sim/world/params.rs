//! The world's tunables and the values a tick takes and gives.

use serde::{Deserialize, Serialize};

use super::super::sensors::RoverPose;

/// Tunables of the world (not of the arena). Defaults in each field's doc.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WorldParams {
    /// Duration of one control tick (one action), s; default 0.1.
    pub dt_s: f32,
    /// Longest distance the rover moves in one physics substep, px; default 2.5 (half the
    /// default rover radius; a smaller rover uses half its own radius). A step of `s` px takes
    /// `ceil(s / substep)` substeps, at most [`MAX_SUBSTEPS`]; the default 3 px SPARK step takes 2
    /// and a full-speed 10 px step 4.
    pub max_substep_px: f32,
    /// Rapier's `length_unit`, px; default 10 (see the module doc).
    pub length_unit_px: f32,
    /// Commands are clamped to `|step_px| ≤ max_step_px`; default 10 px ("full speed").
    pub max_step_px: f32,
    /// Commands are clamped to `|turn_rad| ≤ max_turn_rad`; default π.
    pub max_turn_rad: f32,
    /// Rapier solver iterations per substep; default 4 (Rapier's default).
    pub solver_iterations: usize,
    /// A respawned target (rule `ReappearRandomFree`) keeps at least this distance, px, between
    /// its centre and any wall or obstacle; default 15.
    pub respawn_clearance_px: f32,
    /// … and at least this distance from the rover; default 60 px.
    pub respawn_min_distance_px: f32,
    /// What a step does when the rover meets a wall or obstacle; default
    /// [`ContactResponse::Stop`] (this project's reading of the chapter's pixel world; see
    /// docs/readings.md).
    #[serde(default)]
    pub contact: ContactResponse,
    /// What [`World::collisions_total`] counts; default [`CollisionCount::ActionsInContact`]
    /// (this project's reading of Table 7.3's counts). Both counts are always kept
    /// ([`World::contact_actions_total`], [`World::contact_starts_total`]).
    ///
    /// [`World::collisions_total`]: crate::sim::World::collisions_total
    /// [`World::contact_actions_total`]: crate::sim::World::contact_actions_total
    /// [`World::contact_starts_total`]: crate::sim::World::contact_starts_total
    #[serde(default)]
    pub collisions: CollisionCount,
    /// The contact tolerance, px; default 0.1 (half Rapier's 0.2 px contact prediction
    /// distance). Under [`ContactResponse::Stop`] a step stops where it would sink more than
    /// this into a wall or obstacle (so a glancing step that only grazes a corner goes on, as
    /// in a pixel world, where a move is refused only if the rover would overlap something);
    /// the rover is touching, for [`CollisionCount::ActionsInContact`], when within this
    /// distance of a wall or obstacle (any response).
    #[serde(default = "default_contact_gap_px")]
    pub contact_gap_px: f32,
    /// Under [`ContactResponse::Stop`], how often the rover's disc is cast; default
    /// [`StopCast::PerSubstep`] (not serialised when default, so older files and reports are
    /// unchanged).
    #[serde(default, skip_serializing_if = "StopCast::is_default")]
    pub stop_cast: StopCast,
}

/// Under [`ContactResponse::Stop`], how a step finds where it stops.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StopCast {
    /// The step is cut into physics substeps of at most [`WorldParams::max_substep_px`]; each
    /// casts the disc along its own motion and moves up to the time of impact; the touching test
    /// runs after each substep.
    #[default]
    PerSubstep,
    /// One cast of the disc along the whole step, then one physics step up to the time of
    /// impact, as long in time as the first of the substeps [`StopCast::PerSubstep`] would take
    /// (so a step that starts in contact is solved over the same time), and the touching test
    /// after it (the cast already keeps the disc from passing through anything, so substeps
    /// are not needed under Stop). A step that grazes something only half-way and ends clear
    /// of it no longer counts as touching. Not the same behaviour as
    /// [`StopCast::PerSubstep`], and not only by rounding: `basic` on `spark-testing.ron` from
    /// six starting headings, 30 000 actions each, is in contact on 77–79 % of actions and
    /// finds 152–182 targets, against 71–74 % and 202–236 (`random`: 21–23 % and 572–633 either
    /// way); the cause is not yet found.
    WholeStep,
}

impl StopCast {
    fn is_default(&self) -> bool {
        *self == StopCast::default()
    }
}

fn default_contact_gap_px() -> f32 {
    0.1
}

/// What a step does when the rover meets a wall or obstacle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum ContactResponse {
    /// The step stops where the rover touches: each physics substep first casts the rover's
    /// disc along its motion through Rapier's query pipeline and moves only up to the time of
    /// impact, then the step ends. A step into what the rover already touches does not move
    /// it; a step away from it does. The chapter's world is pixels, where a move into an
    /// obstacle is refused; a frictionless disc instead slides free of every trap, and the
    /// chapter's fixed robot is pinned (95.4 collisions in 166.8 actions, Table 7.3).
    #[default]
    Stop,
    /// The solver resolves the contact and the frictionless disc slides along what it meets
    /// for the rest of the step (the earlier readings, `--earlier-readings`).
    Slide,
}

/// What counts as one collision.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum CollisionCount {
    /// An action during which the rover touches a wall or obstacle (after any of its physics
    /// substeps): 95.4 collisions in 166.8 actions (Table 7.3) can only count actions in
    /// contact, not contact starts.
    #[default]
    ActionsInContact,
    /// Rapier's `CollisionEvent::Started` edges between the rover and a wall or obstacle (the
    /// earlier readings, `--earlier-readings`).
    ContactStarts,
}

impl Default for WorldParams {
    fn default() -> Self {
        Self {
            dt_s: 0.1,
            max_substep_px: 5.0,
            length_unit_px: 10.0,
            max_step_px: 10.0,
            max_turn_rad: std::f32::consts::PI,
            solver_iterations: 4,
            respawn_clearance_px: 15.0,
            respawn_min_distance_px: 60.0,
            contact: ContactResponse::Stop,
            collisions: CollisionCount::ActionsInContact,
            contact_gap_px: default_contact_gap_px(),
            stop_cast: StopCast::PerSubstep,
        }
    }
}

impl WorldParams {
    pub(super) fn problems(&self) -> Vec<String> {
        let mut p = Vec::new();
        let pos = |name: &str, v: f32, p: &mut Vec<String>| {
            if !(v.is_finite() && v > 0.0) {
                p.push(format!("world params: {name} must be > 0, got {v}"));
            }
        };
        pos("dt_s", self.dt_s, &mut p);
        pos("max_substep_px", self.max_substep_px, &mut p);
        pos("length_unit_px", self.length_unit_px, &mut p);
        pos("max_step_px", self.max_step_px, &mut p);
        pos("max_turn_rad", self.max_turn_rad, &mut p);
        if self.solver_iterations == 0 {
            p.push("world params: solver_iterations must be ≥ 1".into());
        }
        if !(self.respawn_clearance_px.is_finite() && self.respawn_clearance_px >= 0.0) {
            p.push("world params: respawn_clearance_px must be ≥ 0".into());
        }
        pos("contact_gap_px", self.contact_gap_px, &mut p);
        if !(self.respawn_min_distance_px.is_finite() && self.respawn_min_distance_px >= 0.0) {
            p.push("world params: respawn_min_distance_px must be ≥ 0".into());
        }
        p
    }
}

/// What one control tick did.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct StepOutcome {
    /// `CollisionEvent::Started` edges between the rover and walls or obstacles this tick.
    pub collisions_started: u32,
    /// Whether the rover touched a wall or obstacle during this action (after any substep).
    pub in_contact: bool,
    /// The number of the target reached this tick, if any.
    pub target_reached: Option<u32>,
    /// The rover's pose after the tick.
    pub pose: RoverPose,
}

/// A target's live state.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TargetState {
    /// Its number in the arena file.
    pub number: u32,
    /// Current centre, px (moves under `ReappearRandomFree`).
    pub position_px: (f32, f32),
    /// Reach radius, px.
    pub reach_radius_px: f32,
    /// Visibility radius, px.
    pub visibility_radius_px: f32,
    /// Whether it can currently be sensed and reached.
    pub enabled: bool,
}

/// Upper bound on physics substeps per control tick.
pub const MAX_SUBSTEPS: u32 = 64;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::{Arena, BuiltinArena, Command, World};

    /// Both Stop casts stop a full-speed run into the square block (its face at x = 125, the
    /// rover's radius 5) at the same place up to rounding, pinned there with every later action
    /// in contact; the poses of the free ticks before agree to rounding too.
    #[test]
    fn both_stop_casts_stop_where_the_block_is() {
        let builtin = BuiltinArena::all()
            .into_iter()
            .find(|b| b.name == "spark-testing")
            .unwrap();
        let arena = Arena::from_ron_str(builtin.text, builtin.name).unwrap();
        let world = |stop_cast| {
            let params = WorldParams {
                stop_cast,
                ..WorldParams::default()
            };
            World::with_params(&arena, params, 1).unwrap()
        };
        let (mut per, mut whole) = (world(StopCast::PerSubstep), world(StopCast::WholeStep));
        let cmd = Command {
            turn_rad: 0.0,
            step_px: 10.0,
        };
        for tick in 0..20 {
            let (a, b) = (per.step(&cmd), whole.step(&cmd));
            assert!(
                (a.pose.x_px - b.pose.x_px).abs() < 1e-3,
                "tick {tick}: {a:?} {b:?}"
            );
            assert!(
                (a.pose.y_px - b.pose.y_px).abs() < 1e-3,
                "tick {tick}: {a:?} {b:?}"
            );
            assert_eq!(a.in_contact, b.in_contact, "tick {tick}");
            if tick >= 10 {
                assert!(b.in_contact, "tick {tick}: {b:?}");
                assert!((b.pose.x_px - 120.0).abs() < 0.2, "tick {tick}: {b:?}");
            }
        }
    }
}
