//! Reading an arena: the file (or its built-in copy), the RON parse with located errors,
//! then validation.

use std::path::Path;

use super::builtins::{builtin_arena, builtin_names};
use super::schema::Arena;
use crate::sim::ArenaError;

/// The built-in arena whose name is nearest `path`'s file stem (at most a third of its letters
/// apart), for a missing file's error.
fn nearest_builtin(path: &Path) -> Option<&'static str> {
    let stem = path.file_stem()?.to_str()?;
    builtin_names()
        .map(|n| (strsim::levenshtein(stem, n), n))
        .filter(|&(d, n)| d > 0 && d * 3 <= n.len().max(stem.len()))
        .min()
        .map(|(_, n)| n)
}

impl Arena {
    /// Read, parse and validate an arena file.
    pub fn load(path: impl AsRef<Path>) -> Result<Arena, ArenaError> {
        let path = path.as_ref();
        let text = match crate::input::read_text(path) {
            Ok(text) => text,
            // A shipped arena named as in the checkout (`arenas/NAME.ron`, the commands'
            // defaults) is built in, so an installed binary runs from any folder.
            Err(source) => match builtin_arena(path) {
                Some(text) if source.kind() == std::io::ErrorKind::NotFound => text.to_string(),
                _ => {
                    let hint = if source.kind() == std::io::ErrorKind::NotFound {
                        nearest_builtin(path)
                            .map(|n| format!(" (did you mean the built-in arenas/{n}.ron?)"))
                            .unwrap_or_default()
                    } else {
                        String::new()
                    };
                    return Err(ArenaError::Read {
                        path: path.to_path_buf(),
                        source,
                        hint,
                    });
                }
            },
        };
        let stem = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        let mut arena = Self::parse(&text, &path.display().to_string())?;
        if arena.name.is_empty() {
            arena.name = stem;
        }
        arena.validate(&path.display().to_string())?;
        Ok(arena)
    }

    /// The built-in copy of a shipped arena named as in the checkout, `arenas/NAME.ron`
    /// (`None` for any other path), parsed and validated.
    pub fn builtin(path: &Path) -> Option<Result<Arena, ArenaError>> {
        builtin_arena(path).map(|text| Self::from_ron_str(text, &path.display().to_string()))
    }

    /// Parse and validate an arena from RON text; `name` names it in errors and is its
    /// default `name`.
    pub fn from_ron_str(text: &str, name: &str) -> Result<Arena, ArenaError> {
        let mut arena = Self::parse(text, name)?;
        if arena.name.is_empty() {
            arena.name = name.to_string();
        }
        arena.validate(name)?;
        Ok(arena)
    }

    fn parse(text: &str, file: &str) -> Result<Arena, ArenaError> {
        // IMPLICIT_SOME: optional fields take a bare value (`attribute: 3`, not `Some(3)`).
        let options = ron::Options::default()
            .with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME);
        // The message names the field where parsing stopped (`noise.range_sigma: …`).
        crate::input::parse_ron::<Arena>(text, &options).map_err(|e| ArenaError::Parse {
            file: file.to_string(),
            line: e.line,
            column: e.column,
            message: e.what(),
        })
    }
}
