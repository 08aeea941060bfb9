//! What can be read of a [`World`]: its parts, the rover's pose, the episode's counts, and
//! the observation its sensors make after every step.

use rapier2d::math::Vector;
use rapier2d::prelude::*;

use super::bounds;
use super::params::{CollisionCount, TargetState, WorldParams};
use super::World;
use crate::sim::arena::Arena;
use crate::sim::sensors::{
    angle_reading, bearing_rad, scale_distance, AngleReading, Observation, RoverPose, SensorSuite,
    TargetRangeReading,
};

impl World {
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

    pub(super) fn rover_centre(&self) -> Vector {
        self.physics.bodies[self.rover_body].translation()
    }

    pub(super) fn update_observation(&mut self) {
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
            self.obs.distance.push(crate::sim::noise::read_distance(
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
