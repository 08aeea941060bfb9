//! Every parameter of `experiment spark` and `experiment representation` is checked before any
//! work starts: for each numeric or enumerated flag, out-of-range values end with exit 2 and
//! the command never reached its progress line (on a pipe it prints one as soon as the seeds
//! start, so a refusal after the learning would show it). A flag added to either command
//! without a case here fails `every_value_flag_has_a_case`.

mod common;

use std::collections::BTreeSet;

use clap::CommandFactory;

/// The flags taking a value that are paths, not parameters with a range (a missing or bad
/// file is the output and input checks', tested in fault_outputs and faults).
const PATHS: [&str; 9] = [
    "learning-arena",
    "testing-arena",
    "unknown-arena",
    "out",
    "load-brain",
    "save-brain",
    "shard-out",
    "record-dir",
    // Covered below by a file of out-of-range constants.
    "params",
];

/// Valid, short runs: what each command gets besides the flag under test (so that a value
/// that were accepted would end quickly, and a refusal is not clap's "given twice").
fn base(experiment: &str) -> Vec<(&'static str, String)> {
    let a = common::arena;
    match experiment {
        "spark" => vec![
            ("seed", "1".into()),
            ("max-targets", "1".into()),
            ("max-actions", "20".into()),
            ("test-every", "10".into()),
            ("learning-arena", a("spark-learning.ron")),
            ("testing-arena", a("spark-testing.ron")),
        ],
        _ => vec![
            ("seed", "1".into()),
            ("cycles", "1".into()),
            ("test-cycles", "1".into()),
            ("cycle-cap", "20".into()),
            ("basin-res", "2".into()),
            ("learning-arena", a("representation-learning.ron")),
            ("unknown-arena", a("representation-unknown.ron")),
        ],
    }
}

/// (flag, out-of-range values, the flags it needs) for the flags both commands share.
fn shared_cases() -> Vec<(&'static str, Vec<&'static str>, Vec<&'static str>)> {
    vec![
        ("seed", vec!["-1", "x"], vec![]),
        ("seeds", vec!["0", "100001", "-3"], vec![]),
        (
            "shard",
            vec!["3/2", "2/2", "0/1", "1/0"],
            vec!["--shard-out", "SHARD"],
        ),
        ("record-every", vec!["0", "-1"], vec!["--record-dir", "REC"]),
        ("live", vec!["nonsense", "127.0.0.1:99999"], vec![]),
        (
            "speed",
            vec!["0", "-1", "NaN"],
            vec!["--live", "127.0.0.1:0"],
        ),
        ("live-wait", vec!["0", "10"], vec!["--live", "127.0.0.1:0"]),
    ]
}

fn spark_cases() -> Vec<(&'static str, Vec<&'static str>, Vec<&'static str>)> {
    let bogus = || vec!["bogus"];
    let mut cases = shared_cases();
    cases.extend([
        ("max-targets", vec!["0", "1000000001", "-1"], vec![]),
        (
            "behaviours",
            vec!["bogus", "optomotor,optomotor", "", "optomotor,,avoidance"],
            vec![],
        ),
        ("test-every", vec!["0", "-1"], vec![]),
        ("eta-a", vec!["-0.1", "2", "NaN"], vec![]),
        ("failure", bogus(), vec![]),
        ("drf-unit", bogus(), vec![]),
        ("step", vec!["0", "1000", "-3", "NaN"], vec![]),
        ("contact", bogus(), vec![]),
        ("collisions", bogus(), vec![]),
        ("behaviour-limit", bogus(), vec![]),
        ("random", bogus(), vec![]),
        ("capped-target", bogus(), vec![]),
        ("c-front", vec!["-1", "1e300", "NaN"], vec![]),
        ("c-side", vec!["-1", "inf"], vec![]),
        ("max-actions", vec!["-1", "x"], vec![]),
        ("sensor-noise", vec!["-0.1", "1.5"], vec![]),
        ("actuation-noise", vec!["-0.1", "1.5"], vec![]),
    ]);
    cases
}

fn representation_cases() -> Vec<(&'static str, Vec<&'static str>, Vec<&'static str>)> {
    let bogus = || vec!["bogus"];
    let mut cases = shared_cases();
    cases.extend([
        (
            "cycles",
            vec!["0", "1000001", "18446744073709551615"],
            vec![],
        ),
        (
            "test-cycles",
            vec!["0", "1000001", "18446744073709551615"],
            vec![],
        ),
        (
            "cycle-cap",
            vec!["0", "1000001", "18446744073709551615"],
            vec![],
        ),
        ("basin-res", vec!["1", "2002", "1000000"], vec![]),
        ("search", bogus(), vec![]),
        ("contact", bogus(), vec![]),
        ("match-metric", bogus(), vec![]),
        ("consult", bogus(), vec![]),
        ("follow", bogus(), vec![]),
        ("sensing-bound", vec!["0", "-1", "1e300"], vec![]),
        ("test-escape", bogus(), vec![]),
        ("attributes", bogus(), vec![]),
        ("visibility-radius", vec!["0", "-5", "NaN"], vec![]),
    ]);
    cases
}

/// Run `experiment EXPERIMENT` with the base arguments and `--flag value` (and what it needs),
/// and check it was refused with exit 2 before any work.
fn assert_refused_up_front(experiment: &str, flag: &str, value: &str, needs: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let mut args: Vec<String> = vec!["experiment".into(), experiment.into()];
    for (f, v) in base(experiment) {
        // `--seeds` conflicts with the base's `--seed`.
        if f != flag && !(flag == "seeds" && f == "seed") {
            args.extend([format!("--{f}"), v]);
        }
    }
    args.extend([format!("--{flag}"), value.to_string()]);
    for n in needs {
        args.push(match *n {
            "SHARD" => dir.path().join("s.jsonl").display().to_string(),
            "REC" => dir.path().join("rec").display().to_string(),
            other => other.to_string(),
        });
    }
    let out = common::bin().args(&args).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    let shown = format!("{}\n{stderr}", args.join(" "));
    assert_eq!(out.status.code(), Some(2), "{shown}");
    assert!(out.stdout.is_empty(), "{shown}");
    // Refused for its value, not for how the case was put together.
    for clash in [
        "cannot be used",
        "required arguments were not provided",
        "already exists",
    ] {
        assert!(!stderr.contains(clash), "the case itself is wrong: {shown}");
    }
    // The progress line ("[    0.0 s] 0/8 cycles (0 %), 1 seed(s)") and the live server's
    // address come only once the checks passed.
    for work in [
        " s] ",
        "seed(s)",
        "learning targets",
        "cycles (",
        "spark-rover: live on ",
    ] {
        assert!(!stderr.contains(work), "work started ({work:?}): {shown}");
    }
}

#[test]
fn the_base_runs_are_valid_and_show_their_progress() {
    for experiment in ["spark", "representation"] {
        let mut args: Vec<String> = vec!["experiment".into(), experiment.into()];
        for (f, v) in base(experiment) {
            args.extend([format!("--{f}"), v]);
        }
        let out = common::succeed(common::bin().args(&args));
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(
            stderr.contains(" s] ") && stderr.contains("seed(s)"),
            "{stderr}"
        );
    }
}

#[test]
fn every_spark_parameter_is_refused_before_any_work() {
    for (flag, values, needs) in spark_cases() {
        for v in values {
            assert_refused_up_front("spark", flag, v, &needs);
        }
    }
    // The robustness sweep takes the same plan.
    let dir = tempfile::tempdir().unwrap();
    let out = common::bin()
        .args(["experiment", "spark", "--noise-sweep", "--seeds", "1"])
        .args(["--max-targets", "0", "--out"])
        .arg(dir.path())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(!String::from_utf8_lossy(&out.stderr).contains(" s] "));
}

#[test]
fn a_basin_resolution_above_the_maps_is_refused_before_the_learning() {
    // It was refused only by the basin sweep after all the learning (minutes by default).
    assert_refused_up_front("representation", "basin-res", "1000000", &[]);
}

#[test]
fn every_representation_parameter_is_refused_before_any_work() {
    for (flag, values, needs) in representation_cases() {
        for v in values {
            assert_refused_up_front("representation", flag, v, &needs);
        }
    }
}

#[test]
fn out_of_range_controller_constants_in_params_are_refused_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let printed =
        common::succeed(common::bin().args(["experiment", "representation", "--print-params"]));
    let text = String::from_utf8(printed.stdout).unwrap();
    assert!(text.contains("gamma: 20.0"), "{text}");
    let params = dir.path().join("params.ron");
    std::fs::write(&params, text.replace("gamma: 20.0", "gamma: -5.0")).unwrap();
    assert_refused_up_front("representation", "params", params.to_str().unwrap(), &[]);
}

#[test]
fn every_value_flag_has_a_case() {
    let cli = spark_rover::cli::Cli::command();
    let experiment = cli.find_subcommand("experiment").unwrap();
    for (name, cases) in [
        ("spark", spark_cases()),
        ("representation", representation_cases()),
    ] {
        let cmd = experiment.find_subcommand(name).unwrap();
        let covered: BTreeSet<&str> = cases.iter().map(|(f, _, _)| *f).collect();
        for arg in cmd.get_arguments() {
            let Some(long) = arg.get_long() else { continue };
            if !arg.get_action().takes_values() || PATHS.contains(&long) {
                continue;
            }
            assert!(
                covered.contains(long),
                "experiment {name} --{long} takes a value but has no out-of-range case here"
            );
        }
        for f in &covered {
            assert!(
                cmd.get_arguments().any(|a| a.get_long() == Some(f)),
                "experiment {name} has no --{f}"
            );
        }
    }
}
