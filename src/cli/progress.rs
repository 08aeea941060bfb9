//! One progress style for every long command (`experiment spark|representation`, `reproduce`):
//! on a terminal a bar with the elapsed time and an ETA on stderr; on a pipe (Slurm, CI, a log
//! file) a plain line on stderr when the work or a stage starts, at least every
//! [`PLAIN_EVERY`] and when a stage ends, with the same numbers the bar shows. A staged
//! progress (`reproduce`'s sections) counts each stage's own units: its bar, share and ETA
//! are the stage's.

use std::io::IsTerminal;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Condvar, Mutex};
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// How often a piped progress prints a line when nothing else did.
pub const PLAIN_EVERY: Duration = Duration::from_secs(10);

struct Shared {
    bar: ProgressBar,
    unit: &'static str,
    staged: bool,
    /// A staged progress's current stage (0 before the first) and its number of stages.
    stage: Mutex<(u64, u64)>,
    start: Instant,
    done: AtomicBool,
    wake: (Mutex<()>, Condvar),
}

impl Shared {
    /// The plain line: `[  12.3 s] 40/1000 cycles (4 %), eta 3m, 2 seed(s)` or, for a stage
    /// (its number and name the bar's prefix, its unit the bar's message),
    /// `[  12.3 s] 5/8 Table 7.2: 40/1000 cycles (4 %), eta 3m`.
    fn line(&self) -> String {
        let t = self.start.elapsed().as_secs_f64();
        let (pos, len) = (self.bar.position(), self.bar.length().unwrap_or(0));
        let pct = (100 * pos).checked_div(len).unwrap_or(0);
        let eta = if pos > 0 && pos < len {
            format!(", eta {}", indicatif::HumanDuration(self.bar.eta()))
        } else {
            String::new()
        };
        let msg = self.bar.message();
        if self.staged {
            return format!(
                "[{t:>7.1} s] {}: {pos}/{len} {msg} ({pct} %){eta}",
                self.bar.prefix()
            );
        }
        let msg = if msg.is_empty() {
            msg
        } else {
            format!(", {msg}")
        };
        format!("[{t:>7.1} s] {pos}/{len} {} ({pct} %){eta}{msg}", self.unit)
    }
}

/// A progress display on stderr (see the module's text). Stops its ticker when dropped.
pub struct Progress {
    shared: Arc<Shared>,
    plain: bool,
    ticker: Option<std::thread::JoinHandle<()>>,
}

impl Progress {
    /// Progress over `len` units of work (`unit`: "cycles", "targets"), a bar on a terminal.
    pub fn counted(len: u64, unit: &'static str) -> Self {
        Self::new(
            len,
            unit,
            false,
            "{spinner} [{elapsed_precise}] {bar:30} {pos}/{len} {prefix}(eta {eta}) {msg}",
        )
    }

    /// Progress over `stages` stages, each started by [`Self::stage`] with its own units.
    pub fn staged(stages: u64) -> Self {
        let p = Self::new(
            0,
            "stages",
            true,
            "{spinner} [{elapsed_precise}] {prefix} {bar:30} {pos}/{len} {msg} (eta {eta})",
        );
        *p.stages() = (0, stages);
        p
    }

    /// The staged progress's (current stage, stages).
    fn stages(&self) -> std::sync::MutexGuard<'_, (u64, u64)> {
        match self.shared.stage.lock() {
            Ok(g) => g,
            Err(e) => e.into_inner(),
        }
    }

    fn new(len: u64, unit: &'static str, staged: bool, template: &str) -> Self {
        let plain = !std::io::stderr().is_terminal();
        let bar = ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::hidden());
        if !plain {
            bar.set_draw_target(ProgressDrawTarget::stderr());
            if let Ok(style) = ProgressStyle::with_template(template) {
                bar.set_style(style.progress_chars("=> "));
            }
            if !staged {
                bar.set_prefix(format!("{unit} "));
            }
            bar.enable_steady_tick(Duration::from_millis(200));
        }
        let shared = Arc::new(Shared {
            bar,
            unit,
            staged,
            stage: Mutex::new((0, 0)),
            start: Instant::now(),
            done: AtomicBool::new(false),
            wake: (Mutex::new(()), Condvar::new()),
        });
        let ticker = plain.then(|| {
            let s = shared.clone();
            std::thread::spawn(move || {
                let (lock, cvar) = &s.wake;
                let Ok(mut guard) = lock.lock() else { return };
                // `done` is set under the lock, so it cannot be missed between the check
                // and the wait.
                while !s.done.load(Ordering::SeqCst) {
                    match cvar.wait_timeout(guard, PLAIN_EVERY) {
                        Ok((g, _)) => guard = g,
                        Err(_) => return,
                    }
                    if !s.done.load(Ordering::SeqCst) {
                        eprintln!("{}", s.line());
                    }
                }
            })
        });
        Self {
            shared,
            plain,
            ticker,
        }
    }

    /// Stage `k` of this progress's stages starts (1-based), named `name`, with `units` units
    /// of work named `unit` ("cycles", "trials") that [`Self::inc`] counts. A piped progress
    /// prints the previous stage's last line (its units done) and this stage's first.
    pub fn stage(&self, k: u64, name: &str, units: u64, unit: &'static str) {
        let s = &self.shared;
        let stages = {
            let mut g = self.stages();
            if self.plain && g.0 > 0 {
                eprintln!("{}", s.line());
            }
            g.0 = k;
            g.1
        };
        // The counts first, the name last: a frame drawn between the calls never shows the
        // old stage's count against the new stage's length.
        s.bar.set_position(0);
        s.bar.set_length(units);
        s.bar.reset_eta();
        s.bar.set_message(unit);
        s.bar.set_prefix(format!("{k}/{stages} {name}"));
        if self.plain {
            eprintln!("{}", s.line());
        }
    }

    /// A message beside the counts (the seeds being run, …); a piped progress prints its
    /// line at once.
    pub fn set_message(&self, msg: impl Into<String>) {
        self.shared.bar.set_message(msg.into());
        if self.plain {
            eprintln!("{}", self.shared.line());
        }
    }

    /// `n` more units (of the work, or of the current stage) done.
    pub fn inc(&self, n: u64) {
        self.shared.bar.inc(n);
    }

    /// The work is over: the bar is cleared; a piped progress says `done`.
    pub fn finish(mut self) {
        self.stop();
        // The last stage's last line, before clearing the bar (which may fill it).
        if self.plain && self.shared.staged && self.stages().0 > 0 {
            eprintln!("{}", self.shared.line());
        }
        self.shared.bar.finish_and_clear();
        if self.plain {
            eprintln!(
                "[{:>7.1} s] done",
                self.shared.start.elapsed().as_secs_f64()
            );
        }
    }

    fn stop(&mut self) {
        if let Ok(_guard) = self.shared.wake.0.lock() {
            self.shared.done.store(true, Ordering::SeqCst);
        }
        self.shared.wake.1.notify_all();
        if let Some(t) = self.ticker.take() {
            let _ = t.join();
        }
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        self.stop();
        self.shared.bar.finish_and_clear();
    }
}
