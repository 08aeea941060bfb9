//! Docs and `--help` stand on their own: no reference a user cannot follow — no "SPEC §N" or
//! "SPEC.md" (a specification users do not have), no "issue N" (a tracker they cannot see), no
//! tracker-numbered flag (`--issue5-readings` is only a hidden alias of `--earlier-readings`).
//! The same holds for what `cargo doc` shows a library user (every `//!` and `///` line under
//! src/), for the Python package's docstrings and comments, and for public names.

use clap::CommandFactory;

/// The references found in `text`, as `what: excerpt`.
fn references(text: &str) -> Vec<String> {
    let mut found: Vec<usize> = Vec::new();
    let lower = text.to_lowercase();
    for (i, _) in lower
        .match_indices("spec §")
        .chain(lower.match_indices("spec.md"))
    {
        // "SPEC" in capitals only: "spec" is an ordinary word.
        if text[i..].starts_with("SPEC") {
            found.push(i);
        }
    }
    for (i, _) in lower.match_indices("issue") {
        if lower[..i].ends_with(|c: char| c.is_alphanumeric()) {
            continue; // "tissue"
        }
        let rest = &lower[i + "issue".len()..];
        let rest = rest.strip_prefix('s').unwrap_or(rest);
        if rest.starts_with(' ') && rest[1..].starts_with(|c: char| c.is_ascii_digit()) {
            found.push(i);
        }
        if rest.starts_with(|c: char| c.is_ascii_digit()) {
            found.push(i);
        }
    }
    for (i, _) in lower.match_indices("--issue") {
        found.push(i);
    }
    // "SPEC" as a word in capitals: the specification users do not have.
    for (i, _) in text.match_indices("SPEC") {
        let before = text[..i].chars().next_back();
        let after = text[i + 4..].chars().next();
        let word = |c: Option<char>| c.is_some_and(|c| c.is_alphanumeric() || c == '_');
        if !word(before) && !word(after) {
            found.push(i);
        }
    }
    found.sort();
    found.dedup();
    found.into_iter().map(|i| excerpt(text, i)).collect()
}

fn excerpt(text: &str, i: usize) -> String {
    let start = text[..i].char_indices().rev().nth(30).map_or(0, |(j, _)| j);
    let end = text[i..]
        .char_indices()
        .nth(40)
        .map_or(text.len(), |(j, _)| i + j);
    text[start..end].replace('\n', " ")
}

#[test]
fn the_check_finds_each_kind_of_reference() {
    assert_eq!(references("as SPEC §8 says").len(), 1);
    assert_eq!(references("see ../shared/SPEC.md").len(), 1);
    assert_eq!(references("before issue 12, and Issue 5").len(), 2);
    assert_eq!(references("issues 5/12").len(), 1);
    assert!(!references("`--issue5-readings`").is_empty());
    assert!(references("the spec § of a file, no issue here, an issue: none, tissue 5").is_empty());
    assert_eq!(references("(SPEC 9) and SPEC: x").len(), 2);
    assert!(references("SPECIAL, MY_SPEC").is_empty());
}

#[test]
fn readme_and_docs_cite_nothing_a_user_does_not_have() {
    let root = env!("CARGO_MANIFEST_DIR");
    let mut files = vec!["README.md".to_string(), "ARCHITECTURE.md".to_string()];
    for dir in ["docs", "assets"] {
        let mut names: Vec<String> = std::fs::read_dir(format!("{root}/{dir}"))
            .unwrap()
            .filter_map(|e| {
                let name = e.unwrap().file_name().to_string_lossy().into_owned();
                name.ends_with(".md").then(|| format!("{dir}/{name}"))
            })
            .collect();
        names.sort();
        files.extend(names);
    }
    let mut bad = Vec::new();
    for file in files.iter() {
        let text = std::fs::read_to_string(format!("{root}/{file}")).unwrap();
        for r in references(&text) {
            bad.push(format!("{file}: …{r}…"));
        }
    }
    assert!(
        bad.is_empty(),
        "references a user cannot follow:\n{}",
        bad.join("\n")
    );
}

#[test]
fn no_subcommand_s_help_cites_what_a_user_does_not_have() {
    fn walk(cmd: &mut clap::Command, path: String, bad: &mut Vec<String>) {
        let help = cmd.render_long_help().to_string();
        for r in references(&help) {
            bad.push(format!("{path} --help: …{r}…"));
        }
        for sub in cmd.get_subcommands_mut() {
            let name = format!("{path} {}", sub.get_name());
            walk(sub, name, bad);
        }
    }
    let mut cmd = spark_rover::cli::Cli::command();
    cmd.build();
    let mut bad = Vec::new();
    walk(&mut cmd, "spark-rover".into(), &mut bad);
    assert!(
        bad.is_empty(),
        "references a user cannot follow:\n{}",
        bad.join("\n")
    );
}

#[test]
fn the_old_flag_name_still_works_but_is_not_shown() {
    use clap::Parser;
    let args = ["spark-rover", "experiment", "spark", "--issue5-readings"];
    let cli = spark_rover::cli::Cli::try_parse_from(args).unwrap();
    let spark_rover::cli::Command::Experiment(
        spark_rover::cli::experiment::ExperimentCommand::Spark(a),
    ) = cli.command
    else {
        panic!("not experiment spark");
    };
    assert!(a.earlier_readings);
    let mut cmd = spark_rover::cli::Cli::command();
    let help = cmd
        .find_subcommand_mut("experiment")
        .and_then(|e| e.find_subcommand_mut("spark"))
        .unwrap()
        .render_long_help()
        .to_string();
    assert!(
        help.contains("--earlier-readings") && !help.contains("issue5"),
        "{help}"
    );
}

/// Every `cargo install` line in README and docs pins `Cargo.lock`'s versions (`--locked`):
/// without it Cargo resolves newer dependency versions than the tests ran with.
#[test]
fn every_install_line_is_locked() {
    let root = env!("CARGO_MANIFEST_DIR");
    let mut files = vec!["README.md".to_string()];
    for entry in std::fs::read_dir(format!("{root}/docs")).unwrap() {
        let name = entry.unwrap().file_name().to_string_lossy().into_owned();
        if name.ends_with(".md") {
            files.push(format!("docs/{name}"));
        }
    }
    let mut seen = 0;
    let mut bad = Vec::new();
    for file in &files {
        let text = std::fs::read_to_string(format!("{root}/{file}")).unwrap();
        for (i, _) in text.match_indices("cargo install") {
            seen += 1;
            let line_end = text[i..].find('`').map_or(text.len(), |j| i + j);
            if !text[i..line_end].contains("--locked") {
                bad.push(format!("{file}: {}", &text[i..line_end]));
            }
        }
    }
    assert!(seen > 0, "README gives no cargo install line");
    assert!(
        bad.is_empty(),
        "unlocked install lines:\n{}",
        bad.join("\n")
    );
}

fn files_under(dir: &std::path::Path, ext: &str, out: &mut Vec<std::path::PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            files_under(&p, ext, out);
        } else if p.extension().is_some_and(|e| e == ext) {
            out.push(p);
        }
    }
}

#[test]
fn no_doc_comment_cites_what_a_user_does_not_have() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut bad = Vec::new();
    let mut rust = Vec::new();
    files_under(&root.join("src"), "rs", &mut rust);
    for f in rust {
        let text = std::fs::read_to_string(&f).unwrap();
        for (n, line) in text.lines().enumerate() {
            let t = line.trim_start();
            if t.starts_with("///") || t.starts_with("//!") {
                for r in references(t) {
                    bad.push(format!("{}:{}: {r}", f.display(), n + 1));
                }
            }
        }
    }
    // Python: docstrings and comments are what help() and a reader see; the whole file.
    let mut python = Vec::new();
    files_under(&root.join("python"), "py", &mut python);
    for f in python {
        let text = std::fs::read_to_string(&f).unwrap();
        for (n, line) in text.lines().enumerate() {
            for r in references(line) {
                bad.push(format!("{}:{}: {r}", f.display(), n + 1));
            }
        }
    }
    assert!(
        bad.is_empty(),
        "doc comments citing SPEC or an issue:\n{}",
        bad.join("\n")
    );
}

#[test]
fn no_name_in_the_code_carries_an_issue_number() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    files_under(&root.join("src"), "rs", &mut files);
    files_under(&root.join("python"), "py", &mut files);
    let mut bad = Vec::new();
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap();
        for (n, line) in text.lines().enumerate() {
            // Names only: the hidden `issue5-readings` alias is a string, not a name.
            let code = line.split("//").next().unwrap();
            let lower = code.to_lowercase();
            for (i, _) in lower.match_indices("issue") {
                let rest = &lower[i + 5..];
                let rest = rest.strip_prefix('_').unwrap_or(rest);
                let in_string = code[..i].matches('"').count() % 2 == 1;
                if rest.starts_with(|c: char| c.is_ascii_digit()) && !in_string {
                    bad.push(format!("{}:{}: {}", f.display(), n + 1, line.trim()));
                }
            }
        }
    }
    assert!(
        bad.is_empty(),
        "names with an issue number:\n{}",
        bad.join("\n")
    );
}
