use std::path::{Path, PathBuf};

use super::*;
use crate::error::Error;
use crate::experiment::mean_ci95;

fn part(index: u64, count: u64, seeds: u64) -> ShardOf {
    ShardOf::new(
        Shard::new(index, count).unwrap(),
        SeedRange::new(1, seeds).unwrap(),
    )
    .unwrap()
}

/// Shard `index`/`count` of seeds 1..=`seeds` written to `dir/s{index}.jsonl` with the
/// result 1.0 for each seed.
fn shard_file(dir: &Path, index: u64, count: u64, seeds: u64) -> PathBuf {
    let p = part(index, count, seeds);
    let path = dir.join(format!("s{index}.jsonl"));
    let lines: Vec<(u64, &f64)> = p.seeds().into_iter().map(|s| (s, &1.0)).collect();
    write_shard_lines(&path, "fake", "{}", Some(p), &lines, true).unwrap();
    path
}

fn refused(files: &[impl AsRef<Path>]) -> String {
    match read_sweep::<f64>(files, "fake", |_| None) {
        Err(e @ Error::InvalidParam(_)) => e.to_string(),
        other => panic!("not refused: {other:?}"),
    }
}

#[test]
fn shards_merged_equal_the_unsharded_statistics_exactly() {
    let seeds: Vec<u64> = (1..=10).collect();
    let value = |s: u64| (s as f64 * 1.618).sin() * 1e3;
    let whole = mean_ci95(&seeds.iter().map(|&s| value(s)).collect::<Vec<_>>());
    let dir = tempfile::tempdir().unwrap();
    let mut files = Vec::new();
    for i in 1..=3 {
        let p = part(i, 3, 10);
        let path = dir.path().join(format!("shard{i}.jsonl"));
        let mine: Vec<(u64, f64)> = p.seeds().iter().map(|&s| (s, value(s))).collect();
        let refs: Vec<(u64, &f64)> = mine.iter().map(|(s, v)| (*s, v)).collect();
        write_shard_lines(&path, "fake", "{}", Some(p), &refs, false).unwrap();
        files.push(path);
    }
    files.reverse();
    assert_eq!(experiment_of(&files[0]).unwrap(), "fake");
    let sweep = read_sweep::<f64>(&files, "fake", |_| None).unwrap();
    assert!(sweep.coverage.is_complete(), "{:?}", sweep.coverage);
    let merged = mean_ci95(&sweep.lines.iter().map(|l| l.result).collect::<Vec<_>>());
    assert_eq!(merged, whole);
    assert_eq!(
        sweep.lines.iter().map(|l| l.seed).collect::<Vec<_>>(),
        seeds
    );
}

#[test]
fn missing_shards_and_seeds_are_named() {
    let dir = tempfile::tempdir().unwrap();
    let files = [
        shard_file(dir.path(), 1, 4, 8),
        shard_file(dir.path(), 3, 4, 8),
    ];
    let c = read_sweep::<f64>(&files, "fake", |_| None)
        .unwrap()
        .coverage;
    assert_eq!(c.missing_shards, vec![2, 4]);
    assert_eq!(c.missing_seeds, Some(vec![2, 4, 6, 8]));
    let why = c.incomplete().unwrap();
    assert!(why.contains("shard 2/4 missing (seeds 2, 6"), "{why}");
    assert!(why.contains("shard 4/4 missing (seeds 4, 8"), "{why}");
    // One seed line of a shard deleted: that seed, its shard and its file are named.
    let text = std::fs::read_to_string(&files[0]).unwrap();
    let kept: Vec<&str> = text
        .lines()
        .filter(|l| !l.contains("\"seed\":5,"))
        .collect();
    assert_eq!(kept.len(), 1);
    std::fs::write(&files[0], kept.join("\n")).unwrap();
    let c = read_sweep::<f64>(&files, "fake", |_| None)
        .unwrap()
        .coverage;
    assert_eq!(c.missing_seeds, Some(vec![2, 4, 5, 6, 8]));
    let why = c.incomplete().unwrap();
    assert!(why.contains("seed 5 missing from shard 1/4 ("), "{why}");
    // Files that record no shard, or a shard but no sweep (older versions), cannot be proved
    // complete.
    let old = dir.path().join("old.jsonl");
    write_lines(&old, "fake", "{}", &[(9, &1.0)], false).unwrap();
    let c = read_sweep::<f64>(&[&old], "fake", |_| None)
        .unwrap()
        .coverage;
    assert!(c
        .incomplete()
        .unwrap()
        .contains("cannot be proved complete"));
    std::fs::write(
        &old,
        "{\"experiment\":\"fake\",\"config\":\"{}\",\"seed\":1,\"shard\":{\"index\":1,\"count\":2},\"result\":1.0}\n",
    )
    .unwrap();
    let c = read_sweep::<f64>(&[&old], "fake", |_| None)
        .unwrap()
        .coverage;
    let why = c.incomplete().unwrap();
    assert!(
        why.contains("cannot be proved complete") && why.contains("2/2"),
        "{why}"
    );
}

#[test]
fn shards_of_different_sweeps_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let a = shard_file(dir.path(), 1, 2, 4);
    let b = shard_file(dir.path(), 2, 2, 6);
    let why = refused(&[&a, &b]);
    assert!(why.contains("different sweeps"), "{why}");
    let b = shard_file(dir.path(), 2, 3, 4);
    assert!(refused(&[&a, &b]).contains("different sweeps"));
    // The same shard twice, and an old file beside a new one.
    assert!(refused(&[&a, &a]).contains("given twice"));
    let old = dir.path().join("old.jsonl");
    write_lines(&old, "fake", "{}", &[(2, &1.0)], false).unwrap();
    assert!(refused(&[&a, &old]).contains("different versions"));
}

#[test]
fn lines_outside_their_shard_or_sweep_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let a = shard_file(dir.path(), 1, 2, 4);
    let b = dir.path().join("b.jsonl");
    // A seed of shard 1/2 in the file of shard 2/2.
    write_shard_lines(
        &b,
        "fake",
        "{}",
        Some(part(2, 2, 4)),
        &[(2, &1.0), (3, &1.0)],
        true,
    )
    .unwrap();
    assert!(refused(&[&b]).contains("belongs to shard 1/2"));
    // A seed beyond the sweep.
    write_shard_lines(
        &b,
        "fake",
        "{}",
        Some(part(2, 2, 4)),
        &[(2, &1.0), (6, &1.0)],
        true,
    )
    .unwrap();
    assert!(refused(&[&a, &b]).contains("not one of the sweep's seeds 1..=4"));
    // Two shards in one file.
    let text = std::fs::read_to_string(&a).unwrap();
    write_shard_lines(&b, "fake", "{}", Some(part(2, 2, 4)), &[(2, &1.0)], true).unwrap();
    let both = format!("{text}{}", std::fs::read_to_string(&b).unwrap());
    std::fs::write(&b, both).unwrap();
    assert!(refused(&[&b]).contains("one shard of one sweep"));
    // A seed twice (a line duplicated).
    let first = text.lines().next().unwrap();
    std::fs::write(&b, format!("{text}{first}\n")).unwrap();
    assert!(refused(&[&b]).contains("seed 1 appears twice"));
    // Shard 0/0 and a shard count beyond the limit, in a file.
    for bad in [
        "\"index\":0,\"count\":0",
        "\"index\":1,\"count\":1000000000",
    ] {
        std::fs::write(&b, text.replace("\"index\":1,\"count\":2", bad)).unwrap();
        let why = refused(&[&b]);
        assert!(
            why.contains("1 ≤ I ≤ N") || why.contains("at most 100000"),
            "{why}"
        );
    }
    // A seed count of 0 or beyond the limit.
    for bad in ["\"count\":0}", "\"count\":1000000000}"] {
        std::fs::write(&b, text.replace("\"count\":4}", bad)).unwrap();
        assert!(refused(&[&b]).contains("a sweep runs 1 to 100000 seeds"));
    }
    // More shards than seeds.
    std::fs::write(&b, text.replace("\"count\":4}", "\"count\":1}")).unwrap();
    assert!(refused(&[&b]).contains("more shards than seeds"));
}

#[test]
fn shards_partition_the_seeds() {
    let seeds: Vec<u64> = (1..=8).collect();
    let mut all: Vec<u64> = (1..=3)
        .flat_map(|i| Shard { index: i, count: 3 }.select(&seeds))
        .collect();
    all.sort();
    assert_eq!(all, seeds);
    let range = SeedRange::new(1, 8).unwrap();
    for i in 1..=3 {
        for s in (Shard { index: i, count: 3 }).select(&seeds) {
            assert_eq!(range.shard_of(s, 3), Some(i));
        }
    }
    assert_eq!(range.shard_of(0, 3), None);
    assert_eq!(range.shard_of(9, 3), None);
    for bad in [
        "0/3",
        "4/3",
        "1/0",
        "0/0",
        "x",
        "1/2/3",
        "a/b",
        "1/1000000000",
    ] {
        assert!(bad.parse::<Shard>().is_err(), "{bad}");
    }
    assert!(SeedRange::new(u64::MAX, 2).is_err());
    assert!(SeedRange::new(u64::MAX, 1).is_ok());
}

#[test]
fn mixed_or_unreadable_files_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a.jsonl"), dir.path().join("b.jsonl"));
    write_lines(&a, "fake", "{}", &[(1, &1.0)], false).unwrap();
    write_lines(&b, "fake", "{}", &[(1, &2.0)], false).unwrap();
    assert!(refused(&[&a, &b]).contains("seed 1 appears twice"));
    write_lines(&b, "fake", "{\"other\":1}", &[(2, &2.0)], true).unwrap();
    assert!(refused(&[&a, &b]).contains("other settings"));
    assert!(read_sweep::<f64>(&[&a], "spark", |_| None).is_err());
    // A file of another experiment is named with what it holds, before any is read whole.
    write_lines(&b, "spark", "{}", &[(2, &2.0)], true).unwrap();
    let why = refused(&[&a, &b]);
    assert!(
        why.contains("b.jsonl holds a spark shard; the others are fake shards"),
        "{why}"
    );
    let why = refused(&[&b]);
    assert!(
        why.contains("b.jsonl holds a spark shard, not fake shards"),
        "{why}"
    );
    // A line of another experiment in a file of this one.
    let other = std::fs::read_to_string(&b).unwrap();
    std::fs::write(
        &b,
        format!("{}{other}", std::fs::read_to_string(&a).unwrap()),
    )
    .unwrap();
    let why = refused(&[&b]);
    assert!(
        why.contains("b.jsonl:2: a line of experiment \"spark\""),
        "{why}"
    );
    std::fs::write(&b, "not json\n").unwrap();
    assert!(refused(&[&b]).contains("b.jsonl:1:2: not a shard file: expected ident"));
    std::fs::write(&b, "\n\n").unwrap();
    assert!(refused(&[&b]).contains("holds no results"));
    assert!(refused(&[PathBuf::from("/dev/zero")]).contains("not a regular file"));
    assert!(refused(&[dir.path().to_path_buf()]).contains("not a regular file"));
    std::fs::write(&b, [b'{', 0xff, b'\n']).unwrap();
    assert!(refused(&[&b]).contains("not UTF-8"));
}
