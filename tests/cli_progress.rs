//! Long commands show their progress on stderr also when it is not a terminal (a pipe, a log
//! file, Slurm): a line when the work starts and at least every 10 s, `done` at the end, and
//! `reproduce` numbers its sections as its bar does.

mod common;
use common::{bin, short_spark_protocol};

fn stderr_of(cmd: &mut std::process::Command) -> String {
    let out = cmd.output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[test]
fn piped_experiments_write_progress_lines() {
    let err = stderr_of(
        bin()
            .args(["experiment", "spark", "--seeds", "2", "--json"])
            .args(short_spark_protocol()),
    );
    assert!(
        err.contains("0/40 learning targets (0 %), 2 seed(s)"),
        "no start line: {err}"
    );
    assert!(err.trim_end().ends_with("done"), "no end line: {err}");
    let err = stderr_of(bin().args([
        "experiment",
        "representation",
        "--seeds",
        "2",
        "--cycles",
        "3",
        "--test-cycles",
        "2",
        "--cycle-cap",
        "200",
    ]));
    assert!(err.contains(" cycles (0 %), 2 seed(s)"), "{err}");
    assert!(err.trim_end().ends_with("done"), "{err}");
}

#[test]
fn piped_reproduce_numbers_every_section() {
    let dir = tempfile::tempdir().unwrap();
    let err = stderr_of(
        bin()
            .args(["reproduce", "--quick", "--out"])
            .arg(dir.path().join("r")),
    );
    for (k, name) in [
        (1, "Turing analysis"),
        (5, "Table 7.2"),
        (7, "robustness"),
        (8, "recordings"),
    ] {
        assert!(
            err.contains(&format!("s] {k}/8 {name}")),
            "no {k}/8 {name}: {err}"
        );
    }
    assert!(err.trim_end().ends_with("done"), "{err}");
}
