//! Starting the writeback of a recording's file as it grows ([`start_writeback`]), so that
//! its final sync finds little left to write.

use std::fs::File;

/// Starts writing the file's dirty pages from byte `from` to its current end to disk without
/// waiting for it, so the `sync_all` in [`McapRecorder::finish`](crate::record::McapRecorder::finish) finds little left to write
/// (without it, a recording's whole file is still in the page cache at the end, and the episode
/// waits for all of it there). Returns the end, where the next call starts: each call covers
/// only what was written since the last, because a whole-file range makes the kernel walk all
/// the file's pages every time (kernel time growing with the recording's length).
#[cfg(target_os = "linux")]
pub(super) fn start_writeback(file: &File, from: u64) -> u64 {
    use std::os::fd::AsRawFd;
    let Ok(end) = file.metadata().map(|m| m.len()) else {
        return from;
    };
    if end > from {
        // SAFETY: a valid open descriptor; SYNC_FILE_RANGE_WRITE only starts the writeback
        // of the given range. A failure here is harmless: the final sync writes everything.
        unsafe {
            libc::sync_file_range(
                file.as_raw_fd(),
                from as libc::off64_t,
                (end - from) as libc::off64_t,
                libc::SYNC_FILE_RANGE_WRITE,
            );
        }
    }
    end
}

#[cfg(not(target_os = "linux"))]
pub(super) fn start_writeback(_file: &File, from: u64) -> u64 {
    from
}
