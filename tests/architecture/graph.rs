//! The crate's sources as a graph of files: which file's code names which other file's module.
//!
//! A file's code is its text with comments, strings and character literals blanked and its
//! `#[cfg(test)]` and `#[cfg(doc)]` items cut. Every path in it that starts with `crate::`,
//! `super::` or `self::`, or with the name of one of the file's own child modules, is followed
//! down the module tree as far as files exist; the file reached is an edge. A folder's
//! re-exports of its own children (`pub use child::…;` in its `mod.rs` or `lib.rs`) are its
//! public face and no dependency of its items, so they are not edges.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// A module path (`["record", "write", "writer"]`); the crate root is empty.
pub type Module = Vec<String>;

/// The crate's source files by module, and the edges between them.
pub struct Graph {
    pub files: BTreeMap<Module, PathBuf>,
    pub edges: BTreeMap<Module, BTreeSet<Module>>,
}

pub fn name(m: &Module) -> String {
    if m.is_empty() {
        "crate".to_string()
    } else {
        m.join("::")
    }
}

/// The text with comments, strings and character literals replaced by spaces.
pub fn blank(text: &str) -> String {
    let b = text.as_bytes();
    let mut out = b.to_vec();
    let ident = |c: u8| c.is_ascii_alphanumeric() || c == b'_';
    let mut i = 0;
    let wipe = |out: &mut Vec<u8>, from: usize, to: usize| {
        for c in &mut out[from..to.min(b.len())] {
            if *c != b'\n' {
                *c = b' ';
            }
        }
    };
    while i < b.len() {
        let c = b[i];
        if c == b'/' && b.get(i + 1) == Some(&b'/') {
            let end = text[i..].find('\n').map_or(b.len(), |e| i + e);
            wipe(&mut out, i, end);
            i = end;
        } else if c == b'/' && b.get(i + 1) == Some(&b'*') {
            let (mut depth, mut j) = (1, i + 2);
            while j < b.len() && depth > 0 {
                if b[j] == b'/' && b.get(j + 1) == Some(&b'*') {
                    depth += 1;
                    j += 2;
                } else if b[j] == b'*' && b.get(j + 1) == Some(&b'/') {
                    depth -= 1;
                    j += 2;
                } else {
                    j += 1;
                }
            }
            wipe(&mut out, i, j);
            i = j;
        } else if (c == b'r' || c == b'b')
            && (i == 0 || !ident(b[i - 1]))
            && raw_string_start(&b[i..]).is_some()
        {
            let (hashes, open) = raw_string_start(&b[i..]).unwrap();
            let close: Vec<u8> = std::iter::once(b'"')
                .chain(std::iter::repeat_n(b'#', hashes))
                .collect();
            let body = i + open;
            let end = b[body..]
                .windows(close.len())
                .position(|w| w == close.as_slice())
                .map_or(b.len(), |p| body + p + close.len());
            wipe(&mut out, i, end);
            i = end;
        } else if c == b'"' {
            let mut j = i + 1;
            while j < b.len() && b[j] != b'"' {
                j += if b[j] == b'\\' { 2 } else { 1 };
            }
            wipe(&mut out, i, j + 1);
            i = j + 1;
        } else if c == b'\'' {
            // A character literal ('x', '\n', '\u{..}'), else a lifetime or label.
            let end = if b.get(i + 1) == Some(&b'\\') {
                b[i + 2..]
                    .iter()
                    .position(|&x| x == b'\'')
                    .map(|p| i + 2 + p)
            } else {
                let ch_len = text[i + 1..].chars().next().map_or(1, char::len_utf8);
                (b.get(i + 1 + ch_len) == Some(&b'\'')).then_some(i + 1 + ch_len)
            };
            match end {
                Some(e) => {
                    wipe(&mut out, i, e + 1);
                    i = e + 1;
                }
                None => i += 1,
            }
        } else {
            i += 1;
        }
    }
    String::from_utf8(out).expect("blanking keeps UTF-8 (only ASCII is written)")
}

/// `r"`, `r#"`, `br"`, `b"`…: the number of hashes and the length of the opening.
fn raw_string_start(b: &[u8]) -> Option<(usize, usize)> {
    let mut j = 0;
    if b.first() == Some(&b'b') {
        j += 1;
        if b.get(j) == Some(&b'"') {
            return Some((0, j + 1));
        }
    }
    if b.get(j) != Some(&b'r') {
        return None;
    }
    j += 1;
    let hashes = b[j..].iter().take_while(|&&c| c == b'#').count();
    (b.get(j + hashes) == Some(&b'"')).then_some((hashes, j + hashes + 1))
}

/// The end (exclusive) of the item starting at `from`: through its `;` or its `{…}` block,
/// whichever comes first.
fn item_end(code: &str, from: usize) -> usize {
    let b = code.as_bytes();
    let mut depth = 0usize;
    for (k, &c) in b.iter().enumerate().skip(from) {
        match c {
            b'{' => depth += 1,
            b'}' => {
                depth = depth.saturating_sub(1);
                if depth == 0 {
                    return k + 1;
                }
            }
            b';' if depth == 0 => return k + 1,
            _ => {}
        }
    }
    b.len()
}

/// The code with every `#[cfg(test)]` and `#[cfg(doc)]` item cut.
pub fn without_test_items(code: &str) -> String {
    let mut out = code.to_string();
    for attr in ["#[cfg(test)]", "#[cfg(doc)]"] {
        while let Some(at) = out.find(attr) {
            let end = item_end(&out, at + attr.len());
            out.replace_range(at..end, "");
        }
    }
    out
}

/// The number of lines of a file that are not in `#[cfg(test)]` items.
pub fn code_lines(text: &str) -> usize {
    let code = blank(text);
    let mut lines = text.lines().count();
    let mut from = 0;
    while let Some(at) = code[from..].find("#[cfg(test)]").map(|p| from + p) {
        let end = item_end(&code, at + "#[cfg(test)]".len());
        lines -= code[at..end].lines().count();
        from = end;
    }
    lines
}

fn module_of(src: &Path, file: &Path) -> Module {
    let rel = file.strip_prefix(src).unwrap().with_extension("");
    let mut parts: Module = rel
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    if parts.last().is_some_and(|p| p == "mod") || parts == ["lib"] {
        parts.pop();
    }
    parts
}

pub fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

/// The paths a `::`-separated path continuing at `code[at..]` names: `a::b`, or each member of
/// a group `{a, b::{c, d}}`.
fn continuations(code: &str, at: usize) -> Vec<Vec<String>> {
    let rest = &code[at..];
    let trimmed = rest.trim_start();
    let at = at + rest.len() - trimmed.len();
    if trimmed.starts_with('{') {
        let end = item_end(code, at);
        let inner = &code[at + 1..end - 1];
        let mut out = Vec::new();
        let (mut depth, mut start) = (0, 0);
        for (k, c) in inner
            .char_indices()
            .chain(std::iter::once((inner.len(), ',')))
        {
            match c {
                '{' => depth += 1,
                '}' => depth -= 1,
                ',' if depth == 0 => {
                    let member = inner[start..k].trim();
                    if !member.is_empty() {
                        let text = format!("{member} ");
                        out.extend(continuations(&text, 0));
                    }
                    start = k + 1;
                }
                _ => {}
            }
        }
        return out;
    }
    let seg: String = trimmed
        .chars()
        .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
        .collect();
    if seg.is_empty() {
        return vec![Vec::new()];
    }
    let after = at + seg.len();
    if code[after..].starts_with("::") {
        continuations(code, after + 2)
            .into_iter()
            .map(|mut tail| {
                tail.insert(0, seg.clone());
                tail
            })
            .collect()
    } else {
        vec![vec![seg]]
    }
}

impl Graph {
    pub fn of(src: &Path) -> Graph {
        let mut all = Vec::new();
        rust_files(src, &mut all);
        let mut files = BTreeMap::new();
        for f in all {
            let stem = f.file_stem().unwrap().to_string_lossy().into_owned();
            if f == src.join("main.rs") || stem == "tests" {
                continue;
            }
            files.insert(module_of(src, &f), f);
        }
        // What each folder re-exports from its children: name → the child's module that
        // defines it (followed through re-exports of re-exports below).
        let mut reexports: BTreeMap<Module, BTreeMap<String, Module>> = BTreeMap::new();
        for (module, path) in &files {
            if !(path.ends_with("mod.rs") || path.ends_with("lib.rs")) {
                continue;
            }
            let code = without_test_items(&blank(&std::fs::read_to_string(path).unwrap()));
            let map = reexports.entry(module.clone()).or_default();
            for (at, _) in code.match_indices("use ") {
                let before = code[..at].trim_end();
                if !(before.ends_with("pub") || before.ends_with(')')) {
                    continue;
                }
                for tail in continuations(&code, at + 4) {
                    let tail: Vec<String> = tail.into_iter().filter(|s| s != "self").collect();
                    let Some((last, dirs)) = tail.split_last() else {
                        continue;
                    };
                    if dirs.is_empty() || !files.contains_key(&child_of(module, &dirs[0])) {
                        continue;
                    }
                    let target = resolve(module, dirs, &files, &BTreeMap::new());
                    map.insert(last.clone(), target);
                }
            }
        }
        let mut edges = BTreeMap::new();
        for (module, path) in &files {
            let text = std::fs::read_to_string(path).unwrap();
            let mut code = without_test_items(&blank(&text));
            let is_folder = path.ends_with("mod.rs") || path.ends_with("lib.rs");
            if is_folder {
                code = strip_child_reexports(&code, module, &files);
            }
            let mut out = BTreeSet::new();
            let bytes = code.as_bytes();
            for (k, _) in code.match_indices("::") {
                // The segment before `::`, when it starts a path.
                let start = code[..k]
                    .rfind(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
                    .map_or(0, |p| p + 1);
                if start == k || (start >= 1 && bytes[start - 1] == b':') {
                    continue;
                }
                let first = &code[start..k];
                let base: Option<Module> = match first {
                    "crate" => Some(Vec::new()),
                    "super" => Some(module[..module.len().saturating_sub(1)].to_vec()),
                    "self" => Some(module.clone()),
                    child if is_folder && files.contains_key(&child_of(module, child)) => {
                        Some(child_of(module, child))
                    }
                    _ => None,
                };
                let Some(base) = base else { continue };
                for tail in continuations(&code, k + 2) {
                    let target = resolve(&base, &tail, &files, &reexports);
                    if &target != module {
                        out.insert(target);
                    }
                }
            }
            edges.insert(module.clone(), out);
        }
        Graph { files, edges }
    }

    /// Every cycle's files (strongly connected components of more than one file).
    pub fn cycles(&self) -> Vec<Vec<Module>> {
        // Tarjan's algorithm, iterative over a small graph: recursion is fine here.
        struct T<'a> {
            g: &'a Graph,
            index: BTreeMap<Module, usize>,
            low: BTreeMap<Module, usize>,
            stack: Vec<Module>,
            on: BTreeSet<Module>,
            out: Vec<Vec<Module>>,
        }
        fn visit(t: &mut T<'_>, v: &Module) {
            let n = t.index.len();
            t.index.insert(v.clone(), n);
            t.low.insert(v.clone(), n);
            t.stack.push(v.clone());
            t.on.insert(v.clone());
            for w in t.g.edges.get(v).into_iter().flatten() {
                if !t.g.files.contains_key(w) {
                    continue;
                }
                if !t.index.contains_key(w) {
                    visit(t, w);
                    let lw = t.low[w];
                    let lv = t.low.get_mut(v).unwrap();
                    *lv = (*lv).min(lw);
                } else if t.on.contains(w) {
                    let iw = t.index[w];
                    let lv = t.low.get_mut(v).unwrap();
                    *lv = (*lv).min(iw);
                }
            }
            if t.low[v] == t.index[v] {
                let mut comp = Vec::new();
                loop {
                    let w = t.stack.pop().unwrap();
                    t.on.remove(&w);
                    let done = &w == v;
                    comp.push(w);
                    if done {
                        break;
                    }
                }
                if comp.len() > 1 {
                    comp.sort();
                    t.out.push(comp);
                }
            }
        }
        let mut t = T {
            g: self,
            index: BTreeMap::new(),
            low: BTreeMap::new(),
            stack: Vec::new(),
            on: BTreeSet::new(),
            out: Vec::new(),
        };
        for v in self.files.keys() {
            if !t.index.contains_key(v) {
                visit(&mut t, v);
            }
        }
        t.out
    }
}

fn child_of(module: &Module, child: &str) -> Module {
    let mut m = module.clone();
    m.push(child.to_string());
    m
}

/// The deepest module with a file along `base::tail`; an item a folder re-exports resolves
/// to the child that defines it.
fn resolve(
    base: &Module,
    tail: &[String],
    files: &BTreeMap<Module, PathBuf>,
    reexports: &BTreeMap<Module, BTreeMap<String, Module>>,
) -> Module {
    let mut cur = base.clone();
    for seg in tail {
        match seg.as_str() {
            "super" => {
                cur.pop();
            }
            "self" => {}
            s => {
                let next = child_of(&cur, s);
                if files.contains_key(&next) {
                    cur = next;
                } else {
                    // Followed through at most a few folders of re-exports.
                    for _ in 0..8 {
                        match reexports.get(&cur).and_then(|m| m.get(s)) {
                            Some(target) if target != &cur => cur = target.clone(),
                            _ => break,
                        }
                    }
                    break;
                }
            }
        }
    }
    cur
}

/// `code` without its `pub use child::…;` / `pub(crate) use child::…;` statements that re-export
/// the folder's own children.
fn strip_child_reexports(code: &str, module: &Module, files: &BTreeMap<Module, PathBuf>) -> String {
    let mut out = code.to_string();
    let mut from = 0;
    while let Some(at) = out[from..].find("pub").map(|p| from + p) {
        let rest = &out[at + 3..];
        let after_vis = if rest.starts_with('(') {
            rest.find(')').map_or(0, |p| p + 1)
        } else {
            0
        };
        let tail = rest[after_vis..].trim_start();
        let is_word_start = at == 0 || !out.as_bytes()[at - 1].is_ascii_alphanumeric();
        if is_word_start && tail.starts_with("use ") {
            let path = tail["use ".len()..].trim_start();
            let path = path.strip_prefix("self::").unwrap_or(path);
            let first: String = path
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                .collect();
            if files.contains_key(&child_of(module, &first)) {
                let end = item_end(&out, at);
                out.replace_range(at..end, "");
                continue;
            }
        }
        from = at + 3;
    }
    out
}
