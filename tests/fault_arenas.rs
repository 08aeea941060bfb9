//! Issue 25: seeded mutations of every shipped arena never panic, abort or hang the program.
//! Each mutation is loaded, validated, built into a world and driven for a few ticks
//! in-process (a panic is caught and names the mutation; an abort would end this test), each
//! under a second; a sample goes through the binary too, which must exit 0 or 2.

use std::panic::AssertUnwindSafe;
use std::path::Path;
use std::time::{Duration, Instant};

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use spark_rover::control::{controller_by_name, Episode, EpisodeLimits};
use spark_rover::sim::{Arena, World};

mod common;
use common::bin;

/// Mutations per shipped arena, in-process.
const MUTATIONS: usize = 300;
/// Of those, how many also go through the binary.
const THROUGH_THE_BINARY: usize = 12;

/// Numbers that break arithmetic: huge, tiny, negative, zero, not numbers, out of u32.
const EXTREMES: &[&str] = &[
    "1e308",
    "-1e308",
    "3.5e38",
    "1e-300",
    "0",
    "-0.0",
    "-1",
    "NaN",
    "inf",
    "-inf",
    "4294967296",
    "18446744073709551616",
    "1e5",
    "100001",
    "0.0000001",
];

fn shipped() -> Vec<(String, String)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("arenas");
    let mut v: Vec<(String, String)> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "ron"))
        .map(|p| {
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                std::fs::read_to_string(&p).unwrap(),
            )
        })
        .collect();
    v.sort();
    assert!(v.len() >= 5, "the shipped arenas: {v:?}");
    v
}

/// The byte ranges of the numbers in `text`.
fn numbers(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let starts =
            b[i].is_ascii_digit() || (b[i] == b'-' && b.get(i + 1).is_some_and(u8::is_ascii_digit));
        let word_before = i > 0 && (b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_');
        if starts && !word_before {
            let s = i;
            i += 1;
            while i < b.len() && (b[i].is_ascii_digit() || b".eE-+".contains(&b[i])) {
                i += 1;
            }
            out.push((s, i));
        } else {
            i += 1;
        }
    }
    out
}

/// One seeded mutation of `text`: a number replaced by an extreme, a byte flipped, a line
/// deleted or repeated (an obstacle twice, a target twice), or the text cut.
fn mutate(text: &str, rng: &mut StdRng) -> (String, String) {
    let nums = numbers(text);
    let lines: Vec<&str> = text.lines().collect();
    match rng.random_range(0..6) {
        0 | 1 if !nums.is_empty() => {
            let (s, e) = nums[rng.random_range(0..nums.len())];
            let x = EXTREMES[rng.random_range(0..EXTREMES.len())];
            (
                format!("{}{x}{}", &text[..s], &text[e..]),
                format!("number at byte {s} → {x}"),
            )
        }
        2 => {
            let mut b = text.as_bytes().to_vec();
            let at = rng.random_range(0..b.len());
            b[at] = rng.random();
            (
                String::from_utf8_lossy(&b).into_owned(),
                format!("byte {at} → {:#04x}", b[at]),
            )
        }
        3 => {
            let k = rng.random_range(0..lines.len());
            let mut l = lines.clone();
            l.remove(k);
            (l.join("\n"), format!("line {k} deleted"))
        }
        4 => {
            let k = rng.random_range(0..lines.len());
            // Now and then far beyond the limits (an obstacle 5000 times).
            let times = if rng.random_bool(0.1) {
                5000
            } else {
                rng.random_range(2..40)
            };
            let mut l = lines.clone();
            for _ in 1..times {
                l.insert(k, lines[k]);
            }
            (l.join("\n"), format!("line {k} repeated {times}×"))
        }
        _ => {
            let at = rng.random_range(0..text.len());
            let at = (0..=at)
                .rev()
                .find(|&i| text.is_char_boundary(i))
                .unwrap_or(0);
            (text[..at].to_string(), format!("cut at byte {at}"))
        }
    }
}

/// Load, build and drive `text` for a few ticks; Ok(true) when the arena was accepted.
fn exercise(text: &str, controller: &str) -> Result<bool, String> {
    let arena = match Arena::from_ron_str(text, "mutated") {
        Ok(a) => a,
        Err(_) => return Ok(false),
    };
    let Ok(mut world) = World::new(&arena, 1) else {
        return Ok(false);
    };
    let mut c = controller_by_name(controller, 1).map_err(|e| e.to_string())?;
    Episode::run(&mut world, c.as_mut(), EpisodeLimits::ticks(5), &mut ())
        .map_err(|e| e.to_string())?;
    Ok(true)
}

#[test]
fn seeded_mutations_of_every_shipped_arena_are_refused_or_run() {
    let dir = tempfile::tempdir().unwrap();
    let mut accepted = 0;
    let mut refused = 0;
    let mut slowest = Duration::ZERO;
    for (k, (name, text)) in shipped().into_iter().enumerate() {
        let controller = if name.starts_with("representation") {
            "representation"
        } else {
            "spark"
        };
        let mut rng = StdRng::seed_from_u64(25_000 + k as u64);
        for m in 0..MUTATIONS {
            let (mutated, what) = mutate(&text, &mut rng);
            let start = Instant::now();
            let r = std::panic::catch_unwind(AssertUnwindSafe(|| exercise(&mutated, controller)));
            let took = start.elapsed();
            slowest = slowest.max(took);
            match r {
                Ok(Ok(true)) => accepted += 1,
                Ok(Ok(false)) => refused += 1,
                Ok(Err(e)) => panic!("{name}, mutation {m} ({what}): a run failed: {e}"),
                Err(_) => panic!("{name}, mutation {m} ({what}): panicked"),
            }
            assert!(
                took < Duration::from_secs(1),
                "{name}, mutation {m} ({what}): {took:?}"
            );
            if m < THROUGH_THE_BINARY {
                let p = dir.path().join(format!("m{k}-{m}.ron"));
                std::fs::write(&p, &mutated).unwrap();
                let out = bin()
                    .args(["run", "--controller", controller, "--ticks", "5", "--arena"])
                    .arg(&p)
                    .output()
                    .unwrap();
                let code = out.status.code();
                assert!(
                    code == Some(0) || code == Some(2),
                    "{name}, mutation {m} ({what}): exit {code:?}: {}",
                    String::from_utf8_lossy(&out.stderr)
                );
            }
        }
    }
    eprintln!("{accepted} mutated arenas accepted and run, {refused} refused; slowest {slowest:?}");
    // Both outcomes occur: the mutations are neither all harmless nor all fatal.
    assert!(
        accepted > 50 && refused > 500,
        "{accepted} accepted, {refused} refused"
    );
}
