//! Ctrl-C handling for episode loops: the first Ctrl-C sets a flag that the loop polls with
//! [`interrupted`] so it can stop and still close its recording; a second one exits at once
//! (code 130), which leaves at most a temporary `.partial` file, never a truncated final file.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Once;

use crate::error::{Error, Result};

static INTERRUPTED: AtomicBool = AtomicBool::new(false);
static INSTALL: Once = Once::new();

/// Installs the Ctrl-C handler once per process; later calls do nothing.
///
/// Fails with [`Error::Record`] if the handler could not be installed (for example because
/// another Ctrl-C handler was installed in this process: install only this one); a caller may
/// treat that as a warning, since the episode can still run, only without an early stop.
pub fn install_interrupt_handler() -> Result<()> {
    let mut result = Ok(());
    INSTALL.call_once(|| {
        if let Err(e) = ctrlc::set_handler(|| {
            if INTERRUPTED.swap(true, Ordering::SeqCst) {
                eprintln!("spark-rover: interrupted twice, exiting without closing files");
                std::process::exit(130);
            }
            eprintln!("spark-rover: interrupted, finishing the episode (Ctrl-C again to abort)");
        }) {
            result = Err(Error::Record(format!(
                "cannot install the Ctrl-C handler: {e}"
            )));
        }
    });
    result
}

/// Whether Ctrl-C was pressed since the start (or the last [`reset_interrupted`]).
pub fn interrupted() -> bool {
    INTERRUPTED.load(Ordering::SeqCst)
}

/// Clears the flag, for example between the episodes of an experiment.
pub fn reset_interrupted() {
    INTERRUPTED.store(false, Ordering::SeqCst);
}
