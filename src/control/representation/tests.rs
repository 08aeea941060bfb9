use super::*;

#[test]
fn cells_follow_fig_7_2b() {
    let mut brain = RepresentationBrain::new(RepresentationParams::default());
    for (k, sn) in brain.sensing.iter_mut().enumerate() {
        sn.levels = [k as f64 + 1.0; 10];
    }
    let x1 = brain.initial_x1(&[0.0; 6]);
    let mut expect = [0.0; 16];
    expect[0] = 1.0; // F → C(1,1)
    expect[3] = 2.0; // R → C(1,4)
    expect[12] = 3.0; // L → C(4,1)
    expect[15] = 4.0; // B → C(4,4)
    expect[5] = 5.0; // T → C(2,2)
    expect[10] = 5.0; // T → C(3,3)
    expect[6] = 6.0; // O → C(2,3)
    expect[9] = 6.0; // O → C(3,2)
    assert_eq!(x1, expect);
}

#[test]
fn brain_round_trips_through_ron() {
    let mut c = RepresentationController::new(3).unwrap();
    // Fill the brain with something learned.
    for sn in c.brain.sensing.iter_mut() {
        let mut rng = rng_stream(1, 9);
        for _ in 0..50 {
            sn.learn(rng.random_range(-1.0..=1.0), &mut rng);
        }
    }
    let params = c.brain.params;
    for code in [255u64, 13107, 52428] {
        let rng = &mut c.rng_explore;
        c.brain.patterns.observe(code, code, || {
            ActionElement::new(&params.action, &params.motor, rng)
        });
    }
    c.brain.memory.record(MemoryEntry {
        code: Some(255),
        objects: vec![SensedObject::NOTHING; 4],
        action: MotorAction {
            module: 0.3,
            phase_rad: -0.1,
        },
    });
    c.brain.memory.target_reached();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("brain.ron");
    c.brain().save(&path, false).unwrap();
    let back = RepresentationBrain::load(&path).unwrap();
    assert_eq!(&back, c.brain());
    assert!(RepresentationBrain::load(&dir.path().join("missing.ron")).is_err());
    std::fs::write(&path, "(nonsense").unwrap();
    assert!(RepresentationBrain::load(&path).is_err());
}

/// An observation with every obstacle sensor seeing attribute 1 at `front_px` (front) and
/// 20 px (the others), and a target visible 30 px ahead.
fn seen(front_px: f32) -> Observation {
    use crate::sim::{AngleReading, DistanceReading, TargetRangeReading};
    let d = |role, raw_px: f32| DistanceReading {
        role,
        raw_px,
        scaled: 2.0 * raw_px / 40.0 - 1.0,
        range_px: 40.0,
        attribute: Some(1),
    };
    Observation {
        distance: vec![
            d(SensorRole::Front, front_px),
            d(SensorRole::Left, 20.0),
            d(SensorRole::Right, 20.0),
            d(SensorRole::Back, 20.0),
        ],
        target_number: Some(1),
        target_range: Some(TargetRangeReading {
            visible: true,
            distance_px: 30.0,
            distance_scaled: -0.25,
            orientation: AngleReading {
                angle_rad: 0.0,
                scaled: 0.0,
            },
        }),
        ..Default::default()
    }
}

#[test]
fn replayed_steps_are_recorded_so_a_promoted_sequence_has_no_hole() {
    let mut c = RepresentationController::new(5).unwrap();
    // A stored successful sequence of three steps, all at the objects of `seen(20)`.
    let objects = RepresentationController::objects(&seen(20.0));
    for code in [11u64, 12, 13] {
        c.brain.memory.record(MemoryEntry {
            code: Some(code),
            objects: objects.clone(),
            action: MotorAction {
                module: 0.5,
                phase_rad: 0.0,
            },
        });
    }
    c.brain.memory.target_reached();
    let mut c = RepresentationController::with_brain(c.into_brain(), ReprMode::Frozen, 5).unwrap();
    c.set_context(true);
    // Two replayed steps, then the target goes out of sight (the replay fails; a search
    // step, not recorded), then it is seen again and the low-level layer acts (the failed
    // sequence is not tried again in this cycle).
    c.act(&seen(20.0));
    c.act(&seen(20.0));
    assert_eq!(c.counters().from_memory, 2);
    let mut lost = seen(20.0);
    if let Some(t) = lost.target_range.as_mut() {
        t.visible = false;
    }
    c.act(&lost);
    assert_eq!(c.brain().memory.stats.replay_failures, 1);
    c.act(&seen(20.0));
    assert_eq!(c.counters().from_memory, 2);
    assert_eq!(c.counters().patterns_emerged, 1);
    c.on_target_reached(1);
    let ltm = c.brain().memory.ltm();
    assert_eq!(ltm.len(), 2, "the partial replay's cycle was promoted");
    let codes: Vec<Option<u64>> = ltm[1].entries.iter().map(|e| e.code).collect();
    assert_eq!(
        codes.len(),
        3,
        "both replayed steps and the emerged one: {codes:?}"
    );
    assert_eq!(&codes[..2], &[Some(11), Some(12)]);
}

#[test]
fn reactive_search_lets_the_patterns_act_when_an_obstacle_is_sensed() {
    let params = RepresentationParams {
        search: SearchStep::Reactive,
        ..Default::default()
    };
    let mut c = RepresentationController::with_brain(
        RepresentationBrain::new(params),
        ReprMode::Learning,
        7,
    )
    .unwrap();
    // No target visible, obstacles sensed (20 px of a 40 px range): a pattern-driven step,
    // perceived with T = +1, O = 0, recorded, not a search step.
    let mut near = seen(20.0);
    near.target_range = None;
    let (inputs, visible) = RepresentationController::inputs(&near);
    assert!(!visible);
    assert_eq!((inputs[4], inputs[5]), (1.0, 0.0));
    c.act(&near);
    let n = c.counters();
    assert_eq!((n.patterns_emerged, n.search, n.new_patterns), (1, 0, 1));
    assert!(c.last_step().and_then(|s| s.code).is_some());
    assert_eq!(c.brain().memory.stm().len(), 1);
    // Nothing in any sensor's range and no target: the random search, no pattern.
    let mut empty = near.clone();
    for d in &mut empty.distance {
        d.raw_px = d.range_px;
        d.scaled = 1.0;
        d.attribute = None;
    }
    c.act(&empty);
    let n = c.counters();
    assert_eq!((n.patterns_emerged, n.search, n.new_patterns), (1, 1, 1));
    assert_eq!(c.last_step().and_then(|s| s.code), None);
    assert_eq!(c.last_step().map(|s| s.action.module), Some(1.0));
    assert_eq!(
        c.brain().memory.stm().len(),
        1,
        "a search step is not recorded"
    );
    // The same obstacle view under the default full search is a search step.
    let mut full = RepresentationController::new(7).unwrap();
    full.act(&near);
    let n = full.counters();
    assert_eq!((n.patterns_emerged, n.search), (0, 1));
}
