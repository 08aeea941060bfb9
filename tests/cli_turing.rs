//! The `turing` subcommands end to end: JSON shapes, acceptance bounds, bad input → exit 2.

mod common;
use common::{bin, json};

#[test]
fn modes_reports_conditions_k2_and_unstable_counts() {
    let v = json(&["turing", "modes", "--json"]);
    for (_, ok) in v["conditions"].as_object().unwrap() {
        assert_eq!(ok, true);
    }
    assert_eq!(v["unstable_count"], 3);
    assert_eq!(v["unstable"].as_array().unwrap().len(), 3);
    assert!((v["k2"][3][3].as_f64().unwrap() - 11.10).abs() < 0.005);
    assert_eq!(
        json(&["turing", "modes", "--gamma", "20", "--json"])["unstable_count"],
        12
    );
}

#[test]
fn a_broken_condition_is_named_not_refused() {
    let v = json(&["turing", "modes", "--mu", "0.2", "--json"]);
    assert_eq!(v["conditions"]["mu_negative"], false);
    assert!(v["failing"]
        .as_array()
        .unwrap()
        .contains(&"mu_negative".into()));
}

#[test]
fn table_json_has_the_documented_shape_and_is_reproducible() {
    let args = [
        "turing", "table", "--trials", "400", "--seed", "3", "--json",
    ];
    let a = json(&args);
    assert_eq!(a, json(&args));
    assert_eq!(a["trials"], 400);
    assert_eq!(a["converged"], 400);
    let p = a["patterns"].as_array().unwrap();
    let counts: Vec<u64> = p.iter().map(|x| x["count"].as_u64().unwrap()).collect();
    assert!(counts.windows(2).all(|w| w[0] >= w[1]), "sorted by count");
    for key in ["code", "count", "fraction", "saturated"] {
        assert!(p[0].get(key).is_some(), "{key}");
    }
}

#[test]
fn subsets_json_names_each_subsets_pattern() {
    let v = json(&["turing", "subsets", "--trials", "200", "--json"]);
    let subsets = v["subsets"].as_array().unwrap();
    assert_eq!(subsets.len(), 4);
    for s in subsets {
        assert_eq!(s["patterns"][0]["code"], s["expected"]);
        assert!(s["patterns"][0]["fraction"].as_f64().unwrap() >= 0.75);
    }
}

#[test]
fn basins_at_the_acceptance_resolution_and_plots() {
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("basins.png");
    let v = json(&[
        "turing",
        "basins",
        "--res",
        "101",
        "--plot",
        png.to_str().unwrap(),
        "--json",
    ]);
    let distinct = v["distinct"].as_u64().unwrap();
    assert!((30..=70).contains(&distinct), "{distinct}");
    assert_eq!(v["res"], 101);
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[..4], b"\x89PNG");
    let svg = dir.path().join("d.svg");
    let out = bin()
        .args(["turing", "dispersion", "--plot", svg.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(out.status.success());
    assert!(std::fs::read_to_string(&svg).unwrap().contains("<svg"));
}

#[test]
fn bad_input_exits_2_with_a_message() {
    let cases: &[&[&str]] = &[
        &["turing", "modes", "--gamma", "0"],
        &["turing", "modes", "--gamma", "NaN"],
        &["turing", "modes", "--d", "-1"],
        &["turing", "modes", "--rows", "9", "--cols", "8"],
        &["turing", "modes", "--rows", "0"],
        &["turing", "table", "--trials", "0"],
        &[
            "turing",
            "basins",
            "--res",
            "11",
            "--plot",
            "/nonexistent/dir/b.png",
        ],
        &["turing", "dispersion", "--plot", "figure.jpg"],
        &["turing", "modes", "--gamma", "inf"],
    ];
    for args in cases {
        let out = bin().args(*args).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("error"), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
}
