use super::*;

#[test]
fn tracking_follows_the_best_entry_ahead_and_stops_when_lost() {
    let mut m = Memory::new(MemoryParams::default());
    for i in 0..6 {
        m.record(entry(i, 0.1 * i as f64));
    }
    m.target_reached();
    let at = |d: f64| [obj(d, Some(0)), obj(1.0, None)];
    assert_eq!(acted(&mut m, &at(0.0)), Some(0));
    // The robot moved faster than the sequence: skip ahead to the matching entry.
    assert_eq!(acted(&mut m, &at(0.3)), Some(3));
    // Never backwards: entry 1 matches best overall, but only entries ≥ 4 are searched.
    assert_eq!(acted(&mut m, &at(0.1)), Some(4));
    // Lost: nothing ahead within 50 %.
    assert_eq!(acted(&mut m, &[obj(0.5, Some(9)), obj(0.5, Some(9))]), None);
    assert!((m.ltm()[0].valid - 0.35).abs() < 1e-12);
    assert_eq!(m.replay(), None);
}

fn acted(m: &mut Memory<u64>, objects: &[SensedObject]) -> Option<u64> {
    m.act(objects).map(|e| e.action)
}

fn obj(d: f64, a: Option<u32>) -> SensedObject {
    SensedObject {
        distance: d,
        attribute: a,
    }
}

fn entry(i: u64, d: f64) -> MemoryEntry<u64> {
    MemoryEntry {
        code: Some(i),
        objects: vec![obj(d, Some(0)), obj(1.0, None)],
        action: i,
    }
}

#[test]
fn the_metric_counts_attribute_mismatch_as_one() {
    assert_eq!(object_difference(&obj(0.2, None), &obj(0.9, None)), 0.0);
    assert_eq!(
        object_difference(&obj(0.2, Some(1)), &obj(0.2, Some(2))),
        1.0
    );
    assert_eq!(object_difference(&obj(0.2, Some(1)), &obj(1.0, None)), 1.0);
    assert!((object_difference(&obj(0.2, Some(1)), &obj(0.5, Some(1))) - 0.3).abs() < 1e-12);
    let a = [obj(0.2, Some(1)), obj(1.0, None)];
    let b = [obj(0.6, Some(1)), obj(0.5, Some(3))];
    assert!((objects_difference(&a, &b) - 0.7).abs() < 1e-12);
    assert_eq!(objects_difference(&a, &b[..1]), 1.0);
}

#[test]
fn stm_keeps_the_last_20() {
    let mut m = Memory::new(MemoryParams::default());
    for i in 0..35 {
        m.record(entry(i, 0.5));
    }
    assert_eq!(m.stm().len(), 20);
    assert_eq!(m.stm().front().map(|e| e.action), Some(15));
    assert_eq!(m.stm().back().map(|e| e.action), Some(34));
}

#[test]
fn reaching_a_target_promotes_the_stm_and_replay_follows_it() {
    let mut m = Memory::new(MemoryParams {
        replay: ReplayMode::OpenLoop,
        ..Default::default()
    });
    for i in 0..5 {
        m.record(entry(i, 0.1 * i as f64));
    }
    m.target_reached();
    assert_eq!(m.ltm().len(), 1);
    assert_eq!(m.ltm()[0].entries.len(), 5);
    assert_eq!(m.ltm()[0].valid, 0.5);
    assert!(m.stm().is_empty());
    // Objects close to entry 2 (distance 0.2): follow from there.
    let here = [obj(0.22, Some(0)), obj(1.0, None)];
    assert_eq!(acted(&mut m, &here), Some(2));
    assert_eq!(acted(&mut m, &[]), Some(3));
    assert_eq!(acted(&mut m, &[]), Some(4));
    m.target_reached();
    assert!((m.ltm()[0].valid - 0.6).abs() < 1e-12);
    assert_eq!(
        m.ltm().len(),
        1,
        "a followed sequence is not promoted again"
    );
    assert_eq!(m.stats.replay_successes, 1);
    // Nothing close enough: no replay.
    let far = [obj(0.5, Some(7)), obj(0.5, Some(7))];
    assert_eq!(acted(&mut m, &far), None);
}

/// An open-loop memory whose LTM holds one promoted two-entry sequence.
fn open_loop_with_one_sequence() -> Memory<u64> {
    let mut m = Memory::new(MemoryParams {
        replay: ReplayMode::OpenLoop,
        ..Default::default()
    });
    m.record(entry(0, 0.3));
    m.record(entry(1, 0.3));
    m.target_reached();
    m
}

#[test]
fn failures_lower_validity_and_clear_the_sequence() {
    let mut m = open_loop_with_one_sequence();
    let here = [obj(0.3, Some(0)), obj(1.0, None)];
    // Followed to its end without a target: 0.5 − 0.15.
    assert_eq!(acted(&mut m, &here), Some(0));
    assert_eq!(acted(&mut m, &here), Some(1));
    assert_eq!(acted(&mut m, &here), None);
    assert!((m.ltm()[0].valid - 0.35).abs() < 1e-12);
    // Not matched again in the same cycle.
    assert_eq!(acted(&mut m, &here), None);
    m.target_reached(); // a target by other means: a new cycle (and a promotion of nothing)
    assert_eq!(m.ltm().len(), 1);
    // A collision while following: 0.35 − 0.25 < 0.2 → cleared.
    assert_eq!(acted(&mut m, &here), Some(0));
    m.collided();
    assert!(m.ltm().is_empty());
    assert_eq!(m.stats.cleared, 1);
    assert_eq!(m.stats.replay_failures, 2);
}

#[test]
fn a_full_ltm_replaces_the_least_valid_and_off_means_no_replay() {
    let p = MemoryParams {
        ltm_capacity: 2,
        replay: ReplayMode::OpenLoop,
        ..Default::default()
    };
    let mut m = Memory::new(p);
    // Two entries each: the last entry of a sequence is never the start of a replay.
    let promote = |m: &mut Memory<u64>, i: u64| {
        m.record(entry(i, 0.5));
        m.record(entry(i, 0.5));
        m.target_reached();
    };
    for i in 0..2 {
        promote(&mut m, i);
    }
    // Make slot 1 more valid by a successful replay.
    m.tried.push(0);
    assert_eq!(acted(&mut m, &[obj(0.5, Some(0)), obj(1.0, None)]), Some(1));
    m.target_reached();
    assert!((m.ltm()[1].valid - 0.6).abs() < 1e-12);
    promote(&mut m, 9);
    assert_eq!(m.ltm().len(), 2);
    assert_eq!(m.ltm()[0].entries[0].action, 1, "the more valid one stays");
    assert_eq!(
        m.ltm()[1].entries[0].action,
        9,
        "the least valid was replaced"
    );
    // Among equally valid sequences the oldest goes (after 9 is cleared of its tie).
    promote(&mut m, 10);
    let kept: Vec<u64> = m.ltm().iter().map(|s| s.entries[0].action).collect();
    assert_eq!(kept, vec![1, 10]);
    let mut off = Memory::new(MemoryParams {
        enabled: false,
        ..p
    });
    off.ltm = m.ltm.clone();
    assert_eq!(acted(&mut off, &[obj(0.5, Some(0)), obj(1.0, None)]), None);
}

#[test]
fn best_match_never_starts_at_the_last_entry() {
    // The last entry is the one that reached the target: nothing follows it, so a replay
    // never starts there, however well it matches.
    let mut m = Memory::new(MemoryParams::default());
    m.record(entry(0, 0.0));
    m.record(entry(1, 0.9));
    m.target_reached();
    let (s, k, _) = m.best_match(&[obj(0.9, Some(0)), obj(1.0, None)]).unwrap();
    assert_eq!((s, k), (0, 0), "entry 1 matches exactly but is the last");
    let mut one = Memory::new(MemoryParams::default());
    one.record(entry(0, 0.5));
    one.target_reached();
    assert_eq!(one.best_match(&[obj(0.5, Some(0)), obj(1.0, None)]), None);
}

#[test]
fn a_sequence_is_cleared_after_three_failures_not_two() {
    // valid 0.5, each failure −0.15, cleared under 0.2: 0.35, 0.20 (kept), 0.05 (cleared).
    // In floating point 0.5 − 0.15 − 0.15 = 0.19999…, which cleared it after two.
    let mut m = open_loop_with_one_sequence();
    let here = [obj(0.3, Some(0)), obj(1.0, None)];
    for failures in 1..=3 {
        assert_eq!(acted(&mut m, &here), Some(0), "failure {failures}");
        m.lost();
        m.tried.clear(); // a new cycle
        let left = m.ltm().len();
        assert_eq!(left, usize::from(failures < 3), "after {failures} failures");
    }
    assert_eq!(m.stats.cleared, 1);
}

#[test]
fn the_max_metric_fails_when_only_empty_sensors_agree() {
    let empty = [obj(1.0, None); 4];
    // The mean lets two open-space situations match whatever the target does…
    let a = [empty.as_slice(), &[obj(0.1, Some(7)), obj(0.5, Some(8))]].concat();
    let b = [empty.as_slice(), &[obj(0.9, Some(7)), obj(1.0, Some(8))]].concat();
    assert!(MatchMetric::Mean.difference(&a, &b) < 0.5);
    // … the maximum does not: the target distance differs by 0.8.
    assert!((MatchMetric::MaxSeen.difference(&a, &b) - 0.8).abs() < 1e-12);
    // Nothing seen on either side: no evidence, no match.
    assert_eq!(MatchMetric::MaxSeen.difference(&empty, &empty), 1.0);
    assert_eq!(MatchMetric::Mean.difference(&empty, &empty), 0.0);
    // One seen object that agrees is evidence; a single object off by more than half fails.
    let c = [obj(0.3, Some(1)), obj(1.0, None)];
    assert!(
        (MatchMetric::MaxSeen.difference(&c, &[obj(0.4, Some(1)), obj(1.0, None)]) - 0.1).abs()
            < 1e-12
    );
    assert!(MatchMetric::MaxSeen.difference(&c, &[obj(0.9, Some(1)), obj(1.0, None)]) > 0.5);
    assert_eq!(MatchMetric::MaxSeen.difference(&c, &c[..1]), 1.0);
}
