//! Refusals that name what is wrong: a bad brain, shard file, suite or arena exits 2 with an
//! error naming the file, the line and column, and the field's path (or, for a merge of shards
//! of two experiments, which file holds which), not only what the parser expected.

use std::path::{Path, PathBuf};

mod common;
use common::{arena, bin, stderr, tiny_spark};

/// Run `cmd`, asserting it exits 2 (bad input); its stderr.
fn refused(cmd: &mut std::process::Command) -> String {
    let out = cmd.output().unwrap();
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    err
}

/// The 1-based line and column of the first `needle` in `text`.
fn line_col(text: &str, needle: &str) -> (usize, usize) {
    let at = text.find(needle).unwrap();
    let line = 1 + text[..at].matches('\n').count();
    let start = text[..at].rfind('\n').map_or(0, |i| i + 1);
    (line, 1 + text[start..at].chars().count())
}

/// Shard `shard` of a tiny SPARK sweep of `seeds` seeds, written to `path`.
fn spark_shard(path: &Path, seeds: &str, shard: &str) {
    common::succeed(
        bin()
            .args(tiny_spark())
            .args(["--seeds", seeds, "--shard", shard, "--shard-out"])
            .arg(path),
    );
}

#[test]
fn a_brain_whose_rd_cnn_is_not_4x4_names_the_field_and_where_it_is() {
    let dir = tempfile::tempdir().unwrap();
    let brain = dir.path().join("brain.ron");
    common::succeed(
        bin()
            .args(["run", "--arena", &arena("spark-learning.ron")])
            .args(["--controller", "spark", "--ticks", "20", "--seed", "1"])
            .arg("--save-brain")
            .arg(&brain),
    );
    let text = std::fs::read_to_string(&brain).unwrap();
    for (from, to, field, shape) in [
        ("rows: 4", "rows: 2", "params.cnn.rows", "2×4"),
        ("cols: 4", "cols: 3", "params.cnn.cols", "4×3"),
    ] {
        assert_eq!(text.matches(from).count(), 1, "{from}");
        let bad = text.replace(from, to);
        let file = dir.path().join("bad.ron");
        std::fs::write(&file, &bad).unwrap();
        let (line, column) = line_col(&bad, to);
        let err = refused(
            bin()
                .args(["run", "--arena", &arena("spark-learning.ron")])
                .args(["--controller", "spark", "--ticks", "20", "--load-brain"])
                .arg(&file),
        );
        let want = format!(
            "bad.ron:{line}:{}: not a valid SPARK brain: {field}: the SPARK cell map needs a \
             4×4 RD-CNN, not {shape}",
            column + "rows: ".len()
        );
        assert!(err.contains(&want), "{err}\nwanted: {want}");
    }
}

#[test]
fn a_merge_of_spark_and_representation_shards_says_which_file_holds_which() {
    let dir = tempfile::tempdir().unwrap();
    let spark = dir.path().join("S-1.jsonl");
    spark_shard(&spark, "2", "1/2");
    let repr = dir.path().join("R-2.jsonl");
    common::succeed(
        bin()
            .args([
                "experiment",
                "representation",
                "--seeds",
                "2",
                "--shard",
                "2/2",
            ])
            .args(["--cycles", "5", "--test-cycles", "2", "--basin-res", "5"])
            .arg("--shard-out")
            .arg(&repr),
    );
    let err = refused(bin().arg("merge").arg(&spark).arg(&repr));
    assert!(
        err.contains("R-2.jsonl holds a representation shard; the others are spark shards"),
        "{err}"
    );
    // Two spark shards and the representation one, in any order: the odd one is named.
    let spark2 = dir.path().join("S-2.jsonl");
    spark_shard(&spark2, "2", "2/2");
    let err = refused(bin().arg("merge").arg(&repr).arg(&spark).arg(&spark2));
    assert!(
        err.contains("R-2.jsonl holds a representation shard; the others are spark shards"),
        "{err}"
    );
}

#[test]
fn a_result_that_is_not_an_object_names_the_line_and_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let good = dir.path().join("S-1.jsonl");
    spark_shard(&good, "2", "1/2");
    let mut line: serde_json::Value =
        serde_json::from_str(std::fs::read_to_string(&good).unwrap().trim()).unwrap();
    for (result, field, why) in [
        (
            serde_json::json!(5),
            "result",
            "invalid type: integer `5`, expected struct SeedRun",
        ),
        (
            serde_json::json!("x"),
            "result",
            "invalid type: string \"x\", expected struct SeedRun",
        ),
        // A list is read as the struct's fields in order: the second is refused.
        (
            serde_json::json!([1, 2]),
            "result[1]",
            "invalid type: integer `2`, expected struct LearningSummary",
        ),
    ] {
        line["result"] = result;
        let bad: PathBuf = dir.path().join("bad.jsonl");
        std::fs::write(&bad, format!("{line}\n")).unwrap();
        let err = refused(bin().arg("merge").arg(&bad));
        let at = err.find("bad.jsonl:1:").expect(&err);
        let rest = &err[at + "bad.jsonl:1:".len()..];
        let digits = rest.chars().take_while(char::is_ascii_digit).count();
        assert!(digits > 0, "{err}");
        assert!(
            rest[digits..].starts_with(&format!(": not a spark shard line: {field}: {why}")),
            "{err}"
        );
    }
}

#[test]
fn a_suite_seed_that_is_not_an_integer_names_its_index() {
    let dir = tempfile::tempdir().unwrap();
    let suite = dir.path().join("suite.ron");
    let text = format!(
        "(\n    arenas: [{:?}],\n    controllers: [(controller: \"basic\")],\n    seeds: [1, \
         2.5],\n    targets: 1,\n)\n",
        arena("spark-learning.ron")
    );
    std::fs::write(&suite, &text).unwrap();
    let err = refused(bin().args(["regress", "bless", "--suite"]).arg(&suite));
    let (line, column) = line_col(&text, ".5");
    let want = format!("suite.ron: seeds[1]: Expected comma (line {line}, column {column})");
    assert!(err.contains(&want), "{err}\nwanted: {want}");
}

#[test]
fn an_arena_noise_field_of_the_wrong_type_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let shipped = std::fs::read_to_string(arena("spark-learning.ron")).unwrap();
    let end = shipped.rfind(')').unwrap();
    let text = format!(
        "{}    noise: (range_sigma: \"big\"),\n{}",
        &shipped[..end],
        &shipped[end..]
    );
    let file = dir.path().join("noisy.ron");
    std::fs::write(&file, &text).unwrap();
    let err = refused(
        bin()
            .args(["run", "--controller", "basic", "--ticks", "5", "--arena"])
            .arg(&file),
    );
    let (line, column) = line_col(&text, "\"big\"");
    let want = format!("noisy.ron:{line}:{column}: noise.range_sigma: Expected float");
    assert!(err.contains(&want), "{err}\nwanted: {want}");
}
