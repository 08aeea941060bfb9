use std::path::PathBuf;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::phases::{run_cycles, Driver};
use super::phases::{PhaseRecording, PhaseRun, ReprExperimentParams, SeedResult};
use super::report::ReprReport;
use crate::cnn::trials::{self, BasinMap};
use crate::cnn::{RdCnn, RdCnnParams};
use crate::control::{
    RandomMotorController, ReprMode, RepresentationBrain, RepresentationController,
};
use crate::error::{Error, Result};
use crate::experiment::recording::RecordPlan;
use crate::sim::Arena;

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

    /// Both arenas with each obstacle its own attribute ([`super::Attributes::PerObject`]):
    /// the learning arena's obstacle `i` gets `OBJECT_ATTRIBUTE_BASE + i`, an obstacle of the
    /// unknown arena the same as the learning arena's of the same shape and place, else the
    /// next free one; the border walls and wall segments keep theirs.
    pub fn with_object_attributes(&self) -> Self {
        let mut a = self.clone();
        let n = a.learning.obstacles.len() as u32;
        for (i, o) in a.learning.obstacles.iter_mut().enumerate() {
            o.attribute = OBJECT_ATTRIBUTE_BASE + i as u32;
        }
        let mut next = OBJECT_ATTRIBUTE_BASE + n;
        for o in a.unknown.obstacles.iter_mut() {
            o.attribute = match self
                .learning
                .obstacles
                .iter()
                .position(|l| l.shape == o.shape)
            {
                Some(i) => OBJECT_ATTRIBUTE_BASE + i as u32,
                None => {
                    next += 1;
                    next - 1
                }
            };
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
    on_cycle: &(dyn Fn() + Sync),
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
        on_cycle,
        recording,
    )?;
    // The learned brain carries the contextual layer as the parameters set it (on by
    // default), so a saved brain replays its memory when loaded (`run --context off` turns it
    // off); only phase 1 ran without it.
    let mut brain = c.into_brain();
    brain.params.memory.enabled = params.controller.memory.enabled;
    Ok((brain, run))
}

/// The arms of a frozen test run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum TestArm {
    /// The contextual layer off.
    NoContext,
    /// The contextual layer on.
    Context,
    /// The contextual layer on, every action it would drive replaced by a random one (the
    /// control of the context comparison).
    Placebo,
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
    on_cycle: &(dyn Fn() + Sync),
    recording: Option<PhaseRecording<'_>>,
) -> Result<PhaseRun> {
    let arm = if context {
        TestArm::Context
    } else {
        TestArm::NoContext
    };
    test_arm(arena, brain, arm, params, seed, record, on_cycle, recording)
}

/// A frozen test run of `brain` in `arena` in one of the [`TestArm`]s.
#[allow(clippy::too_many_arguments)]
pub fn test_arm(
    arena: &Arena,
    brain: &RepresentationBrain,
    arm: TestArm,
    params: &ReprExperimentParams,
    seed: u64,
    record: usize,
    on_cycle: &(dyn Fn() + Sync),
    recording: Option<PhaseRecording<'_>>,
) -> Result<PhaseRun> {
    let mut brain = brain.clone();
    // The test phases' reading of DRF ≤ 0 is the experiment's (a loaded brain keeps the one
    // it was learned with otherwise).
    brain.params.test_escape = params.controller.test_escape;
    let mut c = RepresentationController::with_brain(brain, ReprMode::Frozen, seed)?;
    c.set_context(arm != TestArm::NoContext);
    c.set_placebo(arm == TestArm::Placebo);
    run_cycles(
        arena,
        &params.world,
        seed,
        &mut Driver::Brain(&mut c),
        (params.test_cycles, params.cycle_cap, params.restart_on_cap),
        record,
        on_cycle,
        recording,
    )
}

/// The first attribute of [`ReprArenas::with_object_attributes`] (clear of the arenas' own).
pub const OBJECT_ATTRIBUTE_BASE: u32 = 100;

/// The untrained baseline in `arena`.
pub fn baseline(
    arena: &Arena,
    params: &ReprExperimentParams,
    seed: u64,
    on_cycle: &(dyn Fn() + Sync),
    recording: Option<PhaseRecording<'_>>,
) -> Result<PhaseRun> {
    run_cycles(
        arena,
        &params.world,
        seed,
        &mut Driver::Random(Box::new(RandomMotorController::new(seed))),
        (params.test_cycles, params.cycle_cap, params.restart_on_cap),
        0,
        on_cycle,
        recording,
    )
}

/// Cycles one seed runs (for a progress bar).
pub fn cycles_per_seed(params: &ReprExperimentParams, learning: bool) -> u64 {
    let l = if learning { params.learning_cycles } else { 0 };
    let arms = if params.placebo { 7 } else { 6 };
    (l + arms * params.test_cycles) as u64
}

/// Run the whole protocol for one seed; `loaded` skips phase 1.
pub fn run_seed(
    arenas: &ReprArenas,
    params: &ReprExperimentParams,
    seed: u64,
    loaded: Option<&RepresentationBrain>,
    on_cycle: &(dyn Fn() + Sync),
) -> Result<SeedResult> {
    let (brain, learning) = match loaded {
        Some(b) => (b.clone(), None),
        None => {
            let (b, run) = learn(
                &arenas.learning,
                params,
                phase_seed(seed, 1),
                on_cycle,
                PhaseRecording::of(arenas.record.as_ref(), "learning", true, seed),
            )?;
            (b, Some(run))
        }
    };
    let plan = arenas.record.as_ref();
    let t = |arena: &Arena, arm: TestArm, phase: u64, record: usize| {
        let name = format!(
            "phase{phase}{}",
            match arm {
                TestArm::NoContext => "",
                TestArm::Context => "-context",
                TestArm::Placebo => "-placebo",
            }
        );
        test_arm(
            arena,
            &brain,
            arm,
            params,
            phase_seed(seed, phase),
            record,
            on_cycle,
            PhaseRecording::of(plan, &name, false, seed),
        )
    };
    let phase2_no_context = t(&arenas.learning, TestArm::NoContext, 2, 5)?;
    let phase2_context = t(&arenas.learning, TestArm::Context, 2, 0)?;
    let phase3_no_context = t(&arenas.unknown, TestArm::NoContext, 3, 0)?;
    let phase3_context = t(&arenas.unknown, TestArm::Context, 3, 0)?;
    let phase3_placebo = if params.placebo {
        Some(t(&arenas.unknown, TestArm::Placebo, 3, 0)?)
    } else {
        None
    };
    let b = |arena: &Arena, phase: u64| {
        let name = format!("baseline-phase{phase}");
        baseline(
            arena,
            params,
            phase_seed(seed, phase),
            on_cycle,
            PhaseRecording::of(plan, &name, false, seed),
        )
    };
    let baseline_phase2 = b(&arenas.learning, 2)?;
    let baseline_phase3 = b(&arenas.unknown, 3)?;
    let cnn = RdCnn::new(RdCnnParams::with_gamma(brain.params.gamma))?;
    // After SIGINT / SIGTERM (a phase's tick loop stopped) the report is marked interrupted:
    // skip the long sweeps (2 × 2).
    let stopped = [
        learning.as_ref().is_some_and(|r| r.interrupted),
        phase2_no_context.interrupted,
        phase2_context.interrupted,
        phase3_no_context.interrupted,
        phase3_context.interrupted,
        phase3_placebo.as_ref().is_some_and(|r| r.interrupted),
        baseline_phase2.interrupted,
        baseline_phase3.interrupted,
    ];
    let res = if stopped.contains(&true) {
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
        phase3_placebo,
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

/// Run every seed in parallel (rayon) and summarise them ([`ReprReport::per_seed`] in seed
/// order), as [`crate::experiment::spark::run_seeds`] does. `progress` is called after
/// every cycle of any seed.
pub fn run_seeds(
    arenas: &ReprArenas,
    params: &ReprExperimentParams,
    seeds: &[u64],
    loaded: Option<&RepresentationBrain>,
    progress: &(dyn Fn() + Sync),
) -> Result<ReprReport> {
    if seeds.is_empty() {
        return Err(Error::InvalidParam("give at least one seed".into()));
    }
    params.validate(loaded.is_none())?;
    let resized;
    let arenas = match params.visibility_radius_px {
        Some(r) => {
            resized = arenas.with_visibility_radius(r);
            &resized
        }
        None => arenas,
    };
    let per_object;
    let arenas = match params.attributes {
        super::Attributes::PerObject => {
            per_object = arenas.with_object_attributes();
            &per_object
        }
        super::Attributes::PerClass => arenas,
    };
    let results: Vec<SeedResult> = seeds
        .par_iter()
        .map(|&s| run_seed(arenas, params, s, loaded, progress))
        .collect::<Result<_>>()?;
    Ok(super::report(params, results))
}
