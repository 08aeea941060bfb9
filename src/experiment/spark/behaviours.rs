//! Does learning find the useful behaviours? For a set other than the chapter's three, each
//! basic behaviour's mean weight in the learned mix's final tests, against the fixed mix's
//! 1/N, with the verdict of a rule fixed before any run ([`WEIGHT_RULE`]).

use serde::{Deserialize, Serialize};

use super::learning::SeedRun;
use crate::behaviour::BehaviourSet;
use crate::experiment::{mean_ci95, MeanCi};

/// The rule the verdicts follow, fixed before the experiment was run: a behaviour's weight is
/// judged against the fixed mix's 1/N by its mean over the seeds' final tests (each seed's
/// weight averaged over its test actions) and that mean's 95 % confidence interval.
pub const WEIGHT_RULE: &str = "a behaviour is down-weighted when its mean learned weight in the final tests, \
plus its 95 % CI, is below the fixed mix's 1/N; up-weighted when the mean minus its CI is above 1/N; \
otherwise undecided. Learning works on the set when the learned mix needs fewer actions per target \
than the fixed mix of the same set, the two 95 % CIs apart.";

/// How a behaviour's learned weight compares with the fixed mix's 1/N ([`WEIGHT_RULE`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WeightVerdict {
    /// Below 1/N, the CI apart.
    DownWeighted,
    /// Above 1/N, the CI apart.
    UpWeighted,
    /// The CI contains 1/N.
    Undecided,
}

impl WeightVerdict {
    /// The verdict of a mean weight against `fixed` = 1/N.
    pub fn of(weight: &MeanCi, fixed: f64) -> Self {
        if weight.mean + weight.ci95 < fixed {
            Self::DownWeighted
        } else if weight.mean - weight.ci95 > fixed {
            Self::UpWeighted
        } else {
            Self::Undecided
        }
    }

    /// In words.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::DownWeighted => "down-weighted",
            Self::UpWeighted => "up-weighted",
            Self::Undecided => "undecided",
        }
    }
}

/// One behaviour's learned weight over the seeds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BehaviourWeight {
    /// The behaviour.
    pub name: String,
    /// Its mean weight in the learned mix's final tests, over the seeds.
    pub learned: MeanCi,
    /// The verdict of [`WEIGHT_RULE`].
    pub verdict: WeightVerdict,
}

/// The behaviour section of a SPARK report for a set other than the chapter's.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BehaviourWeights {
    /// The set.
    pub set: BehaviourSet,
    /// The fixed mix's weight of each behaviour, 1/N.
    pub fixed_weight: f64,
    /// Each behaviour's learned weight, in the set's order.
    pub behaviours: Vec<BehaviourWeight>,
    /// The learned mix needs fewer actions per target than the fixed mix of the same set, the
    /// two 95 % CIs apart.
    pub learned_below_fixed_actions: bool,
    /// [`WEIGHT_RULE`].
    pub rule: String,
}

/// The section of `runs` (all of one set), `None` when no run has weights (the chapter's set).
pub fn behaviour_weights(
    runs: &[SeedRun],
    learned_below_fixed_actions: bool,
) -> Option<BehaviourWeights> {
    let first = runs.iter().find_map(|r| r.weights.as_ref())?;
    let set = first.set.clone();
    let n = set.len();
    let fixed_weight = 1.0 / n as f64;
    let behaviours = set
        .names()
        .iter()
        .enumerate()
        .map(|(i, name)| {
            let w: Vec<f64> = runs
                .iter()
                .filter_map(|r| r.weights.as_ref())
                .filter_map(|w| w.learned.get(i).copied())
                .collect();
            let learned = mean_ci95(&w);
            BehaviourWeight {
                name: name.clone(),
                verdict: WeightVerdict::of(&learned, fixed_weight),
                learned,
            }
        })
        .collect();
    Some(BehaviourWeights {
        set,
        fixed_weight,
        behaviours,
        learned_below_fixed_actions,
        rule: WEIGHT_RULE.to_string(),
    })
}

/// The section as a text table: the rule, then one line per behaviour (fixed 1/N, learned
/// mean ± CI, verdict), then the actions verdict.
pub fn weights_table(w: &BehaviourWeights) -> String {
    let mut t = format!(
        "behaviour weights in the final tests ({}; rule: {})\n{:<18} {:>8} {:>20}  verdict\n",
        w.set, w.rule, "", "fixed", "learned"
    );
    for b in &w.behaviours {
        t.push_str(&format!(
            "{:<18} {:>8.3} {:>20}  {}\n",
            b.name,
            w.fixed_weight,
            format!("{:.3}", b.learned),
            b.verdict.as_str()
        ));
    }
    t.push_str(&format!(
        "learned below fixed in actions per target, the 95 % CIs apart: {}\n",
        if w.learned_below_fixed_actions {
            "yes"
        } else {
            "no"
        }
    ));
    t
}
