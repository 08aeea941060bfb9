use super::*;

#[test]
fn cell_map_follows_spec_2() {
    let x1 = SparkController::cell_map([0.1, 0.2, 0.3, 0.4]);
    assert_eq!(x1[0], 0.1);
    assert_eq!(x1[12], 0.2);
    assert_eq!(x1[3], 0.3);
    assert_eq!((x1[6], x1[9]), (0.4, 0.4));
    assert_eq!(x1[15], 0.0);
    assert_eq!(x1.iter().filter(|v| **v != 0.0).count(), 5);
}

#[test]
fn brain_round_trips_through_ron() {
    let mut c = SparkController::new(3).unwrap();
    let obs = Observation::default();
    for _ in 0..50 {
        c.act(&obs);
    }
    let brain = c.into_brain();
    assert!(!brain.patterns.slots().is_empty());
    let text = brain.to_ron().unwrap();
    let back = SparkBrain::from_ron(&text, "test").unwrap();
    assert_eq!(back, brain);
    assert!(SparkBrain::from_ron("(nonsense)", "x").is_err());
}

#[test]
fn frozen_controller_does_not_change_the_brain() {
    let mut c = SparkController::new(5).unwrap();
    let obs = Observation::default();
    for _ in 0..20 {
        c.act(&obs);
    }
    c.set_learning(false);
    let before = c.brain().clone();
    for _ in 0..20 {
        c.act(&obs);
    }
    let after = c.brain();
    assert_eq!(after.sensing, before.sensing);
    for (a, b) in after.patterns.slots().iter().zip(before.patterns.slots()) {
        assert_eq!(a.data, b.data);
    }
}

#[test]
fn modulations_stay_on_the_simplex() {
    let mut c = SparkController::new(9).unwrap();
    let obs = Observation::default();
    for _ in 0..100 {
        c.act(&obs);
        let m = &c.last_step().unwrap().modulation;
        assert_eq!(m.len(), 3);
        assert!(m.weights().iter().all(|k| *k >= 0.0));
        assert!((m.weights().iter().sum::<f32>() - 1.0).abs() < 1e-5);
    }
}

#[test]
fn brains_of_three_weight_tuples_still_load() {
    // Brain files written when the modulation was a fixed (k_o, k_a, k_p) hold each weight
    // tuple as `w: ((a, b, c))` and no behaviour set: they load as the chapter's set.
    let mut c = SparkController::new(3).unwrap();
    let obs = Observation::default();
    for _ in 0..30 {
        c.act(&obs);
    }
    let brain = c.into_brain();
    let text = brain.to_ron().unwrap();
    let mut old = String::new();
    let mut rest = text.as_str();
    while let Some(at) = rest.find("w: ([") {
        let end = at + rest[at..].find("])").unwrap();
        old.push_str(&rest[..at]);
        old.push_str("w: ((");
        old.push_str(&rest[at + "w: ([".len()..end]);
        old.push_str("))");
        rest = &rest[end + 2..];
    }
    old.push_str(rest);
    let set_at = old.find("    behaviour_set:").unwrap();
    let set_end = set_at + old[set_at..].find("],\n").unwrap() + 3;
    old.replace_range(set_at..set_end, "");
    assert!(!old.contains("w: ([") && old.contains("w: (("), "{old}");
    assert_eq!(SparkBrain::from_ron(&old, "old.ron").unwrap(), brain);
}
