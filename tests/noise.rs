//! Sensor and actuation noise: zero noise gives exactly the noiseless bytes; a noisy run is as
//! deterministic per seed as a clean one and differs from it; each noise has its own stream, so
//! adding one leaves the others' draws alone; the arena file's `noise` section and the flags are
//! validated at the boundary (exit 2).

mod common;
use common::{arena, bin, json_of, short_spark_protocol, stderr, succeed, without_timings};

use spark_rover::sim::{Arena, Command, NoiseSpec, SensorRole, World};

/// The block arena of tests/sim_world.rs (the front ray fan 25 px from a block) with `noise`.
fn block_arena(noise: &str) -> Arena {
    let text = format!(
        r#"(
            size_px: (300.0, 300.0),
            obstacles: [
                (shape: Rect(center_px: (140.0, 150.0), half_extents_px: (10.0, 50.0)), attribute: 7),
            ],
            targets: [(number: 1, position_px: (250.0, 280.0))],
            rover: (position_px: (100.0, 150.0), heading_rad: 0.0, radius_px: 5.0),
            target_rule: NumberedSequence,
            sensors: (preset: "spark"),
            {noise}
        )"#
    );
    Arena::from_ron_str(&text, "block").expect("test arena is valid")
}

/// Open-loop commands: a slow turning walk.
fn commands(n: usize) -> Vec<Command> {
    (0..n)
        .map(|i| Command {
            turn_rad: if i % 7 < 3 { 0.3 } else { -0.2 },
            step_px: if i % 5 == 0 { 0.0 } else { 3.0 },
        })
        .collect()
}

/// Every observation of the open-loop walk, as JSON text.
fn walk(arena: &Arena, seed: u64, cmds: &[Command]) -> Vec<String> {
    let mut w = World::new(arena, seed).unwrap();
    let mut out = vec![serde_json::to_string(w.observation()).unwrap()];
    for c in cmds {
        w.step(c);
        out.push(serde_json::to_string(w.observation()).unwrap());
    }
    out
}

fn poses(obs: &[String]) -> Vec<serde_json::Value> {
    obs.iter()
        .map(|o| serde_json::from_str::<serde_json::Value>(o).unwrap()["pose"].clone())
        .collect()
}

fn distances(obs: &[String]) -> Vec<serde_json::Value> {
    obs.iter()
        .map(|o| serde_json::from_str::<serde_json::Value>(o).unwrap()["distance"].clone())
        .collect()
}

#[test]
fn zero_noise_is_the_noiseless_world() {
    let cmds = commands(300);
    let clean = walk(&block_arena(""), 3, &cmds);
    for zero in [
        "noise: (),",
        "noise: (range_sigma: 0.0, dropout: 0.0, turn_sigma: 0.0, step_sigma: 0.0),",
    ] {
        assert_eq!(walk(&block_arena(zero), 3, &cmds), clean, "{zero}");
    }
}

#[test]
fn a_noisy_world_is_deterministic_per_seed_and_noisy() {
    let cmds = commands(300);
    let all = "noise: (range_sigma: 0.1, dropout: 0.1, turn_sigma: 0.1, step_sigma: 0.1),";
    let a = walk(&block_arena(all), 3, &cmds);
    assert_eq!(a, walk(&block_arena(all), 3, &cmds));
    assert_ne!(
        a,
        walk(&block_arena(all), 4, &cmds),
        "another seed, other draws"
    );
    assert_ne!(a, walk(&block_arena(""), 3, &cmds));
}

/// Each noise from its own stream: sensor noise leaves the motion's draws alone (the same
/// poses as with actuation noise only), and actuation noise leaves the rays' draws alone (with
/// the rover standing still, the same noisy readings as with sensor noise only).
#[test]
fn adding_one_noise_leaves_the_other_streams_alone() {
    let cmds = commands(300);
    let act = walk(
        &block_arena("noise: (turn_sigma: 0.1, step_sigma: 0.1),"),
        5,
        &cmds,
    );
    let both = walk(
        &block_arena("noise: (range_sigma: 0.1, dropout: 0.2, turn_sigma: 0.1, step_sigma: 0.1),"),
        5,
        &cmds,
    );
    let clean = walk(&block_arena(""), 5, &cmds);
    assert_eq!(poses(&act), poses(&both));
    assert_ne!(poses(&act), poses(&clean), "the wheels slip");
    assert_ne!(distances(&act), distances(&both), "the rays are noisy");

    let still = vec![
        Command {
            turn_rad: 0.0,
            step_px: 0.0
        };
        200
    ];
    let sensor = walk(&block_arena("noise: (range_sigma: 0.1),"), 5, &still);
    let sensor_and_act = walk(
        &block_arena("noise: (range_sigma: 0.1, turn_sigma: 0.2, step_sigma: 0.2),"),
        5,
        &still,
    );
    assert_eq!(distances(&sensor), distances(&sensor_and_act));
}

/// Range noise spreads the front reading around the clean 25 px (5 rays, σ = 4 px each: the
/// nearest noisy ray sits below 25 on average), and full dropout reads nothing.
#[test]
fn noisy_rays_read_around_the_truth_and_dropped_rays_read_nothing() {
    let still = vec![Command::default(); 2000];
    let obs = walk(&block_arena("noise: (range_sigma: 0.1),"), 1, &still);
    let fronts: Vec<f64> = obs
        .iter()
        .map(|o| {
            let v: spark_rover::sim::Observation = serde_json::from_str(o).unwrap();
            f64::from(v.distance_by_role(SensorRole::Front).unwrap().raw_px)
        })
        .collect();
    let mean = fronts.iter().sum::<f64>() / fronts.len() as f64;
    let sd = (fronts.iter().map(|f| (f - mean).powi(2)).sum::<f64>() / fronts.len() as f64).sqrt();
    // The minimum of five N(25, 4²) (the five rays hit the block's face at 25–29 px): mean
    // ≈ 25 − 1.16·4 ≈ 20 at most, spread 2–4 px. Bounds wide for the slanted rays.
    assert!((17.0..24.0).contains(&mean), "mean {mean}");
    assert!((1.5..4.0).contains(&sd), "sd {sd}");
    let dropped = walk(&block_arena("noise: (dropout: 1.0),"), 1, &still[..10]);
    for o in &dropped {
        let v: spark_rover::sim::Observation = serde_json::from_str(o).unwrap();
        for d in &v.distance {
            assert_eq!((d.scaled, d.attribute), (1.0, None));
        }
    }
}

#[test]
fn bad_noise_is_bad_input() {
    for bad in [
        "noise: (range_sigma: -0.1),",
        "noise: (dropout: 1.5),",
        "noise: (turn_sigma: NaN),",
    ] {
        let text = format!(
            r#"(size_px: (300.0, 300.0), targets: [(number: 1, position_px: (250.0, 280.0))],
               rover: (position_px: (100.0, 150.0)), target_rule: NumberedSequence, {bad})"#
        );
        let e = Arena::from_ron_str(&text, "bad").unwrap_err().to_string();
        assert!(e.contains("noise."), "{bad}: {e}");
    }
    assert!(Arena::from_ron_str(
        "(size_px: (300.0, 300.0), targets: [(number: 1, position_px: (250.0, 280.0))], \
         rover: (position_px: (100.0, 150.0)), target_rule: NumberedSequence, noise: (sigma: 1.0))",
        "unknown field"
    )
    .is_err());
    for flag in [
        "--sensor-noise=-0.1",
        "--sensor-noise=NaN",
        "--actuation-noise=2",
    ] {
        let out = bin()
            .args([
                "run",
                "--ticks",
                "5",
                "--arena",
                &arena("spark-testing.ron"),
                flag,
            ])
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{flag}");
        assert!(stderr(&out).contains("outside [0, 1]"), "{}", stderr(&out));
    }
    assert_eq!(
        NoiseSpec::with_overrides(None, Some(0.05), None).map(|n| n.range_sigma),
        Some(0.05)
    );
}

/// `run --trace`: noise 0 on the command line gives the noiseless trace's bytes; noise gives
/// another trace, the same on a second run.
#[test]
fn run_traces_zero_noise_exactly_and_noise_deterministically() {
    let dir = tempfile::tempdir().unwrap();
    let trace = |name: &str, extra: &[&str]| -> Vec<u8> {
        let p = dir.path().join(name);
        succeed(
            bin()
                .args([
                    "run",
                    "--controller",
                    "random",
                    "--ticks",
                    "400",
                    "--seed",
                    "2",
                ])
                .args(["--arena", &arena("spark-testing.ron"), "--trace"])
                .arg(&p)
                .args(extra),
        );
        std::fs::read(p).unwrap()
    };
    let clean = trace("clean.jsonl", &[]);
    let zero = trace(
        "zero.jsonl",
        &["--sensor-noise", "0", "--actuation-noise", "0"],
    );
    assert_eq!(clean, zero);
    let noisy = ["--sensor-noise", "0.05", "--actuation-noise", "0.05"];
    let a = trace("a.jsonl", &noisy);
    assert_eq!(a, trace("b.jsonl", &noisy));
    assert_ne!(a, clean);
}

/// `experiment spark --seeds 2 --json` on the short protocol with `extra` flags, without its
/// wall-clock fields.
fn spark_json(extra: &[&str]) -> serde_json::Value {
    let mut v = json_of(
        bin()
            .args(["experiment", "spark", "--seeds", "2", "--json"])
            .args(short_spark_protocol())
            .args(extra),
    );
    without_timings(&mut v);
    v
}

/// `experiment spark --seeds 2 --sensor-noise 0.05 --actuation-noise 0.05 --json` (on a
/// short protocol): identical on two runs, different from the noiseless one; noise 0 gives
/// the noiseless JSON.
#[test]
fn experiment_spark_with_noise_is_deterministic_and_zero_noise_is_noiseless() {
    let run = spark_json;
    let clean = run(&[]);
    let noisy = ["--sensor-noise", "0.05", "--actuation-noise", "0.05"];
    let a = run(&noisy);
    assert_eq!(a, run(&noisy));
    assert_ne!(a, clean);
    assert_eq!(
        run(&["--sensor-noise", "0", "--actuation-noise", "0"]),
        clean
    );
}

/// `experiment spark --noise-sweep` (short protocol, 2 seeds): the same JSON twice; six
/// conditions and the generated arenas; the no-noise row is Table 7.3's final tests of the
/// same seeds (the same brains, the same fresh test worlds); "learned wins" follows the
/// intervals.
#[test]
fn the_noise_sweep_is_deterministic_and_its_clean_row_is_table_7_3() {
    let run = spark_json;
    let sweep = run(&["--noise-sweep"]);
    assert_eq!(sweep, run(&["--noise-sweep"]));
    let rows = sweep["rows"].as_array().unwrap();
    let conditions: Vec<(f64, f64)> = rows
        .iter()
        .map(|r| {
            let c = &r["condition"];
            (
                c["sensor_noise"].as_f64().unwrap(),
                c["actuation_noise"].as_f64().unwrap(),
            )
        })
        .collect();
    let round = |v: f64| (v * 100.0).round() / 100.0;
    let conditions: Vec<(f64, f64)> = conditions
        .into_iter()
        .map(|(s, a)| (round(s), round(a)))
        .collect();
    assert_eq!(
        conditions,
        vec![
            (0.0, 0.0),
            (0.05, 0.0),
            (0.1, 0.0),
            (0.2, 0.0),
            (0.0, 0.05),
            (0.0, 0.1)
        ]
    );
    let table = run(&[]);
    for (i, seed) in table["per_seed"].as_array().unwrap().iter().enumerate() {
        let clean = &sweep["per_seed"][i]["noisy"][0];
        for (k, mix) in ["fixed", "random", "learned"].iter().enumerate() {
            assert_eq!(clean[k], seed[mix], "seed {i} {mix}");
        }
    }
    for r in rows.iter().chain([&sweep["generated"]]) {
        let t = &r["table"];
        let hi = |m: &str| {
            t[m]["actions"]["mean"].as_f64().unwrap() + t[m]["actions"]["ci95"].as_f64().unwrap()
        };
        let lo = |m: &str| {
            t[m]["actions"]["mean"].as_f64().unwrap() - t[m]["actions"]["ci95"].as_f64().unwrap()
        };
        let wins = hi("learned") < lo("fixed") && hi("learned") < lo("random");
        assert_eq!(r["learned_wins"].as_bool().unwrap(), wins);
    }
    // Noise changes the tests: some noisy row differs from the clean one.
    assert!(rows[1..].iter().any(|r| r["table"] != rows[0]["table"]));
}

/// `experiment spark --noise-sweep` states its rule with the table; with 2 seeds it warns on
/// stderr before running that the count is too few to conclude (a mean's interval is ± 8.98
/// seed-to-seed standard deviations) and marks the undecided rows; from 7 seeds, where the
/// interval is under one standard deviation, it does not warn.
#[test]
fn the_noise_sweep_states_its_rule_and_warns_below_seven_seeds() {
    let sweep = |seeds: &str| {
        succeed(
            bin()
                .args(["experiment", "spark", "--noise-sweep", "--seeds", seeds])
                .args(short_spark_protocol()),
        )
    };
    let two = sweep("2");
    let (out, err) = (String::from_utf8_lossy(&two.stdout), stderr(&two));
    assert!(out.contains("Rule: learned wins a condition when the top of its 95 % interval"));
    let warning = "warning: 2 seed(s) are too few to conclude whether learned wins";
    assert!(err.contains(warning), "{err}");
    assert!(
        err.contains("± 8.98 seed-to-seed standard deviations"),
        "{err}"
    );
    assert!(err.contains("run --seeds 7 or more"), "{err}");
    // Before the running: the warning precedes the first progress line.
    let first_progress = err.find(" s] ").expect("a progress line");
    assert!(err.find(warning).unwrap() < first_progress, "{err}");
    assert!(
        out.contains("note: 2 seed(s) are too few to conclude"),
        "{out}"
    );
    assert!(!out.contains("learned wins (below fixed and random, intervals apart) in every"));
    let seven = sweep("7");
    let (out, err) = (String::from_utf8_lossy(&seven.stdout), stderr(&seven));
    assert!(out.contains("Rule: learned wins"), "{out}");
    assert!(!err.contains("too few"), "{err}");
    assert!(!out.contains("note:"), "{out}");
}
