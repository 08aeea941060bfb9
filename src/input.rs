//! Every file spark-rover reads from a user (arenas, brains, parameter files, suites, golden
//! files): a regular file of bounded size, read in one go.
//!
//! A path that is a FIFO would block in `open` for ever (no signal ends a process blocked
//! there before its handlers run), a device such as `/dev/zero` never ends, and a file of
//! gigabytes would be read whole before a parser refuses it. So the file's metadata is checked
//! first (a regular file, at most the limit), and the read itself is bounded by the limit too
//! (the file may grow meanwhile). A leaf module: it returns [`std::io::Error`]s (kind
//! `InvalidInput` for the refusals), which each caller maps to its own typed error.

use std::io::Read;
use std::path::Path;

/// The largest text input (arena, brain, parameter file, suite, golden file): 64 MiB, far
/// above any real one (a learned representation brain is under 1 MiB).
pub const MAX_TEXT_BYTES: u64 = 64 << 20;

fn refuse(why: String) -> std::io::Error {
    std::io::Error::new(std::io::ErrorKind::InvalidInput, why)
}

/// Refuse what the metadata `meta` of `path` says is not a regular file of at most `limit`
/// bytes.
fn check_metadata(meta: &std::fs::Metadata, limit: u64) -> std::io::Result<u64> {
    if !meta.is_file() {
        let what = if meta.is_dir() {
            "a directory, not a regular file"
        } else {
            "not a regular file (a FIFO, socket or device)"
        };
        return Err(refuse(format!("{what}; give a regular file")));
    }
    if meta.len() > limit {
        return Err(refuse(format!(
            "{} bytes, above the limit of {limit} bytes",
            meta.len()
        )));
    }
    Ok(meta.len())
}

/// Open the regular file `path` of at most `limit` bytes for reading, and its length: checked
/// before it is opened (opening a FIFO would block) and again once open (it may have been
/// replaced in between; opened non-blocking, so that a FIFO put there cannot block either).
pub fn open_regular(path: &Path, limit: u64) -> std::io::Result<(std::fs::File, u64)> {
    check_metadata(&std::fs::metadata(path)?, limit)?;
    let mut options = std::fs::OpenOptions::new();
    options.read(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        options.custom_flags(libc::O_NONBLOCK);
    }
    let file = options.open(path)?;
    let len = check_metadata(&file.metadata()?, limit)?;
    Ok((file, len))
}

/// The bytes of the regular file `path`, at most `limit` of them (see the module's text).
pub fn read_bytes(path: &Path, limit: u64) -> std::io::Result<Vec<u8>> {
    let (file, len) = open_regular(path, limit)?;
    let mut data = Vec::with_capacity(len as usize);
    file.take(limit + 1).read_to_end(&mut data)?;
    if data.len() as u64 > limit {
        return Err(refuse(format!(
            "it grew above the limit of {limit} bytes while read"
        )));
    }
    Ok(data)
}

/// The text of the regular file `path` (UTF-8), at most [`MAX_TEXT_BYTES`].
pub fn read_text(path: &Path) -> std::io::Result<String> {
    let data = read_bytes(path, MAX_TEXT_BYTES)?;
    String::from_utf8(data).map_err(|e| {
        std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!("not UTF-8 text (byte {})", e.utf8_error().valid_up_to()),
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn regular_files_are_read_and_everything_else_refused() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.ron");
        std::fs::write(&p, "(x: 1)").unwrap();
        assert_eq!(read_text(&p).unwrap(), "(x: 1)");
        let e = read_text(dir.path()).unwrap_err();
        assert_eq!(e.kind(), std::io::ErrorKind::InvalidInput);
        assert!(e.to_string().contains("directory"), "{e}");
        let e = read_bytes(&p, 3).unwrap_err();
        assert!(e.to_string().contains("above the limit of 3"), "{e}");
        std::fs::write(&p, [0xff, 0xfe]).unwrap();
        assert!(read_text(&p).unwrap_err().to_string().contains("UTF-8"));
        #[cfg(unix)]
        {
            let e = read_text(Path::new("/dev/zero")).unwrap_err();
            assert!(e.to_string().contains("not a regular file"), "{e}");
        }
        assert_eq!(
            read_text(&dir.path().join("none")).unwrap_err().kind(),
            std::io::ErrorKind::NotFound
        );
    }
}
