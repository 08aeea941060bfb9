//! Every file spark-rover reads from a user (arenas, brains, parameter files, suites, golden
//! files): a regular file of bounded size, read in one go.
//!
//! A path that is a FIFO would block in `open` for ever (no signal ends a process blocked
//! there before its handlers run), a device such as `/dev/zero` never ends, and a file of
//! gigabytes would be read whole before a parser refuses it. So the file's metadata is checked
//! first (a regular file, at most the limit), and the read itself is bounded by the limit too
//! (the file may grow meanwhile). A leaf module: it returns [`std::io::Error`]s (kind
//! `InvalidInput` for the refusals), which each caller maps to its own typed error.
//!
//! RON text that does not parse into its type is a [`RonError`] ([`parse_ron`]): the line and
//! column where the parser stopped and the path of the field it was reading
//! (`noise.range_sigma`, `seeds[1]`), which each caller words in its own error;
//! [`locate_ron`] finds where a field is for a value refused after parsing.

use std::io::Read;
use std::path::Path;

use serde::de::DeserializeOwned;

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

/// Where a RON text does not parse into its type: the line and column where the parser stopped
/// (1-based, characters), the path of the field it was reading (`noise.range_sigma`,
/// `seeds[1]`; empty at the top level) and why.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RonError {
    pub line: usize,
    pub column: usize,
    pub path: String,
    pub reason: String,
}

impl RonError {
    /// `path: reason`, or the reason alone at the top level.
    pub fn what(&self) -> String {
        if self.path.is_empty() {
            self.reason.clone()
        } else {
            format!("{}: {}", self.path, self.reason)
        }
    }
}

/// Parse RON `text` into `T` with `options`; an error names the line, the column and the
/// field's path ([`ron_error`]).
pub fn parse_ron<T: DeserializeOwned>(text: &str, options: &ron::Options) -> Result<T, RonError> {
    let mut de = ron::Deserializer::from_str_with_options(text, options)
        .map_err(|e| ron_error(text, "", &e))?;
    let value = serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let path = e.path().to_string();
        ron_error(text, &path, &de.span_error(e.into_inner()))
    })?;
    de.end()
        .map_err(|e| ron_error(text, "", &de.span_error(e)))?;
    Ok(value)
}

/// The [`RonError`] of `e`, raised while the field at `path` (serde_path_to_error's, `.` or
/// empty at the top level) of RON `text` was read, at the first character the parser had not
/// passed over as white space or comment. Where the parser stops between two items of
/// a list or struct (no comma after the `2` of `[1, 2.5]`), `path` is the container's, and the
/// item it stopped after is named from the text (`seeds[1]`).
pub fn ron_error(text: &str, path: &str, e: &ron::error::SpannedError) -> RonError {
    use ron::error::Error as E;
    let mut path = match path {
        "." | "?" => String::new(),
        p => p.to_string(),
    };
    let between = matches!(
        e.code,
        E::ExpectedComma | E::ExpectedArrayEnd | E::ExpectedStructLikeEnd | E::ExpectedMapEnd
    );
    // Between two items the error is where the parser stands (the span may start at the item
    // before); elsewhere it starts at the token refused, or at the white space before it,
    // which is skipped: the error is about what follows.
    let at = if between { e.span.end } else { e.span.start };
    let offset = skip_space(text.as_bytes(), char_offset(text, at.line, at.col));
    if between {
        let frames = walk(text, offset, |_, _| false);
        if let Some(seg) = frames.last().and_then(Frame::segment) {
            push_segment(&mut path, &seg);
        }
    }
    let (line, column) = line_col(text, offset);
    RonError {
        line,
        column,
        path,
        reason: e.code.to_string(),
    }
}

/// The line and column (1-based) where the value at `path` (as [`RonError::path`] spells it,
/// e.g. `params.cnn.rows`) starts in RON `text`; when the whole path is not found, where the
/// deepest part of it that is starts (`None` if not even its first part is found).
pub fn locate_ron(text: &str, path: &str) -> Option<(usize, usize)> {
    let mut best: Option<(usize, usize)> = None;
    let mut here = String::new();
    walk(text, text.len(), |frames, offset| {
        here.clear();
        for seg in frames.iter().filter_map(Frame::segment) {
            push_segment(&mut here, &seg);
        }
        let whole = here == path;
        let part = !here.is_empty()
            && path.starts_with(here.as_str())
            && matches!(path.as_bytes().get(here.len()), Some(b'.' | b'['));
        if (whole || part) && best.is_none_or(|(len, _)| here.len() > len) {
            best = Some((here.len(), offset));
        }
        whole
    });
    best.map(|(_, offset)| line_col(text, offset))
}

/// One part of a field path: a struct field or map key, or a list or tuple index.
enum Segment {
    Key(String),
    Index(usize),
}

fn push_segment(path: &mut String, seg: &Segment) {
    match seg {
        Segment::Key(k) => {
            if !path.is_empty() {
                path.push('.');
            }
            path.push_str(k);
        }
        Segment::Index(i) => path.push_str(&format!("[{i}]")),
    }
}

/// An open bracket while a RON text is walked: its item (the key read in a struct or map, else
/// the index), and whether it adds nothing to a path (`Some(…)`).
struct Frame {
    index: usize,
    key: Option<String>,
    transparent: bool,
}

impl Frame {
    fn segment(&self) -> Option<Segment> {
        match (&self.key, self.transparent) {
            (Some(k), _) => Some(Segment::Key(k.clone())),
            (None, true) => None,
            (None, false) => Some(Segment::Index(self.index)),
        }
    }
}

/// The byte offset of the 1-based `line` and `column` (in characters) of `text`.
fn char_offset(text: &str, line: usize, column: usize) -> usize {
    let mut start = 0;
    for _ in 1..line {
        match text[start..].find('\n') {
            Some(i) => start += i + 1,
            None => return text.len(),
        }
    }
    text[start..]
        .char_indices()
        .nth(column.saturating_sub(1))
        .map_or(text.len(), |(i, _)| start + i)
}

/// The 1-based line and column (in characters) of byte `offset` of `text`.
fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset];
    let line = 1 + before.matches('\n').count();
    let start = before.rfind('\n').map_or(0, |i| i + 1);
    (line, 1 + before[start..].chars().count())
}

/// Walk RON `text` up to byte `until`, calling `value(frames, offset)` where each value starts
/// (stopping when it returns `true`), and return the brackets open there. Strings, characters
/// and comments are skipped whole; a word followed by `:` in a struct or map is its key.
fn walk(text: &str, until: usize, mut value: impl FnMut(&[Frame], usize) -> bool) -> Vec<Frame> {
    let b = text.as_bytes();
    let mut frames: Vec<Frame> = Vec::new();
    let mut i = 0;
    // The next `(` opens `Some(…)`, which adds nothing to a path.
    let mut some = false;
    while i < until.min(b.len()) {
        let c = b[i];
        match c {
            b' ' | b'\t' | b'\r' | b'\n' => i += 1,
            b'/' if b.get(i + 1) == Some(&b'/') => {
                i = text[i..].find('\n').map_or(b.len(), |n| i + n + 1);
            }
            b'/' if b.get(i + 1) == Some(&b'*') => i = skip_block_comment(b, i),
            b',' => {
                if let Some(f) = frames.last_mut() {
                    f.index += 1;
                    f.key = None;
                }
                some = false;
                i += 1;
            }
            b':' => i += 1,
            b'(' | b'[' | b'{' => {
                if !some && value(&frames, i) {
                    break;
                }
                frames.push(Frame {
                    index: 0,
                    key: None,
                    transparent: some,
                });
                some = false;
                i += 1;
            }
            b')' | b']' | b'}' => {
                frames.pop();
                some = false;
                i += 1;
            }
            _ => {
                let start = i;
                let (end, word) = token(text, i);
                // A character no token starts with (white space beyond ASCII) is passed over.
                i = if end > i {
                    end
                } else {
                    i + text[i..].chars().next().map_or(1, char::len_utf8)
                };
                let next = next_significant(b, i);
                let keyed = frames.last().is_some_and(|f| f.key.is_none());
                if keyed && next == Some(b':') && b.get(skip_space(b, i) + 1) != Some(&b':') {
                    if let Some(f) = frames.last_mut() {
                        f.key = Some(word);
                    }
                    continue;
                }
                if value(&frames, start) {
                    break;
                }
                some = word == "Some" && next == Some(b'(');
            }
        }
    }
    frames
}

/// The end of the token at `i` (a string, a raw string, a character or a word) and its text
/// (a string's without its quotes).
fn token(text: &str, i: usize) -> (usize, String) {
    let b = text.as_bytes();
    let hashes = b[i + 1..].iter().take_while(|&&c| c == b'#').count();
    if b[i] == b'r' && b.get(i + 1 + hashes) == Some(&b'"') {
        let close = format!("\"{}", "#".repeat(hashes));
        let body = i + 2 + hashes;
        let end = text[body..].find(&close).map_or(b.len(), |n| body + n);
        return (
            (end + close.len()).min(b.len()),
            text[body..end].to_string(),
        );
    }
    if b[i] == b'"' || b[i] == b'\'' {
        let quote = b[i];
        let mut j = i + 1;
        while j < b.len() && b[j] != quote {
            j += if b[j] == b'\\' { 2 } else { 1 };
        }
        let end = j.min(b.len());
        return ((end + 1).min(b.len()), text[i + 1..end].to_string());
    }
    let end = text[i..]
        .find(|c: char| c.is_whitespace() || "()[]{},:/\"'".contains(c))
        .map_or(b.len(), |n| i + n);
    (end, text[i..end].to_string())
}

/// The end of the block comment starting at `i` (RON's nest).
fn skip_block_comment(b: &[u8], mut i: usize) -> usize {
    let mut depth = 0usize;
    while i < b.len() {
        if b[i] == b'/' && b.get(i + 1) == Some(&b'*') {
            depth += 1;
            i += 2;
        } else if b[i] == b'*' && b.get(i + 1) == Some(&b'/') {
            depth -= 1;
            i += 2;
            if depth == 0 {
                return i;
            }
        } else {
            i += 1;
        }
    }
    b.len()
}

/// The offset of the first byte at or after `i` that is neither white space nor in a comment.
fn skip_space(b: &[u8], mut i: usize) -> usize {
    while i < b.len() {
        match b[i] {
            b' ' | b'\t' | b'\r' | b'\n' => i += 1,
            b'/' if b.get(i + 1) == Some(&b'/') => {
                while i < b.len() && b[i] != b'\n' {
                    i += 1;
                }
            }
            b'/' if b.get(i + 1) == Some(&b'*') => i = skip_block_comment(b, i),
            _ => break,
        }
    }
    i
}

fn next_significant(b: &[u8], i: usize) -> Option<u8> {
    b.get(skip_space(b, i)).copied()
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

    #[derive(serde::Deserialize, Debug)]
    #[allow(dead_code)]
    #[serde(deny_unknown_fields)]
    struct Suite {
        seeds: Vec<u64>,
        #[serde(default)]
        noise: Option<Noise>,
        #[serde(default)]
        pair: (f32, f32),
    }

    #[derive(serde::Deserialize, Debug)]
    #[allow(dead_code)]
    struct Noise {
        range_sigma: f32,
    }

    fn refused(text: &str) -> (usize, usize, String) {
        let options = ron::Options::default()
            .with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME);
        let e = parse_ron::<Suite>(text, &options).unwrap_err();
        (e.line, e.column, e.path)
    }

    #[test]
    fn ron_errors_name_the_field_where_the_parser_stopped() {
        // A number that is not an integer: the parser stops after `2`, between two items.
        assert_eq!(
            refused("(\n  seeds: [1, 2.5],\n)"),
            (2, 15, "seeds[1]".into())
        );
        // A wrong type: at the value, not the white space before it.
        assert_eq!(
            refused("(seeds: [], noise: (range_sigma:   \"big\"))"),
            (1, 36, "noise.range_sigma".into())
        );
        assert_eq!(
            refused("(seeds: [], pair: (1 2))"),
            (1, 22, "pair[0]".into())
        );
        assert_eq!(
            refused("(seeds: [1], /* ( [ */ nosie: 1)"),
            (1, 24, "nosie".into())
        );
        // The end of the text after the field `seeds`.
        assert_eq!(refused("(seeds: [1]"), (1, 12, "seeds".into()));
    }

    #[test]
    fn ron_fields_are_located() {
        let text =
            "// a comment (with [brackets]\n(a: Some((b: [1, \"]\", (c: 3)])), d: r#\"x)\"#, e: 5)";
        let at = |path| locate_ron(text, path);
        assert_eq!(at("a.b[2].c"), Some((2, 27)));
        assert_eq!(at("a.b[1]"), Some((2, 18)));
        // The deepest part found: `a.b[2]`.
        assert_eq!(at("a.b[2].z"), Some((2, 23)));
        assert_eq!(at("e"), Some((2, 49)));
        assert_eq!(at("z"), None);
        assert_eq!(at("a"), Some((2, 5)));
    }
}
