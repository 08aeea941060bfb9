//! The memory block, the contextual layer (§7.3.5, Fig. 7.9): a short-term memory of
//! the last emerged patterns with the sensed "objects" that led to them, promoted to a bounded
//! long-term memory when a target is reached; each iteration the current objects are matched
//! against the stored ones and, when the best match differs by less than 50 %, the stored
//! sequence is followed. Reaching the target raises the sequence's reliability `valid`; not
//! reaching it, or touching an obstacle, lowers it; under a threshold the sequence is cleared.
//!
//! **The matching metric** (the chapter does not give one): a per-sensor difference in [0, 1]:
//! 1 when the attributes differ (one sees something, the other nothing, or different colours),
//! 0 when both see nothing, else |d − d'| with both distances in units of the sensor's range.
//! Two object sets differ by the maximum over the sensors ([`MatchMetric::MaxSeen`]), and by 1
//! when no sensor sees an object in both (nothing but empty sensors agree); the mean over the
//! sensors ([`MatchMetric::Mean`], the first reading) lets any open-space entry match.
//!
//! **Following a sequence**: the stored sequence holds the pattern that emerged at each step
//! and the action executed after it; following it from the matched entry re-matches the objects
//! within the next few entries ([`ReplayMode::Tracking`]) and executes the action the entry's
//! pattern holds ([`Follow::StoredPatterns`]), or the stored action ([`Follow::StoredActions`]),
//! block S of Fig. 7.9. The memory is consulted at every iteration ([`Consult`]).

use std::collections::VecDeque;

use serde::{Deserialize, Serialize};

/// What one sensor sees (§7.3.5's objects): the distance of the closest obstacle, in units of
/// the sensor's range ([0, 1]), and its attribute (`None` when nothing is in range).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SensedObject {
    /// Distance in units of the sensor's range, [0, 1].
    pub distance: f64,
    /// Attribute (colour id) of the closest obstacle, `None` when nothing is seen.
    pub attribute: Option<u32>,
}

impl SensedObject {
    /// A sensor that sees nothing.
    pub const NOTHING: SensedObject = SensedObject {
        distance: 1.0,
        attribute: None,
    };
}

/// The difference between two sensors' objects, in [0, 1] (see the module doc).
pub fn object_difference(a: &SensedObject, b: &SensedObject) -> f64 {
    match (a.attribute, b.attribute) {
        (None, None) => 0.0,
        (Some(x), Some(y)) if x == y => (a.distance - b.distance).abs().min(1.0),
        _ => 1.0,
    }
}

/// The difference between two object sets: the mean of [`object_difference`] over the sensors;
/// sets of different lengths differ by 1.
pub fn objects_difference(a: &[SensedObject], b: &[SensedObject]) -> f64 {
    if a.len() != b.len() || a.is_empty() {
        return 1.0;
    }
    a.iter()
        .zip(b)
        .map(|(x, y)| object_difference(x, y))
        .sum::<f64>()
        / a.len() as f64
}

/// The difference between two object sets when a single differing object must fail the match:
/// the maximum of [`object_difference`] over the sensors, ignoring sensors where both see
/// nothing; when no sensor sees an object in both sets there is no evidence of a match and the
/// difference is 1 (nothing but empty sensors agree). Sets of different lengths differ by 1.
pub fn objects_max_difference(a: &[SensedObject], b: &[SensedObject]) -> f64 {
    if a.len() != b.len() || a.is_empty() {
        return 1.0;
    }
    let mut seen_in_both = false;
    let mut max = 0.0f64;
    for (x, y) in a.iter().zip(b) {
        if x.attribute.is_some() && y.attribute.is_some() {
            seen_in_both = true;
        }
        max = max.max(object_difference(x, y));
    }
    if seen_in_both {
        max
    } else {
        1.0
    }
}

/// How two object sets are compared (§7.3.5: the best match must differ "less than 50 %"; the
/// chapter gives no metric).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, clap::ValueEnum)]
pub enum MatchMetric {
    /// The mean per-sensor difference. With four empty obstacle sensors the difference is at
    /// most 2/6, so any open-space entry matches whatever the target's distance and bearing.
    Mean,
    /// The maximum per-sensor difference, ignoring agreeing empty sensors and failing when
    /// nothing else agrees: one object that differs by half fails the match ("When the best
    /// matching element of the LTM differs from the current position less then 50 %", §7.3.5,
    /// read per object).
    #[default]
    MaxSeen,
}

impl MatchMetric {
    /// The difference between two object sets, in [0, 1].
    pub fn difference(self, a: &[SensedObject], b: &[SensedObject]) -> f64 {
        match self {
            MatchMetric::Mean => objects_difference(a, b),
            MatchMetric::MaxSeen => objects_max_difference(a, b),
        }
    }
}

/// When the controller consults the memory (§7.3.5).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, clap::ValueEnum)]
pub enum Consult {
    /// Only while a target is visible (the stored sequences are of emerged patterns, which
    /// need one); losing sight of the target ends a followed sequence.
    TargetVisible,
    /// "At each iteration, the current positions of the objects are matched with the
    /// positions stored in the LTM" (§7.3.5); a followed sequence ends when the objects no
    /// longer match what it expects.
    #[default]
    EveryIteration,
}

/// What following a stored sequence executes (§7.3.5).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, clap::ValueEnum)]
pub enum Follow {
    /// The action stored with each entry (the one executed when the sequence was recorded).
    StoredActions,
    /// "The robot will try to follow the sequence of stored patterns" (§7.3.5): each entry's
    /// pattern drives the action its element holds now (the stored action when the pattern
    /// is no longer in the pattern vector or the entry has none).
    #[default]
    StoredPatterns,
}

/// One remembered iteration: the pattern that emerged (`None` during random search), the
/// objects that led to it and the action executed after it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MemoryEntry<A> {
    /// Pattern code (7.6), `None` when no pattern drove the action (random search).
    pub code: Option<u64>,
    /// The sensed objects.
    pub objects: Vec<SensedObject>,
    /// The action executed.
    pub action: A,
}

/// The tolerance of `valid`'s comparisons with the clearing threshold: sums of the decimal
/// steps (0.1, 0.15, 0.25) are not exact in binary floating point.
pub const VALID_TOLERANCE: f64 = 1e-9;

/// A successful sequence in the LTM with its reliability.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StoredSequence<A> {
    /// The entries, oldest first; the last one reached the target.
    pub entries: Vec<MemoryEntry<A>>,
    /// Reliability ("valid" of Fig. 7.9), in [0, 1].
    pub valid: f64,
}

/// How a matched sequence is followed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum ReplayMode {
    /// Execute the stored actions in order from the matched entry, whatever is sensed.
    OpenLoop,
    /// Each iteration, match the objects again against the next `track_window` entries of the
    /// followed sequence and execute the best one's action; when none differs by less than the
    /// threshold the expectation failed (Neisser's cycle, §7.3.5) and following stops, lowering
    /// `valid`.
    #[default]
    Tracking,
}

/// Constants of the memory block (§7.3.5). Defaults in each field's doc.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MemoryParams {
    /// The contextual layer is on (matching and replay). Recording and promotion happen either
    /// way, so a brain learned with it off can be tested with it on. Default true.
    pub enabled: bool,
    /// STM length: the last 20 emerged patterns (§7.3.5). Default 20.
    pub stm_len: usize,
    /// LTM capacity in sequences; when full a new sequence replaces the least valid (the oldest
    /// among equals). Default 32.
    pub ltm_capacity: usize,
    /// A match is taken when the best difference is below this (the chapter's 50 %). Default 0.5.
    pub match_threshold: f64,
    /// `valid` of a newly promoted sequence. Default 0.5.
    pub valid_init: f64,
    /// `valid` rises by this when following the sequence reaches a target. Default 0.1.
    pub valid_up: f64,
    /// `valid` falls by this when the sequence ends without a target. Default 0.15.
    pub valid_down: f64,
    /// … and by this when following it touches an obstacle (then following stops). Default 0.25.
    pub valid_down_collision: f64,
    /// Under this `valid` the sequence is cleared. Default 0.2.
    pub clear_threshold: f64,
    /// How a matched sequence is followed. Default [`ReplayMode::Tracking`].
    #[serde(default)]
    pub replay: ReplayMode,
    /// Entries ahead searched by [`ReplayMode::Tracking`]. Default 5.
    #[serde(default = "default_track_window")]
    pub track_window: usize,
    /// How object sets are compared. Default [`MatchMetric::MaxSeen`].
    #[serde(default)]
    pub metric: MatchMetric,
    /// When the memory is consulted ("At each iteration", §7.3.5). Default
    /// [`Consult::EveryIteration`].
    #[serde(default)]
    pub consult: Consult,
    /// What a followed sequence executes ("the robot will try to follow the sequence of stored
    /// patterns", §7.3.5). Default [`Follow::StoredPatterns`].
    #[serde(default)]
    pub follow: Follow,
}

fn default_track_window() -> usize {
    5
}

impl Default for MemoryParams {
    fn default() -> Self {
        Self {
            enabled: true,
            stm_len: 20,
            ltm_capacity: 32,
            match_threshold: 0.5,
            valid_init: 0.5,
            valid_up: 0.1,
            valid_down: 0.15,
            valid_down_collision: 0.25,
            clear_threshold: 0.2,
            replay: ReplayMode::Tracking,
            track_window: 5,
            metric: MatchMetric::MaxSeen,
            consult: Consult::EveryIteration,
            follow: Follow::StoredPatterns,
        }
    }
}

/// A sequence being followed: which LTM slot and the next entry to execute.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Replay {
    /// LTM slot.
    pub sequence: usize,
    /// Next entry to execute.
    pub next: usize,
}

/// Counters of what the memory did.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct MemoryStats {
    /// Sequences promoted to the LTM.
    pub promotions: u64,
    /// Replays started.
    pub replays: u64,
    /// Replays that reached a target.
    pub replay_successes: u64,
    /// Replays that ended without a target or touched an obstacle.
    pub replay_failures: u64,
    /// … of which: the target went out of sight.
    #[serde(default)]
    pub replay_target_lost: u64,
    /// … of which: touched an obstacle.
    #[serde(default)]
    pub replay_collisions: u64,
    /// Sequences cleared under the threshold.
    pub cleared: u64,
}

/// The memory block: STM, LTM, the sequence being followed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Memory<A> {
    /// Constants.
    pub params: MemoryParams,
    stm: VecDeque<MemoryEntry<A>>,
    ltm: Vec<StoredSequence<A>>,
    replay: Option<Replay>,
    /// Slots that failed in the current cycle and are not matched again until a target.
    #[serde(default)]
    tried: Vec<usize>,
    /// What happened so far.
    #[serde(default)]
    pub stats: MemoryStats,
}

impl<A: Clone> Memory<A> {
    /// An empty memory.
    pub fn new(params: MemoryParams) -> Self {
        Self {
            params,
            stm: VecDeque::new(),
            ltm: Vec::new(),
            replay: None,
            tried: Vec::new(),
            stats: MemoryStats::default(),
        }
    }

    /// The STM, oldest first.
    pub fn stm(&self) -> &VecDeque<MemoryEntry<A>> {
        &self.stm
    }

    /// The LTM.
    pub fn ltm(&self) -> &[StoredSequence<A>] {
        &self.ltm
    }

    /// The sequence being followed.
    pub fn replay(&self) -> Option<Replay> {
        self.replay
    }

    /// Record one iteration in the STM, dropping the oldest beyond `stm_len`.
    pub fn record(&mut self, entry: MemoryEntry<A>) {
        self.stm.push_back(entry);
        while self.stm.len() > self.params.stm_len.max(1) {
            self.stm.pop_front();
        }
    }

    /// The best match of `objects` in the LTM: (slot, entry, difference), skipping the slots
    /// that failed in this cycle.
    pub fn best_match(&self, objects: &[SensedObject]) -> Option<(usize, usize, f64)> {
        let mut best: Option<(usize, usize, f64)> = None;
        for (s, seq) in self.ltm.iter().enumerate() {
            if self.tried.contains(&s) {
                continue;
            }
            // The last entry is the one that reached the target: nothing follows it.
            let followable = seq.entries.len().saturating_sub(1);
            for (k, e) in seq.entries.iter().enumerate().take(followable) {
                let d = self.params.metric.difference(objects, &e.objects);
                if best.is_none_or(|b| d < b.2) {
                    best = Some((s, k, d));
                }
            }
        }
        best
    }

    /// The action to execute this iteration from memory, if the contextual layer is on and a
    /// stored sequence is followed (continued, or started because the best match of `objects`
    /// differs by less than the threshold): the stored entry followed (its pattern code and
    /// action). `None` lets the low-level layer act. The caller records the step it executes
    /// in the STM ([`Self::record`]), replayed or not, so that a sequence promoted after a
    /// partial replay has no hole.
    pub fn act(&mut self, objects: &[SensedObject]) -> Option<MemoryEntry<A>> {
        if !self.params.enabled {
            return None;
        }
        if self.replay.is_none() {
            if let Some((s, k, d)) = self.best_match(objects) {
                if d < self.params.match_threshold {
                    self.replay = Some(Replay {
                        sequence: s,
                        next: k,
                    });
                    self.stats.replays += 1;
                }
            }
        }
        let r = self.replay?;
        let seq = self.ltm.get(r.sequence)?;
        let next = match self.params.replay {
            ReplayMode::OpenLoop => Some(r.next),
            ReplayMode::Tracking => seq
                .entries
                .iter()
                .enumerate()
                .skip(r.next)
                .take(self.params.track_window.max(1))
                .map(|(k, e)| (k, self.params.metric.difference(objects, &e.objects)))
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .filter(|(_, d)| *d < self.params.match_threshold)
                .map(|(k, _)| k),
        };
        let Some(next) = next else {
            // The sensed objects no longer match what the sequence expects.
            self.replay_failed(self.params.valid_down);
            return None;
        };
        let r = Replay { next, ..r };
        match seq.entries.get(r.next) {
            Some(e) => {
                let e = e.clone();
                self.replay = Some(Replay {
                    next: r.next + 1,
                    ..r
                });
                Some(e)
            }
            None => {
                // Ran out of entries without reaching a target.
                self.replay_failed(self.params.valid_down);
                None
            }
        }
    }

    /// The situation the followed sequence is about has gone (e.g. the target is no longer
    /// visible): lower `valid` by `valid_down`, stop following.
    pub fn lost(&mut self) {
        if self.replay.is_some() {
            self.stats.replay_target_lost += 1;
            self.replay_failed(self.params.valid_down);
        }
    }

    /// Following the current sequence touched an obstacle: lower `valid`, stop following.
    pub fn collided(&mut self) {
        if self.replay.is_some() {
            self.stats.replay_collisions += 1;
            self.replay_failed(self.params.valid_down_collision);
        }
    }

    fn replay_failed(&mut self, by: f64) {
        if let Some(r) = self.replay.take() {
            self.stats.replay_failures += 1;
            self.tried.push(r.sequence);
            if let Some(seq) = self.ltm.get_mut(r.sequence) {
                seq.valid -= by;
                // Compare with a tolerance: 0.5 − 0.15 − 0.15 is 0.19999… in floating point,
                // which would clear after two failures where the constants say three.
                if seq.valid < self.params.clear_threshold - VALID_TOLERANCE {
                    self.ltm.remove(r.sequence);
                    self.stats.cleared += 1;
                    // Slot indices above the removed one shift down.
                    self.tried.retain(|&t| t != r.sequence);
                    for t in &mut self.tried {
                        if *t > r.sequence {
                            *t -= 1;
                        }
                    }
                }
            }
        }
    }

    /// A target was reached: a followed sequence gains `valid`; otherwise the STM is promoted
    /// to the LTM (replacing the least valid sequence when full). The STM is emptied.
    pub fn target_reached(&mut self) {
        if let Some(r) = self.replay.take() {
            self.stats.replay_successes += 1;
            if let Some(seq) = self.ltm.get_mut(r.sequence) {
                seq.valid = (seq.valid + self.params.valid_up).min(1.0);
            }
        } else if !self.stm.is_empty() {
            let seq = StoredSequence {
                entries: self.stm.iter().cloned().collect(),
                valid: self.params.valid_init,
            };
            self.stats.promotions += 1;
            if self.ltm.len() >= self.params.ltm_capacity.max(1) {
                // The least valid goes; among equals the oldest (the LTM is kept oldest first).
                if let Some((i, _)) = self
                    .ltm
                    .iter()
                    .enumerate()
                    .min_by(|a, b| a.1.valid.total_cmp(&b.1.valid))
                {
                    self.ltm.remove(i);
                }
            }
            self.ltm.push(seq);
        }
        self.stm.clear();
        self.tried.clear();
    }

    /// Forget the STM and any sequence being followed (a new episode); the LTM stays.
    pub fn reset_episode(&mut self) {
        self.stm.clear();
        self.replay = None;
        self.tried.clear();
    }
}

#[cfg(test)]
mod tests;
