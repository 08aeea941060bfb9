//! What the representation experiment's figures show (Figs. 7.13–7.17), taken from its
//! results: the series, the learned brain's parts, the basin maps and the trajectory, ready
//! for the `plot` module to draw.

use crate::cnn::trials::{self, BasinMap};
use crate::cnn::{RdCnn, RdCnnParams};
use crate::control::ReprSensor;
use crate::error::Result;
use crate::perception::{ActionElement, MotorAction, PatternSlot, SensingNeuron};

use super::representation::{ReprExperimentParams, SeedResult};

/// The data of the representation figures.
#[derive(Debug, Clone)]
pub struct ReprFigures<'a> {
    /// Fig. 7.13: mean new patterns per cycle in each 5-cycle interval, as (the mean over
    /// seeds, each seed's series); absent when no seed learned.
    pub new_patterns: Option<(Vec<f64>, Vec<Vec<f64>>)>,
    /// The other figures, of the first seed.
    pub first: Option<FirstSeed<'a>>,
}

/// The first seed's figures.
#[derive(Debug, Clone)]
pub struct FirstSeed<'a> {
    /// Its seed.
    pub seed: u64,
    /// Figs. 7.14, 7.16 and 7.15 (before), when it has a learned brain.
    pub brain: Option<BrainParts<'a>>,
    /// Fig. 7.15 (after learning).
    pub basins_after: Option<&'a BasinMap>,
    /// Fig. 7.17: the first recorded phase-2 cycle of more than 30 points (else the longest).
    pub trajectory: Option<Trajectory>,
}

/// What the figures show of a learned brain.
#[derive(Debug, Clone)]
pub struct BrainParts<'a> {
    /// Fig. 7.14: each sensor's label and its sensing neuron.
    pub sensing: Vec<(String, SensingNeuron)>,
    /// Fig. 7.16: the stored patterns and their actions.
    pub slots: &'a [PatternSlot<ActionElement<MotorAction>>],
    /// Fig. 7.16's scale: module 1.
    pub max_step_px: f64,
    /// Fig. 7.15 before learning: the raw C(1,4) × C(4,1) sweep at the brain's γ.
    pub basins_before: BasinMap,
}

/// One phase-2 cycle's path.
#[derive(Debug, Clone)]
pub struct Trajectory {
    /// The cycle's index (0-based).
    pub cycle: usize,
    /// (x, y, the pattern that drove the action) per point, px.
    pub points: Vec<(f32, f32, Option<u64>)>,
}

impl<'a> ReprFigures<'a> {
    /// The figures' data of `results` (Fig. 7.15's raw sweep is computed here).
    pub fn of(params: &ReprExperimentParams, results: &'a [SeedResult]) -> Result<Self> {
        // Fig. 7.13: every seed's series and their mean.
        let per_seed: Vec<Vec<f64>> = results
            .iter()
            .filter_map(|r| r.learning.as_ref())
            .map(|l| {
                l.cycles
                    .chunks(5)
                    .filter(|c| c.len() == 5)
                    .map(|c| c.iter().map(|c| c.new_patterns as f64).sum::<f64>() / 5.0)
                    .collect()
            })
            .collect();
        let new_patterns = (!per_seed.is_empty()).then(|| {
            let n = per_seed.iter().map(Vec::len).min().unwrap_or(0);
            let mean: Vec<f64> = (0..n)
                .map(|i| per_seed.iter().map(|s| s[i]).sum::<f64>() / per_seed.len() as f64)
                .collect();
            (mean, per_seed)
        });
        let first = match results.first() {
            Some(r) => Some(FirstSeed::of(params, r)?),
            None => None,
        };
        Ok(Self {
            new_patterns,
            first,
        })
    }
}

impl<'a> FirstSeed<'a> {
    fn of(params: &ReprExperimentParams, r: &'a SeedResult) -> Result<Self> {
        let brain = match &r.brain {
            Some(brain) => {
                let cnn = RdCnn::new(RdCnnParams::with_gamma(brain.params.gamma))?;
                Some(BrainParts {
                    sensing: ReprSensor::ALL
                        .iter()
                        .zip(&brain.sensing)
                        .map(|(s, n)| (format!("{} ({:?})", s.label(), s), n.clone()))
                        .collect(),
                    slots: brain.patterns.slots(),
                    max_step_px: brain.params.max_step_px,
                    basins_before: trials::basins(&cnn, params.basin_res, r.seed)?,
                })
            }
            None => None,
        };
        let trajs = &r.phase2_no_context.trajectories;
        let pick = trajs
            .iter()
            .position(|t| t.len() > 30)
            .or_else(|| (0..trajs.len()).max_by_key(|&i| trajs[i].len()));
        Ok(Self {
            seed: r.seed,
            brain,
            basins_after: r.basins_after_map.as_ref(),
            trajectory: pick.map(|i| Trajectory {
                cycle: i,
                points: trajs[i].iter().map(|p| (p.x_px, p.y_px, p.code)).collect(),
            }),
        })
    }
}
