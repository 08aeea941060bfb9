//! The one output policy of every file spark-rover writes (recordings, traces, brains, shard
//! files, figures, reports):
//!
//! 1. **Checked before any work starts** ([`Outputs::check`]): the folder exists and is
//!    writable, an existing file is kept unless `--force`, and no output path equals an input
//!    path or another output path (compared canonicalised). `--force` replaces only a regular
//!    file; a character device or a FIFO is written into, any other kind (a folder, a socket,
//!    a block device) refused (see the `kind` submodule).
//! 2. **Written under a unique temporary name in the target folder**
//!    (`.NAME.XXXXXX.partial`, [`temp_file`]) and renamed onto the final name only when
//!    complete ([`persist`]): two concurrent runs never share a temporary file, and a run that
//!    fails or is killed leaves the previous file intact. Without `--force` the rename never
//!    replaces a file that appeared meanwhile (another run's), so of two concurrent runs one
//!    succeeds and the other refuses.

use std::ffi::OsString;
use std::fs::File;
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};

mod kind;
mod paths;
mod staged;
pub use paths::{canonical, parent_of, write_failed};
use paths::{unwritable, unwritable_io};
pub use staged::Staged;

/// The policy in one paragraph, for the `--help` texts (`concat!`-able).
macro_rules! policy_help {
    () => {
        "Outputs: each is checked before any work starts (folder writable, not an input, an
existing file kept unless --force), written under a unique temporary name
.NAME.XXXXXX.partial beside it and renamed when complete: a failed or killed run leaves the
old file intact. --force replaces only a regular file: a character device or FIFO
(/dev/null, a named pipe) is written into, a folder, socket or block device refused. SIGINT / SIGTERM stop at the next tick with the files closed, marked
interrupted; exit 130 / 143."
    };
}
pub(crate) use policy_help;

/// The output policy paragraph of the `--help` texts, as a constant.
pub const POLICY_HELP: &str = policy_help!();

/// The mode new output files are created with, before the umask: 0666, so that outputs follow
/// the umask (0644 under 022) as every Unix tool's do; the temporary file keeps that mode when
/// it is renamed onto the final name.
#[cfg(unix)]
fn output_permissions() -> std::fs::Permissions {
    use std::os::unix::fs::PermissionsExt;
    std::fs::Permissions::from_mode(0o666)
}

/// Check one output file before any work: its folder exists and is writable, it does not
/// exist unless `force`, and what exists is a regular file (replaced), a character device or a
/// FIFO (written into, so it must be writable); anything else is refused.
pub fn check_file(path: &Path, force: bool) -> Result<()> {
    if path.file_name().is_none() {
        return Err(unwritable(path, "no file name"));
    }
    let now = kind::existing(path);
    match now {
        kind::Existing::Refused(k) => return Err(kind::refused(path, k)),
        kind::Existing::Stream(k) if force && !kind::writable(path) => {
            return Err(unwritable(path, format!("{k} this user may not write")));
        }
        _ => {}
    }
    let dir = parent_of(path);
    if !dir.is_dir() {
        return Err(unwritable(
            path,
            format!("folder {} does not exist", dir.display()),
        ));
    }
    if now.exists() && !force {
        return Err(Error::AlreadyExists {
            path: path.to_path_buf(),
        });
    }
    // Prove the folder of the temporary file writable without touching the file itself.
    tempfile::Builder::new()
        .prefix(".spark-rover-probe.")
        .tempfile_in(kind::temp_folder(path))
        .map_err(|e| unwritable_io(path, e))?;
    Ok(())
}

/// The outputs and inputs of one command, checked together before any work.
#[derive(Debug, Default)]
pub struct Outputs {
    force: bool,
    inputs: Vec<PathBuf>,
    dirs: Vec<PathBuf>,
    files: Vec<PathBuf>,
}

impl Outputs {
    /// An empty set; `force` allows replacing existing files.
    pub fn new(force: bool) -> Self {
        Self {
            force,
            ..Self::default()
        }
    }

    /// An input file (it may not be written).
    pub fn input(mut self, path: Option<&Path>) -> Self {
        self.inputs.extend(path.map(Path::to_path_buf));
        self
    }

    /// An output folder, created if missing when checked.
    pub fn dir(mut self, path: Option<&Path>) -> Self {
        self.dirs.extend(path.map(Path::to_path_buf));
        self
    }

    /// An output file.
    pub fn file(mut self, path: Option<&Path>) -> Self {
        self.files.extend(path.map(Path::to_path_buf));
        self
    }

    /// Every output file of `names` in `dir`.
    pub fn files_in(mut self, dir: &Path, names: impl IntoIterator<Item = String>) -> Self {
        self.files.extend(names.into_iter().map(|n| dir.join(n)));
        self
    }

    /// Apply the policy (after creating the output folders): every output writable, none
    /// existing (unless `force`), none equal to an input or to another output.
    pub fn check(&self) -> Result<()> {
        for d in &self.dirs {
            std::fs::create_dir_all(d).map_err(|e| unwritable(d, e))?;
        }
        let inputs: Vec<PathBuf> = self.inputs.iter().map(|p| canonical(p)).collect();
        let mut seen: Vec<PathBuf> = Vec::new();
        for f in &self.files {
            let c = canonical(f);
            if let Some(i) = inputs.iter().position(|i| *i == c) {
                return Err(Error::InvalidParam(format!(
                    "output {} is the input {}: it would be overwritten",
                    f.display(),
                    self.inputs[i].display()
                )));
            }
            if seen.contains(&c) {
                return Err(Error::InvalidParam(format!(
                    "{} is given as two outputs",
                    f.display()
                )));
            }
            seen.push(c);
            check_file(f, self.force)?;
        }
        Ok(())
    }
}

/// Check an output folder before any work: no entry of `dir` whose name `ours` claims (a
/// file this command would write) may exist already unless `force`, nor be of a kind an output
/// never replaces (a folder, a socket, a block device) even with `force`.
pub fn check_dir(dir: &Path, force: bool, ours: impl Fn(&str) -> bool) -> Result<()> {
    if !dir.is_dir() {
        return Ok(());
    }
    let entries = std::fs::read_dir(dir).map_err(|e| unwritable(dir, e))?;
    let mut claimed: Vec<PathBuf> = entries
        .filter_map(|e| e.ok())
        .filter(|e| ours(&e.file_name().to_string_lossy()))
        .map(|e| e.path())
        .collect();
    claimed.sort();
    for path in claimed {
        match kind::existing(&path) {
            kind::Existing::Refused(k) => return Err(kind::refused(&path, k)),
            kind::Existing::Missing => {}
            _ if !force => return Err(Error::AlreadyExists { path }),
            _ => {}
        }
    }
    Ok(())
}

fn partial_prefix(path: &Path) -> Result<OsString> {
    let name = path
        .file_name()
        .ok_or_else(|| unwritable(path, "no file name"))?;
    let mut prefix = OsString::from(".");
    prefix.push(name);
    prefix.push(".");
    Ok(prefix)
}

/// A new, uniquely named temporary file beside `path` (`.NAME.XXXXXX.partial`), deleted when
/// dropped unless [`persist`]ed.
pub fn temp_file(path: &Path) -> Result<tempfile::NamedTempFile> {
    temp_file_with_suffix(path, ".partial")
}

/// [`temp_file`] whose name ends in `.partial.EXT` (EXT the final name's extension), for
/// writers that choose the format by the extension (figures).
pub fn temp_file_keeping_extension(path: &Path) -> Result<tempfile::NamedTempFile> {
    let suffix = match path.extension() {
        Some(ext) => format!(".partial.{}", ext.to_string_lossy()),
        None => ".partial".to_string(),
    };
    temp_file_with_suffix(path, &suffix)
}

fn temp_file_with_suffix(path: &Path, suffix: &str) -> Result<tempfile::NamedTempFile> {
    let prefix = partial_prefix(path)?;
    let mut builder = tempfile::Builder::new();
    builder.prefix(&prefix).suffix(suffix);
    #[cfg(unix)]
    builder.permissions(output_permissions());
    builder
        .tempfile_in(kind::temp_folder(path))
        .map_err(|e| unwritable_io(path, e))
}

/// A uniquely named temporary file beside `path` that the caller deletes or renames itself
/// (a recording's writer thread owns the file): its open handle and its path.
pub fn temp_file_kept(path: &Path) -> Result<(File, PathBuf)> {
    let (file, tmp) = temp_file(path)?.into_parts();
    let kept = tmp.keep().map_err(|e| write_failed(path, e))?;
    Ok((file, kept))
}

/// The temporary files of writes to `path` still present in its folder (`.NAME.*.partial*`):
/// none once every writer finished or failed.
pub fn partials_of(path: &Path) -> Vec<PathBuf> {
    let Some(name) = path.file_name() else {
        return Vec::new();
    };
    let prefix = format!(".{}.", name.to_string_lossy());
    let Ok(entries) = std::fs::read_dir(parent_of(path)) else {
        return Vec::new();
    };
    let mut found: Vec<PathBuf> = entries
        .filter_map(|e| e.ok())
        .filter(|e| {
            let n = e.file_name().to_string_lossy().to_string();
            n.starts_with(&prefix) && n.contains(".partial")
        })
        .map(|e| e.path())
        .collect();
    found.sort();
    found
}

/// Rename the complete temporary file `tmp` onto `path`. Without `force` an existing file
/// (for example one another run wrote meanwhile) is never replaced: the result is
/// [`Error::AlreadyExists`] and `tmp` is deleted. With `force`, a character device or a FIFO
/// at `path` is written into instead (its node stays), and any other kind but a regular file
/// is refused; `tmp` is deleted then too.
pub fn persist(tmp: tempfile::TempPath, path: &Path, force: bool) -> Result<()> {
    match kind::existing(path) {
        kind::Existing::Refused(k) => return Err(kind::refused(path, k)),
        kind::Existing::Stream(_) if force => return kind::write_into(&tmp, path),
        kind::Existing::Stream(_) => {
            return Err(Error::AlreadyExists {
                path: path.to_path_buf(),
            })
        }
        kind::Existing::Regular | kind::Existing::Missing => {}
    }
    let done = if force {
        tmp.persist(path)
    } else {
        tmp.persist_noclobber(path)
    };
    done.map_err(|e| {
        if e.error.kind() == std::io::ErrorKind::AlreadyExists {
            Error::AlreadyExists {
                path: path.to_path_buf(),
            }
        } else {
            write_failed(path, e.error)
        }
    })
}

/// [`persist`] for a temporary file made by [`temp_file_kept`].
pub fn persist_kept(tmp: &Path, path: &Path, force: bool) -> Result<()> {
    let tmp = tempfile::TempPath::try_from_path(tmp).map_err(|e| write_failed(path, e))?;
    persist(tmp, path, force)
}

/// Write `bytes` to `path` through a unique temporary file renamed at the end (replacing an
/// existing file only if `force`).
pub fn write_atomic(path: &Path, force: bool, bytes: &[u8]) -> Result<()> {
    use std::io::Write;
    let mut tmp = temp_file(path)?;
    tmp.write_all(bytes)
        .and_then(|()| tmp.flush())
        .and_then(|()| tmp.as_file().sync_data())
        .map_err(|e| write_failed(path, e))?;
    persist(tmp.into_temp_path(), path, force)
}

/// Where the result of an interrupted run goes instead of `path` (`b.ron` →
/// `b.interrupted.ron`): beside it, under a name that says so, so that an interrupted run
/// never replaces a complete output. The first of [`interrupted_names`].
pub fn interrupted_name(path: &Path) -> PathBuf {
    interrupted_name_numbered(path, 1)
}

/// `b.interrupted.ron` for `n` = 1, `b.interrupted-N.ron` after.
fn interrupted_name_numbered(path: &Path, n: u32) -> PathBuf {
    let mark = match n {
        1 => "interrupted".to_string(),
        n => format!("interrupted-{n}"),
    };
    let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned());
    let name = match (stem, path.extension()) {
        (Some(stem), Some(ext)) => format!("{stem}.{mark}.{}", ext.to_string_lossy()),
        (Some(stem), None) => format!("{stem}.{mark}"),
        _ => mark,
    };
    path.with_file_name(name)
}

/// The names the result of an interrupted run may take beside `path`, in the order they are
/// tried: `b.interrupted.ron`, `b.interrupted-2.ron`, `b.interrupted-3.ron`, …
pub fn interrupted_names(path: &Path) -> impl Iterator<Item = PathBuf> + '_ {
    (1..=MAX_INTERRUPTED_NAMES).map(move |n| interrupted_name_numbered(path, n))
}

/// Whether `path` is a character device or a FIFO now (`/dev/null`, a named pipe a script
/// reads), and which: an output there is written into, and there is no "beside it" for the
/// result of an interrupted run (its folder is `/dev`, or a pipe's reader waits on that name).
pub fn stream_kind(path: &Path) -> Option<&'static str> {
    match kind::existing(path) {
        kind::Existing::Stream(what) => Some(what),
        _ => None,
    }
}

/// How many interrupted names [`save_interrupted`] tries before it gives up.
const MAX_INTERRUPTED_NAMES: u32 = 1000;

/// Save the result of an interrupted run beside `path` under the first of
/// [`interrupted_names`] at which nothing exists, by `save(name, false)`: never onto an
/// existing file, so never onto an input of the run (`run --load-brain b.interrupted.ron
/// --save-brain b.ron`: every input exists, and a free name is none of them) nor onto the
/// result of an earlier interruption. A name that appears meanwhile (another run's) is kept
/// and the next one tried. Returns the name written.
pub fn save_interrupted(
    path: &Path,
    mut save: impl FnMut(&Path, bool) -> Result<()>,
) -> Result<PathBuf> {
    for name in interrupted_names(path) {
        if std::fs::symlink_metadata(&name).is_ok() {
            continue;
        }
        match save(&name, false) {
            Err(Error::AlreadyExists { .. }) => continue,
            done => return done.map(|()| name),
        }
    }
    Err(unwritable(
        path,
        format!(
            "the interrupted result has no free name: {} exists",
            interrupted_name_numbered(path, MAX_INTERRUPTED_NAMES).display()
        ),
    ))
}

/// Create the output folder `dir` if missing and prove it writable, before any work starts.
pub fn prepare_dir(dir: &std::path::Path) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| unwritable_io(dir, e))?;
    let probe = dir.join(format!(".spark-rover-probe-{}", std::process::id()));
    std::fs::write(&probe, b"").map_err(|e| unwritable_io(dir, e))?;
    let _ = std::fs::remove_file(probe);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn partials(dir: &Path) -> Vec<String> {
        std::fs::read_dir(dir)
            .unwrap()
            .filter_map(|e| e.ok())
            .map(|e| e.file_name().to_string_lossy().to_string())
            .filter(|n| n.contains(".partial"))
            .collect()
    }

    #[test]
    fn write_atomic_keeps_existing_files_without_force() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.txt");
        write_atomic(&p, false, b"one").unwrap();
        let e = write_atomic(&p, false, b"two").unwrap_err();
        assert!(matches!(e, Error::AlreadyExists { .. }), "{e}");
        assert_eq!(std::fs::read(&p).unwrap(), b"one");
        write_atomic(&p, true, b"two").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"two");
        assert!(partials(dir.path()).is_empty());
    }

    #[test]
    fn temporary_names_are_unique_and_dropped_ones_vanish() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("r.mcap");
        let (a, b) = (temp_file(&p).unwrap(), temp_file(&p).unwrap());
        assert_ne!(a.path(), b.path());
        let name = a.path().file_name().unwrap().to_string_lossy().to_string();
        assert!(
            name.starts_with(".r.mcap.") && name.ends_with(".partial"),
            "{name}"
        );
        drop((a, b));
        assert!(partials(dir.path()).is_empty());
        let f = temp_file_keeping_extension(&dir.path().join("f.png")).unwrap();
        assert!(f.path().to_string_lossy().ends_with(".partial.png"));
    }

    #[test]
    fn an_interrupted_result_takes_the_first_free_name() {
        let dir = tempfile::tempdir().unwrap();
        let b = dir.path().join("b.ron");
        let names: Vec<PathBuf> = interrupted_names(&b).take(3).collect();
        let want = [
            "b.interrupted.ron",
            "b.interrupted-2.ron",
            "b.interrupted-3.ron",
        ];
        assert_eq!(names, want.map(|n| dir.path().join(n)));
        // The first is the run's input, the second appears while it saves (another run's).
        std::fs::write(&names[0], "the input").unwrap();
        let saved = save_interrupted(&b, |p, force| {
            assert!(!force);
            if p == names[1] {
                std::fs::write(p, "another run's").unwrap();
            }
            write_atomic(p, force, b"learned")
        })
        .unwrap();
        assert_eq!(saved, names[2]);
        assert_eq!(std::fs::read(&names[0]).unwrap(), b"the input");
        assert_eq!(std::fs::read(&names[1]).unwrap(), b"another run's");
        assert_eq!(std::fs::read(&names[2]).unwrap(), b"learned");
        assert!(!b.exists());
    }

    #[test]
    fn check_refuses_inputs_duplicates_missing_folders_and_existing_files() {
        let dir = tempfile::tempdir().unwrap();
        let input = dir.path().join("arena.ron");
        std::fs::write(&input, "x").unwrap();
        let same = dir.path().join(".").join("arena.ron");
        let e = Outputs::new(true)
            .input(Some(&input))
            .file(Some(&same))
            .check()
            .unwrap_err();
        assert!(e.to_string().contains("is the input"), "{e}");
        let t = dir.path().join("t.jsonl");
        let e = Outputs::new(false)
            .file(Some(&t))
            .file(Some(&t))
            .check()
            .unwrap_err();
        assert!(e.to_string().contains("two outputs"), "{e}");
        let e = Outputs::new(false)
            .file(Some(&dir.path().join("no/such/x.ron")))
            .check()
            .unwrap_err();
        assert!(e.to_string().contains("does not exist"), "{e}");
        let e = Outputs::new(false).file(Some(&input)).check().unwrap_err();
        assert!(matches!(e, Error::AlreadyExists { .. }), "{e}");
        Outputs::new(false).file(Some(&t)).check().unwrap();
        assert!(partials(dir.path()).is_empty());
    }
}
