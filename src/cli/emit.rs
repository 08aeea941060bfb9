//! What the commands write besides their output files: standard output (`outln!`, `out!`,
//! JSON), figures through a staging folder, and brains (beside the path after an
//! interruption).

use crate::error::Result;

/// `println!` for the commands' results: a failed write to standard output (`> /dev/full`)
/// is kept and returned by [`dispatch`](crate::cli::dispatch) as [`crate::Error::Stdout`] (exit 1) instead of
/// panicking; later writes are skipped. A closed pipe ends the process quietly (`main`
/// restores SIGPIPE's default).
macro_rules! outln {
    () => {
        $crate::cli::emit::write_stdout(format_args!("\n"))
    };
    ($($arg:tt)*) => {
        $crate::cli::emit::write_stdout(format_args!("{}\n", format_args!($($arg)*)))
    };
}

/// `print!` for the commands' results, as [`outln!`].
macro_rules! out {
    ($($arg:tt)*) => {
        $crate::cli::emit::write_stdout(format_args!($($arg)*))
    };
}

/// The first failed write to standard output since the start, if any (a closed pipe is not
/// one: it ends the output quietly).
static STDOUT_FAILED: std::sync::Mutex<Option<String>> = std::sync::Mutex::new(None);
static STDOUT_CLOSED: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Write `args` to standard output ([`outln!`], [`out!`]); after a failure nothing more is
/// written.
pub(crate) fn write_stdout(args: std::fmt::Arguments<'_>) {
    use std::io::Write;
    use std::sync::atomic::Ordering;
    if STDOUT_CLOSED.load(Ordering::SeqCst) {
        return;
    }
    let mut out = std::io::stdout().lock();
    if let Err(e) = out.write_fmt(args) {
        STDOUT_CLOSED.store(true, Ordering::SeqCst);
        if e.kind() != std::io::ErrorKind::BrokenPipe {
            if let Ok(mut failed) = STDOUT_FAILED.lock() {
                failed.get_or_insert_with(|| e.to_string());
            }
        }
    }
}

/// Flush standard output and say whether everything written reached it.
pub(super) fn stdout_result() -> Result<()> {
    use std::io::Write;
    if !STDOUT_CLOSED.load(std::sync::atomic::Ordering::SeqCst) {
        if let Err(e) = std::io::stdout().lock().flush() {
            if e.kind() != std::io::ErrorKind::BrokenPipe {
                return Err(crate::Error::Stdout(e.to_string()));
            }
        }
    }
    match STDOUT_FAILED.lock().ok().and_then(|f| f.clone()) {
        Some(e) => Err(crate::Error::Stdout(e)),
        None => Ok(()),
    }
}

/// Draw one figure to `path` through a staging folder beside it ([`crate::output::Staged`]):
/// an existing file is replaced only if `force`, also one that appeared during the work. A
/// character device or a FIFO is drawn into a temporary file in the system's temporary folder
/// and written into, so that its folder (`/dev`) need not be writable.
pub(crate) fn write_figure(
    path: &std::path::Path,
    force: bool,
    draw: impl FnOnce(&std::path::Path) -> Result<()>,
) -> Result<()> {
    let name = path.file_name().ok_or_else(|| crate::Error::Unwritable {
        path: path.to_path_buf(),
        reason: "no file name".into(),
    })?;
    if crate::output::stream_kind(path).is_some() {
        let dir = tempfile::Builder::new()
            .prefix(".spark-rover-figure.")
            .tempdir()
            .map_err(|e| crate::output::write_failed(path, e))?;
        let drawn = dir.path().join(name);
        draw(&drawn)?;
        let drawn = tempfile::TempPath::try_from_path(drawn)
            .map_err(|e| crate::output::write_failed(path, e))?;
        return crate::output::persist(drawn, path, force);
    }
    let staged = crate::output::Staged::new(&crate::output::parent_of(path), force)?;
    draw(&staged.path().join(name))?;
    staged.commit(&[])?;
    Ok(())
}

/// Save a learned brain to `path` (`save(path, force)`). After an interruption it goes beside
/// it instead, as `NAME.interrupted.EXT` or, when that exists (an input of this run, an
/// earlier interruption's brain), the first free `NAME.interrupted-N.EXT`
/// ([`crate::output::save_interrupted`]): a complete brain, and an input, is never replaced by
/// a part-trained one. A character device or a FIFO holds no complete brain to keep and has no
/// folder to save beside it in (`/dev`): the brain learned so far is written into it, under the
/// same rule as an uninterrupted save (only with `--force`). Says which on stderr.
pub(crate) fn save_brain(
    path: &std::path::Path,
    force: bool,
    interrupted: bool,
    mut save: impl FnMut(&std::path::Path, bool) -> Result<()>,
) -> Result<()> {
    if !interrupted {
        return save(path, force);
    }
    if let Some(what) = crate::output::stream_kind(path) {
        save(path, force)?;
        eprintln!(
            "spark-rover: interrupted: the brain learned so far is written into {} ({what}: \
             nothing there to keep, nowhere beside it to save)",
            path.display()
        );
        return Ok(());
    }
    let beside = crate::output::save_interrupted(path, save)?;
    let first = crate::output::interrupted_name(path);
    let taken = if beside == first {
        String::new()
    } else {
        format!(" ({} exists)", first.display())
    };
    eprintln!(
        "spark-rover: interrupted: the brain learned so far is saved as {}{taken}; {} is not written",
        beside.display(),
        path.display()
    );
    Ok(())
}

pub(crate) use crate::output::prepare_dir;

/// Print `value` as one JSON document on stdout.
pub(crate) fn print_json<T: serde::Serialize>(value: &T) -> Result<()> {
    let text = serde_json::to_string_pretty(value)
        .map_err(|e| crate::Error::Io(std::io::Error::other(e)))?;
    outln!("{text}");
    Ok(())
}
