//! The per-tick trace: one flat JSON object per line (pandas `read_json(path, lines=True)`),
//! written by an [`EpisodeObserver`] (the observer for per-tick metrics).
//!
//! Each line is the state at the start of a tick — tick, `time_s`, pose, every distance sensor
//! as `<role>_raw_px`, `<role>_scaled`, `<role>_attribute`, the target sensors — then the command
//! the controller chose (`turn_rad`, `step_px`) and what the step did (`in_contact`,
//! `contact_starts`, `collisions_total` as the world counts collisions, `target_reached`, `x_after_px`, `y_after_px`), and the controller's telemetry scalars (for
//! `spark`: `rf`, `drf`, `pattern_code`, `new_pattern`, `a_q` and one modulation weight per
//! basic behaviour of its set; for `basic` and `random` their modulation's weights; for
//! `representation` its pattern, reward and memory state) with an `events` list when any.
//! The weights are `k_o`, `k_a`, `k_p` for the chapter's optomotor, avoidance and phonotaxis
//! and `k_<name>` for any other behaviour (`k_wander`, `k_anti_phonotaxis`;
//! [`BehaviourSet::series`](crate::behaviour::BehaviourSet::series)). `docs/trace.md` documents each field
//! (`tests/sim_arena.rs` checks that it names every one).

use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use serde_json::{Map, Value};

use super::episode::{EpisodeObserver, EpisodeSummary, TickRecord};
use crate::error::{Error, Result};
use crate::sim::World;

/// Writes the trace of an episode to a JSON Lines file, under a unique temporary name renamed
/// onto the final one at the episode's end ([`crate::output`]): a failed or killed run leaves
/// no cut trace under the final name.
pub struct TraceWriter {
    path: PathBuf,
    force: bool,
    out: Option<BufWriter<tempfile::NamedTempFile>>,
}

impl TraceWriter {
    /// Start a trace to `path`, replacing an existing file at the end (the command line checks
    /// `--force` first); an unwritable path is [`Error::Unwritable`].
    pub fn create(path: impl AsRef<Path>) -> Result<Self> {
        Self::create_with(path, true)
    }

    /// [`create`](Self::create); without `force` an existing file (also one that appeared
    /// during the episode) is kept and the episode's end fails with [`Error::AlreadyExists`].
    pub fn create_with(path: impl AsRef<Path>, force: bool) -> Result<Self> {
        let path = path.as_ref().to_path_buf();
        crate::output::check_file(&path, force)?;
        let file = crate::output::temp_file(&path)?;
        Ok(Self {
            path,
            force,
            out: Some(BufWriter::new(file)),
        })
    }

    /// One trace line as a JSON object.
    pub fn line(record: &TickRecord<'_>) -> Map<String, Value> {
        let o = record.observation;
        let mut m = Map::new();
        let f = |v: f32| Value::from(f64::from(v));
        m.insert("tick".into(), o.tick.into());
        m.insert("time_s".into(), o.time_s.into());
        m.insert("x_px".into(), f(o.pose.x_px));
        m.insert("y_px".into(), f(o.pose.y_px));
        m.insert("heading_rad".into(), f(o.pose.heading_rad));
        for d in &o.distance {
            let n = d.role.name();
            m.insert(format!("{n}_raw_px"), f(d.raw_px));
            m.insert(format!("{n}_scaled"), f(d.scaled));
            m.insert(
                format!("{n}_attribute"),
                d.attribute.map_or(Value::Null, Value::from),
            );
        }
        m.insert(
            "target_number".into(),
            o.target_number.map_or(Value::Null, Value::from),
        );
        if let Some(p) = o.target_phase {
            m.insert("phase_rad".into(), f(p.angle_rad));
            m.insert("phase_scaled".into(), f(p.scaled));
        }
        if let Some(t) = o.target_range {
            m.insert("target_visible".into(), t.visible.into());
            m.insert("target_distance_px".into(), f(t.distance_px));
            m.insert("target_distance_scaled".into(), f(t.distance_scaled));
            m.insert("target_orientation_rad".into(), f(t.orientation.angle_rad));
            m.insert("target_orientation_scaled".into(), f(t.orientation.scaled));
        }
        m.insert("turn_rad".into(), f(record.command.turn_rad));
        m.insert("step_px".into(), f(record.command.step_px));
        m.insert("in_contact".into(), record.outcome.in_contact.into());
        m.insert(
            "contact_starts".into(),
            record.outcome.collisions_started.into(),
        );
        m.insert("collisions_total".into(), record.collisions_total.into());
        m.insert(
            "target_reached".into(),
            record
                .outcome
                .target_reached
                .map_or(Value::Null, Value::from),
        );
        m.insert("x_after_px".into(), f(record.outcome.pose.x_px));
        m.insert("y_after_px".into(), f(record.outcome.pose.y_px));
        // What the controller perceived and decided (its telemetry: pattern code, RF, DRF,
        // the modulation, the memory's state, …), the same scalars the recording plots.
        let mut t = super::Telemetry::default();
        record.controller.telemetry(&mut t);
        for (name, v) in t.scalars {
            m.entry(name.to_string()).or_insert_with(|| {
                serde_json::Number::from_f64(v).map_or(Value::Null, Value::Number)
            });
        }
        if !t.events.is_empty() {
            m.insert(
                "events".into(),
                t.events
                    .into_iter()
                    .map(|(kind, msg)| Value::from(format!("{}: {msg}", kind.as_str())))
                    .collect(),
            );
        }
        m
    }

    fn io(&self, e: impl std::fmt::Display) -> Error {
        crate::output::write_failed(&self.path, e)
    }
}

impl EpisodeObserver for TraceWriter {
    fn on_tick(&mut self, _world: &World, record: &TickRecord<'_>) -> Result<()> {
        let line = Self::line(record);
        let Some(out) = self.out.as_mut() else {
            return Err(self.io("the trace is already closed"));
        };
        let written = serde_json::to_writer(&mut *out, &line)
            .map_err(std::io::Error::from)
            .and_then(|()| out.write_all(b"\n"));
        written.map_err(|e| self.io(e))
    }

    fn on_episode_end(&mut self, _world: &World, _summary: &EpisodeSummary) -> Result<()> {
        let Some(out) = self.out.take() else {
            return Ok(());
        };
        let file = out.into_inner().map_err(|e| self.io(e.into_error()))?;
        file.as_file().sync_data().map_err(|e| self.io(e))?;
        crate::output::persist(file.into_temp_path(), &self.path, self.force)
    }
}
