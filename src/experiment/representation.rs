//! Experiment 1 (§7.4, Table 7.2): the representation layer drives the action.
//!
//! Per seed: phase 1 learns for `learning_cycles` cycles (a cycle = the iterations between two
//! target findings) in the learning arena; phase 2 tests in the same arena with exploration and
//! learning frozen; phase 3 tests in the unknown arena. Phases 2 and 3 each start from a copy of
//! the same learned brain, once without and once with the contextual layer (§7.3.5); an untrained
//! baseline (a random action every iteration, nothing learned) runs in both for scale. Every
//! cycle ends: one that reaches `cycle_cap` iterations is cut there, counted as a failure, and
//! enters Nsteps at the cap (so Nsteps is a lower bound when failures occur); the rover then
//! restarts from the arena's start pose (`restart_on_cap`).
//!
//! The basins of Fig. 7.15 are counted by sweeping the Right and Left inputs over [−1, 1]²
//! through the learned sensing neurons, the other inputs fixed at F = B = +1 (nothing seen),
//! T = 0 (half the visibility radius), O = 0 (target ahead); "before" is Fig. 7.8's map of the
//! raw corner inputs (with flat newborn neurons every input would map to the same zero state).

use std::path::PathBuf;
use std::time::Instant;

use indicatif::ProgressBar;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::recording::{MaybeRecording, RecordPlan};
use super::{mean_ci95, MeanCi};
use crate::cnn::trials::{self, BasinMap};
use crate::cnn::{RdCnn, RdCnnParams};
use crate::control::{
    Controller, RandomMotorController, ReprMode, RepresentationBrain, RepresentationController,
    RepresentationParams, TickLoop,
};
use crate::error::{Error, Result};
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
    /// The world's constants (contact response, collision counting), as for SPARK; default
    /// [`WorldParams::default`]: a step stops where it touches (SPEC §8).
    #[serde(default)]
    pub world: WorldParams,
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
            world: WorldParams::default(),
        }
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
    /// What the memory block did in this run (promotions, replays, successes, failures,
    /// clearings).
    pub memory: MemoryStats,
    /// Wall-clock seconds.
    pub seconds: f64,
    /// The recorded trajectory of each of the first few cycles, when asked.
    #[serde(skip)]
    pub trajectories: Vec<Vec<TrajectoryPoint>>,
}

/// What drives a phase.
enum Driver<'a> {
    Brain(&'a mut RepresentationController),
    Random(Box<RandomMotorController>),
}

impl Driver<'_> {
    /// The driving controller, whichever it is.
    fn controller(&mut self) -> &mut dyn Controller {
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
    fn of(plan: Option<&'a RecordPlan>, phase: &'a str, learning: bool, seed: u64) -> Option<Self> {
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
fn run_cycles(
    arena: &Arena,
    world_params: &WorldParams,
    seed: u64,
    driver: &mut Driver<'_>,
    (cycles, cap, restart): (usize, u64, bool),
    record: usize,
    progress: Option<&ProgressBar>,
    recording: Option<PhaseRecording<'_>>,
) -> Result<PhaseRun> {
    let start = Instant::now();
    let mut world = World::with_params(arena, world_params.clone(), seed)?;
    let mut rec = MaybeRecording::new(
        recording
            .map(|r| {
                r.plan.open(
                    "representation",
                    r.phase,
                    driver.controller().name(),
                    r.seed,
                    arena,
                    &world,
                    r.learning,
                )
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
    for k in 0..cycles {
        if tick_loop.stop_requested() {
            break;
        }
        let before = counters(driver).new_patterns;
        let mut n = 0;
        let mut reached = false;
        let mut traj = Vec::new();
        while n < cap && !tick_loop.stop_requested() {
            let (_, out) = tick_loop.tick(&mut world, driver.controller(), rec.observer())?;
            if k < record {
                // The pose the controller acted from and the pattern it perceived there.
                let code = match driver {
                    Driver::Brain(c) => c.last_step().and_then(|s| s.code),
                    Driver::Random(_) => None,
                };
                let pose = tick_loop.observation().pose;
                traj.push(TrajectoryPoint {
                    x_px: pose.x_px,
                    y_px: pose.y_px,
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
        if let Some(pb) = progress {
            pb.inc(1);
        }
    }
    driver.controller().on_episode_end();
    rec.finish(&world, ticks, found)?;
    let n = logs.len().max(1) as f64;
    let c1 = counters(driver);
    let m1 = memory_stats(driver);
    Ok(PhaseRun {
        nsteps: logs.iter().map(|c| c.iterations as f64).sum::<f64>() / n,
        pnew: logs.iter().map(|c| c.new_patterns as f64).sum::<f64>() / n,
        failures: logs.iter().filter(|c| c.capped).count() as u64,
        collisions: collisions + world.collisions_total(),
        from_memory: c1.from_memory - c0.from_memory,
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

/// The two arenas.
#[derive(Debug, Clone)]
pub struct ReprArenas {
    /// Phases 1 and 2 (Fig. 7.12a).
    pub learning: Arena,
    /// Phase 3 (Fig. 7.12b).
    pub unknown: Arena,
    /// Record the episodes to MCAP, if set: phase 1 (`representation-learning-…`, every
    /// [`RecordPlan::learning_every`]-th tick) and each test phase at full rate
    /// (`representation-{phase2,phase2-context,phase3,phase3-context}-representation-seed{S}`,
    /// `representation-baseline-{phase2,phase3}-random-motor-seed{S}`).
    pub record: Option<RecordPlan>,
}

impl ReprArenas {
    /// Both arenas with every target's visibility radius set to `radius_px`.
    pub fn with_visibility_radius(&self, radius_px: f32) -> Self {
        let mut a = self.clone();
        for t in a
            .learning
            .targets
            .iter_mut()
            .chain(a.unknown.targets.iter_mut())
        {
            t.visibility_radius_px = radius_px;
        }
        a
    }

    /// Load both.
    pub fn load(learning: &PathBuf, unknown: &PathBuf) -> Result<Self> {
        Ok(Self {
            learning: Arena::load(learning)?,
            unknown: Arena::load(unknown)?,
            record: None,
        })
    }
}

/// The inputs of Fig. 7.15's sweep: Right and Left as given, the others fixed (module doc).
pub fn sweep_inputs(right: f64, left: f64) -> [f64; 6] {
    [1.0, right, left, 1.0, 0.0, 0.0]
}

/// Fig. 7.15's basin map for a brain.
pub fn learned_basins(brain: &RepresentationBrain, res: usize, seed: u64) -> Result<BasinMap> {
    let cnn = RdCnn::new(RdCnnParams::with_gamma(brain.params.gamma))?;
    trials::basins_with(&cnn, res, seed, |right, left| {
        brain.initial_x1(&sweep_inputs(right, left)).to_vec()
    })
}

/// Seeds for the phases (one controller stream set per phase, all from the run's seed).
fn phase_seed(seed: u64, phase: u64) -> u64 {
    seed.wrapping_mul(0x9E37_79B9_7F4A_7C15).wrapping_add(phase)
}

/// Phase 1: learn a brain from scratch (returns the brain and the run).
pub fn learn(
    arena: &Arena,
    params: &ReprExperimentParams,
    seed: u64,
    progress: Option<&ProgressBar>,
    recording: Option<PhaseRecording<'_>>,
) -> Result<(RepresentationBrain, PhaseRun)> {
    let mut cp = params.controller;
    // Phase 1 records and promotes sequences but does not follow them.
    cp.memory.enabled = false;
    let mut c = RepresentationController::with_brain(
        RepresentationBrain::new(cp),
        ReprMode::Learning,
        seed,
    )?;
    let run = run_cycles(
        arena,
        &params.world,
        seed,
        &mut Driver::Brain(&mut c),
        (
            params.learning_cycles,
            params.cycle_cap,
            params.restart_on_cap,
        ),
        0,
        progress,
        recording,
    )?;
    // The learned brain carries the contextual layer as the parameters set it (on by
    // default), so a saved brain replays its memory when loaded (`run --context off` turns it
    // off); only phase 1 ran without it.
    let mut brain = c.into_brain();
    brain.params.memory.enabled = params.controller.memory.enabled;
    Ok((brain, run))
}

/// A frozen test run of `brain` in `arena`, with or without the contextual layer.
#[allow(clippy::too_many_arguments)]
pub fn test(
    arena: &Arena,
    brain: &RepresentationBrain,
    context: bool,
    params: &ReprExperimentParams,
    seed: u64,
    record: usize,
    progress: Option<&ProgressBar>,
    recording: Option<PhaseRecording<'_>>,
) -> Result<PhaseRun> {
    let mut c = RepresentationController::with_brain(brain.clone(), ReprMode::Frozen, seed)?;
    c.set_context(context);
    run_cycles(
        arena,
        &params.world,
        seed,
        &mut Driver::Brain(&mut c),
        (params.test_cycles, params.cycle_cap, params.restart_on_cap),
        record,
        progress,
        recording,
    )
}

/// The untrained baseline in `arena`.
pub fn baseline(
    arena: &Arena,
    params: &ReprExperimentParams,
    seed: u64,
    progress: Option<&ProgressBar>,
    recording: Option<PhaseRecording<'_>>,
) -> Result<PhaseRun> {
    run_cycles(
        arena,
        &params.world,
        seed,
        &mut Driver::Random(Box::new(RandomMotorController::new(seed))),
        (params.test_cycles, params.cycle_cap, params.restart_on_cap),
        0,
        progress,
        recording,
    )
}

/// Cycles one seed runs (for a progress bar).
pub fn cycles_per_seed(params: &ReprExperimentParams, learning: bool) -> u64 {
    let l = if learning { params.learning_cycles } else { 0 };
    (l + 6 * params.test_cycles) as u64
}

/// Run the whole protocol for one seed; `loaded` skips phase 1.
pub fn run_seed(
    arenas: &ReprArenas,
    params: &ReprExperimentParams,
    seed: u64,
    loaded: Option<&RepresentationBrain>,
    progress: Option<&ProgressBar>,
) -> Result<SeedResult> {
    let (brain, learning) = match loaded {
        Some(b) => (b.clone(), None),
        None => {
            let (b, run) = learn(
                &arenas.learning,
                params,
                phase_seed(seed, 1),
                progress,
                PhaseRecording::of(arenas.record.as_ref(), "learning", true, seed),
            )?;
            (b, Some(run))
        }
    };
    let plan = arenas.record.as_ref();
    let t = |arena: &Arena, context: bool, phase: u64, record: usize| {
        let name = format!("phase{phase}{}", if context { "-context" } else { "" });
        test(
            arena,
            &brain,
            context,
            params,
            phase_seed(seed, phase),
            record,
            progress,
            PhaseRecording::of(plan, &name, false, seed),
        )
    };
    let phase2_no_context = t(&arenas.learning, false, 2, 5)?;
    let phase2_context = t(&arenas.learning, true, 2, 0)?;
    let phase3_no_context = t(&arenas.unknown, false, 3, 0)?;
    let phase3_context = t(&arenas.unknown, true, 3, 0)?;
    let b = |arena: &Arena, phase: u64| {
        let name = format!("baseline-phase{phase}");
        baseline(
            arena,
            params,
            phase_seed(seed, phase),
            progress,
            PhaseRecording::of(plan, &name, false, seed),
        )
    };
    let baseline_phase2 = b(&arenas.learning, 2)?;
    let baseline_phase3 = b(&arenas.unknown, 3)?;
    let cnn = RdCnn::new(RdCnnParams::with_gamma(brain.params.gamma))?;
    // After SIGINT / SIGTERM the report is marked interrupted: skip the long sweeps (2 × 2).
    let res = if crate::interrupt::interrupted() {
        2
    } else {
        params.basin_res
    };
    let before = trials::basins(&cnn, res, seed)?;
    let after = learned_basins(&brain, res, seed)?;
    Ok(SeedResult {
        seed,
        learning,
        phase2_no_context,
        phase2_context,
        phase3_no_context,
        phase3_context,
        baseline_phase2,
        baseline_phase3,
        basins_before: before.distinct(),
        basins_after: after.distinct(),
        stored_patterns: brain.patterns.slots().len(),
        ltm_sequences: brain.memory.ltm().len(),
        brain: Some(brain),
        basins_after_map: Some(after),
    })
}

/// Run every seed in parallel (rayon), results in seed order.
pub fn run_seeds(
    arenas: &ReprArenas,
    params: &ReprExperimentParams,
    seeds: &[u64],
    loaded: Option<&RepresentationBrain>,
    progress: Option<&ProgressBar>,
) -> Result<Vec<SeedResult>> {
    if seeds.is_empty() {
        return Err(Error::InvalidParam("give at least one seed".into()));
    }
    if params.test_cycles == 0 || (loaded.is_none() && params.learning_cycles == 0) {
        return Err(Error::InvalidParam("cycle counts must be ≥ 1".into()));
    }
    if params.cycle_cap == 0 {
        return Err(Error::InvalidParam("the cycle cap must be ≥ 1".into()));
    }
    let resized;
    let arenas = match params.visibility_radius_px {
        Some(r) => {
            if !(r.is_finite() && r > 0.0) {
                return Err(Error::InvalidParam(format!(
                    "the visibility radius must be > 0 px, got {r}"
                )));
            }
            resized = arenas.with_visibility_radius(r);
            &resized
        }
        None => arenas,
    };
    seeds
        .par_iter()
        .map(|&s| run_seed(arenas, params, s, loaded, progress))
        .collect()
}

/// The width, in cycles, of the windows of [`PhaseStats::pnew_per_window`].
pub const PNEW_WINDOW_CYCLES: usize = 50;

/// Nsteps and Pnew over seeds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PhaseStats {
    /// Mean iterations per cycle.
    pub nsteps: MeanCi,
    /// Mean new patterns per cycle.
    pub pnew: MeanCi,
    /// Mean new patterns per cycle in each window of [`PNEW_WINDOW_CYCLES`] cycles (the last
    /// may be shorter), so that a transient shows.
    #[serde(default)]
    pub pnew_per_window: Vec<MeanCi>,
    /// Cycles cut at the cap, summed over seeds.
    pub failures: u64,
}

fn stats(runs: &[&PhaseRun]) -> PhaseStats {
    let v =
        |f: &dyn Fn(&PhaseRun) -> f64| mean_ci95(&runs.iter().map(|r| f(r)).collect::<Vec<_>>());
    let n = runs.iter().map(|r| r.cycles.len()).min().unwrap_or(0);
    let windows = n.div_ceil(PNEW_WINDOW_CYCLES);
    PhaseStats {
        nsteps: v(&|r| r.nsteps),
        pnew: v(&|r| r.pnew),
        pnew_per_window: (0..windows)
            .map(|w| {
                let from = w * PNEW_WINDOW_CYCLES;
                v(&|r| pnew_over(r, from..(from + PNEW_WINDOW_CYCLES).min(n)))
            })
            .collect(),
        failures: runs.iter().map(|r| r.failures).sum(),
    }
}

/// The checks of issue 13's acceptance, computed from the report (each `bool` is one check).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ReprAcceptance {
    /// Phase-3 Nsteps without minus with the contextual layer.
    pub phase3_context_gain: f64,
    /// Half the sum of the two phase-3 95 % CIs.
    pub phase3_half_ci_sum: f64,
    /// The gain exceeds half the CI sum.
    pub phase3_context_lowers: bool,
    /// Seeds whose phase-3 Nsteps is lower with the contextual layer (paired).
    pub phase3_paired_lower: usize,
    /// Seeds run.
    pub seeds: usize,
    /// At least three quarters of the seeds are lower (12 of 16).
    pub phase3_paired_ok: bool,
    /// Phase-2 Nsteps with and without context agree within their CIs (the intervals
    /// overlap).
    pub phase2_context_within_ci: bool,
    /// Phase-2 Nsteps without context is within 97 ± 30.
    pub phase2_near_chapter: bool,
    /// Phase-3 Nsteps is above phase 2's, without and with context.
    pub phase3_above_phase2: bool,
    /// Phase-2 Pnew is at most 0.03, without and with context.
    pub phase2_pnew_low: bool,
    /// Fewer basins after learning than before (Figs. 7.8, 7.15).
    pub basins_fall: bool,
    /// Every check above.
    pub all: bool,
}

/// Issue 13's acceptance checks for a Table 7.2 and its seeds.
pub fn acceptance(t: &Table72, basins: &BasinStats, results: &[SeedResult]) -> ReprAcceptance {
    let (p2, p3) = (&t.phase2, &t.phase3);
    let gain = p3.no_context.nsteps.mean - p3.context.nsteps.mean;
    let half = 0.5 * (p3.no_context.nsteps.ci95 + p3.context.nsteps.ci95);
    let lower = results
        .iter()
        .filter(|r| r.phase3_context.nsteps < r.phase3_no_context.nsteps)
        .count();
    let seeds = results.len();
    let phase3_context_lowers = gain > half;
    let phase3_paired_ok = seeds > 0 && 4 * lower >= 3 * seeds;
    let phase2_context_within_ci = (p2.context.nsteps.mean - p2.no_context.nsteps.mean).abs()
        <= p2.context.nsteps.ci95 + p2.no_context.nsteps.ci95;
    let phase2_near_chapter = (p2.no_context.nsteps.mean - 97.0).abs() <= 30.0;
    let phase3_above_phase2 = p3.no_context.nsteps.mean > p2.no_context.nsteps.mean
        && p3.context.nsteps.mean > p2.context.nsteps.mean;
    let phase2_pnew_low = p2.no_context.pnew.mean <= 0.03 && p2.context.pnew.mean <= 0.03;
    let basins_fall = basins.after < basins.before;
    ReprAcceptance {
        phase3_context_gain: gain,
        phase3_half_ci_sum: half,
        phase3_context_lowers,
        phase3_paired_lower: lower,
        seeds,
        phase3_paired_ok,
        phase2_context_within_ci,
        phase2_near_chapter,
        phase3_above_phase2,
        phase2_pnew_low,
        basins_fall,
        all: phase3_context_lowers
            && phase3_paired_ok
            && phase2_context_within_ci
            && phase2_near_chapter
            && phase3_above_phase2
            && phase2_pnew_low
            && basins_fall,
    }
}

/// Without and with the contextual layer.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ContextPair {
    /// Contextual layer off.
    pub no_context: PhaseStats,
    /// Contextual layer on.
    pub context: PhaseStats,
}

/// Table 7.2.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Table72 {
    /// Test in the learning arena.
    pub phase2: ContextPair,
    /// Test in the unknown arena.
    pub phase3: ContextPair,
}

/// The baseline's Nsteps.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BaselineStats {
    /// Learning arena.
    pub phase2: PhaseStats,
    /// Unknown arena.
    pub phase3: PhaseStats,
}

/// Fig. 7.13's series and the learning-phase summary.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LearningStats {
    /// Mean over seeds of the new patterns per cycle in each 5-cycle interval.
    pub pnew_per_5_cycles: Vec<f64>,
    /// Mean new patterns per cycle over the first 50 cycles (mean ± CI over seeds).
    pub pnew_first_50: MeanCi,
    /// … over the last 200 cycles.
    pub pnew_last_200: MeanCi,
    /// Nsteps of phase 1.
    pub nsteps: MeanCi,
    /// Cycles cut at the cap, summed over seeds.
    pub failures: u64,
    /// Wall-clock seconds of phase 1 per seed (mean ± CI).
    pub seconds: MeanCi,
    /// Iterations per seed of phase 1 (mean).
    pub iterations: MeanCi,
}

/// Basin counts (mean over seeds, and each seed's).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BasinStats {
    /// Fig. 7.8's count (the same map for every seed up to the x2 draw).
    pub before: f64,
    /// Fig. 7.15's count, mean over seeds.
    pub after: f64,
    /// Each seed's (before, after).
    pub per_seed: Vec<(usize, usize)>,
}

/// The `--json` document.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ReprReport {
    /// The seeds run.
    pub seeds: Vec<u64>,
    /// The protocol.
    pub params: ReprExperimentParams,
    /// Table 7.2.
    pub table_7_2: Table72,
    /// The untrained baseline.
    pub baseline: BaselineStats,
    /// Phase 1 (absent with a loaded brain).
    pub learning: Option<LearningStats>,
    /// Basin counts.
    pub basins: BasinStats,
    /// Issue 13's acceptance checks.
    pub acceptance: ReprAcceptance,
    /// Per-seed results.
    pub per_seed: Vec<SeedResult>,
}

/// Mean new patterns per cycle over cycles `range` of a run.
fn pnew_over(run: &PhaseRun, range: std::ops::Range<usize>) -> f64 {
    let c = &run.cycles[range.start.min(run.cycles.len())..range.end.min(run.cycles.len())];
    if c.is_empty() {
        return f64::NAN;
    }
    c.iter().map(|c| c.new_patterns as f64).sum::<f64>() / c.len() as f64
}

/// Summarise the seeds into the report.
pub fn report(params: &ReprExperimentParams, results: Vec<SeedResult>) -> ReprReport {
    let pick = |f: fn(&SeedResult) -> &PhaseRun| stats(&results.iter().map(f).collect::<Vec<_>>());
    let learning = {
        let runs: Vec<&PhaseRun> = results.iter().filter_map(|r| r.learning.as_ref()).collect();
        (!runs.is_empty()).then(|| {
            let n = runs.iter().map(|r| r.cycles.len()).min().unwrap_or(0);
            let intervals = n / 5;
            let pnew_per_5_cycles = (0..intervals)
                .map(|i| {
                    runs.iter()
                        .map(|r| pnew_over(r, 5 * i..5 * i + 5))
                        .sum::<f64>()
                        / runs.len() as f64
                })
                .collect();
            let each = |f: &dyn Fn(&PhaseRun) -> f64| {
                mean_ci95(&runs.iter().map(|r| f(r)).collect::<Vec<_>>())
            };
            LearningStats {
                pnew_per_5_cycles,
                pnew_first_50: each(&|r| pnew_over(r, 0..50)),
                pnew_last_200: each(&|r| {
                    pnew_over(r, r.cycles.len().saturating_sub(200)..r.cycles.len())
                }),
                nsteps: each(&|r| r.nsteps),
                failures: runs.iter().map(|r| r.failures).sum(),
                seconds: each(&|r| r.seconds),
                iterations: each(&|r| r.cycles.iter().map(|c| c.iterations as f64).sum()),
            }
        })
    };
    let per_seed: Vec<(usize, usize)> = results
        .iter()
        .map(|r| (r.basins_before, r.basins_after))
        .collect();
    let n = per_seed.len().max(1) as f64;
    let table_7_2 = Table72 {
        phase2: ContextPair {
            no_context: pick(|r| &r.phase2_no_context),
            context: pick(|r| &r.phase2_context),
        },
        phase3: ContextPair {
            no_context: pick(|r| &r.phase3_no_context),
            context: pick(|r| &r.phase3_context),
        },
    };
    let basins = BasinStats {
        before: per_seed.iter().map(|p| p.0 as f64).sum::<f64>() / n,
        after: per_seed.iter().map(|p| p.1 as f64).sum::<f64>() / n,
        per_seed,
    };
    ReprReport {
        seeds: results.iter().map(|r| r.seed).collect(),
        params: params.clone(),
        acceptance: acceptance(&table_7_2, &basins, &results),
        table_7_2,
        baseline: BaselineStats {
            phase2: pick(|r| &r.baseline_phase2),
            phase3: pick(|r| &r.baseline_phase3),
        },
        learning,
        basins,
        per_seed: results,
    }
}
