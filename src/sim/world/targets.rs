//! A [`World`]'s targets and their rules: which target a step reaches, what the rule then
//! enables, and where a reappearing target is placed.

use rand::Rng;
use rapier2d::math::{Real, Vector};
use rapier2d::prelude::*;

use super::params::TargetState;
use super::World;
use crate::sim::arena::TargetRule;

impl World {
    /// Give up the active target of a [`TargetRule::NumberedSequence`] and enable the next one
    /// (what a test does with a target not reached within its action cap); not counted as
    /// found. Returns whether the rule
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

    pub(super) fn check_targets(&mut self) -> Option<u32> {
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
}
