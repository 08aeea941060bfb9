//! `spark-rover reproduce --quick` end to end: the report and its figures are written, every
//! section names its regeneration command, and bad input exits 2.

mod common;
use common::bin;

#[test]
fn quick_reproduction_writes_the_report_and_figures() {
    let dir = tempfile::tempdir().unwrap();
    common::succeed(
        bin()
            .args(["reproduce", "--quick", "--out"])
            .arg(dir.path()),
    );
    let md = std::fs::read_to_string(dir.path().join("REPORT.md")).unwrap();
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
    assert!(!turing.contains("They differ"), "{turing}");
    // One recording per controller, each a finished MCAP file named in the report.
    for rec in [
        "basic-spark-testing.mcap",
        "random-spark-testing.mcap",
        "spark-learned-spark-testing.mcap",
        "representation-learned-unknown.mcap",
    ] {
        let bytes = std::fs::read(dir.path().join(rec)).unwrap();
        assert_eq!(&bytes[..8], b"\x89MCAP0\r\n", "{rec}");
        assert!(md.contains(rec), "{rec} not named in the report");
    }
    // Every figure the report shows exists and is a PNG.
    for line in md.lines().filter(|l| l.starts_with("![")) {
        let file = &line[line.find("](").unwrap() + 2..line.len() - 1];
        let bytes = std::fs::read(dir.path().join(file)).unwrap();
        assert_eq!(&bytes[..4], b"\x89PNG", "{file}");
    }
    assert_eq!(
        md.matches("Regenerate: `spark-rover").count(),
        md.matches("\n## ").count()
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
