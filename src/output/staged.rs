//! A set of output files written as one unit ([`Staged`]): a private staging folder inside
//! the target folder, committed onto the final names once every file is complete.

use std::ffi::OsString;
use std::path::{Path, PathBuf};

use super::kind::Existing;
use super::{persist, unwritable_io, write_failed};
use crate::error::{Error, Result};

/// A set of output files written as one unit (a reproduction, an experiment's figures): drawn
/// into a private staging folder inside the target folder (`.spark-rover-staging.XXXXXX.partial`),
/// then moved onto their final names only by [`Staged::commit`], once all of them are complete.
/// A failed or interrupted run drops it, which deletes the staging folder: the files of an
/// earlier run are left as they were.
#[derive(Debug)]
pub struct Staged {
    dir: tempfile::TempDir,
    target: PathBuf,
    force: bool,
}

impl Staged {
    /// Stage files for the folder `target` (created if missing); `force` lets the commit
    /// replace existing files.
    pub fn new(target: &Path, force: bool) -> Result<Self> {
        std::fs::create_dir_all(target).map_err(|e| unwritable_io(target, e))?;
        let dir = tempfile::Builder::new()
            .prefix(".spark-rover-staging.")
            .suffix(".partial")
            .tempdir_in(target)
            .map_err(|e| unwritable_io(target, e))?;
        Ok(Self {
            dir,
            target: target.to_path_buf(),
            force,
        })
    }

    /// The staging folder: write the files here, under their final names.
    pub fn path(&self) -> &Path {
        self.dir.path()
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
        let read = std::fs::read_dir(self.dir.path()).map_err(|e| write_failed(&self.target, e))?;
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
            let from = tempfile::TempPath::try_from_path(self.dir.path().join(&n))
                .map_err(|e| write_failed(&self.target, e))?;
            let to = self.target.join(&n);
            persist(from, &to, self.force)?;
            done.push(to);
        }
        Ok(done)
    }
}
