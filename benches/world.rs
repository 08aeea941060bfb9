//! Control-tick cost (issue 3): `basic` on `arenas/spark-testing.ron` — the whole tick
//! (controller + Rapier step + sensor ray fans + target check), the controller alone, and a bare
//! Rapier step of the same scene with the same 15 ray casts.
//!
//! `cargo bench --bench world`; compare with a baseline:
//! `cargo bench --bench world -- --save-baseline before` then `-- --baseline before`.

use std::f32::consts::{FRAC_PI_4, FRAC_PI_6};
use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use rapier2d::math::Vector;
use rapier2d::prelude::*;
use spark_rover::control::controller_by_name;
use spark_rover::sim::{Arena, StopCast, World, WorldParams};

fn arena() -> Arena {
    Arena::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/arenas/spark-testing.ron"
    ))
    .expect("spark-testing.ron loads")
}

fn control_tick(c: &mut Criterion) {
    let arena = arena();
    let mut g = c.benchmark_group("spark-testing");

    let mut world = World::new(&arena, 1).unwrap();
    let mut basic = controller_by_name("basic", 1).unwrap();
    g.bench_function("control_tick_basic", |b| {
        b.iter(|| {
            let cmd = basic.act(world.observation());
            black_box(world.step(&cmd))
        })
    });

    // The same under Stop with one cast and one Rapier step per action (StopCast::WholeStep,
    // not the default; its episodes differ from the default's after a while).
    let params = WorldParams {
        stop_cast: StopCast::WholeStep,
        ..WorldParams::default()
    };
    let mut world = World::with_params(&arena, params, 1).unwrap();
    let mut basic = controller_by_name("basic", 1).unwrap();
    g.bench_function("control_tick_basic_whole_step_cast", |b| {
        b.iter(|| {
            let cmd = basic.act(world.observation());
            black_box(world.step(&cmd))
        })
    });

    // The controller alone, on observations from a running episode.
    let mut world = World::new(&arena, 1).unwrap();
    let mut basic2 = controller_by_name("basic", 1).unwrap();
    let mut obs = Vec::new();
    for _ in 0..1000 {
        obs.push(world.observation().clone());
        let cmd = basic2.act(world.observation());
        world.step(&cmd);
    }
    let mut i = 0;
    g.bench_function("controller_act_basic", |b| {
        b.iter(|| {
            i = (i + 1) % obs.len();
            black_box(basic2.act(&obs[i]))
        })
    });

    // A bare Rapier world of the same colliders: one step of a moving ball plus 15 ray casts
    // (3 sensors × 5 rays), no spark-rover code in the loop.
    let mut pw = PhysicsWorld::new();
    pw.gravity = Vector::ZERO;
    pw.integration_parameters.length_unit = 10.0;
    pw.integration_parameters.dt = 0.1;
    for (pose, shape, _) in arena.solid_shapes_with_attributes() {
        pw.colliders
            .insert(ColliderBuilder::new(shape).position(pose).friction(0.0));
    }
    let body = pw.bodies.insert(
        RigidBodyBuilder::dynamic()
            .translation(Vector::new(30.0, 150.0))
            .lock_rotations()
            .can_sleep(false)
            .soft_ccd_prediction(10.0),
    );
    pw.colliders.insert_with_parent(
        ColliderBuilder::ball(5.0)
            .friction(0.0)
            .active_events(ActiveEvents::COLLISION_EVENTS),
        body,
        &mut pw.bodies,
    );
    let mut heading = 0.0f32;
    g.bench_function("bare_rapier_step_15_rays", |b| {
        b.iter(|| {
            heading += 0.05;
            let (s, co) = heading.sin_cos();
            pw.bodies[body].set_linvel(Vector::new(co, s) * 30.0, true);
            pw.step();
            let p = pw.bodies[body].translation();
            let filter = QueryFilter::default().exclude_rigid_body(body);
            let q = pw.query_pipeline_with_filter(filter);
            let mut best = f32::MAX;
            for sensor in [0.0f32, FRAC_PI_4, -FRAC_PI_4] {
                for k in 0..5 {
                    let a = heading + sensor - FRAC_PI_6 + FRAC_PI_6 / 2.0 * k as f32;
                    let (s, c) = a.sin_cos();
                    let ray = Ray::new(p, Vector::new(c, s));
                    if let Some((_, toi)) = q.cast_ray(&ray, 45.0, true) {
                        best = best.min(toi);
                    }
                }
            }
            black_box(best)
        })
    });
    g.finish();
}

criterion_group!(benches, control_tick);

/// Issue 29: what noise costs a world tick. The same 1000 commands (from a `random` episode on
/// spark-testing) stepped through a fresh world without noise, with sensor noise (range noise
/// and dropout on all 15 rays) and with every noise (also turn and step slip); only the steps
/// are timed (`iter_custom`), a new world every 1000 ticks.
fn noise_tick(c: &mut Criterion) {
    use spark_rover::sim::{Command, NoiseSpec};
    use std::time::{Duration, Instant};
    let clean = arena();
    let mut world = World::new(&clean, 1).unwrap();
    let mut random = controller_by_name("random", 1).unwrap();
    let cmds: Vec<Command> = (0..1000)
        .map(|_| {
            let cmd = random.act(world.observation());
            world.step(&cmd);
            cmd
        })
        .collect();
    let with = |noise: NoiseSpec| Arena {
        noise: Some(noise),
        ..clean.clone()
    };
    let sensor = with(NoiseSpec {
        range_sigma: 0.05,
        dropout: 0.01,
        ..NoiseSpec::default()
    });
    let all = with(NoiseSpec {
        range_sigma: 0.05,
        dropout: 0.01,
        turn_sigma: 0.05,
        step_sigma: 0.05,
    });
    let mut g = c.benchmark_group("noise");
    for (name, a) in [
        ("tick_clean", &clean),
        ("tick_sensor_noise", &sensor),
        ("tick_all_noise", &all),
    ] {
        g.bench_function(name, |b| {
            b.iter_custom(|iters| {
                let mut total = Duration::ZERO;
                let mut done = 0u64;
                while done < iters {
                    let mut w = World::new(a, 1).unwrap();
                    let n = (iters - done).min(cmds.len() as u64) as usize;
                    let t = Instant::now();
                    for cmd in &cmds[..n] {
                        black_box(w.step(cmd));
                    }
                    total += t.elapsed();
                    done += n as u64;
                }
                total
            })
        });
    }
    g.finish();
}

criterion_group!(noise_benches, noise_tick);
criterion_main!(benches, noise_benches);
