//! The crate's error type: every failure a user can cause is a typed error, never a panic.
//!
//! [`Error::exit_code`] tells `main` how to exit: 2 for bad input (parameters, files, arenas,
//! an output path that cannot be written), 1 for a failure while working (an I/O error, a full
//! disk, a regression found); [`EXIT_CODES_HELP`] is that table for `--help`.

use std::path::PathBuf;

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
    /// SIGINT or SIGTERM stopped the work ([`crate::interrupt`]); `main` exits 130 or 143.
    #[error("interrupted: {0}")]
    Interrupted(String),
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
    /// The process exit code for this error: 2 for bad input, 1 for a failure while working.
    pub fn exit_code(&self) -> i32 {
        match self {
            Error::InvalidParam(_)
            | Error::Unwritable { .. }
            | Error::AlreadyExists { .. }
            | Error::BadRecording { .. }
            | Error::Unreadable { .. }
            | Error::LiveAddress { .. }
            | Error::Arena(_)
            | Error::Suite { .. } => 2,
            Error::Plot(_)
            | Error::Record(_)
            | Error::Regression(_)
            | Error::Io(_)
            | Error::WriteFailed { .. }
            | Error::Stdout(_) => 1,
            Error::Interrupted(_) => crate::interrupt::exit_code().unwrap_or(130),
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

/// [`exit_codes_help!`] as a constant.
pub const EXIT_CODES_HELP: &str = exit_codes_help!();

/// A shorthand for results of spark-rover operations.
pub type Result<T, E = Error> = std::result::Result<T, E>;
