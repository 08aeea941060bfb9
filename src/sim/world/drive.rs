//! Driving a [`World`]: one action (a turn, then a straight step through the physics
//! substeps), the contact response, and the collision counts.

use std::sync::atomic::Ordering;

use rapier2d::math::Vector;
use rapier2d::parry::query::ShapeCastOptions;
use rapier2d::prelude::*;

use super::bounds;
use super::params::{CollisionCount, ContactResponse, StepOutcome, StopCast, MAX_SUBSTEPS};
use super::{World, KIND_SHIFT, KIND_SOLID};
use crate::sim::command::Command;
use crate::sim::sensors::wrap_angle_rad;

impl World {
    /// Clamp a command to the rover's limits; non-finite parts become 0.
    pub fn clamp_command(&self, cmd: &Command) -> Command {
        let f = |v: f32, max: f32| {
            if v.is_finite() {
                v.clamp(-max, max)
            } else {
                0.0
            }
        };
        Command {
            turn_rad: f(cmd.turn_rad, self.params.max_turn_rad),
            step_px: f(cmd.step_px, self.params.max_step_px),
        }
    }

    /// Execute one action: turn, step through the physics substeps, count collisions, check
    /// targets, refresh the observation.
    pub fn step(&mut self, cmd: &Command) -> StepOutcome {
        let cmd = self.clamp_command(cmd);
        let cmd = crate::sim::noise::perturb_command(self.noise.as_mut(), cmd);
        self.heading_rad = wrap_angle_rad(self.heading_rad + cmd.turn_rad);
        // Substeps no longer than max_substep_px nor half the rover's radius, at most
        // MAX_SUBSTEPS (a 10 px step of a 1 px rover takes 20).
        let substep_px = self.params.max_substep_px.min(self.rover_radius_px);
        let planned = ((cmd.step_px.abs() / substep_px).ceil() as u32).clamp(1, MAX_SUBSTEPS);
        // Under Stop with StopCast::WholeStep, one substep as long in time as the first of the
        // planned ones, whose cast covers the whole step.
        let whole = self.params.contact == ContactResponse::Stop
            && self.params.stop_cast == StopCast::WholeStep;
        let substeps = if whole { 1 } else { planned };
        let dt = self.params.dt_s / planned as f32;
        self.physics.integration_parameters.dt = dt;
        let (s, c) = self.heading_rad.sin_cos();
        let v = Vector::new(c, s) * (cmd.step_px / self.params.dt_s);
        let mut in_contact = false;
        for _ in 0..substeps {
            let v_sub = match self.params.contact {
                ContactResponse::Slide => v,
                ContactResponse::Stop if whole => {
                    self.unobstructed_velocity(v, self.params.dt_s) * planned as f32
                }
                ContactResponse::Stop => self.unobstructed_velocity(v, dt),
            };
            self.physics.bodies[self.rover_body].set_linvel(v_sub, true);
            self.physics.step_with_events(&(), &self.events);
            in_contact |= self.touching();
            if self.params.contact == ContactResponse::Stop && v_sub != v {
                break;
            }
        }
        self.physics.bodies[self.rover_body].set_linvel(Vector::ZERO, false);
        let collisions = self.events.started.swap(0, Ordering::Relaxed);
        self.contact_starts_total += u64::from(collisions);
        self.contact_actions_total += u64::from(in_contact);
        self.collisions_since_target += match self.params.collisions {
            CollisionCount::ActionsInContact => u64::from(in_contact),
            CollisionCount::ContactStarts => u64::from(collisions),
        };
        self.tick += 1;
        self.time_s += f64::from(self.params.dt_s);

        let target_reached = self.check_targets();
        self.update_observation();
        StepOutcome {
            collisions_started: collisions,
            in_contact,
            target_reached,
            pose: self.obs.pose,
        }
    }

    /// The velocity that moves the rover along `v` for `dt` s but no further than where it
    /// would sink more than [`WorldParams::contact_gap_px`] into a wall or obstacle (a shape
    /// cast of its disc, less that tolerance; a motion away from what it touches is free).
    ///
    /// The cast is that of Rapier's query pipeline (`QueryPipeline::cast_shape`): with query
    /// skipping on, it is made directly against the solids whose boxes the swept disc meets,
    /// with the pipeline's own dispatcher and frames, and the pipeline is asked only on a near
    /// tie, where its tree could keep another time of impact.
    fn unobstructed_velocity(&mut self, v: Vector, dt: f32) -> Vector {
        let filter = QueryFilter::default()
            .exclude_rigid_body(self.rover_body)
            .exclude_sensors();
        let query = self.physics.query_pipeline_with_filter(filter);
        let pose = Pose::from_translation(self.rover_centre());
        let options = ShapeCastOptions {
            max_time_of_impact: dt,
            target_distance: 0.0,
            stop_at_penetration: false,
            compute_impact_geometry_on_penetration: false,
        };
        let via_query = || {
            query
                .cast_shape(&pose, v, &self.rover_shape, options)
                .map(|(_, hit)| hit.time_of_impact)
        };
        let toi = if self.prune_queries {
            let near = &mut self.near_solids;
            self.solids
                .near_swept_disc(pose.translation, v * dt, self.rover_shape.radius, near);
            // The nearest and second-nearest times of impact below dt, as the pipeline's
            // leaf test finds them.
            let (mut first, mut second) = (None::<f32>, f32::INFINITY);
            for &i in near.iter() {
                let co = &query.colliders[self.solids.handle(i)];
                let part_pose = co.position();
                let hit = query
                    .dispatcher
                    .cast_shapes(
                        &part_pose.inv_mul(&pose),
                        part_pose.rotation.inverse() * v,
                        co.shape(),
                        &self.rover_shape,
                        options,
                    )
                    .ok()
                    .flatten();
                if let Some(t) = hit.map(|h| h.time_of_impact).filter(|&t| t < dt) {
                    match first {
                        Some(f) if t >= f => second = second.min(t),
                        _ => {
                            second = second.min(first.unwrap_or(f32::INFINITY));
                            first = Some(t);
                        }
                    }
                }
            }
            match first {
                Some(t) if bounds::near_tie(t, second) || bounds::near_tie(t, dt) => via_query(),
                other => other,
            }
        } else {
            via_query()
        };
        match toi {
            Some(t) if t < dt => v * (t / dt),
            _ => v,
        }
    }

    /// Whether the rover is within [`WorldParams::contact_gap_px`] of a wall or obstacle:
    /// an intersection test of its inflated disc, at the pose the last substep left, that of
    /// Rapier's query pipeline (`QueryPipeline::intersect_shape`; with query skipping on, made
    /// directly against the solids whose boxes the disc reaches). (Rapier's narrow phase, which
    /// raises the contact events, runs at the start of each physics step, so after a control
    /// tick its contacts describe the pose before the last substep; the `Started` edges are
    /// still counted beside this.)
    fn touching(&self) -> bool {
        let filter = QueryFilter::default()
            .exclude_rigid_body(self.rover_body)
            .exclude_sensors();
        let query = self.physics.query_pipeline_with_filter(filter);
        let reach = self.rover_radius_px + self.params.contact_gap_px;
        let inflated = Ball::new(reach);
        let pose = Pose::from_translation(self.rover_centre());
        if self.prune_queries {
            return self
                .solids
                .each_near_disc(pose.translation, reach)
                .any(|i| {
                    let co = &query.colliders[self.solids.handle(i)];
                    query
                        .dispatcher
                        .intersection_test(&pose.inv_mul(co.position()), &inflated, co.shape())
                        .is_ok_and(|hit| hit.intersecting)
                });
        }
        let touching = query
            .intersect_shape(pose, &inflated)
            .any(|(_, c)| c.user_data >> KIND_SHIFT == KIND_SOLID);
        touching
    }
}
