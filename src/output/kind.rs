//! What an output path that exists already is, and how each kind is written.
//!
//! Only a regular file is ever replaced (by the rename of a complete temporary file, under
//! `--force`). A character device or a FIFO (`/dev/null`, a named pipe a script reads) is
//! written into: the complete temporary file, kept in the system's temporary folder, is copied
//! into it, and the node stays what it was. Any other kind (a folder, a socket, a block
//! device) is refused: renaming over it would destroy it, writing into it is not what its
//! owner meant.

use std::path::{Path, PathBuf};

use super::paths::{parent_of, unwritable, write_failed};
use crate::error::{Error, Result};

/// What is at an output path now (symbolic links followed).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Existing {
    /// Nothing (or a dangling link): the rename creates the file.
    Missing,
    /// A regular file: kept unless `--force`, then replaced by the rename.
    Regular,
    /// A character device or a FIFO, named: kept unless `--force`, then written into.
    Stream(&'static str),
    /// Any other kind, named: refused with or without `--force`.
    Refused(&'static str),
}

impl Existing {
    /// Whether something is at the path.
    pub(crate) fn exists(self) -> bool {
        self != Existing::Missing
    }
}

/// What is at `path` now.
pub(crate) fn existing(path: &Path) -> Existing {
    use std::os::unix::fs::FileTypeExt;
    let Ok(meta) = std::fs::metadata(path) else {
        return Existing::Missing;
    };
    let t = meta.file_type();
    if t.is_file() {
        Existing::Regular
    } else if t.is_char_device() {
        Existing::Stream("a character device")
    } else if t.is_fifo() {
        Existing::Stream("a FIFO")
    } else if t.is_dir() {
        Existing::Refused("a directory")
    } else if t.is_socket() {
        Existing::Refused("a socket")
    } else if t.is_block_device() {
        Existing::Refused("a block device")
    } else {
        Existing::Refused("not a regular file")
    }
}

/// The refusal of an output path of kind `kind` (exit 2), naming both.
pub(crate) fn refused(path: &Path, kind: &str) -> Error {
    unwritable(
        path,
        format!(
            "is {kind}: an output replaces only a regular file (with --force) and writes \
             into only a character device or a FIFO"
        ),
    )
}

/// The folder the temporary file of an output to `path` is made in: beside it, so that the
/// rename stays in one file system; the system's temporary folder when `path` is a device or
/// a FIFO, which is written into, not renamed over (its folder, `/dev`, need not be writable).
pub(crate) fn temp_folder(path: &Path) -> PathBuf {
    match existing(path) {
        Existing::Stream(_) => std::env::temp_dir(),
        _ => parent_of(path),
    }
}

/// Whether this process may write into `path` (access(2) with W_OK).
pub(crate) fn writable(path: &Path) -> bool {
    use std::os::unix::ffi::OsStrExt;
    let Ok(c) = std::ffi::CString::new(path.as_os_str().as_bytes()) else {
        return false;
    };
    // SAFETY: access(2) on a NUL-terminated path that lives across the call.
    unsafe { libc::access(c.as_ptr(), libc::W_OK) == 0 }
}

/// Copy the complete file `from` into the device or FIFO `path` (opened for writing, neither
/// created nor truncated nor renamed over). A FIFO's open waits for its reader. A reader that
/// goes away, or a device that refuses the bytes (`/dev/full`), is [`Error::WriteFailed`]
/// (exit 1), not a death by SIGPIPE.
pub(crate) fn write_into(from: &Path, path: &Path) -> Result<()> {
    use std::os::unix::fs::OpenOptionsExt;
    let fail = |e: std::io::Error| write_failed(path, e);
    let mut src = std::fs::File::open(from).map_err(fail)?;
    let _quiet = NoSigpipe::block();
    let mut dst = std::fs::OpenOptions::new()
        .write(true)
        .custom_flags(libc::O_NOCTTY)
        .open(path)
        .map_err(fail)?;
    std::io::copy(&mut src, &mut dst).map_err(fail)?;
    Ok(())
}

/// SIGPIPE blocked on this thread while it lives, so that a write to a FIFO without a reader
/// fails with EPIPE instead of ending the process (main restores SIGPIPE's default for
/// standard output). Dropping it discards a SIGPIPE the writes raised, then restores the mask.
struct NoSigpipe {
    old: libc::sigset_t,
}

impl NoSigpipe {
    fn sigpipe() -> libc::sigset_t {
        // SAFETY: sigemptyset/sigaddset initialise the set they are given.
        unsafe {
            let mut set: libc::sigset_t = std::mem::zeroed();
            libc::sigemptyset(&mut set);
            libc::sigaddset(&mut set, libc::SIGPIPE);
            set
        }
    }

    fn block() -> Self {
        let set = Self::sigpipe();
        // SAFETY: pthread_sigmask on this thread with valid sets.
        unsafe {
            let mut old: libc::sigset_t = std::mem::zeroed();
            libc::pthread_sigmask(libc::SIG_BLOCK, &set, &mut old);
            Self { old }
        }
    }
}

impl Drop for NoSigpipe {
    fn drop(&mut self) {
        let set = Self::sigpipe();
        let now = libc::timespec {
            tv_sec: 0,
            tv_nsec: 0,
        };
        // SAFETY: sigtimedwait with a zero timeout only takes a pending SIGPIPE (returns -1
        // when none is); then the mask saved by `block` is restored.
        unsafe {
            while libc::sigtimedwait(&set, std::ptr::null_mut(), &now) == libc::SIGPIPE {}
            libc::pthread_sigmask(libc::SIG_SETMASK, &self.old, std::ptr::null_mut());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::{check_file, write_atomic, Staged};
    use super::*;
    use std::os::unix::ffi::OsStrExt;

    fn c_path(p: &Path) -> std::ffi::CString {
        std::ffi::CString::new(p.as_os_str().as_bytes()).unwrap()
    }

    #[test]
    fn a_fifo_is_written_into_and_stays_a_fifo() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("out.txt");
        // SAFETY: mkfifo(3) on a path in our own temporary folder.
        assert_eq!(unsafe { libc::mkfifo(c_path(&p).as_ptr(), 0o600) }, 0);
        assert!(matches!(existing(&p), Existing::Stream("a FIFO")));
        let e = check_file(&p, false).unwrap_err();
        assert!(matches!(e, Error::AlreadyExists { .. }), "{e}");
        check_file(&p, true).unwrap();
        let q = p.clone();
        let reader = std::thread::spawn(move || std::fs::read(q).unwrap());
        write_atomic(&p, true, b"through the pipe").unwrap();
        assert_eq!(reader.join().unwrap(), b"through the pipe");
        // A staged set commits into it the same way.
        let q = p.clone();
        let reader = std::thread::spawn(move || std::fs::read(q).unwrap());
        let staged = Staged::new(dir.path(), true).unwrap();
        std::fs::write(staged.path().join("out.txt"), b"staged").unwrap();
        staged.commit(&[]).unwrap();
        assert_eq!(reader.join().unwrap(), b"staged");
        assert!(matches!(existing(&p), Existing::Stream(_)));
        let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
        assert_eq!(names.len(), 1, "{names:?}");
    }

    #[test]
    fn sockets_and_folders_are_refused_with_or_without_force() {
        let dir = tempfile::tempdir().unwrap();
        let sock = dir.path().join("s.ron");
        let _l = std::os::unix::net::UnixListener::bind(&sock).unwrap();
        let folder = dir.path().join("d.ron");
        std::fs::create_dir(&folder).unwrap();
        for (p, kind) in [(&sock, "a socket"), (&folder, "a directory")] {
            for force in [false, true] {
                let e = check_file(p, force).unwrap_err();
                assert!(e.to_string().contains(kind), "{e}");
                let e = write_atomic(p, force, b"x").unwrap_err();
                assert!(matches!(e, Error::Unwritable { .. }), "{e}");
            }
            assert_eq!(existing(p), Existing::Refused(kind));
        }
        let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
        assert_eq!(names.len(), 2, "no temporary file is left: {names:?}");
    }
}
