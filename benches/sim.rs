//! Simulation cost: a 12-robot run, 500 robots for 300 steps (omni, and as differential
//! robots that turn), and bare rapier stepping of the same bodies (the 12-robot world for
//! as many substeps as its run, the 500 disks for 3,000) as the reference for what control,
//! measurement and events add.
//!
//! `cargo bench --bench sim`. Each benchmark checks its answer on every iteration, so a
//! fast wrong result cannot pass.

use coati_model::{
    Aabb, Control, DiffDrive, Drive, DynamicObstacle, Plan, Robot, RobotParams, RobotPlan, Scenario, Shape, SimOptions,
    StaticObstacle, Vec2,
};
use coati_sim::simulate;
use criterion::{BatchSize, Criterion, SamplingMode, Throughput, criterion_group, criterion_main};
use rapier2d::prelude::*;
use std::hint::black_box;
use std::time::Duration;

const PARAMS: RobotParams = RobotParams { radius: 0.5, max_speed: 1.0, max_accel: 0.5 };

/// Deterministic numbers for the generators (xorshift64*).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// `count` robots on a grid over a `size` × `size` world, each driving to the grid point
/// of a shuffled order (so paths cross everywhere), with a few static and dynamic
/// obstacles between the grid points.
fn generated(name: &str, count: usize, size: f64, seed: u64) -> Scenario {
    let per_row = (count as f64).sqrt().ceil() as usize;
    let spacing = size / (per_row + 1) as f64;
    let cells: Vec<Vec2> =
        (0..count).map(|k| Vec2::new((k % per_row + 1) as f64 * spacing, (k / per_row + 1) as f64 * spacing)).collect();
    let mut rng = Rng(seed);
    let mut order: Vec<usize> = (0..count).collect();
    for i in (1..count).rev() {
        let j = (rng.next() * (i + 1) as f64) as usize;
        order.swap(i, j.min(i));
    }
    let robots = (0..count)
        .map(|k| Robot {
            id: format!("R{}", k + 1),
            start: cells[k],
            goal: cells[order[k]],
            params: PARAMS,
            drive: Default::default(),
        })
        .collect();
    // Obstacles sit at the centres of grid cells, clear of every start and goal.
    let statics = (0..(count / 25).max(3))
        .map(|k| {
            let cell = (rng.next() * (per_row - 1).pow(2) as f64) as usize;
            let c = Vec2::new(
                (cell % (per_row - 1)) as f64 * spacing + 1.5 * spacing,
                (cell / (per_row - 1)) as f64 * spacing + 1.5 * spacing,
            );
            let r = 0.2 * spacing;
            let shape = if k % 2 == 0 {
                Shape::Circle { center: c, radius: r }
            } else {
                Shape::Rect { min: c - Vec2::new(r, r), max: c + Vec2::new(r, r) }
            };
            StaticObstacle { id: format!("S{}", k + 1), shape }
        })
        .collect();
    let dynamics = (0..count / 50 + 1)
        .map(|k| {
            let y = (k % per_row) as f64 * spacing + 1.5 * spacing;
            DynamicObstacle {
                id: format!("D{}", k + 1),
                start: Vec2::new(0.5 * spacing, y.min(size - 1.0)),
                goal: Vec2::new(size - 0.5 * spacing, (size - y).max(1.0)),
                radius: 1.0,
                speed: 0.6,
            }
        })
        .collect();
    Scenario {
        name: name.into(),
        description: String::new(),
        world: Aabb::new(Vec2::ZERO, Vec2::new(size, size)),
        robot_defaults: PARAMS,
        d_safe: 0.2,
        robots,
        static_obstacles: statics,
        dynamic_obstacles: dynamics,
        grid: None,
        lorr: None,
    }
}

fn seed12() -> Scenario {
    let file = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/seed12.toml");
    if let Ok(text) = std::fs::read_to_string(file) {
        match Scenario::parse(&text, file) {
            Ok(p) => return p.scenario,
            Err(e) => panic!("{e}"),
        }
    }
    generated("seed12-generated", 12, 100.0, 12)
}

fn straight(sc: &Scenario) -> Plan {
    let robots = sc.robots.iter().map(|r| RobotPlan::new(&r.id, vec![r.start, r.goal], None)).collect();
    Plan::new(&sc.name, robots)
}

fn v(p: Vec2) -> Vector {
    Vector::new(p.x as f32, p.y as f32)
}

/// A body of the bare world, driven straight to `goal` at `speed` by setting its velocity.
type Driven = (RigidBodyHandle, Vector, f32);

/// The robots, obstacles and walls of `sc` as plain rapier bodies, without events or the
/// simulator's bookkeeping; dynamic obstacles are velocity-based kinematic bodies.
fn bare_world(sc: &Scenario, substeps: u32) -> (PhysicsWorld, Vec<Driven>) {
    let mut w = PhysicsWorld::new();
    w.gravity = Vector::ZERO;
    w.integration_parameters.dt = 1.0 / substeps as f32;
    let mut driven: Vec<Driven> = Vec::new();
    for r in &sc.robots {
        let body = RigidBodyBuilder::dynamic().translation(v(r.start)).lock_rotations().can_sleep(false);
        let collider = ColliderBuilder::ball(r.params.radius as f32).friction(0.0);
        // The timing model's cruise speed.
        driven.push((w.insert(body, collider).0, v(r.goal), 0.8 * r.params.max_speed as f32));
    }
    for d in &sc.dynamic_obstacles {
        let body = RigidBodyBuilder::kinematic_velocity_based().translation(v(d.start)).can_sleep(false);
        driven.push((w.insert(body, ColliderBuilder::ball(d.radius as f32)).0, v(d.goal), d.speed as f32));
    }
    for o in &sc.static_obstacles {
        let c = match o.shape {
            Shape::Circle { center, radius } => ColliderBuilder::ball(radius as f32).translation(v(center)),
            Shape::Rect { min, max } => {
                let h = (max - min) * 0.5;
                ColliderBuilder::cuboid(h.x as f32, h.y as f32).translation(v((min + max) * 0.5))
            }
        };
        w.insert_collider(c, None);
    }
    // The simulator's walls: two robot diameters thick, closing the corners.
    let (s, t) = (sc.world.size(), 2.0 * PARAMS.radius.max(1.0));
    let c = sc.world.center();
    for (p, h) in [
        (Vec2::new(sc.world.min.x - t, c.y), Vec2::new(t, s.y * 0.5 + 2.0 * t)),
        (Vec2::new(sc.world.max.x + t, c.y), Vec2::new(t, s.y * 0.5 + 2.0 * t)),
        (Vec2::new(c.x, sc.world.min.y - t), Vec2::new(s.x * 0.5 + 2.0 * t, t)),
        (Vec2::new(c.x, sc.world.max.y + t), Vec2::new(s.x * 0.5 + 2.0 * t, t)),
    ] {
        w.insert_collider(ColliderBuilder::cuboid(h.x as f32, h.y as f32).translation(v(p)), None);
    }
    (w, driven)
}

fn bench_sim(c: &mut Criterion) {
    let mut group = c.benchmark_group("sim");
    group.sample_size(10).warm_up_time(Duration::from_secs(1));

    // 12 robots, the whole run.
    let sc12 = seed12();
    let plan12 = straight(&sc12);
    let opts = SimOptions::default();
    let expected12 = simulate(&sc12, &plan12, &opts, &mut [], &Control::NONE).expect("the 12-robot plan fits");
    group.measurement_time(Duration::from_secs(3));
    group.bench_function("seed12_straight", |b| {
        b.iter(|| {
            let s = simulate(black_box(&sc12), &plan12, &opts, &mut [], &Control::NONE).expect("fits");
            assert_eq!(s.digest, expected12.digest);
            s.steps_simulated
        })
    });

    // 500 robots, 300 steps of 10 substeps.
    let sc500 = generated("gen500", 500, 400.0, 500);
    let plan500 = straight(&sc500);
    let opts500 = SimOptions { max_steps: Some(300), ..SimOptions::default() };
    let expected500 = simulate(&sc500, &plan500, &opts500, &mut [], &Control::NONE).expect("the 500-robot plan fits");
    assert_eq!(expected500.steps_simulated, 300, "the generated paths are long enough for 300 steps");
    // Runs of half a second: one per sample, ten samples.
    group.sampling_mode(SamplingMode::Flat);
    group.measurement_time(Duration::from_secs(6));
    group.throughput(Throughput::Elements(500 * 300 * 10));
    group.bench_function("gen500_300_steps", |b| {
        b.iter(|| {
            let s = simulate(black_box(&sc500), &plan500, &opts500, &mut [], &Control::NONE).expect("fits");
            assert_eq!(s.digest, expected500.digest);
            s.steps_simulated
        })
    });

    // The same 500 robots as differential ones (facing +x at the start, turning at most
    // 0.3 rad per step): what turning bodies and the drive law add.
    let mut diff500 = sc500.clone();
    for r in &mut diff500.robots {
        r.drive = Drive::Differential(DiffDrive { max_turn_rate: 0.3, max_turn_accel: 0.1, heading: 0.0 });
    }
    let expected_diff = simulate(&diff500, &plan500, &opts500, &mut [], &Control::NONE).expect("the plan fits");
    assert_ne!(expected_diff.digest, expected500.digest, "differential robots drive otherwise");
    group.bench_function("gen500_300_steps_differential", |b| {
        b.iter(|| {
            let s = simulate(black_box(&diff500), &plan500, &opts500, &mut [], &Control::NONE).expect("fits");
            assert_eq!(s.digest, expected_diff.digest);
            s.steps_simulated
        })
    });

    // The same bodies in bare rapier: velocities set straight toward the goals, no
    // controller, no events, no measurement.
    let bare_run = |(mut w, driven): (PhysicsWorld, Vec<Driven>), substeps: u64| {
        for _ in 0..substeps {
            for &(h, goal, speed) in &driven {
                let rb = &mut w.bodies[h];
                let vel = (goal - rb.translation()).clamp_length_max(speed);
                rb.set_linvel(vel, true);
            }
            w.step();
        }
        driven.iter().map(|&(h, _, _)| w.bodies[h].translation().x as f64).sum::<f64>()
    };
    let bare = |group: &mut criterion::BenchmarkGroup<_>, name: &str, sc: &Scenario, substeps: u64| {
        let expected = bare_run(bare_world(sc, 10), substeps);
        group.bench_function(name, |b| {
            b.iter_batched(
                || bare_world(sc, 10),
                |world| {
                    let x = bare_run(world, substeps);
                    assert_eq!(x.to_bits(), expected.to_bits());
                    x
                },
                BatchSize::LargeInput,
            )
        });
    };
    bare(&mut group, "bare_rapier_500_disks_3000_substeps", &sc500, 3000);
    group.throughput(Throughput::Elements(12 * expected12.steps_simulated * 10));
    bare(&mut group, "bare_rapier_seed12_run_substeps", &sc12, expected12.steps_simulated * 10);
    group.finish();
}

criterion_group!(benches, bench_sim);
criterion_main!(benches);
