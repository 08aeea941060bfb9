//! The output errors and the paths they name: the folder a file goes into and the canonical
//! path outputs are compared by.

use std::path::{Path, PathBuf};

use crate::error::Error;

pub(super) fn unwritable(path: &Path, reason: impl std::fmt::Display) -> Error {
    Error::Unwritable {
        path: path.to_path_buf(),
        reason: reason.to_string(),
    }
}

/// A write to `path` that failed after its checks ([`Error::WriteFailed`], exit 1): a full
/// disk, an I/O error.
pub fn write_failed(path: &Path, reason: impl std::fmt::Display) -> Error {
    Error::WriteFailed {
        path: path.to_path_buf(),
        reason: reason.to_string(),
    }
}

/// An output folder that cannot be written into: bad input ([`Error::Unwritable`]) when the
/// path is wrong (missing, read-only, not a folder), a failure ([`Error::WriteFailed`]) when the
/// disk is full or fails.
pub(super) fn unwritable_io(path: &Path, e: std::io::Error) -> Error {
    use std::io::ErrorKind::{QuotaExceeded, StorageFull};
    match e.kind() {
        StorageFull | QuotaExceeded => write_failed(path, e),
        _ if e.raw_os_error() == Some(libc::EIO) => write_failed(path, e),
        _ => unwritable(path, e),
    }
}

/// The folder `path` is written into (`.` for a bare file name).
pub fn parent_of(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// `path` made absolute and canonical as far as it exists (its folder, when the file does not
/// exist yet), for comparing outputs with inputs.
pub fn canonical(path: &Path) -> PathBuf {
    if let Ok(c) = path.canonicalize() {
        return c;
    }
    match (parent_of(path).canonicalize(), path.file_name()) {
        (Ok(dir), Some(name)) => dir.join(name),
        _ => path.to_path_buf(),
    }
}
