//! ARCHITECTURE.md's module graph holds: every `crate::m` path a top-level module's sources
//! use names a module that the graph lets it use.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// module → the crate modules it may use (ARCHITECTURE.md, "Module graph").
fn allowed() -> BTreeMap<&'static str, Vec<&'static str>> {
    let foundation = ["error", "input", "interrupt", "output", "ronfile", "rng"];
    let mut m = BTreeMap::new();
    m.insert(
        "plot",
        vec!["experiment", "cnn", "perception", "sim", "error", "output"],
    );
    m.insert(
        "experiment",
        vec![
            "record",
            "control",
            "behaviour",
            "cnn",
            "perception",
            "sim",
            "error",
            "interrupt",
            "output",
            "input",
        ],
    );
    m.insert(
        "record",
        vec![
            "control",
            "perception",
            "sim",
            "error",
            "interrupt",
            "output",
            "input",
        ],
    );
    m.insert(
        "control",
        vec![
            "behaviour",
            "cnn",
            "perception",
            "sim",
            "rng",
            "error",
            "interrupt",
            "output",
            "ronfile",
            "input",
        ],
    );
    m.insert("behaviour", vec!["perception", "sim", "error"]);
    m.insert("cnn", vec!["rng", "error"]);
    m.insert("sim", vec!["rng", "input"]);
    m.insert("perception", vec![]);
    m.insert("error", vec!["interrupt", "sim"]);
    m.insert("interrupt", vec!["error"]);
    m.insert("output", vec!["error"]);
    m.insert("ronfile", vec!["error", "output", "input"]);
    m.insert("input", vec![]);
    m.insert("rng", vec![]);
    for f in foundation {
        assert!(m.contains_key(f));
    }
    m
}

fn sources(path: &Path, out: &mut Vec<std::path::PathBuf>) {
    if path.is_dir() {
        for e in std::fs::read_dir(path).unwrap() {
            sources(&e.unwrap().path(), out);
        }
    } else if path.extension().is_some_and(|e| e == "rs") {
        out.push(path.to_path_buf());
    }
}

fn uses(files: &[std::path::PathBuf]) -> BTreeSet<String> {
    let mut used = BTreeSet::new();
    for f in files {
        let text = std::fs::read_to_string(f).unwrap();
        assert!(!text.contains("crate::{"), "{}: group `use crate::{{…}}` imports are not read by this test; write one path per module", f.display());
        for (i, _) in text.match_indices("crate::") {
            let rest = &text[i + "crate::".len()..];
            let name: String = rest
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                .collect();
            // Lower-case names are modules; `crate::Error` and the like are re-exports.
            if name.chars().next().is_some_and(|c| c.is_ascii_lowercase()) {
                used.insert(name);
            }
        }
    }
    used
}

#[test]
fn no_module_uses_one_the_graph_does_not_allow() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut bad = Vec::new();
    for (module, ok) in allowed() {
        let mut files = Vec::new();
        let dir = src.join(module);
        if dir.is_dir() {
            sources(&dir, &mut files);
        }
        let file = src.join(format!("{module}.rs"));
        if file.is_file() {
            files.push(file);
        }
        assert!(!files.is_empty(), "no sources for module {module}");
        for u in uses(&files) {
            if u != module && !ok.contains(&u.as_str()) {
                bad.push(format!("{module} uses crate::{u}"));
            }
        }
    }
    assert!(
        bad.is_empty(),
        "uses the module graph does not allow (ARCHITECTURE.md):\n{}",
        bad.join("\n")
    );
}

#[test]
fn every_module_is_in_the_graph() {
    let lib =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("src/lib.rs")).unwrap();
    let graph = allowed();
    for line in lib.lines() {
        if let Some(m) = line
            .trim()
            .strip_prefix("pub mod ")
            .and_then(|r| r.strip_suffix(';'))
        {
            assert!(
                m == "cli" || m == "python" || graph.contains_key(m),
                "module {m} is not in ARCHITECTURE.md's graph"
            );
        }
    }
}
