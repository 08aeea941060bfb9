//! The `/events` messages: one `foxglove.Log` per event of a tick ([`event_log`]), and for a
//! live stream not paced to real time, the count of the events of the ticks it skipped
//! ([`SkippedEvents`]).
//!
//! Such a stream sends a frame at most every few tens of milliseconds of real time, while an
//! experiment steps thousands of ticks a second and each tick may log a collision: sent one
//! by one, the events alone were about 4,000 messages a second (14,175 in the 3.5 s of one
//! seed of `experiment spark --seeds 4 --live`), which floods a viewer's Log panel and its
//! message queue. The file keeps every event; the live clients get the events of the ticks
//! they are sent and, on those ticks, one line per kind counting the ones in between.

use foxglove::messages::{log, Log};

use super::scene;
use crate::record::schema::EventKind;

/// Every kind, in the order of the summary lines.
const KINDS: [EventKind; 6] = [
    EventKind::TargetReached,
    EventKind::Collision,
    EventKind::NewPattern,
    EventKind::LtmPromotion,
    EventKind::LtmReplay,
    EventKind::Info,
];

/// The log level of an event of `kind`: a collision is a warning, the rest information.
fn level(kind: EventKind) -> log::Level {
    match kind {
        EventKind::Collision => log::Level::Warning,
        _ => log::Level::Info,
    }
}

/// The `foxglove.Log` of an event of `kind` saying `message`, at `ns`.
pub(super) fn event_log(kind: EventKind, message: &str, ns: u64) -> Log {
    Log {
        timestamp: Some(scene::timestamp(ns)),
        level: level(kind) as i32,
        message: message.to_string(),
        name: kind.as_str().to_string(),
        file: String::new(),
        line: 0,
    }
}

/// The events of the ticks a live stream skipped, counted per kind since its last frame.
#[derive(Debug, Default)]
pub(super) struct SkippedEvents {
    counts: [u64; KINDS.len()],
}

impl SkippedEvents {
    /// Count an event of `kind` that the live clients were not sent.
    pub(super) fn add(&mut self, kind: EventKind) {
        if let Some(i) = KINDS.iter().position(|k| *k == kind) {
            self.counts[i] += 1;
        }
    }

    /// The summary lines of the counted events, one per kind with any, named by the kind as
    /// its events are (a Log panel shows `[collision]: +312 on skipped ticks`: short, so that
    /// it stays on one line), at `ns`; the counts start again from zero.
    pub(super) fn take(&mut self, ns: u64) -> Vec<Log> {
        let lines = KINDS
            .iter()
            .zip(self.counts)
            .filter(|(_, n)| *n > 0)
            .map(|(&kind, n)| event_log(kind, &format!("+{n} on skipped ticks"), ns))
            .collect();
        self.counts = [0; KINDS.len()];
        lines
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn skipped_events_are_one_line_per_kind_and_start_again_from_zero() {
        let mut s = SkippedEvents::default();
        assert!(s.take(1).is_empty());
        for _ in 0..312 {
            s.add(EventKind::Collision);
        }
        s.add(EventKind::TargetReached);
        let lines = s.take(7);
        assert_eq!(lines.len(), 2);
        assert_eq!(lines[0].name, "target_reached");
        assert_eq!(lines[0].message, "+1 on skipped ticks");
        assert_eq!(lines[1].name, "collision");
        assert_eq!(lines[1].level, log::Level::Warning as i32);
        assert_eq!(lines[1].message, "+312 on skipped ticks");
        assert!(s.take(8).is_empty());
    }
}
