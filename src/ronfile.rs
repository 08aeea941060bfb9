//! Reading and writing the RON files users keep (learned brains, controller constants): one
//! place for the error mapping, and a write that never leaves half a file under the final name.

use std::path::Path;

use serde::de::DeserializeOwned;
use serde::Serialize;

use crate::error::{Error, Result};

/// `value` as pretty RON.
pub fn to_string<T: Serialize>(value: &T) -> Result<String> {
    ron::ser::to_string_pretty(value, ron::ser::PrettyConfig::default())
        .map_err(|e| Error::InvalidParam(format!("cannot serialise as RON: {e}")))
}

/// Write `value` to `path` as RON, through a uniquely named temporary file renamed at the end
/// ([`crate::output::write_atomic`]); an existing file (another run's, written since the
/// command line checked the path) is replaced only if `force`.
pub fn save<T: Serialize>(path: &Path, force: bool, value: &T) -> Result<()> {
    let text = to_string(value)?;
    crate::output::write_atomic(path, force, text.as_bytes())
}

/// The text of the file `path` ([`Error::Unreadable`] if it cannot be read).
pub fn read(path: &Path) -> Result<String> {
    crate::input::read_text(path).map_err(|source| Error::Unreadable {
        path: path.to_path_buf(),
        source,
    })
}

/// Read a `what` (named in errors) from the RON file `path`.
pub fn load<T: DeserializeOwned>(path: &Path, what: &str) -> Result<T> {
    from_str(&read(path)?, &path.display().to_string(), what)
}

/// Parse a `what` from RON `text`; `origin` names the text in errors, each with the line and
/// column and the path of the field where parsing stopped ([`parse_error`]).
pub fn from_str<T: DeserializeOwned>(text: &str, origin: &str, what: &str) -> Result<T> {
    crate::input::parse_ron(text, &ron::Options::default())
        .map_err(|e| parse_error(origin, what, &e))
}

/// The error of a RON text that is not a `what`: `origin:line:column: not a what: path: why`,
/// the path (e.g. `patterns.slots[3].count`, or `seeds[1]` where the parser stopped after that
/// item) left out at the top level.
pub fn parse_error(origin: &str, what: &str, e: &crate::input::RonError) -> Error {
    Error::InvalidParam(format!(
        "{origin}:{}:{}: not a {what}: {}",
        e.line,
        e.column,
        e.what()
    ))
}

#[cfg(test)]
mod tests {
    #[test]
    fn round_trip_and_errors() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("v.ron");
        super::save(&p, false, &vec![1.5f64, -2.0]).unwrap();
        assert_eq!(
            super::load::<Vec<f64>>(&p, "list").unwrap(),
            vec![1.5, -2.0]
        );
        assert!(!dir.path().join(".v.ron.partial").exists());
        assert!(crate::output::partials_of(&p).is_empty());
        std::fs::write(&p, "(").unwrap();
        let e = super::load::<Vec<f64>>(&p, "list").unwrap_err().to_string();
        assert!(e.contains("v.ron:1:1: not a list: "), "{e}");
        std::fs::write(&p, "[1.5,\n \"x\"]").unwrap();
        let e = super::load::<Vec<f64>>(&p, "list").unwrap_err().to_string();
        assert!(e.contains("v.ron:2:2: not a list: [1]: "), "{e}");
        assert!(super::load::<Vec<f64>>(&dir.path().join("none.ron"), "list").is_err());
        assert!(super::save(&dir.path().join("no/such/dir.ron"), false, &1).is_err());
    }
}
