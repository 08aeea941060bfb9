//! `spark-rover reproduce --quick` end to end: the report and its figures are written, every
//! section names its regeneration command, and bad input exits 2.

mod common;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use common::bin;

/// The folder of one `reproduce --quick` run, shared by the tests that read its report (the
/// run takes seconds; the tests only read what it wrote). A fresh folder per test process
/// (under nextest every test is one), made where `reproduce` must make it (it does not exist
/// yet), inside a temporary folder under the target folder (`CARGO_TARGET_TMPDIR`). The
/// `TempDir` lives in a static, which is never dropped: the folder outlives the tests and is
/// left there, to look at after a failure, until a later run more than an hour on removes it
/// ([`remove_stale_reports`]).
fn quick_report() -> &'static Path {
    static REPORT: OnceLock<(tempfile::TempDir, PathBuf)> = OnceLock::new();
    let (_, report) = REPORT.get_or_init(|| {
        remove_stale_reports(Path::new(env!("CARGO_TARGET_TMPDIR")));
        let dir = tempfile::Builder::new()
            .prefix("cli_reproduce-")
            .tempdir_in(env!("CARGO_TARGET_TMPDIR"))
            .unwrap();
        let report = dir.path().join("report");
        common::succeed(bin().args(["reproduce", "--quick", "--out"]).arg(&report));
        (dir, report)
    });
    report
}

/// Remove the `cli_reproduce-*` folders of earlier runs last touched over an hour ago (a
/// concurrent test process's folder is younger, so it is left alone).
fn remove_stale_reports(tmp: &Path) {
    let Ok(entries) = std::fs::read_dir(tmp) else {
        return;
    };
    let hour = std::time::Duration::from_secs(3600);
    for e in entries.flatten() {
        let stale = e
            .metadata()
            .and_then(|m| m.modified())
            .is_ok_and(|t| t.elapsed().is_ok_and(|age| age > hour));
        if stale
            && e.file_name()
                .to_string_lossy()
                .starts_with("cli_reproduce-")
        {
            let _ = std::fs::remove_dir_all(e.path());
        }
    }
}

#[test]
fn quick_reproduction_writes_the_report_and_figures() {
    let dir = quick_report();
    let md = std::fs::read_to_string(dir.join("REPORT.md")).unwrap();
    for title in [
        "Table 7.1",
        "Fig. 7.6",
        "Fig. 7.8",
        "(7.4, 7.5, Figs. 7.3, 7.7)",
        "Table 7.2",
        "Table 7.3",
    ] {
        assert!(md.contains(title), "{title} missing");
    }
    // The Turing results agree with the chapter (the experiments' verdicts are computed too,
    // and may say they differ).
    let turing = &md[md.find("## Turing").unwrap()..md.find("## Table 7.2").unwrap()];
    assert!(!turing.contains("**Agreement.** Differ"), "{turing}");
    // One recording per controller, each a finished MCAP file named in the report.
    for rec in [
        "basic-spark-testing.mcap",
        "random-spark-testing.mcap",
        "spark-learned-spark-testing.mcap",
        "representation-learned-unknown.mcap",
    ] {
        let bytes = std::fs::read(dir.join(rec)).unwrap();
        assert_eq!(&bytes[..8], b"\x89MCAP0\r\n", "{rec}");
        assert!(md.contains(rec), "{rec} not named in the report");
    }
    // The viewers' layouts beside the recordings, as `spark-rover layout` prints them, and
    // named in the report.
    for viewer in spark_rover::record::layout::Viewer::ALL {
        let name = viewer.file_name();
        let text = std::fs::read_to_string(dir.join(name)).unwrap();
        assert_eq!(
            text,
            spark_rover::record::layout::LayoutSpec::default().json(viewer),
            "{name}"
        );
        assert!(md.contains(name), "{name} not named in the report");
    }
    // Every figure the report shows exists and is a PNG.
    for line in md.lines().filter(|l| l.starts_with("![")) {
        let file = &line[line.find("](").unwrap() + 2..line.len() - 1];
        let bytes = std::fs::read(dir.join(file)).unwrap();
        assert_eq!(&bytes[..4], b"\x89PNG", "{file}");
    }
    // Each result section (every "## " heading but the reading guide and the summary) says
    // how to regenerate it.
    assert!(md.contains("\n## How to read this report\n"));
    assert!(md.contains("\n## Summary\n"));
    assert_eq!(
        md.matches("Regenerate: `spark-rover").count(),
        md.matches("\n## ").count() - 2
    );
}

#[test]
fn zero_seeds_or_an_unwritable_folder_exit_2() {
    let out = bin()
        .args(["reproduce", "--seeds", "0", "--out", "/tmp"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let out = bin()
        .args(["reproduce", "--quick", "--out", "/proc/not-here"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
}

/// The section of REPORT.md whose heading starts with `title`, up to the next heading.
fn section<'a>(md: &'a str, title: &str) -> &'a str {
    let start = md
        .find(&format!("\n## {title}"))
        .unwrap_or_else(|| panic!("no section {title}"));
    let rest = &md[start + 1..];
    &rest[..rest[3..].find("\n## ").map_or(rest.len(), |i| i + 3)]
}

/// Run a section's `Regenerate: `spark-rover …`` command in `dir`; its stdout.
fn regenerate(section: &str, dir: &std::path::Path) -> String {
    let line = section
        .lines()
        .find_map(|l| l.strip_prefix("Regenerate: `"))
        .expect("a Regenerate line");
    let command = line.strip_suffix('`').unwrap();
    let mut words = command.split_whitespace();
    assert_eq!(words.next(), Some("spark-rover"), "{command}");
    let out = common::succeed(
        std::process::Command::new(env!("CARGO_BIN_EXE_spark-rover"))
            .current_dir(dir)
            .args(words),
    );
    String::from_utf8(out.stdout).unwrap()
}

/// Whether `text` has a line whose whitespace-separated words start with `words`.
fn has_line(text: &str, words: &[&str]) -> bool {
    text.lines().any(|l| {
        l.split_whitespace()
            .take(words.len())
            .eq(words.iter().copied())
    })
}

#[test]
fn the_turing_sections_regenerate_commands_give_their_numbers_and_figures() {
    let report = quick_report();
    let md = std::fs::read_to_string(report.join("REPORT.md")).unwrap();
    // The commands run in a folder of their own, and write their figures there.
    let dir = tempfile::tempdir().unwrap();

    // Table 7.1: each pattern's share, mean ± CI over the report's seeds.
    let table = section(&md, "Table 7.1");
    let out = regenerate(table, dir.path());
    let mut rows = 0;
    for row in table.lines().filter(|l| l.starts_with("| ")) {
        let cells: Vec<&str> = row.split('|').map(str::trim).collect();
        let (code, ours) = (cells[1], cells[3]);
        if code.parse::<u64>().is_err() {
            continue;
        }
        let mut words = vec![code];
        words.extend(ours.split_whitespace());
        assert!(
            has_line(&out, &words),
            "Table 7.1 row {row:?} not in:\n{out}"
        );
        rows += 1;
    }
    assert_eq!(rows, 4, "{table}");

    // Fig. 7.6: each subset's most frequent pattern and its share, and the figure itself.
    let subsets = section(&md, "Fig. 7.6");
    let out = regenerate(subsets, dir.path());
    let blocks: Vec<&str> = out.split("Subset ").skip(1).collect();
    assert_eq!(blocks.len(), 4, "{out}");
    for row in subsets.lines().filter(|l| l.starts_with("| ")) {
        let cells: Vec<&str> = row.split('|').map(str::trim).collect();
        let Ok(k) = cells[1].parse::<usize>() else {
            continue;
        };
        let (first, share) = (cells[4], cells[5].replace(' ', ""));
        let block = blocks[k - 1];
        let line = block
            .lines()
            .find(|l| l.split_whitespace().next() == Some(first))
            .unwrap_or_else(|| panic!("subset {k}: no {first} in {block}"));
        assert!(
            line.split_whitespace().any(|w| w == share),
            "{line} vs {share}"
        );
    }
    assert_eq!(
        std::fs::read(dir.path().join("subsets.png")).unwrap(),
        std::fs::read(report.join("fig_7_6_subsets.png")).unwrap(),
        "Fig. 7.6's command draws another figure"
    );

    // Fig. 7.8: the mean ± CI of distinct patterns over seeds, seed 1's count, the figure.
    let basins = section(&md, "Fig. 7.8");
    let out = regenerate(basins, dir.path());
    let ours = basins
        .split("distinct patterns ")
        .nth(1)
        .expect("a distinct-pattern count");
    let mean_ci: Vec<&str> = ours.split_whitespace().take(3).collect();
    let seed1 = ours
        .split("seed 1: ")
        .nth(1)
        .unwrap()
        .split(')')
        .next()
        .unwrap();
    assert!(
        out.contains(&format!("{} (mean ± 95 % CI)", mean_ci.join(" "))),
        "{mean_ci:?} not in:\n{out}"
    );
    assert!(
        out.contains(&format!("distinct patterns: {seed1} (seed 1)")),
        "{seed1} not in:\n{out}"
    );
    assert_eq!(
        std::fs::read(dir.path().join("basins.png")).unwrap(),
        std::fs::read(report.join("fig_7_8_basins.png")).unwrap(),
        "Fig. 7.8's command draws another figure"
    );
}

#[test]
fn every_figure_of_the_report_has_its_own_alt_text() {
    // The alt texts are fixed per figure; a quick report shows every one of them.
    let md = std::fs::read_to_string(quick_report().join("REPORT.md")).unwrap();
    let alts: Vec<&str> = md
        .lines()
        .filter_map(|l| l.strip_prefix("!["))
        .map(|l| &l[..l.find("](").unwrap()])
        .collect();
    assert!(alts.len() >= 12, "{alts:?}");
    let distinct: std::collections::BTreeSet<&&str> = alts.iter().collect();
    assert_eq!(distinct.len(), alts.len(), "{alts:?}");
    // One naming scheme: the chapter's figures are fig_7_N_what.png.
    for line in md.lines().filter(|l| l.starts_with("![")) {
        let file = &line[line.find("](").unwrap() + 2..line.len() - 1];
        assert!(
            file.starts_with("fig_7_")
                || file.starts_with("behaviour_weights_")
                || file == "test_curve.png"
                || file == "robustness.png",
            "{file}"
        );
    }
}

/// The robustness section's verdict gives, for every condition where learned is not below both
/// baselines with the intervals apart, the reason the noise-sweep rule gives: learned does not
/// win, or too few seeds to conclude (`--quick` runs 3 seeds, where intervals overlap).
#[test]
fn the_robustness_verdict_says_why_learned_does_not_win_by_the_rule() {
    let md = std::fs::read_to_string(quick_report().join("REPORT.md")).unwrap();
    let s = section(&md, "Robustness");
    let agreement = s
        .lines()
        .find(|l| l.starts_with("**Agreement.**"))
        .unwrap_or_else(|| panic!("no Agreement line in {s}"));
    assert!(
        agreement.contains("Learned wins in every condition")
            || agreement.contains("too few seeds to conclude")
            || agreement.contains("Too few seeds to conclude")
            || agreement.contains("does not win"),
        "{agreement}"
    );
    assert!(!agreement.contains("stops winning"), "{agreement}");
}

/// The behaviour-sets section: a row per set (the chapter's three first), a weight row per
/// behaviour of each extra set with a verdict of the stated rule, one figure per set, and a
/// verdict that names each extra behaviour.
#[test]
fn the_behaviour_sets_section_weighs_every_behaviour_of_each_set() {
    let dir = quick_report();
    let md = std::fs::read_to_string(dir.join("REPORT.md")).unwrap();
    let s = section(&md, "Behaviour sets");
    for set in spark_rover::experiment::chapter::BEHAVIOUR_SETS {
        assert!(
            s.contains(&format!("\n| {set} | ")),
            "no row for {set}: {s}"
        );
        for name in set.split(',') {
            let row = format!("| {set} | {name} | 0.250 | ");
            let line = s
                .lines()
                .find(|l| l.starts_with(&row))
                .unwrap_or_else(|| panic!("no weight row {row}: {s}"));
            assert!(
                ["down-weighted", "up-weighted", "undecided"]
                    .iter()
                    .any(|v| line.ends_with(&format!("| {v} |"))),
                "{line}"
            );
        }
    }
    assert!(s.contains("\n| optomotor,avoidance,phonotaxis | "), "{s}");
    for figure in [
        "behaviour_weights_anti_phonotaxis.png",
        "behaviour_weights_wander.png",
    ] {
        assert!(
            s.contains(&format!("]({figure})")),
            "{figure} not shown: {s}"
        );
        let bytes = std::fs::read(dir.join(figure)).unwrap();
        assert_eq!(&bytes[..4], b"\x89PNG", "{figure}");
    }
    let agreement = s
        .lines()
        .find(|l| l.starts_with("**Agreement.**"))
        .unwrap_or_else(|| panic!("no Agreement line in {s}"));
    assert!(
        agreement.contains("With anti-phonotaxis, its learned weight is"),
        "{agreement}"
    );
    assert!(
        agreement.contains("with wander, its learned weight is"),
        "{agreement}"
    );
}
