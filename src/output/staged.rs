//! A set of output files written as one unit ([`Staged`]): a private staging folder inside
//! the target folder, committed onto the final names once every file is complete.
//!
//! A run holds an exclusive `flock` on its staging folder from the moment the folder has its
//! final name until it is deleted; the kernel releases it when the run dies, however it dies.
//! A staging folder nobody holds is one a killed run (SIGKILL, a power loss) left behind: the
//! next run staging into the same folder deletes it and says so on stderr. One that is held
//! belongs to a live run and is left alone.

use std::ffi::OsString;
use std::fs::File;
use std::path::{Path, PathBuf};

use super::kind::Existing;
use super::paths::{unwritable_io, write_failed};
use super::persist;
use crate::error::{Error, Result};

/// A set of output files written as one unit (a reproduction, an experiment's figures): drawn
/// into a private staging folder inside the target folder (`.spark-rover-staging.XXXXXX.partial`),
/// then moved onto their final names only by [`Staged::commit`], once all of them are complete.
/// A failed or interrupted run drops it, which deletes the staging folder: the files of an
/// earlier run are left as they were. A killed run's staging folder is deleted by the next
/// [`Staged::new`] into the same folder (see the module's documentation).
#[derive(Debug)]
pub struct Staged {
    dir: PathBuf,
    /// The staging folder opened, holding its exclusive lock while the run lives.
    _lock: Option<File>,
    target: PathBuf,
    force: bool,
}

/// The name every staging folder starts with.
const PREFIX: &str = ".spark-rover-staging.";
/// The name a staging folder ends with once locked; it is made under [`CREATING`] first.
const SUFFIX: &str = ".partial";
/// The name a staging folder ends with between its creation and its lock: never swept.
const CREATING: &str = ".creating";

/// Try to take the exclusive lock of the folder `dir` without waiting: the open folder
/// holding it, `None` when another process holds it (or the file system has no locks).
fn try_lock(dir: &Path) -> Option<File> {
    use std::os::unix::io::AsRawFd;
    let f = File::open(dir).ok()?;
    // SAFETY: flock(2) on a descriptor this function owns.
    let r = unsafe { libc::flock(f.as_raw_fd(), libc::LOCK_EX | libc::LOCK_NB) };
    (r == 0).then_some(f)
}

/// Delete the staging folders in `target` that no live run holds (a killed run's), each named
/// on stderr. Returns the folders deleted.
fn remove_stale(target: &Path) -> Vec<PathBuf> {
    let Ok(entries) = std::fs::read_dir(target) else {
        return Vec::new();
    };
    let mut removed = Vec::new();
    for entry in entries.filter_map(|e| e.ok()) {
        let name = entry.file_name().to_string_lossy().into_owned();
        let is_dir = entry.file_type().is_ok_and(|t| t.is_dir());
        if !is_dir || !name.starts_with(PREFIX) || !name.ends_with(SUFFIX) {
            continue;
        }
        let path = entry.path();
        // Held while deleting: a run that dies now cannot be confused with a live one.
        let Some(_held) = try_lock(&path) else {
            continue;
        };
        if std::fs::remove_dir_all(&path).is_ok() {
            eprintln!(
                "spark-rover: removed {}, the staging folder of a run that was killed",
                path.display()
            );
            removed.push(path);
        }
    }
    removed
}

impl Staged {
    /// Stage files for the folder `target` (created if missing); `force` lets the commit
    /// replace existing files.
    pub fn new(target: &Path, force: bool) -> Result<Self> {
        std::fs::create_dir_all(target).map_err(|e| unwritable_io(target, e))?;
        remove_stale(target);
        // Made under a name no sweep touches, locked, then renamed to its final name: a
        // staging folder under that name is always held while its run lives.
        let creating = tempfile::Builder::new()
            .prefix(PREFIX)
            .suffix(CREATING)
            .tempdir_in(target)
            .map_err(|e| unwritable_io(target, e))?;
        let lock = try_lock(creating.path());
        let name = creating.path().to_string_lossy().into_owned();
        let dir = PathBuf::from(format!("{}{SUFFIX}", &name[..name.len() - CREATING.len()]));
        std::fs::rename(creating.path(), &dir).map_err(|e| unwritable_io(target, e))?;
        // Renamed away: the TempDir has nothing left to delete; `Drop` below deletes `dir`.
        drop(creating.keep());
        Ok(Self {
            dir,
            _lock: lock,
            target: target.to_path_buf(),
            force,
        })
    }

    /// The staging folder: write the files here, under their final names.
    pub fn path(&self) -> &Path {
        &self.dir
    }

    /// The final folder.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Move every staged file onto its final name in the target folder, the files named in
    /// `last` after the others (a report after its figures). Without `force`, if any final
    /// name exists (another run's file), nothing is moved and the result is
    /// [`Error::AlreadyExists`]; nor is anything moved if a final name is of a kind an output
    /// never replaces (a folder, a socket). Returns the final paths.
    pub fn commit(self, last: &[&str]) -> Result<Vec<PathBuf>> {
        let read = std::fs::read_dir(&self.dir).map_err(|e| write_failed(&self.target, e))?;
        let mut names: Vec<OsString> = Vec::new();
        for entry in read {
            let entry = entry.map_err(|e| write_failed(&self.target, e))?;
            if entry.file_type().is_ok_and(|t| t.is_file()) {
                names.push(entry.file_name());
            }
        }
        names.sort_by_key(|n| {
            let rank = last
                .iter()
                .position(|l| n.as_os_str() == std::ffi::OsStr::new(l));
            (rank.map_or(0, |r| r + 1), n.clone())
        });
        // Nothing is moved unless every final name may take its file.
        for n in &names {
            let to = self.target.join(n);
            match super::kind::existing(&to) {
                Existing::Refused(k) => return Err(super::kind::refused(&to, k)),
                Existing::Missing => {}
                _ if !self.force => return Err(Error::AlreadyExists { path: to }),
                _ => {}
            }
        }
        let mut done = Vec::new();
        for n in names {
            let from = tempfile::TempPath::try_from_path(self.dir.join(&n))
                .map_err(|e| write_failed(&self.target, e))?;
            let to = self.target.join(&n);
            persist(from, &to, self.force)?;
            done.push(to);
        }
        Ok(done)
    }
}

impl Drop for Staged {
    /// Deletes the staging folder (after a commit, what was not moved), lock still held.
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn staging_folders(dir: &Path) -> Vec<String> {
        let mut names: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.starts_with(PREFIX))
            .collect();
        names.sort();
        names
    }

    #[test]
    fn a_killed_runs_staging_folder_goes_and_a_live_one_stays() {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        // Left by a killed run: nobody holds it. The next staging removes it.
        let stale = d.join(".spark-rover-staging.AbC123.partial");
        std::fs::create_dir(&stale).unwrap();
        std::fs::write(stale.join("fig.png"), "cut short").unwrap();
        // A live run's, in this process: held through its own open folder.
        let live = Staged::new(d, false).unwrap();
        assert!(!stale.exists());
        std::fs::create_dir(&stale).unwrap();
        std::fs::write(live.path().join("REPORT.md"), "live").unwrap();
        let live_name = live
            .path()
            .file_name()
            .unwrap()
            .to_string_lossy()
            .into_owned();
        assert!(live_name.ends_with(SUFFIX), "{live_name}");
        let removed = remove_stale(d);
        assert_eq!(removed, vec![stale.clone()]);
        assert_eq!(staging_folders(d), vec![live_name.clone()]);
        let other = Staged::new(d, false).unwrap();
        assert_eq!(staging_folders(d).len(), 2);
        assert!(live.path().join("REPORT.md").exists());
        drop(other);
        live.commit(&[]).unwrap();
        assert!(staging_folders(d).is_empty());
        assert_eq!(
            std::fs::read_to_string(d.join("REPORT.md")).unwrap(),
            "live"
        );
    }
}
