//! README's results block is what `cargo run --release -- reproduce` (README's first command,
//! with its default settings) computes, and the figures README shows (`assets/figures/`) are
//! that run's figures. Two tests check it:
//!
//! - `readme_results_are_what_reproduce_computes` runs the full `reproduce` (about three
//!   minutes on 2 cores) and compares the block between `<!-- results:begin -->` and
//!   `<!-- results:end -->` with the `README-results.md` it writes, and the figures byte for
//!   byte. It is left out of the default `cargo test --release` (which would otherwise spend
//!   most of its time on it); `.ci/run` runs it on its own with `--ignored`.
//! - `readme_block_has_the_shape_of_a_reproduction` runs `reproduce --quick` (seconds) in the
//!   default run and checks what a quick run shares with the full one: the block's first line
//!   (the command, the crate's version, `reproduce`'s default seed count), one row per section
//!   with the sections' titles in their order, the Turing row word for word (it depends on
//!   neither the seeds nor the trials), and each shipped figure drawn by `reproduce` at the
//!   same size in pixels and shown in README.
//!
//! `SPARK_ROVER_BLESS=1 cargo test --release --test readme_results -- --ignored` rewrites
//! README's block and copies the fresh figures into `assets/figures/`: the one command that
//! regenerates them.

mod common;
use std::path::{Path, PathBuf};

use common::bin;

const BEGIN: &str = "<!-- results:begin -->\n";
const END: &str = "<!-- results:end -->";
const BLESS: &str = "SPARK_ROVER_BLESS=1 cargo test --release --test readme_results -- --ignored";

fn readme_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md")
}

/// README's text and the byte range of its results block.
fn readme_and_block() -> (String, std::ops::Range<usize>) {
    let readme = std::fs::read_to_string(readme_path()).unwrap();
    let start = readme
        .find(BEGIN)
        .expect("README has no results:begin marker")
        + BEGIN.len();
    let end = readme.find(END).expect("README has no results:end marker");
    (readme, start..end)
}

/// The PNGs of `assets/figures/`.
fn shipped_figures() -> Vec<PathBuf> {
    let figures = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/figures");
    let shipped: Vec<PathBuf> = std::fs::read_dir(&figures)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "png"))
        .collect();
    assert!(!shipped.is_empty(), "assets/figures has no PNG");
    shipped
}

/// Run `reproduce ARGS --out DIR`; the `README-results.md` it wrote.
fn reproduce(args: &[&str], dir: &Path) -> String {
    common::succeed(bin().arg("reproduce").args(args).arg("--out").arg(dir));
    std::fs::read_to_string(dir.join(spark_rover::experiment::report::README_RESULTS_FILE)).unwrap()
}

/// Every shipped figure is shown in README and is one `reproduce` drew into `dir`.
fn assert_shown_and_drawn(readme: &str, shipped: &[PathBuf], dir: &Path) {
    for p in shipped {
        let name = p.file_name().unwrap();
        assert!(
            readme.contains(&format!("assets/figures/{}", name.to_string_lossy())),
            "assets/figures/{name:?} is not shown in README"
        );
        let fresh = std::fs::read(dir.join(name))
            .unwrap_or_else(|e| panic!("reproduce drew no {name:?}: {e}"));
        assert_eq!(&fresh[..4], b"\x89PNG", "{name:?}");
    }
}

/// A PNG's width and height (its IHDR chunk).
fn png_size(bytes: &[u8]) -> (u32, u32) {
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    assert_eq!(&bytes[12..16], b"IHDR");
    let be = |i: usize| u32::from_be_bytes(bytes[i..i + 4].try_into().unwrap());
    (be(16), be(20))
}

/// The title cell of each row of a block's summary table (header and rule left out).
fn row_titles(block: &str) -> Vec<&str> {
    block
        .lines()
        .filter(|l| l.starts_with("| "))
        .skip(1)
        .map(|l| l.split(" | ").next().unwrap().trim_start_matches("| "))
        .collect()
}

#[test]
#[ignore = "the full reproduction (about three minutes on 2 cores): .ci/run runs it with --ignored"]
fn readme_results_are_what_reproduce_computes() {
    let dir = tempfile::tempdir().unwrap();
    let fresh = reproduce(&[], dir.path());
    let (readme, block) = readme_and_block();
    let shipped = shipped_figures();
    if std::env::var_os("SPARK_ROVER_BLESS").is_some() {
        let updated = format!("{}{fresh}{}", &readme[..block.start], &readme[block.end..]);
        std::fs::write(readme_path(), updated).unwrap();
        for p in &shipped {
            std::fs::copy(dir.path().join(p.file_name().unwrap()), p).unwrap();
        }
        eprintln!(
            "wrote README.md's results block and {} figures",
            shipped.len()
        );
        return;
    }
    assert_shown_and_drawn(&readme, &shipped, dir.path());
    for p in &shipped {
        let name = p.file_name().unwrap();
        assert!(
            std::fs::read(p).unwrap() == std::fs::read(dir.path().join(name)).unwrap(),
            "assets/figures/{name:?} is not what `reproduce` draws; if intended: {BLESS}"
        );
    }
    assert_eq!(
        &readme[block], fresh,
        "README's results block differs from a fresh `reproduce`; if intended: {BLESS}"
    );
}

#[test]
fn readme_block_has_the_shape_of_a_reproduction() {
    let dir = tempfile::tempdir().unwrap();
    let quick = reproduce(&["--quick"], dir.path());
    let (readme, block) = readme_and_block();
    let shown = &readme[block];
    let hint = format!("if intended: {BLESS}");

    // The first line: the full run's command, this version, the default seed count.
    let help =
        String::from_utf8(common::succeed(bin().args(["reproduce", "--help"])).stdout).unwrap();
    let seeds = help
        .lines()
        .find(|l| l.trim_start().starts_with("--seeds"))
        .and_then(|l| l.split("[default: ").nth(1))
        .and_then(|s| s.split(']').next())
        .expect("reproduce --help gives --seeds' default");
    let first = format!(
        "Made by `spark-rover reproduce` (spark-rover {}), {seeds} seeds (`--seeds`); each \
         section's own count, and why it differs, is in its *seeds* column.",
        env!("CARGO_PKG_VERSION")
    );
    assert_eq!(shown.lines().next(), Some(first.as_str()), "{hint}");
    let quick_first = quick.lines().next().unwrap();
    assert!(
        quick_first.starts_with("Made by `spark-rover reproduce --quick` (spark-rover "),
        "{quick_first}"
    );

    // One row per section, the same titles in the same order.
    let titles = row_titles(shown);
    assert_eq!(titles, row_titles(&quick), "README's sections; {hint}");
    assert!(titles.len() >= 7, "{titles:?}");

    // The Turing section is computed, not sampled: its row is the same at any budget.
    let turing = |b: &str| {
        b.lines()
            .find(|l| l.starts_with("| Turing conditions"))
            .map(str::to_owned)
    };
    assert!(turing(shown).is_some(), "README has no Turing row");
    assert_eq!(turing(shown), turing(&quick), "README's Turing row; {hint}");

    // Each figure README shows is one `reproduce` draws, at the size it draws it.
    let shipped = shipped_figures();
    assert_shown_and_drawn(&readme, &shipped, dir.path());
    for p in &shipped {
        let name = p.file_name().unwrap();
        assert_eq!(
            png_size(&std::fs::read(p).unwrap()),
            png_size(&std::fs::read(dir.path().join(name)).unwrap()),
            "assets/figures/{name:?}'s size in pixels; {hint}"
        );
    }
}
