//! `spark-rover arenas`: the listing names every file in `arenas/` (run from a folder without
//! one: the arenas are built in), `show NAME` prints text that parses as that same arena, and
//! an unknown name is bad input (exit 2) that lists the known names.

mod common;
use common::{bin, json_of, succeed};

use spark_rover::sim::Arena;

/// The stems of the `.ron` files in the checkout's `arenas/`, sorted.
fn shipped() -> Vec<String> {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/arenas");
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| {
            let p = e.unwrap().path();
            (p.extension()? == "ron").then(|| p.file_stem().unwrap().to_string_lossy().into())
        })
        .collect();
    names.sort();
    names
}

#[test]
fn the_listing_names_every_shipped_arena_with_size_description_and_use() {
    let elsewhere = tempfile::tempdir().unwrap();
    let v = json_of(
        bin()
            .current_dir(elsewhere.path())
            .args(["arenas", "--json"]),
    );
    let listed: Vec<String> = v
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["name"].as_str().unwrap().to_string())
        .collect();
    assert_eq!(listed, shipped());
    for e in v.as_array().unwrap() {
        let name = e["name"].as_str().unwrap();
        let desc = e["description"].as_str().unwrap();
        assert!(!desc.is_empty() && desc != name, "{name}: no description");
        assert!(e["size_px"][0].as_f64().unwrap() > 0.0, "{name}: {e}");
        assert!(e["targets"].as_u64().unwrap() > 0, "{name}: {e}");
        let uses = e["used_by"].as_array().unwrap();
        assert!(!uses.is_empty(), "{name}: no experiment uses it: {e}");
        let family = name.split('-').next().unwrap();
        for u in uses {
            assert_eq!(
                u["command"].as_str().unwrap(),
                format!("experiment {family}"),
                "{name}"
            );
        }
    }
    // The experiments' default arenas, as their --help gives them.
    let default_of = |name: &str| {
        v.as_array()
            .unwrap()
            .iter()
            .find(|e| e["name"] == name)
            .unwrap()["used_by"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|u| u["default"] == true)
            .map(|u| u["flag"].as_str().unwrap().to_string())
            .collect::<Vec<_>>()
    };
    assert_eq!(default_of("spark-testing"), ["--testing-arena"]);
    assert_eq!(default_of("spark-learning"), ["--learning-arena"]);
    assert_eq!(default_of("representation-unknown"), ["--unknown-arena"]);
    assert!(default_of("spark-testing-b").is_empty());

    let text = succeed(bin().current_dir(elsewhere.path()).arg("arenas"));
    let text = String::from_utf8(text.stdout).unwrap();
    for name in shipped() {
        assert!(text.contains(&name), "{name} not in\n{text}");
    }
    assert!(text.contains("300 × 300"), "{text}");
}

#[test]
fn show_prints_each_arena_s_ron_which_parses_as_the_same_arena() {
    let elsewhere = tempfile::tempdir().unwrap();
    for name in shipped() {
        let out = succeed(
            bin()
                .current_dir(elsewhere.path())
                .args(["arenas", "show", &name]),
        );
        let text = String::from_utf8(out.stdout).unwrap();
        let path = format!("{}/arenas/{name}.ron", env!("CARGO_MANIFEST_DIR"));
        assert_eq!(text, std::fs::read_to_string(&path).unwrap(), "{name}");
        let shown = Arena::from_ron_str(&text, &name).unwrap();
        assert_eq!(shown, Arena::load(&path).unwrap(), "{name}");
    }
    let out = succeed(bin().args(["arenas", "show", "arenas/spark-testing.ron"]));
    assert!(String::from_utf8(out.stdout)
        .unwrap()
        .contains("\"spark-testing\""));
}

#[test]
fn an_unknown_arena_is_exit_2_and_lists_the_known_names() {
    let out = bin()
        .args(["arenas", "show", "no-such-arena"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stdout.is_empty());
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(err.contains("no-such-arena"), "{err}");
    for name in shipped() {
        assert!(err.contains(&name), "{name} not in {err}");
    }
}

#[test]
fn a_mistyped_built_in_arena_path_names_the_nearest_one() {
    let out = bin()
        .args(["run", "--arena", "arenas/spark-testin.ron", "--ticks", "1"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("did you mean the built-in arenas/spark-testing.ron?"),
        "{err}"
    );
    // A path far from every built-in name gets no guess.
    let out = bin()
        .args(["run", "--arena", "arenas/zzzzzz.ron", "--ticks", "1"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(!String::from_utf8_lossy(&out.stderr).contains("did you mean"));
}
