//! ARCHITECTURE.md's rules hold: every `crate::m` path a top-level module's sources use names
//! a module that the graph lets it use; no source file is in an import circle, and within each
//! folder every file uses only those ARCHITECTURE.md places below it ("Folder layers"); no
//! source file has more than 600 lines outside its tests; the Python package's modules form no
//! circle either.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

#[path = "architecture/graph.rs"]
mod graph;

use graph::{name, Graph, Module};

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
            "behaviour",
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
    m.insert("behaviour", vec!["perception", "sim", "error", "rng"]);
    m.insert("cnn", vec!["rng", "error"]);
    m.insert("sim", vec!["rng", "input"]);
    m.insert("perception", vec![]);
    m.insert("error", vec!["sim"]);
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

fn src() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

#[test]
fn no_source_file_is_in_an_import_circle() {
    let g = Graph::of(&src());
    let cycles: Vec<String> = g
        .cycles()
        .iter()
        .map(|comp| {
            let inside: Vec<String> = comp
                .iter()
                .flat_map(|a| {
                    g.edges[a]
                        .iter()
                        .filter(|b| comp.contains(b))
                        .map(move |b| format!("  {} -> {}", name(a), name(b)))
                })
                .collect();
            format!(
                "{}:\n{}",
                comp.iter().map(name).collect::<Vec<_>>().join(", "),
                inside.join("\n")
            )
        })
        .collect();
    assert!(
        cycles.is_empty(),
        "import circles between source files:\n{}",
        cycles.join("\n")
    );
}

/// ARCHITECTURE.md's "Folder layers": folder → its children from top to bottom.
fn folder_layers() -> BTreeMap<String, Vec<String>> {
    let doc =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("ARCHITECTURE.md"))
            .unwrap();
    let section = doc
        .split("\n## Folder layers")
        .nth(1)
        .expect("ARCHITECTURE.md has a \"Folder layers\" section");
    let section = section.split("\n## ").next().unwrap();
    let mut out = BTreeMap::new();
    for line in section.lines() {
        let Some(rest) = line.strip_prefix("- `src/") else {
            continue;
        };
        let (folder, units) = rest
            .split_once("/`:")
            .expect("- `src/FOLDER/`: `a` → `b` → …");
        let units = units
            .split('→')
            .map(|u| u.trim().trim_matches('`').to_string())
            .collect();
        out.insert(folder.to_string(), units);
    }
    out
}

/// The direct children of a folder's module that have files: its units.
fn units_of(g: &Graph, folder: &Module) -> BTreeSet<String> {
    g.files
        .keys()
        .filter(|m| m.len() > folder.len() && m.starts_with(folder))
        .map(|m| m[folder.len()].clone())
        .collect()
}

/// A top-to-bottom order of a folder's units that its files' uses allow (users first).
fn suggest(g: &Graph, folder: &Module, units: &BTreeSet<String>) -> String {
    let unit_of = |m: &Module| {
        (m.len() > folder.len() && m.starts_with(folder)).then(|| m[folder.len()].clone())
    };
    let mut uses: BTreeMap<String, BTreeSet<String>> =
        units.iter().map(|u| (u.clone(), BTreeSet::new())).collect();
    for (from, tos) in &g.edges {
        for to in tos {
            if let (Some(a), Some(b)) = (unit_of(from), unit_of(to)) {
                if a != b {
                    uses.get_mut(&a).unwrap().insert(b);
                }
            }
        }
    }
    let mut order = Vec::new();
    let mut left: BTreeSet<String> = units.clone();
    while !left.is_empty() {
        // A unit no remaining unit uses goes next.
        let next = left
            .iter()
            .find(|u| !left.iter().any(|o| uses[o].contains(*u)))
            .cloned()
            .unwrap_or_else(|| left.iter().next().unwrap().clone());
        left.remove(&next);
        order.push(format!("`{next}`"));
    }
    order.join(" → ")
}

#[test]
fn every_file_uses_only_the_layers_below_it_in_its_folder() {
    let g = Graph::of(&src());
    let layers = folder_layers();
    let mut bad = Vec::new();
    // Every folder below src/ with two or more units has a line.
    let folders: BTreeSet<Module> = g
        .files
        .keys()
        .filter(|m| m.len() >= 2)
        .map(|m| m[..m.len() - 1].to_vec())
        .flat_map(|f| (1..=f.len()).map(move |k| f[..k].to_vec()))
        .collect();
    for folder in &folders {
        let units = units_of(&g, folder);
        if units.len() < 2 {
            continue;
        }
        let key = folder.join("/");
        match layers.get(&key) {
            None => bad.push(format!(
                "src/{key}/ has no line in ARCHITECTURE.md's \"Folder layers\"; one its uses allow:\n- `src/{key}/`: {}",
                suggest(&g, folder, &units)
            )),
            Some(order) => {
                let listed: BTreeSet<String> = order.iter().cloned().collect();
                if listed != units {
                    bad.push(format!(
                        "src/{key}/: ARCHITECTURE.md lists {order:?}, the folder holds {units:?}"
                    ));
                }
            }
        }
    }
    for (from, tos) in &g.edges {
        for to in tos {
            // The folder both are in, and the unit each is in there.
            let common = from.iter().zip(to).take_while(|(a, b)| a == b).count();
            if common >= from.len() || common >= to.len() {
                continue; // one is the other's folder (its mod.rs)
            }
            let folder = from[..common].join("/");
            let Some(order) = layers.get(&folder) else {
                continue;
            };
            let pos = |u: &str| order.iter().position(|x| x == u);
            if let (Some(a), Some(b)) = (pos(&from[common]), pos(&to[common])) {
                if a > b {
                    bad.push(format!(
                        "{} uses {}, which ARCHITECTURE.md places above it in src/{folder}/",
                        name(from),
                        name(to)
                    ));
                }
            }
        }
    }
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

#[test]
fn no_source_file_has_more_than_600_lines_outside_its_tests() {
    let mut files = Vec::new();
    graph::rust_files(&src(), &mut files);
    let mut long = Vec::new();
    for f in files {
        if f.file_stem().is_some_and(|s| s == "tests") {
            continue;
        }
        let n = graph::code_lines(&std::fs::read_to_string(&f).unwrap());
        if n > 600 {
            long.push(format!("{}: {n} lines", f.display()));
        }
    }
    assert!(
        long.is_empty(),
        "source files over 600 lines (tests aside):\n{}",
        long.join("\n")
    );
}

#[test]
fn the_graph_reader_sees_circles_and_skips_comments_strings_and_tests() {
    let dir = tempfile::tempdir().unwrap();
    let src = dir.path();
    std::fs::create_dir_all(src.join("a")).unwrap();
    std::fs::write(src.join("lib.rs"), "pub mod a;\npub mod b;\n").unwrap();
    std::fs::write(
        src.join("a/mod.rs"),
        "mod x;\nmod y;\npub use x::X;\npub use self::y::Y;\n",
    )
    .unwrap();
    // x uses y in code; y names x only in a comment, a string, a char and a test.
    std::fs::write(src.join("a/x.rs"), "use super::y::Y;\npub struct X(Y);\n").unwrap();
    std::fs::write(
        src.join("a/y.rs"),
        "// super::x::X\npub struct Y;\nconst S: &str = \"super::x::X\";\nconst C: char = '\"';\n\
         #[cfg(test)]\nmod tests { use super::super::x::X; }\n",
    )
    .unwrap();
    std::fs::write(src.join("b.rs"), "use crate::a::X;\n").unwrap();
    let g = Graph::of(src);
    assert!(g.cycles().is_empty(), "{:?}", g.cycles());
    let m = |s: &str| s.split("::").map(String::from).collect::<Module>();
    assert!(g.edges[&m("a::x")].contains(&m("a::y")));
    assert!(
        g.edges[&m("b")].contains(&m("a::x")),
        "a re-export resolves to its child"
    );
    assert!(g.edges[&m("a")].is_empty(), "re-exports are no edges");
    // A deliberate circle: y now uses x in code.
    std::fs::write(
        src.join("a/y.rs"),
        "pub struct Y;\nfn f() { let _ = crate::a::x::X; }\n",
    )
    .unwrap();
    let g = Graph::of(src);
    assert_eq!(g.cycles(), vec![vec![m("a::x"), m("a::y")]]);
    // Group imports are followed member by member.
    std::fs::write(
        src.join("a/y.rs"),
        "use super::{x::{X}, y};\npub struct Y;\n",
    )
    .unwrap();
    let g = Graph::of(src);
    assert_eq!(g.cycles().len(), 1);
}

/// The Python package's modules and the package modules each imports (`from .m import`,
/// `from spark_rover.m import`, `import spark_rover.m`, `from . import m`), anywhere in the file.
fn python_imports() -> BTreeMap<String, BTreeSet<String>> {
    let pkg = Path::new(env!("CARGO_MANIFEST_DIR")).join("python/spark_rover");
    let mut modules = BTreeMap::new();
    let names: BTreeSet<String> = std::fs::read_dir(&pkg)
        .unwrap()
        .filter_map(|e| {
            let p = e.unwrap().path();
            (p.extension().is_some_and(|e| e == "py"))
                .then(|| p.file_stem().unwrap().to_string_lossy().into_owned())
        })
        .collect();
    for n in &names {
        let text = std::fs::read_to_string(pkg.join(format!("{n}.py"))).unwrap();
        let mut uses = BTreeSet::new();
        for line in text.lines() {
            let line = line.split('#').next().unwrap().trim();
            let target = if let Some(r) = line.strip_prefix("from ") {
                let (module, what) = r.split_once(" import ").unwrap_or((r, ""));
                let module = module.trim();
                let module = module
                    .strip_prefix("spark_rover")
                    .map(|m| m.trim_start_matches('.'))
                    .or_else(|| module.strip_prefix('.'))
                    .map(str::to_string);
                match module.as_deref() {
                    Some("") => what
                        .split(',')
                        .map(|w| w.split_whitespace().next().unwrap_or("").to_string())
                        .collect(),
                    Some(m) => vec![m.split('.').next().unwrap().to_string()],
                    None => vec![],
                }
            } else if let Some(r) = line.strip_prefix("import spark_rover.") {
                vec![r.split(['.', ' ']).next().unwrap().to_string()]
            } else {
                vec![]
            };
            for t in target {
                if names.contains(&t) && &t != n && t != "__init__" {
                    uses.insert(t);
                }
            }
        }
        modules.insert(n.clone(), uses);
    }
    modules
}

#[test]
fn no_python_module_is_in_an_import_circle() {
    let g = python_imports();
    let mut bad = Vec::new();
    // Small graph: a module is in a circle when it reaches itself.
    for start in g.keys() {
        let mut seen = BTreeSet::new();
        let mut todo: Vec<&String> = g[start].iter().collect();
        while let Some(m) = todo.pop() {
            if m == start {
                bad.push(start.clone());
                break;
            }
            if seen.insert(m.clone()) {
                todo.extend(g.get(m).into_iter().flatten());
            }
        }
    }
    assert!(
        bad.is_empty(),
        "Python modules in an import circle: {bad:?} ({g:?})"
    );
}
