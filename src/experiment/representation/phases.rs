use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::cnn::trials::BasinMap;
use crate::control::RepresentationBrain;
use crate::control::{
    Controller, RandomMotorController, RepresentationController, RepresentationParams, TickLoop,
};
use crate::error::{Error, Result};
use crate::experiment::recording::{EpisodeId, MaybeRecording, RecordPlan};
use crate::perception::MemoryStats;
use crate::sim::{Arena, World, WorldParams};

/// Protocol constants. Defaults in each field's doc.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReprExperimentParams {
    /// Phase 1 length in cycles (§7.4: 1000).
    pub learning_cycles: usize,
    /// Cycles of each test run (phases 2 and 3, with and without context, baseline). Default 100.
    pub test_cycles: usize,
    /// A cycle longer than this many iterations is cut and counted as a failure. Default 2000.
    pub cycle_cap: u64,
    /// Samples per axis of the basin maps (Figs. 7.8, 7.15). Default 61.
    pub basin_res: usize,
    /// After a cycle cut at the cap, the rover restarts from the arena's start pose (a fresh
    /// world; what the controller learned stays). Without it a frozen robot stuck in a corner
    /// fails every remaining cycle. Default true.
    pub restart_on_cap: bool,
    /// Every target's visibility radius in both arenas, px, replacing the arenas' own
    /// (`None`: each arena's). Default `None`.
    #[serde(default)]
    pub visibility_radius_px: Option<f32>,
    /// The controller's constants.
    pub controller: RepresentationParams,
    /// The world's constants (contact response, collision counting). Default: the rover slides
    /// along what it touches (`ContactResponse::Slide`), chosen by Table 7.2's printed phase-2
    /// numbers; the SPARK experiment keeps its own world. Results written without this field
    /// were run in the stop world ([`WorldParams::default`]).
    #[serde(default)]
    pub world: WorldParams,
    /// What the obstacles' attributes name (§7.3.5: "an attribute distinguishing different
    /// obstacles … allows the robot to recognize single objects"). Default
    /// [`Attributes::PerClass`], the arenas' own.
    #[serde(default)]
    pub attributes: Attributes,
    /// Run phase 3's placebo arm (the contextual layer's actions replaced by random ones), the
    /// control of the context comparison. Default true.
    #[serde(default = "yes")]
    pub placebo: bool,
}

fn yes() -> bool {
    true
}

/// The readings of the obstacles' attributes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, clap::ValueEnum)]
pub enum Attributes {
    /// The arenas' attributes: one per kind of obstacle (walls 0, the block 1, pillars 2, the
    /// unknown arena's gate pillars 4).
    #[default]
    PerClass,
    /// Each obstacle its own attribute, the same obstacle in both arenas the same one (matched
    /// by shape and place); the border walls keep theirs.
    PerObject,
}

impl Default for ReprExperimentParams {
    fn default() -> Self {
        Self {
            learning_cycles: 1000,
            test_cycles: 100,
            cycle_cap: 2000,
            basin_res: 61,
            restart_on_cap: true,
            visibility_radius_px: None,
            controller: RepresentationParams::default(),
            // Table 7.2's world is the one its printed phase-2 numbers call for: with sliding
            // contacts phase 2 gives 95.9 steps and Pnew 0.016 / 0.028 (the chapter: 97.2,
            // 0.013 / 0), where a step that stops where it touches gives 147 (docs/table-7-2.md).
            world: WorldParams {
                contact: crate::sim::ContactResponse::Slide,
                ..WorldParams::default()
            },
            attributes: Attributes::PerClass,
            placebo: true,
        }
    }
}

impl ReprExperimentParams {
    /// Check the protocol constants; `learning`: phase 1 runs (no brain was loaded).
    pub fn validate(&self, learning: bool) -> Result<()> {
        if self.test_cycles == 0 || (learning && self.learning_cycles == 0) {
            return Err(Error::InvalidParam("cycle counts must be ≥ 1".into()));
        }
        if self.cycle_cap == 0 {
            return Err(Error::InvalidParam("the cycle cap must be ≥ 1".into()));
        }
        if let Some(r) = self.visibility_radius_px {
            if !(r.is_finite() && r > 0.0) {
                return Err(Error::InvalidParam(format!(
                    "the visibility radius must be > 0 px, got {r}"
                )));
            }
        }
        Ok(())
    }
}

/// One cycle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct CycleLog {
    /// Iterations in the cycle.
    pub iterations: u64,
    /// New patterns inserted during it.
    pub new_patterns: u64,
    /// Cut at the cap without a target.
    pub capped: bool,
}

/// One point of a recorded trajectory (Fig. 7.17).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TrajectoryPoint {
    /// Position before the action, px.
    pub x_px: f32,
    /// Position before the action, px.
    pub y_px: f32,
    /// The pattern that drove the action (`None`: random search or memory).
    pub code: Option<u64>,
}

/// A step that asks for at least this many px and moves the rover less is pinned
/// ([`PhaseRun::pinned_search`]).
pub const PIN_STEP_PX: f32 = 1.0;

/// One run of cycles.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PhaseRun {
    /// Every cycle.
    pub cycles: Vec<CycleLog>,
    /// Nsteps: mean iterations per cycle (capped cycles at the cap).
    pub nsteps: f64,
    /// Pnew: mean new patterns per cycle.
    pub pnew: f64,
    /// Cycles cut at the cap.
    pub failures: u64,
    /// Collision starts (the world's count).
    pub collisions: u64,
    /// Iterations the memory block drove.
    pub from_memory: u64,
    /// Iterations of random search (no pattern, no memory).
    #[serde(default)]
    pub search: u64,
    /// Iterations a pattern emerged and drove the action.
    #[serde(default)]
    pub patterns_emerged: u64,
    /// Pattern-driven actions replaced by a random one after DRF ≤ 0 (the test phases'
    /// `TestEscape::RandomOnDrf`).
    #[serde(default)]
    pub escapes: u64,
    /// Random-search iterations that were pinned: the step asked for at least
    /// [`PIN_STEP_PX`] and the rover moved less than that (against a wall or obstacle, in the
    /// world where a step stops where it touches). In the untrained baseline's runs
    /// every step is a random action and counts here, though their `search` is 0.
    #[serde(default)]
    pub pinned_search: u64,
    /// Pattern- or memory-driven iterations that were pinned (as [`PhaseRun::pinned_search`]).
    #[serde(default)]
    pub pinned_driven: u64,
    /// What the memory block did in this run (promotions, replays, successes, failures,
    /// clearings).
    pub memory: MemoryStats,
    /// Wall-clock seconds.
    pub seconds: f64,
    /// The recorded trajectory of each of the first few cycles, when asked.
    #[serde(skip)]
    pub trajectories: Vec<Vec<TrajectoryPoint>>,
    /// The tick loop's stop flag (SIGINT / SIGTERM) ended the run early.
    #[serde(skip)]
    pub interrupted: bool,
}

/// What drives a phase.
pub(super) enum Driver<'a> {
    Brain(&'a mut RepresentationController),
    Random(Box<RandomMotorController>),
}

impl Driver<'_> {
    /// The driving controller, whichever it is.
    pub(super) fn controller(&mut self) -> &mut dyn Controller {
        match self {
            Driver::Brain(c) => &mut **c,
            Driver::Random(c) => &mut **c,
        }
    }
}

/// Which recording a phase writes: `plan`'s file for `phase` of the experiment's `seed`.
#[derive(Debug, Clone, Copy)]
pub struct PhaseRecording<'a> {
    /// Where and how.
    pub plan: &'a RecordPlan,
    /// The phase's name in the file name.
    pub phase: &'a str,
    /// A learning phase (recorded every `plan.learning_every` ticks) or a test (every tick).
    pub learning: bool,
    /// The experiment's seed (not the phase's derived one).
    pub seed: u64,
}

impl<'a> PhaseRecording<'a> {
    /// The recording of `phase` of the experiment's `seed` when there is a `plan`.
    pub(super) fn of(
        plan: Option<&'a RecordPlan>,
        phase: &'a str,
        learning: bool,
        seed: u64,
    ) -> Option<Self> {
        plan.map(|plan| Self {
            plan,
            phase,
            learning,
            seed,
        })
    }
}

/// Run `cycles` cycles in `world`, recorded to `recording` (the whole phase as one episode,
/// across the fresh worlds of restarts).
#[allow(clippy::too_many_arguments)]
pub(super) fn run_cycles(
    arena: &Arena,
    world_params: &WorldParams,
    seed: u64,
    driver: &mut Driver<'_>,
    (cycles, cap, restart): (usize, u64, bool),
    record: usize,
    on_cycle: &(dyn Fn() + Sync),
    recording: Option<PhaseRecording<'_>>,
) -> Result<PhaseRun> {
    let start = Instant::now();
    let mut world = World::with_params(arena, world_params.clone(), seed)?;
    let mut rec = MaybeRecording::new(
        recording
            .map(|r| {
                let episode = EpisodeId {
                    experiment: "representation",
                    phase: r.phase,
                    controller: driver.controller().name(),
                    seed: r.seed,
                    learning: r.learning,
                    behaviours: None,
                    interrupts_learning: false,
                };
                r.plan.open(&episode, arena, &world)
            })
            .transpose()?
            .flatten(),
    );
    let mut ticks = 0u64;
    let mut found = 0u64;
    let mut collisions = 0;
    let mut logs = Vec::with_capacity(cycles);
    let mut trajectories = Vec::new();
    let counters = |d: &Driver<'_>| match d {
        Driver::Brain(c) => c.counters(),
        Driver::Random(_) => Default::default(),
    };
    let c0 = counters(driver);
    let memory_stats = |d: &Driver<'_>| match d {
        Driver::Brain(c) => c.brain().memory.stats,
        Driver::Random(_) => MemoryStats::default(),
    };
    let m0 = memory_stats(driver);
    let mut tick_loop = TickLoop::new(&world);
    let (mut pinned_search, mut pinned_driven) = (0u64, 0u64);
    for k in 0..cycles {
        if tick_loop.stop_requested() {
            break;
        }
        let before = counters(driver).new_patterns;
        let mut n = 0;
        let mut reached = false;
        let mut traj = Vec::new();
        while n < cap && !tick_loop.stop_requested() {
            let (cmd, out) = tick_loop.tick(&mut world, driver.controller(), rec.observer())?;
            // The pose the controller acted from.
            let from = tick_loop.observation().pose;
            let moved = (out.pose.x_px - from.x_px).hypot(out.pose.y_px - from.y_px);
            if cmd.step_px >= PIN_STEP_PX && moved < PIN_STEP_PX {
                // Random search: no pattern and not the memory (the random baseline is all search).
                let search = match driver {
                    Driver::Brain(c) => c
                        .last_step()
                        .is_none_or(|s| s.code.is_none() && !s.from_memory),
                    Driver::Random(_) => true,
                };
                if search {
                    pinned_search += 1;
                } else {
                    pinned_driven += 1;
                }
            }
            if k < record {
                // The pose the controller acted from and the pattern it perceived there.
                let code = match driver {
                    Driver::Brain(c) => c.last_step().and_then(|s| s.code),
                    Driver::Random(_) => None,
                };
                traj.push(TrajectoryPoint {
                    x_px: from.x_px,
                    y_px: from.y_px,
                    code,
                });
            }
            n += 1;
            ticks += 1;
            if out.target_reached.is_some() {
                found += 1;
            }
            if out.target_reached.is_some() {
                reached = true;
                break;
            }
        }
        if k < record {
            let p = world.pose();
            traj.push(TrajectoryPoint {
                x_px: p.x_px,
                y_px: p.y_px,
                code: None,
            });
            trajectories.push(traj);
        }
        logs.push(CycleLog {
            iterations: n,
            new_patterns: counters(driver).new_patterns - before,
            capped: !reached,
        });
        if !reached && restart {
            // A failed cycle: the rover starts again from the arena's start pose.
            collisions += world.collisions_total();
            world = World::with_params(arena, world_params.clone(), seed)?;
            driver.controller().on_episode_end();
        }
        on_cycle();
    }
    driver.controller().on_episode_end();
    let interrupted = tick_loop.stop_requested();
    rec.finish(&world, ticks, found, interrupted)?;
    let n = logs.len().max(1) as f64;
    let c1 = counters(driver);
    let m1 = memory_stats(driver);
    Ok(PhaseRun {
        nsteps: logs.iter().map(|c| c.iterations as f64).sum::<f64>() / n,
        pnew: logs.iter().map(|c| c.new_patterns as f64).sum::<f64>() / n,
        failures: logs.iter().filter(|c| c.capped).count() as u64,
        collisions: collisions + world.collisions_total(),
        from_memory: c1.from_memory - c0.from_memory,
        search: c1.search - c0.search,
        patterns_emerged: c1.patterns_emerged - c0.patterns_emerged,
        escapes: c1.escapes - c0.escapes,
        pinned_search,
        pinned_driven,
        memory: MemoryStats {
            promotions: m1.promotions - m0.promotions,
            replays: m1.replays - m0.replays,
            replay_successes: m1.replay_successes - m0.replay_successes,
            replay_failures: m1.replay_failures - m0.replay_failures,
            replay_target_lost: m1.replay_target_lost - m0.replay_target_lost,
            replay_collisions: m1.replay_collisions - m0.replay_collisions,
            cleared: m1.cleared - m0.cleared,
        },
        seconds: start.elapsed().as_secs_f64(),
        cycles: logs,
        trajectories,
        interrupted,
    })
}

/// Everything one seed produced.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SeedResult {
    /// The seed.
    pub seed: u64,
    /// Phase 1 (absent when the brain was loaded).
    pub learning: Option<PhaseRun>,
    /// Phase 2 without the contextual layer.
    pub phase2_no_context: PhaseRun,
    /// Phase 2 with it.
    pub phase2_context: PhaseRun,
    /// Phase 3 without it.
    pub phase3_no_context: PhaseRun,
    /// Phase 3 with it.
    pub phase3_context: PhaseRun,
    /// Phase 3's placebo arm: the contextual layer on, its actions replaced by random ones
    /// ([`RepresentationController::set_placebo`]); absent when
    /// [`ReprExperimentParams::placebo`] is off (and in results written before it existed).
    #[serde(default)]
    pub phase3_placebo: Option<PhaseRun>,
    /// The untrained baseline in the learning arena.
    pub baseline_phase2: PhaseRun,
    /// The untrained baseline in the unknown arena.
    pub baseline_phase3: PhaseRun,
    /// Distinct patterns of Fig. 7.8's raw sweep.
    pub basins_before: usize,
    /// Distinct patterns of the sweep through the learned sensing neurons (Fig. 7.15).
    pub basins_after: usize,
    /// Patterns in the pattern vector after learning.
    pub stored_patterns: usize,
    /// LTM sequences after learning.
    pub ltm_sequences: usize,
    /// The learned brain.
    #[serde(skip)]
    pub brain: Option<RepresentationBrain>,
    /// Fig. 7.15's map.
    #[serde(skip)]
    pub basins_after_map: Option<BasinMap>,
}
