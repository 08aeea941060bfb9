//! `spark-rover arena generate`: the same arguments give the same bytes, another seed another
//! arena; every generated arena loads, reads back as written, and has every target reachable
//! (200 seeds of each kind); the reachability check itself finds a walled-in target; bad
//! arguments are bad input (exit 2).

mod common;
use common::{bin, stderr, succeed};

use spark_rover::sim::generate::{generate, to_ron, REACH_CELL_PX};
use spark_rover::sim::{Arena, ArenaKind, GenerateParams, ObstacleShape, TargetRule};

fn generate_file(dir: &std::path::Path, name: &str, args: &[&str]) -> Vec<u8> {
    let path = dir.join(name);
    let mut cmd = bin();
    cmd.args(["arena", "generate"])
        .args(args)
        .arg("--out")
        .arg(&path);
    succeed(&mut cmd);
    std::fs::read(&path).unwrap()
}

#[test]
fn the_same_arguments_give_the_same_bytes_and_another_seed_another_arena() {
    let dir = tempfile::tempdir().unwrap();
    let a = generate_file(dir.path(), "a.ron", &["--seed", "5"]);
    let b = generate_file(dir.path(), "b.ron", &["--seed", "5"]);
    let c = generate_file(dir.path(), "c.ron", &["--seed", "6"]);
    assert_eq!(a, b);
    assert_ne!(a, c);
    let sized = generate_file(
        dir.path(),
        "d.ron",
        &["--seed", "5", "--size", "400×250", "--obstacles", "12"],
    );
    let d = Arena::load(dir.path().join("d.ron")).unwrap();
    assert_eq!(d.size_px, (400.0, 250.0));
    assert_eq!(d.obstacles.len(), 12);
    assert_ne!(a, sized);
    // `run` on it exits 0; the file is refused a second time without --force.
    succeed(
        bin()
            .args(["run", "--controller", "basic", "--ticks", "300", "--arena"])
            .arg(dir.path().join("a.ron")),
    );
    let again = bin()
        .args(["arena", "generate", "--seed", "5", "--out"])
        .arg(dir.path().join("a.ron"))
        .output()
        .unwrap();
    assert_eq!(again.status.code(), Some(2), "{}", stderr(&again));
}

#[test]
fn bad_arguments_are_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    for args in [
        vec!["--seed", "1", "--size", "50x50"],
        vec!["--seed", "1", "--size", "300"],
        vec!["--seed", "1", "--size", "NaNx300"],
        vec!["--seed", "1", "--obstacles", "100000"],
        vec!["--seed", "1", "--obstacles", "150", "--size", "100x100"],
        vec!["--seed", "1", "--kind", "maze"],
    ] {
        let out = bin()
            .args(["arena", "generate"])
            .args(&args)
            .arg("--out")
            .arg(dir.path().join("x.ron"))
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", stderr(&out));
        assert!(!stderr(&out).is_empty());
        assert!(!dir.path().join("x.ron").exists(), "{args:?}");
    }
}

/// Every generated arena is valid, reads back as written, keeps start, targets and obstacles
/// apart, and has every target reachable: 200 seeds of each kind.
#[test]
fn two_hundred_seeds_load_and_reach_every_target() {
    for kind in [ArenaKind::Spark, ArenaKind::Representation] {
        for seed in 1..=200 {
            let p = GenerateParams::new(seed, kind);
            let arena = generate(&p).unwrap_or_else(|e| panic!("seed {seed}: {e}"));
            let text = to_ron(&arena, &p).unwrap();
            let back = Arena::from_ron_str(&text, "generated").unwrap();
            assert_eq!(back, arena, "seed {seed}: the RON reads back as written");
            assert!(arena.problems().is_empty());
            assert_eq!(arena.obstacles.len(), kind.default_obstacles());
            let reach = back.reachable_targets(REACH_CELL_PX);
            assert!(reach.iter().all(|&r| r), "seed {seed} {kind:?}: {reach:?}");
            let n = match kind {
                ArenaKind::Spark => 10,
                ArenaKind::Representation => 3,
            };
            assert_eq!(arena.targets.len(), n);
            let rule = match kind {
                ArenaKind::Spark => TargetRule::NumberedSequence,
                ArenaKind::Representation => TargetRule::DisabledUntilAnotherReached,
            };
            assert_eq!(arena.target_rule, rule);
            // No target within reach of the start, none two in one place.
            let (sx, sy) = arena.rover.position_px;
            for (i, t) in arena.targets.iter().enumerate() {
                let (x, y) = t.position_px;
                assert!(((x - sx).powi(2) + (y - sy).powi(2)).sqrt() > t.reach_radius_px);
                for u in &arena.targets[i + 1..] {
                    let (ux, uy) = u.position_px;
                    assert!(((x - ux).powi(2) + (y - uy).powi(2)).sqrt() > 2.0 * t.reach_radius_px);
                }
            }
        }
    }
    // Bytes: the same parameters, the same text.
    let p = GenerateParams::new(9, ArenaKind::Spark);
    assert_eq!(
        to_ron(&generate(&p).unwrap(), &p).unwrap(),
        to_ron(&generate(&p).unwrap(), &p).unwrap()
    );
}

/// The flood fill is no rubber stamp: a target walled in by four bars is unreachable, the
/// others stay reachable; a start boxed in reaches nothing.
#[test]
fn a_walled_in_target_is_unreachable() {
    let mut arena = Arena::load(common::arena("spark-testing.ron")).unwrap();
    assert!(arena.reachable_targets(REACH_CELL_PX).iter().all(|&r| r));
    // Target 9 at (270, 270): a box of bars 20 px around it.
    let (x, y) = (270.0, 270.0);
    for (cx, cy, hx, hy) in [
        (x, y - 20.0, 24.0, 3.0),
        (x, y + 20.0, 24.0, 3.0),
        (x - 20.0, y, 3.0, 24.0),
        (x + 20.0, y, 3.0, 24.0),
    ] {
        arena.obstacles.push(spark_rover::sim::Obstacle {
            shape: ObstacleShape::Rect {
                center_px: (cx, cy),
                half_extents_px: (hx, hy),
                angle_rad: 0.0,
            },
            attribute: 9,
        });
    }
    assert!(arena.problems().is_empty(), "{:?}", arena.problems());
    let reach = arena.reachable_targets(REACH_CELL_PX);
    let numbers: Vec<u32> = arena
        .targets
        .iter()
        .zip(&reach)
        .filter(|(_, r)| !**r)
        .map(|(t, _)| t.number)
        .collect();
    assert_eq!(numbers, vec![9]);
    // The rover in the box instead: only target 9 is reachable.
    arena.rover.position_px = (262.0, 262.0);
    let reach = arena.reachable_targets(REACH_CELL_PX);
    let numbers: Vec<u32> = arena
        .targets
        .iter()
        .zip(&reach)
        .filter(|(_, r)| **r)
        .map(|(t, _)| t.number)
        .collect();
    assert_eq!(numbers, vec![9]);
}
