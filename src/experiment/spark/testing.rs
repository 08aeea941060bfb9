use serde::{Deserialize, Serialize};

use super::{CappedTarget, SparkProtocolParams};
use crate::control::Controller;
use crate::error::Result;
use crate::experiment::recording::{EpisodeId, MaybeRecording, RecordPlan};
use crate::sim::{Arena, World};

/// One target of a test.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct TestTarget {
    /// The target's number.
    pub number: u32,
    /// Actions spent on it (the cap when not found).
    pub actions: u64,
    /// Collisions meanwhile (as [`WorldParams::collisions`](crate::sim::WorldParams::collisions) counts them).
    pub collisions: u64,
    /// Contact starts meanwhile (Rapier's `Started` edges), reported beside `collisions`.
    #[serde(default)]
    pub contact_starts: u64,
    /// Whether it was found within the cap.
    pub found: bool,
}

/// One test: up to `test_targets` target findings in the testing arena.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TestOutcome {
    /// Every target attempted, in order.
    pub targets: Vec<TestTarget>,
    /// Mean actions per target attempted.
    pub actions_per_target: f64,
    /// Mean collisions per target attempted.
    pub collisions_per_target: f64,
    /// Mean contact starts per target attempted.
    #[serde(default)]
    pub contact_starts_per_target: f64,
    /// Targets not found within the cap (capped targets).
    pub failures: u64,
    /// Rover positions (x, y) px, one per action, when asked for (figure data: not in the
    /// JSON, so a seed's record is the same whichever seed of a sweep kept the figures).
    #[serde(skip)]
    pub trajectory: Vec<(f32, f32)>,
    /// Rover positions (x, y) px after each action that started a collision, when asked for.
    #[serde(skip)]
    pub collision_points: Vec<(f32, f32)>,
    /// Each basic behaviour's mean weight over the test's actions, in its set's order (empty
    /// for a controller without a modulation); in the JSON through
    /// [`SeedRun::weights`](super::SeedRun::weights).
    #[serde(skip)]
    pub mean_weights: Vec<f64>,
}

/// One test of a controller in `arena` on a fresh world of `seed`, recorded as
/// `spark-{phase}-{controller}-seed{seed}.mcap` when `plan` is set.
pub(super) struct TestRun<'a> {
    /// The testing arena.
    pub arena: &'a Arena,
    /// The seed of the world (and of the recording's name).
    pub seed: u64,
    /// The protocol (the world's constants, the targets and their cap).
    pub params: &'a SparkProtocolParams,
    /// Keep the rover's positions (figure data).
    pub record_trajectory: bool,
    /// Where the test is recorded or streamed, if anywhere.
    pub plan: Option<&'a RecordPlan>,
    /// The test's name in the recording's (`test`, `test-after30000`).
    pub phase: &'a str,
    /// It runs while the learning run is open (a periodic test): not streamed live
    /// ([`EpisodeId::interrupts_learning`](crate::experiment::recording::EpisodeId::interrupts_learning)).
    pub interrupts_learning: bool,
}

impl TestRun<'_> {
    /// Run the test with `controller`.
    pub fn run(&self, controller: &mut dyn Controller) -> Result<TestOutcome> {
        let p = self.params;
        let mut world = World::with_params(self.arena, p.world.clone(), self.seed)?;
        let episode = EpisodeId {
            experiment: "spark",
            phase: self.phase,
            controller: controller.name(),
            seed: self.seed,
            learning: false,
            behaviours: controller.behaviours(),
            interrupts_learning: self.interrupts_learning,
        };
        let mut rec = MaybeRecording::new(
            self.plan
                .map(|plan| plan.open(&episode, self.arena, &world))
                .transpose()?
                .flatten(),
        );
        run_test_in(
            &mut world,
            controller,
            p,
            self.record_trajectory,
            rec.observer(),
        )
    }
}

/// Run one test in `world`, calling `observer` after every tick.
fn run_test_in(
    world: &mut World,
    controller: &mut dyn Controller,
    p: &SparkProtocolParams,
    record_trajectory: bool,
    observer: &mut dyn crate::control::EpisodeObserver,
) -> Result<TestOutcome> {
    let start_tick = world.tick();
    let mut out = Vec::new();
    let mut trajectory = Vec::new();
    let mut collision_points = Vec::new();
    if record_trajectory {
        let p = world.pose();
        trajectory.push((p.x_px, p.y_px));
    }
    let mut ticks = crate::control::TickLoop::new(world);
    let (targets, action_cap) = (p.test_targets, p.test_target_action_cap);
    let mut failures = 0;
    let (mut weight_sums, mut weighed) = (Vec::<f64>::new(), 0u64);
    'targets: for _ in 0..targets {
        let start_collisions = world.collisions_total();
        let start_starts = world.contact_starts_total();
        let number = world.observation().target_number.unwrap_or(0);
        for k in 1..=action_cap {
            if ticks.stop_requested() {
                break 'targets;
            }
            let (_, outcome) = ticks.tick(world, controller, observer)?;
            if let Some(k) = controller.modulation() {
                weight_sums.resize(k.len(), 0.0);
                for (s, &v) in weight_sums.iter_mut().zip(k) {
                    *s += f64::from(v);
                }
                weighed += 1;
            }
            if record_trajectory {
                trajectory.push((outcome.pose.x_px, outcome.pose.y_px));
                if outcome.in_contact {
                    collision_points.push((outcome.pose.x_px, outcome.pose.y_px));
                }
            }
            if let Some(n) = outcome.target_reached {
                out.push(TestTarget {
                    number: n,
                    actions: k,
                    collisions: world.collisions_total() - start_collisions,
                    contact_starts: world.contact_starts_total() - start_starts,
                    found: true,
                });
                continue 'targets;
            }
        }
        failures += 1;
        out.push(TestTarget {
            number,
            actions: action_cap,
            collisions: world.collisions_total() - start_collisions,
            contact_starts: world.contact_starts_total() - start_starts,
            found: false,
        });
        if p.capped_target == CappedTarget::EndTest || !world.skip_target() {
            break;
        }
        controller.on_target_abandoned();
    }
    controller.on_episode_end();
    let found = out.iter().filter(|t| t.found).count() as u64;
    observer.on_episode_end(
        world,
        &crate::control::EpisodeSummary {
            ticks: world.tick() - start_tick,
            targets_found: found,
            collisions: world.collisions_total(),
            actions_per_target: None,
            collisions_per_target: None,
            per_target: Vec::new(),
            hit_tick_cap: failures > 0,
            interrupted: ticks.stop_requested(),
        },
    )?;
    let n = out.len().max(1) as f64;
    Ok(TestOutcome {
        actions_per_target: out.iter().map(|t| t.actions).sum::<u64>() as f64 / n,
        collisions_per_target: out.iter().map(|t| t.collisions).sum::<u64>() as f64 / n,
        contact_starts_per_target: out.iter().map(|t| t.contact_starts).sum::<u64>() as f64 / n,
        targets: out,
        failures,
        trajectory,
        collision_points,
        mean_weights: weight_sums
            .into_iter()
            .map(|s| s / weighed.max(1) as f64)
            .collect(),
    })
}
