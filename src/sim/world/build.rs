//! Building a [`World`] from an arena: the checks, the Rapier bodies and colliders, the
//! targets' start state.

use std::sync::atomic::AtomicU32;

use rapier2d::math::Vector;
use rapier2d::prelude::*;

use super::bounds::{self, SolidBounds};
use super::params::{ContactResponse, TargetState, WorldParams};
use super::{CollisionCounter, World, KIND_ROVER, KIND_SHIFT, KIND_SOLID};
use crate::sim::arena::{Arena, TargetRule};
use crate::sim::sensors::{wrap_angle_rad, Observation};
use crate::sim::{rng_stream, ArenaError, STREAM_TARGETS};

impl World {
    /// Build the world for an arena with default parameters; `seed` seeds every random stream
    /// of the world (target placement).
    pub fn new(arena: &Arena, seed: u64) -> Result<World, ArenaError> {
        Self::with_params(arena, WorldParams::default(), seed)
    }

    /// Build the world with explicit parameters.
    pub fn with_params(arena: &Arena, params: WorldParams, seed: u64) -> Result<World, ArenaError> {
        let mut problems = arena.problems();
        problems.extend(params.problems());
        if params.contact_gap_px >= arena.rover.radius_px {
            problems.push(format!(
                "world params: contact_gap_px ({}) must be below the rover's radius ({})",
                params.contact_gap_px, arena.rover.radius_px
            ));
        }
        if !problems.is_empty() {
            return Err(ArenaError::Invalid {
                file: arena.name.clone(),
                problems,
            });
        }
        let suite = arena
            .sensors
            .resolve()
            .map_err(|problems| ArenaError::Invalid {
                file: arena.name.clone(),
                problems,
            })?;

        let mut physics = PhysicsWorld::new();
        physics.gravity = Vector::ZERO;
        let ip = &mut physics.integration_parameters;
        ip.length_unit = params.length_unit_px;
        ip.dt = params.dt_s;
        ip.num_solver_iterations = params.solver_iterations;

        let mut solid_aabbs = Vec::new();
        for (pose, shape, attribute) in arena.solid_shapes_with_attributes() {
            let co = ColliderBuilder::new(shape)
                .position(pose)
                .friction(0.0)
                .restitution(0.0)
                .user_data((KIND_SOLID << KIND_SHIFT) | attribute as u128)
                .build();
            let aabb = co.compute_aabb();
            solid_aabbs.push((physics.colliders.insert(co), aabb));
        }
        let largest = solid_aabbs
            .iter()
            .flat_map(|(_, a)| [a.mins.x, a.mins.y, a.maxs.x, a.maxs.y])
            .fold(0.0f32, |m, v| m.max(v.abs()));
        let solids = SolidBounds::new(solid_aabbs, bounds::margin_px(largest));

        let r = &arena.rover;
        let body = RigidBodyBuilder::dynamic()
            .translation(Vector::new(r.position_px.0, r.position_px.1))
            .lock_rotations()
            .linear_damping(0.0)
            .can_sleep(false)
            // Under Stop the substeps' shape casts keep the disc from passing through
            // anything; soft CCD's speculative contacts would only widen what counts as a
            // contact.
            .soft_ccd_prediction(match params.contact {
                ContactResponse::Slide => params.max_step_px,
                ContactResponse::Stop => 0.0,
            })
            .build();
        let rover_body = physics.bodies.insert(body);
        let co = ColliderBuilder::ball(r.radius_px)
            .friction(0.0)
            .restitution(0.0)
            .density(1.0)
            .active_events(ActiveEvents::COLLISION_EVENTS)
            .user_data(KIND_ROVER << KIND_SHIFT);
        physics
            .colliders
            .insert_with_parent(co, rover_body, &mut physics.bodies);

        // Fill the broad phase so scene queries work before the first step.
        physics.detect_collisions(&(), &());

        let mut targets: Vec<TargetState> = arena
            .targets
            .iter()
            .map(|t| TargetState {
                number: t.number,
                position_px: t.position_px,
                reach_radius_px: t.reach_radius_px,
                visibility_radius_px: t.visibility_radius_px,
                enabled: true,
            })
            .collect();
        if arena.target_rule == TargetRule::NumberedSequence {
            targets.sort_by_key(|t| t.number);
            for (i, t) in targets.iter_mut().enumerate() {
                t.enabled = i == 0;
            }
        }

        let gap = params.contact_gap_px;
        let mut world = World {
            arena: arena.clone(),
            params,
            suite,
            physics,
            rover_body,
            // The disc the Stop response casts: the rover less the contact tolerance.
            rover_shape: Ball::new(r.radius_px - gap),
            rover_radius_px: r.radius_px,
            solids,
            near_solids: Vec::new(),
            prune_queries: true,
            heading_rad: wrap_angle_rad(r.heading_rad),
            targets,
            sequence_index: 0,
            just_reached: None,
            rng_targets: rng_stream(seed, STREAM_TARGETS),
            events: CollisionCounter {
                started: AtomicU32::new(0),
            },
            tick: 0,
            time_s: 0.0,
            contact_starts_total: 0,
            contact_actions_total: 0,
            collisions_since_target: 0,
            targets_found: 0,
            obs: Observation::default(),
            noise: crate::sim::noise::NoiseState::new(arena.noise.as_ref(), seed),
        };
        world.update_observation();
        Ok(world)
    }
}
