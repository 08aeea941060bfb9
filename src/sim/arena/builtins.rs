//! The arenas shipped in `arenas/`, built into the binary so that an installed binary runs
//! from any folder.

use std::path::Path;

use super::schema::Arena;
use crate::sim::ArenaError;

/// The arenas shipped in `arenas/`, built into the binary.
const BUILTIN_ARENAS: &[(&str, &str)] = &[
    (
        "representation-learning",
        include_str!("../../../arenas/representation-learning.ron"),
    ),
    (
        "representation-unknown",
        include_str!("../../../arenas/representation-unknown.ron"),
    ),
    (
        "representation-unknown-central",
        include_str!("../../../arenas/representation-unknown-central.ron"),
    ),
    (
        "representation-unknown-pockets",
        include_str!("../../../arenas/representation-unknown-pockets.ron"),
    ),
    (
        "spark-learning",
        include_str!("../../../arenas/spark-learning.ron"),
    ),
    (
        "spark-testing",
        include_str!("../../../arenas/spark-testing.ron"),
    ),
    (
        "spark-testing-b",
        include_str!("../../../arenas/spark-testing-b.ron"),
    ),
];

/// A shipped arena, built into the binary: its name (the file stem in `arenas/`) and its RON
/// text as shipped, comments included (`spark-rover arenas` lists them).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BuiltinArena {
    /// The file stem: `arenas/NAME.ron` loads it from any folder.
    pub name: &'static str,
    /// The file's text.
    pub text: &'static str,
}

impl BuiltinArena {
    /// Every shipped arena, in name order.
    pub fn all() -> Vec<BuiltinArena> {
        let mut all: Vec<BuiltinArena> = BUILTIN_ARENAS
            .iter()
            .map(|&(name, text)| BuiltinArena { name, text })
            .collect();
        all.sort_by_key(|a| a.name);
        all
    }

    /// The shipped arena called `name` (its file stem).
    pub fn find(name: &str) -> Option<BuiltinArena> {
        Self::all().into_iter().find(|a| a.name == name)
    }

    /// The file's leading `//` comment, its lines joined by spaces.
    pub fn comment(&self) -> String {
        self.text
            .lines()
            .map_while(|l| l.trim_start().strip_prefix("//"))
            .map(str::trim)
            .collect::<Vec<_>>()
            .join(" ")
    }

    /// What the arena is for: the leading comment's first clause (up to its first `:` or
    /// sentence end outside parentheses; "Fig. 7.12" is no end), else the arena's name.
    pub fn summary(&self) -> String {
        let comment = self.comment();
        let mut end = comment.len();
        let bytes = comment.as_bytes();
        let mut depth = 0usize;
        for (i, c) in comment.char_indices() {
            match c {
                '(' => depth += 1,
                ')' => depth = depth.saturating_sub(1),
                _ => {}
            }
            let next_blank = bytes.get(i + 1).is_none_or(|b| b.is_ascii_whitespace());
            let abbreviation = c == '.'
                && ["Fig", "Figs", "e.g", "i.e", "cf"]
                    .iter()
                    .any(|a| comment[..i].ends_with(a));
            if depth == 0 && (c == ':' || c == '.') && next_blank && !abbreviation {
                end = i;
                break;
            }
        }
        let summary = comment[..end].trim();
        if summary.is_empty() {
            self.name.to_string()
        } else {
            summary.to_string()
        }
    }

    /// The arena, parsed and validated.
    pub fn arena(&self) -> Result<Arena, ArenaError> {
        Arena::from_ron_str(self.text, &format!("arenas/{}.ron", self.name))
    }
}

/// The built-in copy of `path` when it names a shipped arena as `arenas/NAME.ron`.
/// The built-in arenas' names.
pub(super) fn builtin_names() -> impl Iterator<Item = &'static str> {
    BUILTIN_ARENAS.iter().map(|(n, _)| *n)
}

pub(super) fn builtin_arena(path: &Path) -> Option<&'static str> {
    let mut parts = path.components();
    let (dir, file) = (parts.next()?, parts.next()?);
    if parts.next().is_some() || dir.as_os_str() != "arenas" {
        return None;
    }
    let name = Path::new(file.as_os_str()).file_stem()?.to_str()?;
    if Path::new(file.as_os_str()).extension()? != "ron" {
        return None;
    }
    BUILTIN_ARENAS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, text)| *text)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_shipped_arena_is_built_in_and_parses() {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/arenas");
        let mut files: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .filter_map(|e| {
                let p = e.unwrap().path();
                (p.extension()? == "ron").then(|| p.file_stem().unwrap().to_string_lossy().into())
            })
            .collect();
        files.sort();
        let mut built: Vec<String> = BUILTIN_ARENAS.iter().map(|(n, _)| n.to_string()).collect();
        built.sort();
        assert_eq!(files, built, "add new arenas to BUILTIN_ARENAS");
        for (name, text) in BUILTIN_ARENAS {
            assert_eq!(
                builtin_arena(Path::new(&format!("arenas/{name}.ron"))),
                Some(*text)
            );
            Arena::from_ron_str(text, name).unwrap();
        }
        assert_eq!(builtin_arena(Path::new("other/spark-testing.ron")), None);
        assert_eq!(builtin_arena(Path::new("arenas/spark-testing.txt")), None);
    }
}
