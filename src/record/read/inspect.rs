//! The entry points: a recording read whole and inspected, or recovered.

use std::path::Path;

use super::framing::{bad, MAGIC};
use super::report::InspectReport;
use super::scan::Scan;
use crate::error::{Error, Result};

/// The largest recording `inspect` reads (it reads the file whole): 16 GiB.
pub const MAX_RECORDING_BYTES: u64 = 16 << 30;

pub(super) fn read(path: &Path) -> Result<Vec<u8>> {
    // A regular file of bounded size: a FIFO or /dev/zero is refused, never read.
    crate::input::read_bytes(path, MAX_RECORDING_BYTES).map_err(|source| Error::Unreadable {
        path: path.to_path_buf(),
        source,
    })
}

/// Reads and checks a whole recording. A missing file is [`Error::Unreadable`]; a file that is
/// not a sound MCAP (bad magic, truncated, a CRC mismatch, a length that does not fit, an
/// undecodable event) is [`Error::BadRecording`].
pub fn inspect(path: impl AsRef<Path>) -> Result<InspectReport> {
    let path = path.as_ref();
    inspect_bytes(path, &read(path)?)
}

/// [`inspect`] on bytes already in memory; `path` is only used in the report and errors.
pub fn inspect_bytes(path: &Path, data: &[u8]) -> Result<InspectReport> {
    if !data.starts_with(MAGIC) {
        return Err(bad(path, "not an MCAP file (no MCAP magic at its start)"));
    }
    if data.len() < 2 * MAGIC.len() || !data.ends_with(MAGIC) {
        return Err(bad(
            path,
            "truncated: the file ends before the recording was closed (killed, or the disk \
             full); `spark-rover inspect --recover` reads the messages it holds",
        ));
    }
    Scan::new(path, data, true).run()
}

/// Reads what a truncated or damaged recording (a killed run's `.partial`, a full disk, a
/// flipped byte) holds: every record up to the first one cut off, without the summary the file
/// may lack; a chunk that fails its CRC or does not decode is skipped and listed in
/// [`InspectReport::skipped_chunks`], and whatever else is damaged is noted in
/// [`InspectReport::recovered`].
pub fn recover(path: impl AsRef<Path>) -> Result<InspectReport> {
    let path = path.as_ref();
    recover_bytes(path, &read(path)?)
}

/// [`recover`] on bytes already in memory; `path` is only used in the report and errors.
pub fn recover_bytes(path: &Path, data: &[u8]) -> Result<InspectReport> {
    if !data.starts_with(MAGIC) {
        return Err(bad(path, "not an MCAP file (no MCAP magic at its start)"));
    }
    Scan::new(path, data, false).run()
}
