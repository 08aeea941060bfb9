//! Pacing a live episode to `--speed` × real time.

use std::time::{Duration, Instant};

/// The longest sleep of the pacing at once, so that Ctrl-C is seen within this.
const PACE_SLICE: Duration = Duration::from_millis(50);

/// Paces an episode: simulated time never runs ahead of real time × speed. Sleeps in slices
/// so that Ctrl-C is seen at once.
#[derive(Debug)]
pub(crate) struct Pacer {
    speed: f64,
    /// The real time and the simulated time of the first paced tick.
    start: Option<(Instant, f64)>,
}

impl Pacer {
    pub(crate) fn new(speed: f64) -> Self {
        Self { speed, start: None }
    }

    /// Waits until simulated time `time_s` is due.
    pub(crate) fn pace(&mut self, time_s: f64) {
        let (t0, s0) = *self.start.get_or_insert((Instant::now(), time_s));
        let ahead_s = (time_s - s0) / self.speed;
        if !(ahead_s.is_finite() && ahead_s > 0.0) {
            return;
        }
        let due = t0 + Duration::from_secs_f64(ahead_s.min(1e9));
        loop {
            let now = Instant::now();
            if now >= due || crate::interrupt::interrupted() {
                return;
            }
            std::thread::sleep((due - now).min(PACE_SLICE));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_pacer_keeps_simulated_time_behind_real_time() {
        let mut pacer = Pacer::new(10.0);
        let start = Instant::now();
        for tick in 0..=10 {
            pacer.pace(tick as f64 * 0.1);
        }
        // 1 simulated second at 10× = 0.1 s.
        let took = start.elapsed();
        assert!(took >= Duration::from_millis(99), "{took:?}");
        assert!(took < Duration::from_secs(2), "{took:?}");
    }
}
