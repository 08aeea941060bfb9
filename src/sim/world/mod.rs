//! The Rapier2d world: fixed walls and obstacles, the rover as a dynamic disc driven like a
//! differential-drive base, collision events, targets and their rules (§7.4, §7.6, §7.7;
//! SPEC §8).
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

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rapier2d::math::{Real, Vector};
use rapier2d::parry::query::ShapeCastOptions;
use rapier2d::prelude::*;

use super::arena::{Arena, TargetRule};
use super::sensors::{
    angle_reading, bearing_rad, scale_distance, wrap_angle_rad, AngleReading, Observation,
    RoverPose, SensorSuite, TargetRangeReading,
};
use super::{rng_stream, ArenaError, STREAM_TARGETS};

mod bounds;
mod params;

use bounds::SolidBounds;

pub use params::{
    CollisionCount, Command, ContactResponse, StepOutcome, StopCast, TargetState, WorldParams,
    MAX_SUBSTEPS,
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
            noise: super::noise::NoiseState::new(arena.noise.as_ref(), seed),
        };
        world.update_observation();
        Ok(world)
    }

    /// The arena this world was built from.
    pub fn arena(&self) -> &Arena {
        &self.arena
    }

    /// The world's parameters.
    pub fn params(&self) -> &WorldParams {
        &self.params
    }

    /// The resolved sensor suite.
    pub fn sensor_suite(&self) -> &SensorSuite {
        &self.suite
    }

    /// The current observation (updated by every [`World::step`]).
    pub fn observation(&self) -> &Observation {
        &self.obs
    }

    /// The rover's pose (`world_from_rover`).
    pub fn pose(&self) -> RoverPose {
        let t = self.physics.bodies[self.rover_body].translation();
        RoverPose {
            x_px: t.x,
            y_px: t.y,
            heading_rad: self.heading_rad,
        }
    }

    /// The targets' live state.
    pub fn targets(&self) -> &[TargetState] {
        &self.targets
    }

    /// Control ticks done.
    pub fn tick(&self) -> u64 {
        self.tick
    }

    /// Collisions in the episode so far, as [`WorldParams::collisions`] counts them.
    pub fn collisions_total(&self) -> u64 {
        match self.params.collisions {
            CollisionCount::ActionsInContact => self.contact_actions_total,
            CollisionCount::ContactStarts => self.contact_starts_total,
        }
    }

    /// Actions during which the rover touched a wall or obstacle, in the episode so far.
    pub fn contact_actions_total(&self) -> u64 {
        self.contact_actions_total
    }

    /// Contact starts (Rapier's `CollisionEvent::Started` with a wall or obstacle) in the
    /// episode so far.
    pub fn contact_starts_total(&self) -> u64 {
        self.contact_starts_total
    }

    /// Collisions (as [`World::collisions_total`] counts them) since the last target was
    /// reached (or the start).
    pub fn collisions_since_target(&self) -> u64 {
        self.collisions_since_target
    }

    /// Targets reached so far.
    pub fn targets_found(&self) -> u64 {
        self.targets_found
    }

    /// The underlying Rapier world (read-only), for observers and benchmarks.
    pub fn physics(&self) -> &PhysicsWorld {
        &self.physics
    }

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
        let cmd = super::noise::perturb_command(self.noise.as_mut(), cmd);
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

    /// Give up the active target of a [`TargetRule::NumberedSequence`] and enable the next one
    /// (a test's capped target, SPEC §7); not counted as found. Returns whether the rule
    /// allowed it (other rules have no "next" target).
    pub fn skip_target(&mut self) -> bool {
        if self.arena.target_rule != TargetRule::NumberedSequence || self.targets.is_empty() {
            return false;
        }
        self.sequence_index = (self.sequence_index + 1) % self.targets.len();
        for (i, t) in self.targets.iter_mut().enumerate() {
            t.enabled = i == self.sequence_index;
        }
        self.just_reached = None;
        self.collisions_since_target = 0;
        self.update_observation();
        true
    }

    fn rover_centre(&self) -> Vector {
        self.physics.bodies[self.rover_body].translation()
    }

    fn check_targets(&mut self) -> Option<u32> {
        let p = self.rover_centre();
        let within = |t: &TargetState| {
            (Vector::new(t.position_px.0, t.position_px.1) - p).length() <= t.reach_radius_px
        };
        // A target just reached counts again only after the rover has left its reach region
        // (matters when a rule re-enables it at once, e.g. a one-target numbered sequence).
        if let Some(i) = self.just_reached {
            if !within(&self.targets[i]) {
                self.just_reached = None;
            }
        }
        let just = self.just_reached;
        let idx = self
            .targets
            .iter()
            .enumerate()
            .position(|(i, t)| t.enabled && Some(i) != just && within(t))?;
        self.just_reached = Some(idx);
        let number = self.targets[idx].number;
        self.targets_found += 1;
        self.collisions_since_target = 0;
        match self.arena.target_rule {
            TargetRule::DisabledUntilAnotherReached => {
                for (i, t) in self.targets.iter_mut().enumerate() {
                    t.enabled = i != idx;
                }
            }
            TargetRule::ReappearRandomFree => {
                let pos = self.random_free_place(p);
                self.targets[idx].position_px = pos;
            }
            TargetRule::NumberedSequence => {
                self.sequence_index = (self.sequence_index + 1) % self.targets.len();
                for (i, t) in self.targets.iter_mut().enumerate() {
                    t.enabled = i == self.sequence_index;
                }
            }
        }
        Some(number)
    }

    /// A uniformly drawn place at least `respawn_clearance_px` from every wall and obstacle and
    /// `respawn_min_distance_px` from the rover; after 10 000 rejected draws, the draw with the
    /// most clearance.
    fn random_free_place(&mut self, rover: Vector) -> (f32, f32) {
        let (w, h) = self.arena.size_px;
        let margin = self.params.respawn_clearance_px.min(w / 2.0).min(h / 2.0);
        let filter = QueryFilter::default()
            .exclude_rigid_body(self.rover_body)
            .exclude_sensors();
        let query = self.physics.query_pipeline_with_filter(filter);
        let mut best = (f32::NEG_INFINITY, (w / 2.0, h / 2.0));
        for _ in 0..10_000 {
            let x = self.rng_targets.random_range(margin..=(w - margin));
            let y = self.rng_targets.random_range(margin..=(h - margin));
            let pt = Vector::new(x, y);
            let clearance = match query.project_point(pt, Real::MAX, true) {
                Some((_, proj)) if proj.is_inside => 0.0,
                Some((_, proj)) => (proj.point - pt).length(),
                None => f32::INFINITY,
            };
            let far = (pt - rover).length() >= self.params.respawn_min_distance_px;
            if clearance >= self.params.respawn_clearance_px && far {
                return (x, y);
            }
            let score = if far { clearance } else { clearance - 1e6 };
            if score > best.0 {
                best = (score, (x, y));
            }
        }
        best.1
    }

    fn update_observation(&mut self) {
        let centre = self.rover_centre();
        let heading = self.heading_rad;
        let filter = QueryFilter::default()
            .exclude_rigid_body(self.rover_body)
            .exclude_sensors();
        let query = self.physics.query_pipeline_with_filter(filter);
        self.obs.distance.clear();
        let (solids, near, prune) = (&self.solids, &mut self.near_solids, self.prune_queries);
        let mut noise = self.noise.as_mut();
        for spec in &self.suite.distance {
            // Only the boxes within the sensor's reach; each ray is cast directly on the
            // solids whose boxes it meets (the pipeline's leaf test: `Shape::cast_ray` at the
            // collider's pose), and through the pipeline only on a near tie.
            solids.near(centre, self.rover_radius_px + spec.range_px, near);
            let near = &*near;
            let cast = |ray: &Ray, max_toi: f32| {
                let via_query = || {
                    query
                        .cast_ray(ray, max_toi, true)
                        .map(|(h, toi)| (toi, query.colliders.get(h).map(|co| co.user_data as u32)))
                };
                if !prune {
                    return via_query();
                }
                let (mut first, mut second) = (None::<(f32, u32)>, f32::INFINITY);
                for &i in near {
                    if !solids.ray_meets(i, ray.origin, ray.dir, max_toi) {
                        continue;
                    }
                    let co = &query.colliders[solids.handle(i)];
                    let hit = co.shape().cast_ray(co.position(), ray, max_toi, true);
                    if let Some(t) = hit.filter(|&t| t < max_toi) {
                        match first {
                            Some((f, _)) if t >= f => second = second.min(t),
                            _ => {
                                second = second.min(first.map_or(f32::INFINITY, |f| f.0));
                                first = Some((t, co.user_data as u32));
                            }
                        }
                    }
                }
                match first {
                    Some((t, _)) if bounds::near_tie(t, second) || bounds::near_tie(t, max_toi) => {
                        via_query()
                    }
                    other => other.map(|(t, a)| (t, Some(a))),
                }
            };
            self.obs.distance.push(super::noise::read_distance(
                noise.as_deref_mut(),
                centre,
                heading,
                self.rover_radius_px,
                spec,
                cast,
            ));
        }
        self.obs.tick = self.tick;
        self.obs.time_s = self.time_s;
        self.obs.pose = RoverPose {
            x_px: centre.x,
            y_px: centre.y,
            heading_rad: heading,
        };
        // Enabled targets with their distance and position.
        let enabled = || {
            self.targets.iter().filter(|t| t.enabled).map(|t| {
                let tp = Vector::new(t.position_px.0, t.position_px.1);
                ((tp - centre).length(), tp, t)
            })
        };
        // The nearest enabled target (the only enabled one under NumberedSequence).
        let nearest = enabled().min_by(|a, b| a.0.total_cmp(&b.0));
        self.obs.target_number = nearest.map(|(_, _, t)| t.number);
        self.obs.target_phase = if self.suite.target_phase {
            nearest.map(|(_, tp, _)| angle_reading(bearing_rad(centre, heading, tp)))
        } else {
            None
        };
        self.obs.target_range = if self.suite.target_range {
            // The nearest enabled target whose visibility region contains the rover.
            let visible = enabled()
                .filter(|(d, _, t)| *d <= t.visibility_radius_px)
                .min_by(|a, b| a.0.total_cmp(&b.0));
            Some(match visible {
                Some((d, tp, t)) => TargetRangeReading {
                    visible: true,
                    distance_px: d,
                    distance_scaled: scale_distance(d, t.visibility_radius_px),
                    orientation: angle_reading(bearing_rad(centre, heading, tp)),
                },
                None => TargetRangeReading {
                    visible: false,
                    distance_px: nearest.map_or(0.0, |(_, _, t)| t.visibility_radius_px),
                    distance_scaled: 1.0,
                    orientation: AngleReading {
                        angle_rad: 0.0,
                        scaled: 0.0,
                    },
                },
            })
        } else {
            None
        };
    }
}
