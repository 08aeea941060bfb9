//! SIGINT (Ctrl-C) and SIGTERM (what Slurm and Kubernetes send) for every long command: the
//! first signal sets a flag that the tick loops (episodes, experiments) poll with
//! [`interrupted`], so the current episode or experiment stops at its next tick and every open
//! file is closed valid and marked interrupted; the command then exits 130 (SIGINT) or 143
//! (SIGTERM), see [`exit_code`]. A second signal exits at once with that code, which leaves at
//! most a temporary `.partial` file, never a cut file under a final name.
//!
//! A neutral module (not `record`'s): the control and experiment layers poll it too.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, OnceLock};

use crate::error::{exit, Error, Result};

struct Flags {
    interrupted: Arc<AtomicBool>,
    signal: Arc<AtomicUsize>,
    told: AtomicBool,
}

static FLAGS: OnceLock<Flags> = OnceLock::new();
static INSTALLED: OnceLock<std::result::Result<(), String>> = OnceLock::new();

fn flags() -> &'static Flags {
    FLAGS.get_or_init(|| Flags {
        interrupted: Arc::new(AtomicBool::new(false)),
        signal: Arc::new(AtomicUsize::new(0)),
        told: AtomicBool::new(false),
    })
}

fn register() -> std::io::Result<()> {
    use signal_hook::consts::{SIGINT, SIGTERM};
    use signal_hook::flag;
    let f = flags();
    for sig in [SIGINT, SIGTERM] {
        // Registered first, so it sees the flag as it was before this signal: a second
        // signal exits at once with 128 + its number.
        flag::register_conditional_shutdown(sig, exit::SIGNAL_BASE + sig, f.interrupted.clone())?;
        flag::register_usize(sig, f.signal.clone(), sig as usize)?;
        flag::register(sig, f.interrupted.clone())?;
    }
    Ok(())
}

/// Installs the SIGINT and SIGTERM handlers once per process; later calls do nothing.
///
/// Fails with [`Error::SignalHandlers`] if they could not be installed.
pub fn install() -> Result<()> {
    INSTALLED
        .get_or_init(|| register().map_err(|e| e.to_string()))
        .clone()
        .map_err(Error::SignalHandlers)
}

/// Whether SIGINT or SIGTERM arrived since the start (or the last [`reset`]). The first call
/// that sees it says so on stderr.
pub fn interrupted() -> bool {
    let f = flags();
    let yes = f.interrupted.load(Ordering::SeqCst);
    if yes && !f.told.swap(true, Ordering::SeqCst) {
        eprintln!(
            "spark-rover: {}, stopping at the next tick and closing the files (again to abort)",
            signal_name(f.signal.load(Ordering::SeqCst))
        );
    }
    yes
}

fn signal_name(sig: usize) -> &'static str {
    match sig as i32 {
        signal_hook::consts::SIGTERM => "SIGTERM",
        _ => "interrupted (SIGINT)",
    }
}

/// The exit code a command stopped by a signal ends with: 128 + the signal's number
/// ([`exit::SIGINT`], [`exit::SIGTERM`]); `None` without a signal.
pub fn exit_code() -> Option<i32> {
    let f = flags();
    if !f.interrupted.load(Ordering::SeqCst) {
        return None;
    }
    match f.signal.load(Ordering::SeqCst) {
        0 => Some(exit::SIGINT),
        sig => Some(exit::SIGNAL_BASE + sig as i32),
    }
}

/// Clears the flag (tests, or a caller that handled the interruption).
pub fn reset() {
    let f = flags();
    f.interrupted.store(false, Ordering::SeqCst);
    f.signal.store(0, Ordering::SeqCst);
    f.told.store(false, Ordering::SeqCst);
}
