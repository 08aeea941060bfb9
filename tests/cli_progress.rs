//! Long commands show their progress on stderr also when it is not a terminal (a pipe, a log
//! file, Slurm): a line when the work starts and at least every 10 s, `done` at the end, and
//! `reproduce` numbers its sections as its bar does, each with its own units, share and ETA.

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
        (8, "behaviour sets"),
        (9, "recordings"),
    ] {
        assert!(
            err.contains(&format!("s] {k}/9 {name}")),
            "no {k}/9 {name}: {err}"
        );
    }
    assert!(err.trim_end().ends_with("done"), "{err}");
}

/// The shares (%) of the piped lines of section `k/9 name`: `… 5/9 Table 7.2 (…): 12/600
/// cycles (2 %)…` gives 2.
fn section_shares(err: &str, k: u64, name: &str) -> Vec<u64> {
    err.lines()
        .filter(|l| l.contains(&format!("s] {k}/9 {name}")))
        .filter_map(|l| {
            let open = l.rfind(" (")?;
            let rest = &l[open + 2..];
            rest[..rest.find(" %)")?].parse().ok()
        })
        .collect()
}

#[test]
fn piped_reproduce_sections_count_their_own_units() {
    let dir = tempfile::tempdir().unwrap();
    let err = stderr_of(
        bin()
            .args(["reproduce", "--quick", "--out"])
            .arg(dir.path().join("r")),
    );
    // Table 7.2 counts its cycles: its share changes (at least its first and last line).
    let mut shares = section_shares(&err, 5, "Table 7.2");
    assert!(
        err.contains(" cycles ("),
        "Table 7.2's lines name no cycles: {err}"
    );
    shares.dedup();
    assert!(
        shares.len() >= 2,
        "Table 7.2's share never changes ({shares:?}): {err}"
    );
    assert_eq!(shares.first(), Some(&0), "{err}");
    assert_eq!(shares.last(), Some(&100), "{err}");
    // Every section says its units done and its share.
    for (k, name, unit) in [
        (1, "Turing analysis", "analysis"),
        (2, "Table 7.1", "trials"),
        (3, "Fig. 7.6", "trials"),
        (4, "Fig. 7.8", "sweeps"),
        (6, "Table 7.3", "learning targets"),
        (7, "robustness", "seeds tested"),
        (8, "behaviour sets", "learning targets"),
        (9, "recordings", "episodes"),
    ] {
        assert!(
            err.lines()
                .any(|l| l.contains(&format!("s] {k}/9 {name}"))
                    && l.contains(&format!(" {unit} ("))),
            "no {k}/9 {name} line counting {unit}: {err}"
        );
        // Table 7.3 and the behaviour sets count their learning targets at most: a seed may stop learning earlier.
        assert!(
            k == 6 || k == 8 || section_shares(&err, k, name).contains(&100),
            "{k}/9 {name} never reaches 100 %: {err}"
        );
    }
}
