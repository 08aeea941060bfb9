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
        let m = c.last_step().unwrap().modulation;
        assert!(m.k_o >= 0.0 && m.k_a >= 0.0 && m.k_p >= 0.0);
        assert!((m.k_o + m.k_a + m.k_p - 1.0).abs() < 1e-5);
    }
}
