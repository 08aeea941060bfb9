//! The Rapier2d world: fixed walls and obstacles, the rover as a dynamic disc driven like a
//! differential-drive base, collision events, targets and their rules (§7.4, §7.6, §7.7).
//!
//! Units: 1 Rapier unit = 1 px. Rapier's tolerances are tuned for metre-sized bodies, so
//! `IntegrationParameters::length_unit` is set to [`WorldParams::length_unit_px`] (default
//! 10 px ≈ the rover's 10 px diameter, "a typical object"); with it the contact prediction
//! distance is 0.2 px and the allowed penetration 0.05 px, both well under the sensors' 1 px
//! accuracy.
//!
//! Driving: a [`Command`] is the chapter's action (§7.6): a rotation in place, then a straight
//! step — the two primitive motions of a differential-drive base (wheels opposite, wheels
//! equal). The rover body's rotation is locked and the heading integrated here exactly: a
//! frictionless disc's orientation has no physical effect, and this keeps the turn exact. The
//! step becomes a linear velocity `step_px / dt_s` re-imposed at each of the tick's physics
//! substeps, so the solver (with its speculative contacts) stops the disc at a wall instead of
//! the rover being teleported; substeps are at most [`WorldParams::max_substep_px`] long, half
//! the rover's radius by default, so nothing tunnels even at full speed.

use std::sync::atomic::{AtomicU32, Ordering};

use rand_chacha::ChaCha8Rng;
use rapier2d::math::Real;
use rapier2d::prelude::*;

use super::arena::Arena;
use super::sensors::{Observation, SensorSuite};

mod bounds;
mod build;
mod drive;
mod observe;
mod params;
mod targets;

use bounds::SolidBounds;

pub use params::{
    CollisionCount, ContactResponse, StepOutcome, StopCast, TargetState, WorldParams, MAX_SUBSTEPS,
};

/// Collider `user_data`: low 32 bits the attribute, bits 32.. the kind.
const KIND_SHIFT: u32 = 32;
const KIND_SOLID: u128 = 1;
const KIND_ROVER: u128 = 2;

/// Counts `CollisionEvent::Started` edges involving the rover (the only collider with
/// `ActiveEvents::COLLISION_EVENTS`; target sensing is a distance check, so no sensor colliders).
struct CollisionCounter {
    started: AtomicU32,
}

impl EventHandler for CollisionCounter {
    fn handle_collision_event(
        &self,
        _bodies: &RigidBodySet,
        colliders: &ColliderSet,
        event: CollisionEvent,
        _contact_pair: Option<&ContactPair>,
    ) {
        if let CollisionEvent::Started(a, b, _) = event {
            let solid = |h| {
                colliders.get(h).is_some_and(|c: &Collider| {
                    !c.is_sensor() && c.user_data >> KIND_SHIFT == KIND_SOLID
                })
            };
            if solid(a) || solid(b) {
                self.started.fetch_add(1, Ordering::Relaxed);
            }
        }
    }

    fn handle_contact_force_event(
        &self,
        _dt: Real,
        _bodies: &RigidBodySet,
        _colliders: &ColliderSet,
        _contact_pair: &ContactPair,
        _total_force_magnitude: Real,
    ) {
    }

    fn handle_soft_body_tear_event(&self, _soft_bodies: &SoftBodySet, _event: &SoftBodyTearEvent) {}
}

/// The arena world with its rover, stepped one control tick at a time.
pub struct World {
    arena: Arena,
    params: WorldParams,
    suite: SensorSuite,
    physics: PhysicsWorld,
    rover_body: RigidBodyHandle,
    rover_shape: Ball,
    rover_radius_px: f32,
    /// Boxes around the fixed walls and obstacles: a scene query none of them can answer is
    /// skipped (same answers, less work; `world/bounds.rs`).
    solids: SolidBounds,
    /// Scratch: the boxes within a distance sensor's reach.
    near_solids: Vec<u32>,
    /// Whether queries the boxes prove empty are skipped (always, but for the test that
    /// compares both ways).
    prune_queries: bool,
    heading_rad: f32,
    targets: Vec<TargetState>,
    /// Under `NumberedSequence`: index (into `targets`, sorted by number) of the active one.
    sequence_index: usize,
    /// The target reached last, until the rover leaves its reach region.
    just_reached: Option<usize>,
    rng_targets: ChaCha8Rng,
    events: CollisionCounter,
    tick: u64,
    time_s: f64,
    contact_starts_total: u64,
    contact_actions_total: u64,
    collisions_since_target: u64,
    targets_found: u64,
    obs: Observation,
    /// Sensor and actuation noise (`sim::noise`), none without the arena's `noise` section.
    noise: Option<super::noise::NoiseState>,
}
