//! World tests on small arenas built here: sensors, driving into walls, targets and their rules,
//! determinism (issue 3 acceptance).

use spark_rover::control::{controller_by_name, Episode, EpisodeLimits, TraceWriter};
use spark_rover::sim::{
    Arena, CollisionCount, Command, ContactResponse, RoverPose, SensorRole, World, WorldParams,
};

/// A 300 × 300 arena with one block whose left face is at x = 130, the rover at (100, 150)
/// facing +x (front reading 130 − 105 = 25 px), and the given targets and rule.
fn block_arena(targets: &str, rule: &str) -> Arena {
    let text = format!(
        r#"(
            size_px: (300.0, 300.0),
            wall_attribute: 9,
            obstacles: [
                (shape: Rect(center_px: (140.0, 150.0), half_extents_px: (10.0, 50.0)), attribute: 7),
            ],
            targets: [{targets}],
            rover: (position_px: (100.0, 150.0), heading_rad: 0.0, radius_px: 5.0),
            target_rule: {rule},
            sensors: (preset: "spark"),
        )"#
    );
    Arena::from_ron_str(&text, "block").expect("test arena is valid")
}

fn far_target() -> &'static str {
    "(number: 1, position_px: (250.0, 280.0))"
}

#[test]
fn facing_a_wall_at_a_known_distance() {
    let arena = block_arena(far_target(), "NumberedSequence");
    let world = World::new(&arena, 0).unwrap();
    let obs = world.observation();
    let front = obs.distance_by_role(SensorRole::Front).unwrap();
    assert!(
        (front.raw_px - 25.0).abs() <= 1.0,
        "front raw {}",
        front.raw_px
    );
    let expected_scaled = 2.0 * 25.0 / 40.0 - 1.0;
    assert!(
        (front.scaled - expected_scaled).abs() <= 2.0 / 40.0,
        "scaled {}",
        front.scaled
    );
    assert_eq!(front.attribute, Some(7));
    // Left and right (20 px at ±45°) see nothing: saturated, +1, no attribute.
    for role in [SensorRole::Left, SensorRole::Right] {
        let d = obs.distance_by_role(role).unwrap();
        assert_eq!(d.raw_px, 20.0);
        assert_eq!(d.scaled, 1.0);
        assert_eq!(d.attribute, None);
    }
}

#[test]
fn border_walls_are_seen_with_their_attribute() {
    let text = r#"(
        size_px: (300.0, 300.0),
        wall_attribute: 9,
        targets: [(number: 1, position_px: (250.0, 250.0))],
        rover: (position_px: (20.0, 150.0), heading_rad: 3.14159265, radius_px: 5.0),
        target_rule: NumberedSequence,
    )"#;
    let arena = Arena::from_ron_str(text, "walls").unwrap();
    let world = World::new(&arena, 0).unwrap();
    let front = world
        .observation()
        .distance_by_role(SensorRole::Front)
        .unwrap();
    assert!(
        (front.raw_px - 15.0).abs() <= 1.0,
        "front raw {}",
        front.raw_px
    );
    assert_eq!(front.attribute, Some(9));
}

#[test]
fn full_speed_into_a_wall_stops_at_it_with_one_collision() {
    let arena = block_arena(far_target(), "NumberedSequence");
    let mut world = World::new(&arena, 0).unwrap();
    let full = world.params().max_step_px;
    let mut starts = 0;
    let mut max_x = f32::MIN;
    for _ in 0..30 {
        // Ask for far more than full speed: the world clamps to max_step_px.
        let out = world.step(&Command {
            turn_rad: 0.0,
            step_px: 100.0 * full,
        });
        starts += out.collisions_started;
        max_x = max_x.max(out.pose.x_px);
    }
    let x = world.pose().x_px;
    // The face is at x = 130 and the radius 5: the centre stops at 125.
    assert!((x - 125.0).abs() < 0.5, "stopped at x = {x}");
    assert!(max_x < 125.5, "went through to x = {max_x}");
    assert_eq!(starts, 1, "collision starts");
    assert_eq!(world.contact_starts_total(), 1);
    // Steps 1 and 2 are free (100 → 120), step 3 meets the face, steps 4–30 push against it:
    // 28 actions in contact, the default collision count.
    assert_eq!(world.contact_actions_total(), 28);
    assert_eq!(world.collisions_total(), 28);
    let front = world
        .observation()
        .distance_by_role(SensorRole::Front)
        .unwrap();
    assert!(front.raw_px < 1.0 && front.scaled < -0.95);
}

#[test]
fn backing_off_and_hitting_again_counts_two() {
    let arena = block_arena(far_target(), "NumberedSequence");
    let mut world = World::new(&arena, 0).unwrap();
    let mut starts = 0;
    for step_px in [10.0, 10.0, 10.0, 10.0, -10.0, -10.0, 10.0, 10.0, 10.0] {
        starts += world
            .step(&Command {
                turn_rad: 0.0,
                step_px,
            })
            .collisions_started;
    }
    assert_eq!(starts, 2);
}

#[test]
fn a_target_in_reach_is_reported_once() {
    let arena = block_arena(
        "(number: 4, position_px: (105.0, 150.0), reach_radius_px: 10.0)",
        "DisabledUntilAnotherReached",
    );
    let mut world = World::new(&arena, 0).unwrap();
    let mut reached = Vec::new();
    for _ in 0..10 {
        if let Some(n) = world.step(&Command::default()).target_reached {
            reached.push(n);
        }
    }
    assert_eq!(reached, vec![4]);
    assert_eq!(world.targets_found(), 1);
    assert_eq!(world.observation().target_number, None);
}

fn drive(world: &mut World, cmds: &[(f32, f32, usize)]) -> Vec<u32> {
    let mut reached = Vec::new();
    for &(turn_rad, step_px, n) in cmds {
        for i in 0..n {
            let cmd = Command {
                turn_rad: if i == 0 { turn_rad } else { 0.0 },
                step_px,
            };
            if let Some(t) = world.step(&cmd).target_reached {
                reached.push(t);
            }
        }
    }
    reached
}

/// An open arena: rover at (50, 150) facing +x, targets on its path.
fn open_arena(targets: &str, rule: &str) -> Arena {
    let text = format!(
        r#"(
            size_px: (300.0, 300.0),
            targets: [{targets}],
            rover: (position_px: (50.0, 150.0), heading_rad: 0.0, radius_px: 5.0),
            target_rule: {rule},
        )"#
    );
    Arena::from_ron_str(&text, "open").unwrap()
}

#[test]
fn rule_disabled_until_another_is_reached() {
    let arena = open_arena(
        "(number: 1, position_px: (80.0, 150.0)), (number: 2, position_px: (140.0, 150.0))",
        "DisabledUntilAnotherReached",
    );
    let mut world = World::new(&arena, 0).unwrap();
    // Forward through 1 then 2; back through 1 (enabled again because 2 was reached) and on.
    let pi = std::f32::consts::PI;
    let reached = drive(&mut world, &[(0.0, 5.0, 24), (pi, 5.0, 20)]);
    assert_eq!(reached, vec![1, 2, 1]);
    // Forward again: 1 was just reached so it is disabled; passing it again says nothing.
    let reached = drive(&mut world, &[(pi, 5.0, 4), (pi, 5.0, 8)]);
    assert_eq!(reached, Vec::<u32>::new());
}

#[test]
fn rule_reappear_at_a_random_free_place() {
    let arena = open_arena(
        "(number: 1, position_px: (80.0, 150.0))",
        "ReappearRandomFree",
    );
    let place = |seed| {
        let mut world = World::new(&arena, seed).unwrap();
        // Drive until the target is reached (x ≥ 70), then look.
        let reached = drive(&mut world, &[(0.0, 5.0, 4)]);
        assert_eq!(reached, vec![1]);
        assert!(world.targets_found() == 1 && world.pose().x_px >= 70.0);
        let t = world.targets()[0];
        assert!(t.enabled);
        let p = world.pose();
        let d = ((t.position_px.0 - p.x_px).powi(2) + (t.position_px.1 - p.y_px).powi(2)).sqrt();
        assert!(
            d >= world.params().respawn_min_distance_px,
            "respawned {d} px from the rover"
        );
        let c = world.params().respawn_clearance_px;
        assert!(t.position_px.0 >= c && t.position_px.0 <= 300.0 - c);
        assert!(t.position_px.1 >= c && t.position_px.1 <= 300.0 - c);
        t.position_px
    };
    assert_eq!(place(5), place(5), "same seed, same place");
    assert_ne!(place(5), place(6), "another seed, another place");
}

#[test]
fn rule_numbered_sequence() {
    // Listed out of order; number 2 lies first on the path, then 1, then 3.
    let arena = open_arena(
        "(number: 3, position_px: (170.0, 150.0)), (number: 2, position_px: (80.0, 150.0)), \
         (number: 1, position_px: (120.0, 150.0))",
        "NumberedSequence",
    );
    let mut world = World::new(&arena, 0).unwrap();
    assert_eq!(world.observation().target_number, Some(1));
    let pi = std::f32::consts::PI;
    // Forward: 2 is not active yet, 1 is; 3 is passed while 2 is the active one.
    let reached = drive(&mut world, &[(0.0, 5.0, 30)]);
    assert_eq!(reached, vec![1]);
    assert_eq!(world.observation().target_number, Some(2));
    // Back to 2, then forward again to 3, then the sequence starts over at 1.
    let reached = drive(&mut world, &[(pi, 5.0, 24), (pi, 5.0, 22)]);
    assert_eq!(reached, vec![2, 3]);
    assert_eq!(world.observation().target_number, Some(1));
}

#[test]
fn phase_points_at_the_target() {
    let arena = open_arena(
        "(number: 1, position_px: (50.0, 250.0))",
        "NumberedSequence",
    );
    let world = World::new(&arena, 0).unwrap();
    let p = world.observation().target_phase.unwrap();
    assert!((p.angle_rad - std::f32::consts::FRAC_PI_2).abs() < 1e-4);
    assert!((p.scaled - 0.5).abs() < 1e-4);
}

#[test]
fn representation_target_sensors_respect_visibility() {
    let text = r#"(
        size_px: (300.0, 300.0),
        targets: [(number: 1, position_px: (150.0, 150.0), visibility_radius_px: 50.0)],
        rover: (position_px: (50.0, 150.0), heading_rad: 0.0),
        target_rule: DisabledUntilAnotherReached,
        sensors: (preset: "representation"),
    )"#;
    let arena = Arena::from_ron_str(text, "vis").unwrap();
    let mut world = World::new(&arena, 0).unwrap();
    assert_eq!(world.observation().distance.len(), 4);
    let r = world.observation().target_range.unwrap();
    assert!(!r.visible);
    assert_eq!(r.distance_scaled, 1.0);
    assert!(world.observation().target_phase.is_none());
    drive(&mut world, &[(0.0, 5.0, 12)]); // x = 110: 40 px away
    let r = world.observation().target_range.unwrap();
    assert!(r.visible);
    assert!((r.distance_px - 40.0).abs() < 0.5);
    assert!((r.distance_scaled - (2.0 * 40.0 / 50.0 - 1.0)).abs() < 0.02);
    assert!(r.orientation.angle_rad.abs() < 1e-3);
}

#[test]
fn same_seed_gives_identical_trace_bytes() {
    let arena = Arena::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/arenas/spark-learning.ron"
    ))
    .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let run = |seed: u64, name: &str| {
        let path = dir.path().join(name);
        let mut world = World::new(&arena, seed).unwrap();
        let mut c = controller_by_name("random", seed).unwrap();
        let mut trace = TraceWriter::create(&path).unwrap();
        Episode::run(
            &mut world,
            c.as_mut(),
            EpisodeLimits::ticks(2000),
            &mut trace,
        )
        .unwrap();
        std::fs::read(&path).unwrap()
    };
    let a = run(11, "a.jsonl");
    let b = run(11, "b.jsonl");
    let c = run(12, "c.jsonl");
    assert_eq!(a.len(), b.len());
    assert!(a == b, "same seed, different traces");
    assert!(a != c, "different seeds, same trace");
    let first: serde_json::Value =
        serde_json::from_slice(a.split(|&b| b == b'\n').next().unwrap()).unwrap();
    for key in [
        "tick",
        "time_s",
        "x_px",
        "y_px",
        "heading_rad",
        "front_raw_px",
        "front_scaled",
        "turn_rad",
        "step_px",
        "in_contact",
        "contact_starts",
        "collisions_total",
        "target_reached",
    ] {
        assert!(first.get(key).is_some(), "trace line lacks {key}");
    }
}

#[test]
fn nan_commands_do_not_panic() {
    let arena = block_arena(far_target(), "NumberedSequence");
    let mut world = World::new(&arena, 0).unwrap();
    for v in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
        world.step(&Command {
            turn_rad: v,
            step_px: v,
        });
    }
    let p = world.pose();
    assert!(p.x_px.is_finite() && p.y_px.is_finite() && p.heading_rad.is_finite());
}

#[test]
fn full_speed_does_not_tunnel_through_a_thin_wall() {
    let text = r#"(
        size_px: (300.0, 300.0),
        walls: [(from_px: (130.0, 50.0), to_px: (130.0, 250.0), thickness_px: 0.5, attribute: 3)],
        targets: [(number: 1, position_px: (250.0, 280.0))],
        rover: (position_px: (100.0, 150.0), heading_rad: 0.0, radius_px: 2.0),
        target_rule: NumberedSequence,
    )"#;
    let arena = Arena::from_ron_str(text, "thin").unwrap();
    let mut world = World::new(&arena, 0).unwrap();
    let mut starts = 0;
    for _ in 0..40 {
        let out = world.step(&Command {
            turn_rad: 0.0,
            step_px: 1e9,
        });
        starts += out.collisions_started;
        assert!(out.pose.x_px < 130.0, "tunnelled to x = {}", out.pose.x_px);
    }
    assert!(
        (world.pose().x_px - (130.0 - 0.25 - 2.0)).abs() < 0.5,
        "x = {}",
        world.pose().x_px
    );
    assert_eq!(starts, 1);
    let front = world
        .observation()
        .distance_by_role(SensorRole::Front)
        .unwrap();
    assert_eq!(front.attribute, Some(3));
}

#[test]
fn a_re_enabled_target_counts_again_only_after_leaving_it() {
    // One numbered target: the sequence re-enables it at once.
    let arena = block_arena(
        "(number: 1, position_px: (100.0, 150.0), reach_radius_px: 10.0)",
        "NumberedSequence",
    );
    let mut world = World::new(&arena, 0).unwrap();
    let pi = std::f32::consts::PI;
    // Sit in it, then leave backwards (-x) and come back.
    let reached = drive(&mut world, &[(0.0, 0.0, 5), (pi, 5.0, 4), (pi, 5.0, 4)]);
    assert_eq!(reached, vec![1, 1]);
}

fn world_with(arena: &Arena, contact: ContactResponse, collisions: CollisionCount) -> World {
    let params = WorldParams {
        contact,
        collisions,
        ..WorldParams::default()
    };
    World::with_params(arena, params, 0).unwrap()
}

/// Heading 30° up into the face at x = 130 from (100, 150): where does the rover go once it
/// touches?
fn oblique_push(world: &mut World) -> (RoverPose, RoverPose, u64) {
    world.step(&Command {
        turn_rad: std::f32::consts::PI / 6.0,
        step_px: 0.0,
    });
    let mut touched = None;
    let mut in_contact = 0;
    for _ in 0..12 {
        let out = world.step(&Command {
            turn_rad: 0.0,
            step_px: 10.0,
        });
        in_contact += u64::from(out.in_contact);
        if out.in_contact && touched.is_none() {
            touched = Some(out.pose);
        }
    }
    (touched.expect("reaches the face"), world.pose(), in_contact)
}

#[test]
fn a_step_into_an_obstacle_stops_where_it_touches_and_does_not_slide() {
    let arena = block_arena(far_target(), "NumberedSequence");
    let mut world = world_with(
        &arena,
        ContactResponse::Stop,
        CollisionCount::ActionsInContact,
    );
    let (touched, end, in_contact) = oblique_push(&mut world);
    assert!((touched.x_px - 125.0).abs() < 0.5, "touched at {touched:?}");
    // Each push sinks up to the 0.1 px tolerance, which the solver pushes back out along the
    // normal: a creep of ≈ 0.05 px per action, against 10 px steps (and > 20 px when sliding).
    let moved = ((end.x_px - touched.x_px).powi(2) + (end.y_px - touched.y_px).powi(2)).sqrt();
    assert!(
        moved < 1.0,
        "moved from {touched:?} to {end:?} while pushing"
    );
    assert_eq!(world.collisions_total(), in_contact);
    assert_eq!(world.contact_starts_total(), 1);

    // The reading before issue 12: the frictionless disc slides up the face, and one contact
    // start is one collision.
    let mut world = world_with(
        &arena,
        ContactResponse::Slide,
        CollisionCount::ContactStarts,
    );
    let (touched, end, _) = oblique_push(&mut world);
    assert!(
        end.y_px - touched.y_px > 20.0,
        "slid from {touched:?} to {end:?}"
    );
    assert_eq!(world.collisions_total(), world.contact_starts_total());
}

#[test]
fn a_step_along_a_face_it_touches_goes_on() {
    // The block's top face is y = 200; the rover touches it from above (0.05 px away, within
    // the 0.1 px tolerance) and drives along it, and then slightly into it at a corner.
    let text = r#"(
        size_px: (300.0, 300.0),
        wall_attribute: 9,
        obstacles: [
            (shape: Rect(center_px: (140.0, 150.0), half_extents_px: (10.0, 50.0)), attribute: 7),
        ],
        targets: [(number: 1, position_px: (250.0, 280.0))],
        rover: (position_px: (120.0, 205.05), heading_rad: 0.0, radius_px: 5.0),
        target_rule: NumberedSequence,
        sensors: (preset: "spark"),
    )"#;
    let arena = Arena::from_ron_str(text, "ledge").unwrap();
    let mut world = World::new(&arena, 0).unwrap();
    let out = world.step(&Command {
        turn_rad: 0.0,
        step_px: 10.0,
    });
    assert!(out.in_contact);
    assert!((out.pose.x_px - 130.0).abs() < 0.01, "{:?}", out.pose);
    // A glancing step (0.5° into the face) still goes its full length past the corner.
    let out = world.step(&Command {
        turn_rad: -0.5_f32.to_radians(),
        step_px: 10.0,
    });
    assert!((out.pose.x_px - 140.0).abs() < 0.01, "{:?}", out.pose);
}

/// A controller that asks for more than the world allows and counts the targets it is told of.
struct Greedy {
    told: Vec<u32>,
}

impl spark_rover::control::Controller for Greedy {
    fn name(&self) -> &str {
        "greedy"
    }
    fn act(&mut self, _obs: &spark_rover::sim::Observation) -> Command {
        Command {
            turn_rad: 0.0,
            step_px: 1e6,
        }
    }
    fn on_target_reached(&mut self, number: u32) {
        self.told.push(number);
    }
}

/// Records the commands observers see.
#[derive(Default)]
struct Commands(Vec<Command>);

impl spark_rover::control::EpisodeObserver for Commands {
    fn on_tick(
        &mut self,
        _world: &World,
        record: &spark_rover::control::TickRecord<'_>,
    ) -> spark_rover::error::Result<()> {
        self.0.push(record.command);
        Ok(())
    }
}

#[test]
fn the_tick_loop_clamps_tells_the_controller_and_obeys_its_stop_flag() {
    use spark_rover::control::TickLoop;
    let arena = open_arena(
        "(number: 1, position_px: (80.0, 150.0))",
        "NumberedSequence",
    );
    let mut world = World::new(&arena, 0).unwrap();
    let mut ticks = TickLoop::new(&world).with_stop(|| false);
    assert!(!ticks.stop_requested());
    let (mut c, mut seen) = (Greedy { told: Vec::new() }, Commands::default());
    let mut reached = None;
    for _ in 0..10 {
        let start = world.observation().pose;
        let (cmd, out) = ticks.tick(&mut world, &mut c, &mut seen).unwrap();
        assert_eq!(ticks.observation().pose, start, "the observation acted on");
        let asked = Command {
            turn_rad: 0.0,
            step_px: 1e6,
        };
        assert_eq!(cmd, world.clamp_command(&asked));
        if out.target_reached.is_some() {
            reached = out.target_reached;
            break;
        }
    }
    assert_eq!(reached, Some(1));
    assert_eq!(c.told, vec![1]);
    assert!(
        seen.0.iter().all(|cmd| cmd.step_px < 1e6),
        "observers see the executed command"
    );
    assert!(TickLoop::new(&world).with_stop(|| true).stop_requested());
}
