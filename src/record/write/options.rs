//! [`RecordOptions`]: what a recording republishes and how often, and how it is written.

/// How often the recorder republishes what does not change every tick.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordOptions {
    /// Period of the `/arena` and `/rover` republication, seconds of simulated time, so that a
    /// backward seek in Foxglove still finds them. Default 5 s.
    pub arena_every_s: f64,
    /// Longest period of the `/rover/trajectory` publication, ticks. The path is first
    /// published on the first recorded tick where it has two points (a line to draw), then on
    /// the first recorded tick at least 1, 2, 4, … ticks after the last publication, the gap
    /// doubling up to this many. Default 100 (10 s at 0.1 s a tick): the whole path is
    /// republished each time, so that a backward seek still shows it.
    pub trajectory_every_ticks: u64,
    /// A trajectory point is kept when the rover moved at least this far from the last kept
    /// one, pixels. Default 2 px.
    pub trajectory_step_px: f64,
    /// At most this many trajectory points are kept; beyond it every other point is dropped.
    /// Default 500.
    pub trajectory_max_points: usize,
    /// Each pattern cell is drawn as `pattern_scale` × `pattern_scale` image pixels. Default 4.
    pub pattern_scale: usize,
    /// Record the per-tick topics on every `every_ticks`-th call to [`McapRecorder::record`](crate::record::McapRecorder::record)
    /// only (the first call included); the other calls still write their events and target
    /// changes, so counts stay right. Default 1 (full rate).
    pub every_ticks: u64,
    /// Build, encode, compress and write the messages on a writer thread of the recording's
    /// own, so that [`McapRecorder::record`](crate::record::McapRecorder::record) only hands the tick off. Default true; false runs
    /// all of it inside `record` (same bytes; for measuring the writer's work alone).
    pub writer_thread: bool,
    /// Compress the chunks with zstd (level 1). Default true; false writes them uncompressed,
    /// about 5 times the bytes: `benches/episode.rs` measures with it what the writer costs
    /// without any compression (44 % fewer instructions, but only 10–25 % less CPU time here).
    pub compressed: bool,
    /// The name of a controller without a Turing pattern: the first tick then puts on
    /// `/perception/pattern` one image saying so ("NAME has no Turing pattern"), so that the
    /// pattern panel does not wait for images for ever. Default `None`; the episode observer
    /// sets it for `basic`, `random` and `random-motor`.
    pub pattern_note: Option<String>,
    /// The basic behaviours of the controller's modulation, if any. A set other than the
    /// chapter's three makes `/controller/scalars`'s schema also declare each behaviour's
    /// weight series (`k_<name>`, [`BehaviourSet::series`](crate::behaviour::BehaviourSet::series)),
    /// so a viewer offers it, and the metadata name the set (`param.behaviours`); the
    /// chapter's set and `None` (the default) add nothing to the `k_o`, `k_a`, `k_p` the
    /// schema always declares.
    pub behaviours: Option<crate::behaviour::BehaviourSet>,
}

impl Default for RecordOptions {
    fn default() -> Self {
        Self {
            arena_every_s: 5.0,
            trajectory_every_ticks: 100,
            trajectory_step_px: 2.0,
            trajectory_max_points: 500,
            pattern_scale: 4,
            every_ticks: 1,
            writer_thread: true,
            compressed: true,
            pattern_note: None,
            behaviours: None,
        }
    }
}
