use super::*;
use rand::SeedableRng;

fn sum(m: &Modulation) -> f32 {
    m.weights().iter().sum()
}

#[test]
fn sampled_modulation_is_on_the_simplex() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    for n in [1, 3, 5] {
        for _ in 0..1000 {
            let m = Modulation::sample(n, &mut rng);
            assert_eq!(m.len(), n);
            assert!(m.weights().iter().all(|k| *k >= 0.0));
            assert!((sum(&m) - 1.0).abs() < 1e-5);
        }
    }
}

#[test]
fn projection_onto_simplex() {
    let m = Modulation::project(&[2.0, 0.0, 0.0]);
    assert_eq!(m.weights(), &[1.0, 0.0, 0.0]);
    let m = Modulation::project(&[0.5, 0.5, 0.5]);
    assert!((m.weights()[0] - 1.0 / 3.0).abs() < 1e-6);
    let m = Modulation::project(&[0.2, 0.3, 0.5]);
    assert!((m.weights()[2] - 0.5).abs() < 1e-6);
    let m = Modulation::project(&[1.0, 1.0, 1.0, 1.0]);
    assert_eq!(m, Modulation::uniform(4));
}

#[test]
fn avoidance_turns_away_from_the_nearer_side() {
    let p = BehaviourParams::default();
    assert_eq!(avoidance_rad(&p, 1.0, 1.0, 1.0), 0.0);
    assert!(
        avoidance_rad(&p, 1.0, -0.5, 1.0) < 0.0,
        "left near: turn right"
    );
    assert!(
        avoidance_rad(&p, 1.0, 1.0, -0.5) > 0.0,
        "right near: turn left"
    );
    assert!(avoidance_rad(&p, -1.0, 1.0, 1.0) > avoidance_rad(&p, 0.5, 1.0, 1.0));
}

#[test]
fn phonotaxis_turns_toward_the_target() {
    let p = BehaviourParams::default();
    assert!(phonotaxis_rad(&p, 0.1) > 0.0);
    assert!(phonotaxis_rad(&p, -0.1) < 0.0);
    assert_eq!(phonotaxis_rad(&p, 1.0), p.phonotaxis_max_rad);
}

#[test]
fn optomotor_cancels_the_previous_turn() {
    let mut b = SparkBehaviours::default();
    let cmd = b.act(
        &Modulation::new(vec![0.0, 1.0, 0.0]).unwrap(),
        &[0.0, 0.3, 0.0],
    );
    assert!((cmd.turn_rad - 0.3).abs() < 1e-6);
    let obs = Observation::default();
    assert!((b.propose(&obs)[0] + 0.3).abs() < 1e-6);
}

fn with_phase(scaled: f32) -> Observation {
    Observation {
        target_phase: Some(crate::sim::AngleReading {
            angle_rad: scaled * std::f32::consts::PI,
            scaled,
        }),
        ..Observation::default()
    }
}

#[test]
fn anti_phonotaxis_is_the_opposite_of_phonotaxis() {
    let set = BehaviourSet::parse("phonotaxis, anti-phonotaxis").unwrap();
    let mut b = SparkBehaviours::with_set(BehaviourParams::default(), &set, 1).unwrap();
    for phase in [-1.0, -0.3, 0.0, 0.05, 0.7] {
        let a = b.propose(&with_phase(phase));
        assert_eq!(a[0], -a[1], "phase {phase}");
    }
}

#[test]
fn wander_turns_at_random_within_the_limit_and_repeats_per_seed() {
    let set = BehaviourSet::parse("wander").unwrap();
    let p = BehaviourParams::default();
    let turns = |seed| {
        let mut b = SparkBehaviours::with_set(p.clone(), &set, seed).unwrap();
        (0..200)
            .map(|_| b.propose(&Observation::default())[0])
            .collect::<Vec<f32>>()
    };
    let a = turns(3);
    assert_eq!(a, turns(3));
    assert_ne!(a, turns(4));
    assert!(a.iter().all(|t| t.abs() <= p.max_turn_rad));
    assert!(a.iter().any(|t| *t > 0.5) && a.iter().any(|t| *t < -0.5));
}

#[test]
fn sets_are_checked_and_named() {
    assert!(BehaviourSet::parse("").is_err());
    assert!(BehaviourSet::parse("optomotor,optomotor").is_err());
    assert!(BehaviourSet::parse("a b").is_err());
    let s = BehaviourSet::parse("optomotor,avoidance,phonotaxis").unwrap();
    assert!(s.is_chapter());
    assert_eq!(s, BehaviourSet::default());
    assert_eq!(s.series(), ["k_o", "k_a", "k_p"]);
    let s = BehaviourSet::parse("phonotaxis,anti-phonotaxis,wander").unwrap();
    assert_eq!(s.series(), ["k_p", "k_anti_phonotaxis", "k_wander"]);
    assert_eq!(s.to_string(), "phonotaxis,anti-phonotaxis,wander");
    let e = BehaviourSet::parse("optomotor,nope")
        .unwrap()
        .build(&BehaviourParams::default(), 1)
        .unwrap_err()
        .to_string();
    assert!(e.contains("\"nope\"") && e.contains("wander"), "{e}");
    assert!(register_behaviour("phonotaxis", |_, _| Box::new(Phonotaxis)).is_err());
}

#[test]
fn a_registered_behaviour_is_built_by_name() {
    #[derive(Debug, Clone)]
    struct Left;
    impl Behaviour for Left {
        fn name(&self) -> &str {
            "always-left"
        }
        fn propose(&mut self, _: &Observation, _: &Context<'_>) -> f32 {
            1.0
        }
    }
    register_behaviour("always-left", |_, _| Box::new(Left)).unwrap();
    let set = BehaviourSet::parse("always-left,optomotor").unwrap();
    let mut b = SparkBehaviours::with_set(BehaviourParams::default(), &set, 1).unwrap();
    let a = b.propose(&Observation::default());
    assert_eq!(a, [std::f32::consts::FRAC_PI_4, 0.0]);
    assert!(known_behaviours().contains(&"always-left".to_string()));
}

#[test]
fn serialised_sets_are_lists_of_names() {
    let s = BehaviourSet::parse("wander,avoidance").unwrap();
    let text = ron::ser::to_string_pretty(&s, Default::default()).unwrap();
    assert!(
        text.starts_with('[') && text.contains("\"wander\""),
        "{text}"
    );
    let back: BehaviourSet = ron::from_str(&text).unwrap();
    assert_eq!(back, s);
    assert!(ron::from_str::<BehaviourSet>("[]").is_err());
}
