//! The crate's error type: every failure a user can cause is a typed error, never a panic.
//!
//! [`Error::exit_code`] tells `main` how to exit: 2 for bad input (parameters, files, arenas,
//! an output path that cannot be written), 1 for a failure while working (an I/O error, a full
//! disk, a regression found); the codes are the constants in [`exit`], and
//! [`EXIT_CODES_HELP`] is their table for `--help`.

use std::path::PathBuf;

/// The process exit codes, as plain numbers: what `main` ends with and [`EXIT_CODES_HELP`]
/// lists.
pub mod exit {
    /// The work is done.
    pub const SUCCESS: i32 = 0;
    /// A failure while working (an I/O error, a full disk, a regression found).
    pub const FAILURE: i32 = 1;
    /// Bad input (a parameter, a file, an arena, an output path that cannot be written).
    pub const BAD_INPUT: i32 = 2;
    /// A command stopped by a signal ends with this plus the signal's number.
    pub const SIGNAL_BASE: i32 = 128;
    /// Stopped by SIGINT (Ctrl-C): 128 + 2.
    pub const SIGINT: i32 = SIGNAL_BASE + 2;
    /// Stopped by SIGTERM: 128 + 15.
    pub const SIGTERM: i32 = SIGNAL_BASE + 15;
}

/// A failure of any spark-rover operation.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A parameter is out of its domain (NaN, infinite, zero where positive is required, …).
    #[error("invalid parameter: {0}")]
    InvalidParam(String),
    /// An output path cannot be written (checked before any work: a missing or read-only
    /// folder, a directory, a figure name that is not `.png` / `.svg`): bad input.
    #[error("cannot write {path}: {reason}")]
    Unwritable { path: PathBuf, reason: String },
    /// Writing an output failed after its path was checked (a full disk, an I/O error): a
    /// failure while working. Nothing is left under the final name.
    #[error("writing {path} failed: {reason}")]
    WriteFailed { path: PathBuf, reason: String },
    /// Standard output cannot be written (`> /dev/full`, a closed terminal).
    #[error("cannot write to standard output: {0}")]
    Stdout(String),
    /// An output file exists and `--force` was not given.
    #[error("{path} already exists (use --force to overwrite)")]
    AlreadyExists { path: PathBuf },
    /// A file that should be an MCAP recording is not a complete, readable one.
    #[error("bad recording {path}: {reason}")]
    BadRecording { path: PathBuf, reason: String },
    /// Writing a recording failed after its path was checked.
    #[error("recording failed: {0}")]
    Record(String),
    /// An input file cannot be read.
    #[error("cannot read {path}: {source}")]
    Unreadable {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The `--live` address does not parse, does not resolve or cannot be bound (in use, not
    /// local, no permission).
    #[error("cannot serve --live on {addr}: {reason}")]
    LiveAddress { addr: String, reason: String },
    /// An arena file that does not parse or makes no sense.
    #[error(transparent)]
    Arena(#[from] crate::sim::ArenaError),
    /// Drawing a figure failed after its path was checked.
    #[error("plotting failed: {0}")]
    Plot(String),
    /// SIGINT or SIGTERM stopped the work; `main` exits 130 or 143, after the signal that
    /// arrived (this error's own code is SIGINT's).
    #[error("interrupted: {0}")]
    Interrupted(String),
    /// The SIGINT / SIGTERM handlers could not be installed (before any work).
    #[error("cannot install the SIGINT/SIGTERM handlers: {0}")]
    SignalHandlers(String),
    /// A regression suite (or its golden file) that cannot be read, does not parse or makes
    /// no sense: the file, the field (`controllers[1].brain`) and why.
    #[error("{file}: {field}: {reason}")]
    Suite {
        file: PathBuf,
        field: String,
        reason: String,
    },
    /// A regression check found counts that differ from the golden file's.
    #[error("regression: {0}")]
    Regression(String),
    /// An I/O failure while working.
    #[error("I/O error: {0}")]
    Io(#[from] std::io::Error),
}

impl Error {
    /// The process exit code for this error: [`exit::BAD_INPUT`] for bad input,
    /// [`exit::FAILURE`] for a failure while working, [`exit::SIGINT`] for an interruption
    /// (`main` takes the code of the signal that arrived first, 143 for SIGTERM).
    pub fn exit_code(&self) -> i32 {
        match self {
            Error::InvalidParam(_)
            | Error::Unwritable { .. }
            | Error::AlreadyExists { .. }
            | Error::BadRecording { .. }
            | Error::Unreadable { .. }
            | Error::LiveAddress { .. }
            | Error::Arena(_)
            | Error::Suite { .. } => exit::BAD_INPUT,
            Error::Plot(_)
            | Error::Record(_)
            | Error::Regression(_)
            | Error::Io(_)
            | Error::WriteFailed { .. }
            | Error::Stdout(_)
            | Error::SignalHandlers(_) => exit::FAILURE,
            Error::Interrupted(_) => exit::SIGINT,
        }
    }
}

/// The exit codes, for the `--help` texts (`concat!`-able; [`EXIT_CODES_HELP`] as a constant).
macro_rules! exit_codes_help {
    () => {
        "\
Exit codes:
  0    success
  1    failure while working: an I/O error, a full disk, standard output not writable,
       a regression check that found other counts
  2    bad input: an invalid parameter, arena, brain, suite, golden file or recording, an
       input that is not a regular file or is too large, an output that exists (without
       --force) or whose folder is missing or read-only
  130  stopped by SIGINT (Ctrl-C); 143 stopped by SIGTERM"
    };
}
pub(crate) use exit_codes_help;

/// The exit-code table of the `--help` texts (the `exit_codes_help!` macro) as a constant.
pub const EXIT_CODES_HELP: &str = exit_codes_help!();

/// A shorthand for results of spark-rover operations.
pub type Result<T, E = Error> = std::result::Result<T, E>;
