//! One progress style for every long command (`experiment spark|representation`, `reproduce`):
//! on a terminal a bar with the elapsed time and an ETA on stderr; on a pipe (Slurm, CI, a log
//! file) a plain line on stderr when a stage starts and at least every
//! [`PLAIN_EVERY`], with the same numbers the bar shows.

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
    start: Instant,
    done: AtomicBool,
    wake: (Mutex<()>, Condvar),
}

impl Shared {
    /// The plain line: `[  12.3 s] 40/1000 cycles (4 %), eta 3m, 2 seed(s)` or, for stages,
    /// `[  12.3 s] 5/7 Table 7.2`.
    fn line(&self) -> String {
        let t = self.start.elapsed().as_secs_f64();
        if self.staged {
            return format!("[{t:>7.1} s] {} {}", self.bar.prefix(), self.bar.message());
        }
        let (pos, len) = (self.bar.position(), self.bar.length().unwrap_or(0));
        let pct = (100 * pos).checked_div(len).unwrap_or(0);
        let eta = if pos > 0 && pos < len {
            format!(", eta {}", indicatif::HumanDuration(self.bar.eta()))
        } else {
            String::new()
        };
        let msg = self.bar.message();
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

    /// Progress over `len` stages, each named by [`Self::stage`].
    pub fn staged(len: u64) -> Self {
        Self::new(
            len,
            "stages",
            true,
            "{spinner} [{elapsed_precise}] {bar:30} {prefix} {msg} (eta {eta})",
        )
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

    /// Stage `k` of this progress's stages starts (1-based), named `name`.
    pub fn stage(&self, k: u64, name: &str) {
        let s = &self.shared;
        s.bar
            .set_prefix(format!("{k}/{}", s.bar.length().unwrap_or(0)));
        s.bar.set_message(name.to_string());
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

    /// `n` more units (or stages) done.
    pub fn inc(&self, n: u64) {
        self.shared.bar.inc(n);
    }

    /// The work is over: the bar is cleared; a piped progress says `done`.
    pub fn finish(mut self) {
        self.stop();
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
