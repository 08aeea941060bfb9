//! Issue 25, item 4 (and the shard part of items 10 and 11): `merge` proves its seed set
//! complete and from one sweep, or refuses with exit 2 naming what is missing or mismatched.
//! Each probe case of the issue by name, then a seeded loop of a few hundred mutations of real
//! shard files (byte flips, deleted, duplicated, swapped and moved lines, edited seed, shard
//! and count numbers, truncations): exit 0 or 2 only, never a panic, an abort or a hang, and
//! every accepted merge covers the sweep's whole seed set (or, with `--allow-partial`, names
//! every seed it lacks).

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Stdio;
use std::sync::OnceLock;
use std::time::{Duration, Instant};

mod common;
use common::{bin, tiny_spark};

/// The shard files of one tiny SPARK sweep, made once through the binary: shards 1/2 and 2/2
/// of `--seeds 4`, and shard 2/2 of `--seeds 6` (another sweep, same settings).
struct Fixture {
    s1: Vec<u8>,
    s2: Vec<u8>,
    six2: Vec<u8>,
}

fn fixture() -> &'static Fixture {
    static FIXTURE: OnceLock<Fixture> = OnceLock::new();
    FIXTURE.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let make = |seeds: &str, shard: &str| {
            let f = dir.path().join("shard.jsonl");
            common::succeed(
                bin()
                    .args(tiny_spark())
                    .args(["--seeds", seeds, "--shard", shard, "--force", "--shard-out"])
                    .arg(&f),
            );
            std::fs::read(&f).unwrap()
        };
        Fixture {
            s1: make("4", "1/2"),
            s2: make("4", "2/2"),
            six2: make("6", "2/2"),
        }
    })
}

/// How a merge ended: its exit code (`None`: killed by a signal), stdout, stderr.
struct Ended {
    code: Option<i32>,
    stdout: String,
    stderr: String,
}

/// `spark-rover merge --json FILES… [--allow-partial]`, killed (and the test failed) after 30 s.
fn merge(dir: &Path, files: &[PathBuf], allow_partial: bool) -> Ended {
    let (out, err) = (dir.join("merge.out"), dir.join("merge.err"));
    let mut cmd = bin();
    cmd.arg("merge").arg("--json").args(files);
    if allow_partial {
        cmd.arg("--allow-partial");
    }
    let mut child = cmd
        .stdin(Stdio::null())
        .stdout(std::fs::File::create(&out).unwrap())
        .stderr(std::fs::File::create(&err).unwrap())
        .spawn()
        .unwrap();
    let start = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if start.elapsed() > Duration::from_secs(30) {
            child.kill().unwrap();
            child.wait().unwrap();
            panic!("merge {files:?} hangs");
        }
        std::thread::sleep(Duration::from_millis(2));
    };
    Ended {
        code: status.code(),
        stdout: std::fs::read_to_string(&out).unwrap(),
        stderr: String::from_utf8_lossy(&std::fs::read(&err).unwrap()).into_owned(),
    }
}

/// Write `files` (name, bytes) into `dir`; returns their paths.
fn write(dir: &Path, files: &[(&str, &[u8])]) -> Vec<PathBuf> {
    files
        .iter()
        .map(|(name, bytes)| {
            let p = dir.join(name);
            std::fs::write(&p, bytes).unwrap();
            p
        })
        .collect()
}

/// `bytes` without the lines that contain `needle`.
fn without_lines(bytes: &[u8], needle: &str) -> Vec<u8> {
    let text = std::str::from_utf8(bytes).unwrap();
    let kept: String = text
        .lines()
        .filter(|l| !l.contains(needle))
        .map(|l| format!("{l}\n"))
        .collect();
    assert!(kept.len() < text.len(), "no line holds {needle}");
    kept.into_bytes()
}

fn replaced(bytes: &[u8], from: &str, to: &str) -> Vec<u8> {
    let text = std::str::from_utf8(bytes).unwrap();
    assert!(text.contains(from), "{from}");
    text.replace(from, to).into_bytes()
}

/// Assert that `e` was refused as bad input with every one of `words` in its message.
fn assert_refused(e: &Ended, words: &[&str]) {
    assert_eq!(e.code, Some(2), "stdout {}\nstderr {}", e.stdout, e.stderr);
    for w in words {
        assert!(e.stderr.contains(w), "{w:?} not in {}", e.stderr);
    }
}

fn seeds_of(report: &serde_json::Value) -> Vec<u64> {
    report["seeds"]
        .as_array()
        .expect("a report lists its seeds")
        .iter()
        .map(|s| s.as_u64().unwrap())
        .collect()
}

#[test]
fn a_complete_merge_is_accepted() {
    let fx = fixture();
    let dir = tempfile::tempdir().unwrap();
    let files = write(dir.path(), &[("b.jsonl", &fx.s2), ("a.jsonl", &fx.s1)]);
    let e = merge(dir.path(), &files, false);
    assert_eq!(e.code, Some(0), "{}", e.stderr);
    let report: serde_json::Value = serde_json::from_str(&e.stdout).unwrap();
    assert_eq!(seeds_of(&report), vec![1, 2, 3, 4]);
    assert!(report.get("incomplete").is_none());
}

// Probe: one seed line deleted from a shard gave exit 0 over seeds [1, 2, 4].
#[test]
fn a_deleted_seed_line_is_refused_naming_the_seed_its_shard_and_file() {
    let fx = fixture();
    let dir = tempfile::tempdir().unwrap();
    let files = write(
        dir.path(),
        &[
            ("a.jsonl", &without_lines(&fx.s1, "\"seed\":3,")),
            ("b.jsonl", &fx.s2),
        ],
    );
    let e = merge(dir.path(), &files, false);
    assert_refused(
        &e,
        &[
            "seed 3 missing from shard 1/2",
            "a.jsonl",
            "--allow-partial",
        ],
    );
}

// Probe: --allow-partial did not name the missing seed.
#[test]
fn allow_partial_names_the_missing_seed() {
    let fx = fixture();
    let dir = tempfile::tempdir().unwrap();
    let files = write(
        dir.path(),
        &[
            ("a.jsonl", &without_lines(&fx.s1, "\"seed\":3,")),
            ("b.jsonl", &fx.s2),
        ],
    );
    let e = merge(dir.path(), &files, true);
    assert_eq!(e.code, Some(0), "{}", e.stderr);
    assert!(e.stderr.contains("seed 3 missing"), "{}", e.stderr);
    let report: serde_json::Value = serde_json::from_str(&e.stdout).unwrap();
    assert_eq!(seeds_of(&report), vec![1, 2, 4]);
    assert_eq!(
        report["incomplete"]["missing_seeds"],
        serde_json::json!([3])
    );
    assert_eq!(
        report["incomplete"]["missing_shards"],
        serde_json::json!([])
    );
    // A whole shard missing: the shard and its seeds.
    let e = merge(dir.path(), &files[1..], true);
    assert_eq!(e.code, Some(0), "{}", e.stderr);
    assert!(
        e.stderr.contains("shard 1/2 missing (seeds 1, 3"),
        "{}",
        e.stderr
    );
    let report: serde_json::Value = serde_json::from_str(&e.stdout).unwrap();
    assert_eq!(
        report["incomplete"]["missing_seeds"],
        serde_json::json!([1, 3])
    );
    assert_eq!(
        report["incomplete"]["missing_shards"],
        serde_json::json!([1])
    );
}

// Found by the mutation loop: a line whose result is another seed's was merged as that seed
// (the report's seeds come from the results).
#[test]
fn a_line_holding_another_seeds_result_is_refused() {
    let fx = fixture();
    let dir = tempfile::tempdir().unwrap();
    let files = write(
        dir.path(),
        &[
            (
                "a.jsonl",
                &replaced(&fx.s1, "\"result\":{\"seed\":3", "\"result\":{\"seed\":5"),
            ),
            ("b.jsonl", &fx.s2),
        ],
    );
    for allow in [false, true] {
        assert_refused(
            &merge(dir.path(), &files, allow),
            &["a.jsonl:2", "the line of seed 3 holds the result of seed 5"],
        );
    }
}

// Probe: shard 1/2 of --seeds 4 with shard 2/2 of --seeds 6 gave exit 0 over 5 seeds.
#[test]
fn shards_of_different_sweeps_are_refused() {
    let fx = fixture();
    let dir = tempfile::tempdir().unwrap();
    let files = write(dir.path(), &[("a.jsonl", &fx.s1), ("six.jsonl", &fx.six2)]);
    let e = merge(dir.path(), &files, false);
    assert_refused(
        &e,
        &[
            "different sweeps",
            "seeds 1..=6",
            "seeds 1..=4",
            "six.jsonl",
        ],
    );
    // --allow-partial does not make them one sweep.
    assert_refused(&merge(dir.path(), &files, true), &["different sweeps"]);
}

// Probe: a shard index/count of 0/0 in a shard file's lines was accepted.
#[test]
fn shard_0_of_0_in_a_file_is_refused() {
    let fx = fixture();
    let dir = tempfile::tempdir().unwrap();
    let zero = |b: &[u8], i: u64| {
        replaced(
            b,
            &format!("\"shard\":{{\"index\":{i},\"count\":2}}"),
            "\"shard\":{\"index\":0,\"count\":0}",
        )
    };
    let files = write(
        dir.path(),
        &[("a.jsonl", &zero(&fx.s1, 1)), ("b.jsonl", &zero(&fx.s2, 2))],
    );
    for allow in [false, true] {
        assert_refused(
            &merge(dir.path(), &files, allow),
            &["a.jsonl:1", "1 ≤ I ≤ N", "0/0"],
        );
    }
}

// Probe: a shard count of 1e9 in a merge aborted on allocation (exit 134).
#[test]
fn a_shard_count_of_1e9_is_refused_before_allocating() {
    let fx = fixture();
    let dir = tempfile::tempdir().unwrap();
    let huge = |b: &[u8], i: u64| {
        replaced(
            b,
            &format!("\"shard\":{{\"index\":{i},\"count\":2}}"),
            &format!("\"shard\":{{\"index\":{i},\"count\":1000000000}}"),
        )
    };
    let files = write(
        dir.path(),
        &[("a.jsonl", &huge(&fx.s1, 1)), ("b.jsonl", &huge(&fx.s2, 2))],
    );
    for allow in [false, true] {
        assert_refused(
            &merge(dir.path(), &files, allow),
            &["at most 100000 shards", "1/1000000000"],
        );
    }
    // The sweep's seed count too, and on the command line the same limit for both.
    let files = write(
        dir.path(),
        &[(
            "a.jsonl",
            &replaced(&fx.s1, "\"count\":4}", "\"count\":1000000000}"),
        )],
    );
    assert_refused(&merge(dir.path(), &files, true), &["1 to 100000 seeds"]);
    for args in [
        ["--seeds", "100001", "--shard", "1/2"],
        ["--seeds", "4", "--shard", "1/1000000000"],
    ] {
        let out = bin()
            .args(tiny_spark())
            .args(args)
            .arg("--shard-out")
            .arg(dir.path().join("x.jsonl"))
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(String::from_utf8_lossy(&out.stderr).contains("100000"));
    }
}

// More shards than seeds: the sweep could never be merged complete, so it is refused at once.
#[test]
fn more_shards_than_seeds_is_refused_when_run() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("x.jsonl");
    let out = bin()
        .args(tiny_spark())
        .args(["--seeds", "2", "--shard", "1/3", "--shard-out"])
        .arg(&f)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("more shards than seeds"), "{err}");
    assert!(!f.exists());
}

// Files written before the lines recorded their sweep's seeds cannot be proved complete.
#[test]
fn files_without_the_sweep_record_are_merged_only_with_allow_partial() {
    let fx = fixture();
    let dir = tempfile::tempdir().unwrap();
    let old = |b: &[u8]| {
        let text = String::from_utf8(b.to_vec()).unwrap();
        let cut = text.replace("\"sweep\":{\"first\":1,\"count\":4},", "");
        assert_ne!(cut, text);
        cut.into_bytes()
    };
    let files = write(
        dir.path(),
        &[("a.jsonl", &old(&fx.s1)), ("b.jsonl", &old(&fx.s2))],
    );
    assert_refused(
        &merge(dir.path(), &files, false),
        &["cannot be proved complete", "--allow-partial"],
    );
    let e = merge(dir.path(), &files, true);
    assert_eq!(e.code, Some(0), "{}", e.stderr);
    assert!(
        e.stderr.contains("cannot be proved complete"),
        "{}",
        e.stderr
    );
    let report: serde_json::Value = serde_json::from_str(&e.stdout).unwrap();
    assert_eq!(
        report["incomplete"]["missing_seeds"],
        serde_json::Value::Null
    );
    // An old file beside a new one: refused even with --allow-partial.
    let mixed = [
        files[0].clone(),
        write(dir.path(), &[("new.jsonl", &fx.s2)])[0].clone(),
    ];
    assert_refused(&merge(dir.path(), &mixed, true), &["different versions"]);
}

// Item 11 for shard files: what is not a regular file, or too large, is refused unread.
#[test]
fn fifos_devices_and_huge_files_are_refused_unread() {
    let fx = fixture();
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("fifo.jsonl");
    let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
    // SAFETY: mkfifo(3) with a NUL-terminated path.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
    let good = write(dir.path(), &[("a.jsonl", &fx.s1)]);
    for path in [fifo, PathBuf::from("/dev/zero"), dir.path().to_path_buf()] {
        let e = merge(dir.path(), &[good[0].clone(), path], true);
        assert_refused(&e, &["not a regular file"]);
    }
    // A sparse file one byte over the limit.
    let huge = dir.path().join("huge.jsonl");
    std::fs::File::create(&huge)
        .unwrap()
        .set_len((1 << 30) + 1)
        .unwrap();
    let e = merge(dir.path(), &[good[0].clone(), huge], true);
    assert_refused(&e, &["huge.jsonl", "limit of 1073741824"]);
}

/// splitmix64: the mutation loop's deterministic random numbers.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

fn lines_of(bytes: &[u8]) -> Vec<Vec<u8>> {
    bytes
        .split_inclusive(|b| *b == b'\n')
        .map(<[u8]>::to_vec)
        .collect()
}

/// Apply one mutation (of kind `kind`) to the set of shard files `set`; returns its name.
fn mutate(rng: &mut Rng, kind: usize, set: &mut Vec<Vec<u8>>) -> String {
    let f = rng.below(set.len());
    let mut lines = lines_of(&set[f]);
    let l = rng.below(lines.len());
    let name = match kind {
        0 => {
            let at = rng.below(set[f].len());
            let x = 1 + rng.below(255) as u8;
            set[f][at] ^= x;
            return format!("file {f}: byte {at} ^= {x:#x}");
        }
        1 => {
            lines.remove(l);
            format!("file {f}: line {l} deleted")
        }
        2 => {
            let at = rng.below(lines.len() + 1);
            lines.insert(at, lines[l].clone());
            format!("file {f}: line {l} duplicated at {at}")
        }
        3 => {
            let m = rng.below(lines.len());
            lines.swap(l, m);
            format!("file {f}: lines {l} and {m} swapped")
        }
        4 => {
            // A number of a seed, shard or count field replaced.
            let fields = ["\"seed\":", "\"index\":", "\"count\":", "\"first\":"];
            let field = fields[rng.below(fields.len())];
            let values = [
                "0",
                "1",
                "2",
                "3",
                "4",
                "5",
                "6",
                "7",
                "-1",
                "1e9",
                "1000000000",
                "18446744073709551615",
                "18446744073709551616",
                "3.5",
                "null",
            ];
            let value = values[rng.below(values.len())];
            let text = String::from_utf8(lines[l].clone()).unwrap();
            let hits: Vec<usize> = text.match_indices(field).map(|(i, _)| i).collect();
            let start = hits[rng.below(hits.len())] + field.len();
            let end = start
                + text[start..]
                    .find(|c: char| !c.is_ascii_digit())
                    .unwrap_or(text.len() - start);
            lines[l] = format!("{}{value}{}", &text[..start], &text[end..]).into_bytes();
            format!(
                "file {f}: line {l}: {field} {} -> {value}",
                &text[start..end]
            )
        }
        5 => {
            let at = rng.below(set[f].len());
            set[f].truncate(at);
            return format!("file {f}: truncated to {at} bytes");
        }
        6 => {
            // A line moved to the other file.
            let line = lines.remove(l);
            set[f] = lines.concat();
            let g = (f + 1) % set.len();
            let mut other = lines_of(&set[g]);
            let at = rng.below(other.len() + 1);
            other.insert(at, line);
            set[g] = other.concat();
            return format!("line {l} of file {f} moved to file {g} at {at}");
        }
        7 => {
            let g = (f + 1) % set.len();
            set[g] = set[f].clone();
            return format!("file {g} replaced by file {f}");
        }
        8 => {
            set.remove(f);
            return format!("file {f} left out");
        }
        _ => {
            // A line's shard field removed.
            let text = String::from_utf8(lines[l].clone()).unwrap();
            let start = text.find(",\"shard\":").unwrap();
            let end = start + text[start..].find('}').unwrap() + 1;
            lines[l] = format!("{}{}", &text[..start], &text[end..]).into_bytes();
            format!("file {f}: line {l}: shard removed")
        }
    };
    set[f] = lines.concat();
    name
}

#[test]
fn seeded_mutations_of_shard_files_give_exit_0_or_2_and_accepted_merges_cover_the_sweep() {
    const CASES: usize = 400;
    const KINDS: usize = 10;
    let fx = fixture();
    let full: BTreeSet<u64> = (1..=4).collect();
    let dir = tempfile::tempdir().unwrap();
    let mut rng = Rng(25);
    let (mut accepted, mut refused, mut partial) = (0, 0, 0);
    for case in 0..CASES {
        let mut set = vec![fx.s1.clone(), fx.s2.clone()];
        let kind = case % KINDS;
        let what = mutate(&mut rng, kind, &mut set);
        let allow = (case / KINDS) % 2 == 1;
        let named: Vec<(String, &[u8])> = set
            .iter()
            .enumerate()
            .map(|(k, b)| (format!("m{k}.jsonl"), b.as_slice()))
            .collect();
        let named: Vec<(&str, &[u8])> = named.iter().map(|(n, b)| (n.as_str(), *b)).collect();
        let files = write(dir.path(), &named);
        let e = merge(dir.path(), &files, allow);
        let context = format!(
            "case {case} ({what}, allow_partial {allow}): exit {:?}\n{}",
            e.code, e.stderr
        );
        match e.code {
            Some(0) => {
                let report: serde_json::Value = serde_json::from_str(&e.stdout).expect(&context);
                let seeds: BTreeSet<u64> = seeds_of(&report).into_iter().collect();
                assert!(seeds.is_subset(&full), "{context}: seeds {seeds:?}");
                match report.get("incomplete") {
                    None => assert_eq!(seeds, full, "{context}"),
                    Some(inc) => {
                        assert!(allow, "{context}");
                        partial += 1;
                        let missing: BTreeSet<u64> = inc["missing_seeds"]
                            .as_array()
                            .expect(&context)
                            .iter()
                            .map(|s| s.as_u64().unwrap())
                            .collect();
                        assert!(seeds.is_disjoint(&missing), "{context}");
                        let all: BTreeSet<u64> = seeds.union(&missing).copied().collect();
                        assert_eq!(all, full, "{context}");
                        assert!(!missing.is_empty(), "{context}");
                    }
                }
                accepted += 1;
            }
            Some(2) => {
                assert!(e.stderr.starts_with("error: "), "{context}");
                assert_eq!(e.stderr.lines().count(), 1, "{context}");
                refused += 1;
            }
            _ => panic!("{context}"),
        }
        for f in files {
            std::fs::remove_file(f).unwrap();
        }
    }
    // Neither outcome vacuous: harmless mutations (a flipped digit of a result, swapped
    // lines) are accepted, harmful ones refused, and incomplete sets merged with
    // --allow-partial name what they lack.
    eprintln!("{accepted} accepted ({partial} partial), {refused} refused of {CASES}");
    assert!(accepted >= 40 && refused >= 100 && partial >= 10);
}
