//! Property tests of the geometry and the sound objective that the planners, the
//! simulator and the validator share.
//!
//! - The exact distances of [`coati_model::geom`] against dense sampling.
//! - The sound objective's penalties are zero exactly when an independent walk over the
//!   sampled motion finds every clearance kept.
//! - Clearance is symmetric, and the objective's dynamic term integrates
//!   [`DynamicObstacle::position_at`].
//! - The paper objective, with its shortcuts, is bit for bit the plain sum of Eq. 2 to 5,
//!   and a cutoff changes only values at or above it, for both objectives.

use crate::objective::{Evaluator, ObjectiveSettings, plain_paper_terms};
use coati_model::geom::{Aabb, Shape, Vec2};
use coati_model::scenario::{DynamicObstacle, Robot, RobotParams, Scenario, StaticObstacle};
use coati_model::timing::Trajectory;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, RngSeed, TestRng, TestRunner};
use std::cell::Cell;

fn vec2(lo: f64, hi: f64) -> impl Strategy<Value = Vec2> {
    (lo..hi, lo..hi).prop_map(|(x, y)| Vec2::new(x, y))
}

fn circle() -> impl Strategy<Value = Shape> {
    (vec2(-20.0, 20.0), 0.05..15.0f64).prop_map(|(center, radius)| Shape::Circle { center, radius })
}

fn rect() -> impl Strategy<Value = Shape> {
    (vec2(-20.0, 20.0), 0.05..25.0f64, 0.05..25.0f64)
        .prop_map(|(min, w, h)| Shape::Rect { min, max: min + Vec2::new(w, h) })
}

fn shape() -> impl Strategy<Value = Shape> {
    prop_oneof![circle(), rect()]
}

/// Points on the boundary of `shape`, at most `step` apart along it.
fn boundary(shape: &Shape, step: f64) -> Vec<Vec2> {
    match *shape {
        Shape::Circle { center, radius } => {
            let n = ((std::f64::consts::TAU * radius / step).ceil() as usize).max(8);
            (0..n)
                .map(|k| {
                    let a = std::f64::consts::TAU * k as f64 / n as f64;
                    center + Vec2::new(a.cos(), a.sin()) * radius
                })
                .collect()
        }
        Shape::Rect { min, max } => {
            let b = Aabb::new(min, max);
            let c = b.corners();
            let mut out = Vec::new();
            for k in 0..4 {
                let (p, q) = (c[k], c[(k + 1) % 4]);
                let n = (p.dist(q) / step).ceil().max(1.0) as usize;
                out.extend((0..n).map(|i| p.lerp(q, i as f64 / n as f64)));
            }
            out
        }
    }
}

/// Whether `p` is strictly inside `shape`, decided without any distance.
fn strictly_inside(shape: &Shape, p: Vec2) -> bool {
    match *shape {
        Shape::Circle { center, radius } => (p - center).norm_sq() < radius * radius,
        Shape::Rect { min, max } => p.x > min.x && p.x < max.x && p.y > min.y && p.y < max.y,
    }
}

/// A segment: anywhere, a single point, or axis-parallel (the clipping's special cases).
fn segment() -> impl Strategy<Value = (Vec2, Vec2)> {
    prop_oneof![
        3 => (vec2(-40.0, 40.0), vec2(-40.0, 40.0)),
        1 => vec2(-40.0, 40.0).prop_map(|a| (a, a)),
        1 => (vec2(-40.0, 40.0), -40.0..40.0f64).prop_map(|(a, x)| (a, Vec2::new(x, a.y))),
        1 => (vec2(-40.0, 40.0), -40.0..40.0f64).prop_map(|(a, y)| (a, Vec2::new(a.x, y))),
    ]
}

const SAMPLES: usize = 4000;

proptest! {
    // A fixed seed: the same cases on every run and machine, so CI cannot fail by chance.
    #![proptest_config(Config { cases: 1024, failure_persistence: None, rng_seed: RngSeed::Fixed(12), ..Config::default() })]

    /// The signed distance of a point to a circle or a rectangle is the distance to the
    /// nearest of many boundary points (within half the sampling step), negative inside.
    #[test]
    fn point_sdf_matches_the_sampled_boundary(shape in shape(), p in vec2(-45.0, 45.0)) {
        let step = 0.01;
        let sampled = boundary(&shape, step).iter().map(|&q| q.dist(p)).fold(f64::INFINITY, f64::min);
        let exact = shape.sdf(p);
        prop_assert!(exact.abs() <= sampled + 1e-9, "{shape:?} {p:?}: |{exact}| > sampled {sampled}");
        prop_assert!(sampled - exact.abs() <= step / 2.0 + 1e-9, "{shape:?} {p:?}: {exact} vs sampled {sampled}");
        if exact.abs() > 1e-9 {
            prop_assert_eq!(exact < 0.0, strictly_inside(&shape, p), "{:?} {:?}: sign of {}", shape, p, exact);
        }
        if let Shape::Rect { min, max } = shape {
            prop_assert_eq!(Aabb::new(min, max).sdf(p), exact);
        }
    }

    /// `Aabb::sdf` with a random box (the world and the rectangles use it).
    #[test]
    fn aabb_sdf_matches_the_sampled_boundary(min in vec2(-20.0, 20.0), w in 0.05..30.0f64, h in 0.05..30.0f64, p in vec2(-50.0, 50.0)) {
        let b = Aabb::new(min, min + Vec2::new(w, h));
        let step = 0.01;
        let shape = Shape::Rect { min: b.min, max: b.max };
        let sampled = boundary(&shape, step).iter().map(|&q| q.dist(p)).fold(f64::INFINITY, f64::min);
        let exact = b.sdf(p);
        prop_assert!(exact.abs() <= sampled + 1e-9, "{b:?} {p:?}: |{exact}| > {sampled}");
        prop_assert!(sampled - exact.abs() <= step / 2.0 + 1e-9, "{b:?} {p:?}: {exact} vs {sampled}");
        if exact.abs() > 1e-9 {
            prop_assert_eq!(exact < 0.0, strictly_inside(&shape, p));
        }
        // Inside, the inner margin is the same distance seen from within.
        if b.contains(p) {
            prop_assert!((b.inner_margin(p) + exact).abs() < 1e-9);
        }
    }

    /// The smallest signed distance along a segment is at most the smallest of many samples
    /// along it, and no further below it than the sampling step allows (the signed
    /// distance is 1-Lipschitz, so between samples it drops by at most half a step).
    #[test]
    fn segment_sdf_matches_dense_sampling(shape in shape(), (a, b) in segment()) {
        let exact = shape.segment_sdf(a, b);
        let sampled =
            (0..=SAMPLES).map(|i| shape.sdf(a.lerp(b, i as f64 / SAMPLES as f64))).fold(f64::INFINITY, f64::min);
        let step = a.dist(b) / SAMPLES as f64;
        prop_assert!(exact <= sampled + 1e-9, "{shape:?} {a:?}-{b:?}: {exact} > sampled {sampled}");
        prop_assert!(sampled - exact <= step / 2.0 + 1e-9, "{shape:?} {a:?}-{b:?}: {exact} vs sampled {sampled}");
    }

    /// Distance is symmetric to the bit.
    #[test]
    fn dist_is_symmetric(a in vec2(-1e6, 1e6), b in vec2(-1e6, 1e6)) {
        prop_assert_eq!(a.dist(b).to_bits(), b.dist(a).to_bits());
    }
}

// ---------------------------------------------------------------------------------------
// The sound objective against an independent walk over the motion.

const WORLD: f64 = 30.0;

fn params() -> impl Strategy<Value = RobotParams> {
    (0.3..1.2f64, 0.5..2.0f64, 0.2..1.0f64).prop_map(|(radius, max_speed, max_accel)| RobotParams {
        radius,
        max_speed,
        max_accel,
    })
}

fn static_shape() -> impl Strategy<Value = Shape> {
    prop_oneof![
        (vec2(0.0, WORLD), 0.3..4.0f64).prop_map(|(center, radius)| Shape::Circle { center, radius }),
        (vec2(0.0, WORLD), 0.3..6.0f64, 0.3..6.0f64)
            .prop_map(|(min, w, h)| Shape::Rect { min, max: min + Vec2::new(w, h) }),
    ]
}

fn dynamic() -> impl Strategy<Value = DynamicObstacle> {
    (vec2(0.0, WORLD), vec2(0.0, WORLD), 0.3..2.0f64, 0.2..1.5f64)
        .prop_map(|(start, goal, radius, speed)| DynamicObstacle { id: "D1".into(), start, goal, radius, speed })
}

/// A small scenario, a team of `n` waypoints per robot (robot by robot) and a margin.
#[derive(Clone, Debug)]
struct Case {
    sc: Scenario,
    n: usize,
    team: Vec<Vec2>,
    margin: f64,
}

fn scenario_of(params: Vec<RobotParams>, paths: &[Vec2], n: usize, d_safe: f64) -> Scenario {
    let robots = params
        .iter()
        .enumerate()
        .map(|(i, &p)| Robot {
            id: format!("R{}", i + 1),
            start: paths[i * n],
            goal: paths[i * n + n - 1],
            params: p,
            drive: Default::default(),
        })
        .collect();
    Scenario {
        name: "prop".into(),
        description: String::new(),
        world: Aabb::new(Vec2::ZERO, Vec2::new(WORLD, WORLD)),
        robot_defaults: params[0],
        d_safe,
        robots,
        static_obstacles: Vec::new(),
        dynamic_obstacles: Vec::new(),
        grid: None,
        lorr: None,
    }
}

/// `sc` with these static obstacles (ids S1, S2, …) and dynamic obstacle.
fn with_obstacles(mut sc: Scenario, statics: Vec<Shape>, dynamic: Option<DynamicObstacle>) -> Scenario {
    sc.static_obstacles =
        statics.into_iter().enumerate().map(|(i, shape)| StaticObstacle { id: format!("S{}", i + 1), shape }).collect();
    sc.dynamic_obstacles = dynamic.into_iter().collect();
    sc
}

fn case() -> impl Strategy<Value = Case> {
    (1..=3usize, 2..=4usize)
        .prop_flat_map(|(m, n)| {
            (
                proptest::collection::vec(params(), m),
                // Waypoints slightly beyond the world too, so that the wall term is reached.
                proptest::collection::vec(vec2(-0.5, WORLD + 0.5), m * n),
                proptest::collection::vec(static_shape(), 0..=2),
                proptest::option::of(dynamic()),
                0.0..1.0f64,
                prop_oneof![Just(0.0), 0.0..0.5f64],
                Just(n),
            )
        })
        .prop_map(|(params, team, statics, dynamic, d_safe, margin, n)| {
            let sc = with_obstacles(scenario_of(params, &team, n, d_safe), statics, dynamic);
            Case { sc, n, team, margin }
        })
}

/// The smallest slack (clearance minus what is required) over everything the sound
/// objective checks, found without the objective: walls at the waypoints (the world
/// shrunk by the radius is convex, so a path is inside it exactly when its waypoints
/// are), static obstacles on every segment exactly, and robot pairs and robot–dynamic
/// pairs at the times `k · sample_dt` up to the later of the two ends of motion, each
/// trajectory holding at its end. A clearance holds when its slack is `>= 0`.
fn independent_slack(c: &Case, settings: &ObjectiveSettings) -> f64 {
    let sc = &c.sc;
    let (m, n, dt, margin) = (sc.robots.len(), c.n, settings.sample_dt, settings.margin);
    let path = |i: usize| &c.team[i * n..(i + 1) * n];
    let mut slack = f64::INFINITY;
    for (i, r) in sc.robots.iter().enumerate() {
        for &p in path(i) {
            slack = slack.min(sc.world.inner_margin(p) - r.params.radius);
        }
        let thr = r.params.radius + sc.d_safe + margin;
        for w in path(i).windows(2) {
            for o in &sc.static_obstacles {
                slack = slack.min(o.shape.segment_sdf(w[0], w[1]) - thr);
            }
        }
    }
    let trajs: Vec<Trajectory> = (0..m).map(|i| Trajectory::profiled(path(i), &sc.robots[i].params)).collect();
    let samples = |end: f64| (end / dt).ceil() as usize + 1;
    for i in 0..m {
        for j in (i + 1)..m {
            let thr = sc.robots[i].params.radius + sc.robots[j].params.radius + sc.d_safe + margin;
            for k in 0..samples(trajs[i].end_time().max(trajs[j].end_time())) {
                let t = k as f64 * dt;
                slack = slack.min(trajs[i].position(t).dist(trajs[j].position(t)) - thr);
            }
        }
        for d in &sc.dynamic_obstacles {
            let thr = sc.robots[i].params.radius + d.radius + sc.d_safe + margin;
            for k in 0..samples(trajs[i].end_time().max(d.arrival_time())) {
                let t = k as f64 * dt;
                slack = slack.min(trajs[i].position(t).dist(d.position_at(t)) - thr);
            }
        }
    }
    slack
}

fn runner(cases: u32) -> TestRunner {
    let config = Config { cases, failure_persistence: None, ..Config::default() };
    TestRunner::new_with_rng(config, TestRng::deterministic_rng(RngAlgorithm::ChaCha))
}

/// The sound objective's penalties (static with the walls, robot, dynamic) are all exactly
/// zero if and only if every clearance holds on the sampled motion. Cases within 1e-9 of
/// the boundary are left out (rounding decides them). Both outcomes must be common, or the
/// test would prove little.
#[test]
fn sound_penalties_are_zero_exactly_when_every_clearance_holds() {
    let (zero, nonzero) = (Cell::new(0u32), Cell::new(0u32));
    let mut runner = runner(2000);
    let result = runner.run(&case(), |c| {
        let settings = ObjectiveSettings::sound(c.margin);
        let obj = Evaluator::new(&c.sc, c.n, settings).evaluate(&c.team, &mut Default::default());
        let slack = independent_slack(&c, &settings);
        if slack.abs() < 1e-9 {
            return Ok(());
        }
        let penalty_free = obj.static_ == 0.0 && obj.robot == 0.0 && obj.dynamic == 0.0;
        prop_assert_eq!(penalty_free, slack > 0.0, "slack {} but objective {:?}", slack, obj);
        prop_assert!(obj.static_ >= 0.0 && obj.robot >= 0.0 && obj.dynamic >= 0.0, "{:?}", obj);
        if penalty_free {
            zero.set(zero.get() + 1)
        } else {
            nonzero.set(nonzero.get() + 1)
        }
        Ok(())
    });
    if let Err(e) = result {
        panic!("{e}");
    }
    assert!(
        zero.get() >= 200 && nonzero.get() >= 200,
        "zero {} nonzero {}: the cases are too one-sided",
        zero.get(),
        nonzero.get()
    );
}

/// Swapping two robots (their parameters and their paths) leaves the robot term as it was,
/// to the bit for two robots and to rounding for three.
#[test]
fn the_robot_pair_term_is_symmetric() {
    let mut runner = runner(512);
    let strategy = case().prop_filter("two robots or more", |c| c.sc.robots.len() >= 2);
    let result = runner.run(&strategy, |c| {
        let settings = ObjectiveSettings::sound(c.margin);
        let obj = Evaluator::new(&c.sc, c.n, settings).evaluate(&c.team, &mut Default::default());
        let m = c.sc.robots.len();
        let mut order: Vec<usize> = (0..m).collect();
        order.swap(0, m - 1);
        let mut swapped = c.clone();
        swapped.sc.robots = order.iter().map(|&i| c.sc.robots[i].clone()).collect();
        swapped.team = order.iter().flat_map(|&i| c.team[i * c.n..(i + 1) * c.n].iter().copied()).collect();
        let other = Evaluator::new(&swapped.sc, c.n, settings).evaluate(&swapped.team, &mut Default::default());
        if m == 2 {
            prop_assert_eq!(obj.robot.to_bits(), other.robot.to_bits(), "{} vs {}", obj.robot, other.robot);
        } else {
            prop_assert!(
                (obj.robot - other.robot).abs() <= 1e-9 * obj.robot.max(1.0),
                "{} vs {}",
                obj.robot,
                other.robot
            );
        }
        for (i, j) in [(0, 1), (1, 0)] {
            prop_assert_eq!(c.sc.d_min(i, j), c.sc.d_min(j, i));
        }
        Ok(())
    });
    if let Err(e) = result {
        panic!("{e}");
    }
}

/// A robot at rest and one dynamic obstacle: the objective's dynamic term is the integral
/// of the depth of `position_at`'s motion into the robot's threshold, sampled every
/// `sample_dt` steps until the obstacle arrives (the robot's motion ends at 0).
#[test]
fn the_dynamic_term_integrates_position_at() {
    let strategy = (vec2(2.0, WORLD - 2.0), params(), dynamic(), 0.0..1.0f64, 0.0..0.5f64);
    let mut runner = runner(512);
    let hits = Cell::new(0u32);
    let result = runner.run(&strategy, |(p, params, d, d_safe, margin)| {
        let team = [p, p];
        let mut sc = scenario_of(vec![params], &team, 2, d_safe);
        sc.dynamic_obstacles = vec![d.clone()];
        let settings = ObjectiveSettings::sound(margin);
        let obj = Evaluator::new(&sc, 2, settings).evaluate(&team, &mut Default::default());
        let dt = settings.sample_dt;
        let thr = params.radius + d.radius + d_safe + margin;
        let count = (d.arrival_time() / dt).ceil() as usize + 1;
        let expected: f64 = (0..count).map(|k| (thr - p.dist(d.position_at(k as f64 * dt))).max(0.0)).sum::<f64>()
            * settings.w_coll
            * dt;
        prop_assert!((obj.dynamic - expected).abs() <= 1e-9 * expected.max(1.0), "{} vs {}", obj.dynamic, expected);
        prop_assert_eq!(obj.robot, 0.0);
        if expected > 0.0 {
            hits.set(hits.get() + 1);
        }
        Ok(())
    });
    if let Err(e) = result {
        panic!("{e}");
    }
    assert!(hits.get() >= 40, "only {} cases reach the robot", hits.get());
}

// ---------------------------------------------------------------------------------------
// The paper objective against Eq. 2 to 5 as a plain loop.

fn crowded() -> impl Strategy<Value = (Scenario, Vec<Vec2>, usize)> {
    (1..=6usize, 2..=6usize)
        .prop_flat_map(|(m, n)| {
            (
                proptest::collection::vec(params(), m),
                proptest::collection::vec(vec2(-8.0, WORLD + 8.0), m * n),
                // Some outside the world too, which a scenario may have.
                proptest::collection::vec(
                    prop_oneof![
                        4 => static_shape(),
                        1 => (static_shape(), vec2(-12.0, 12.0)).prop_map(|(s, d)| match s {
                            Shape::Circle { center, radius } => Shape::Circle { center: center + d * 2.0, radius },
                            Shape::Rect { min, max } => Shape::Rect { min: min + d * 2.0, max: max + d * 2.0 },
                        }),
                    ],
                    0..=14,
                ),
                proptest::option::of(dynamic()),
                0.0..1.5f64,
                Just(n),
            )
        })
        .prop_map(|(params, team, statics, dynamic, d_safe, n)| {
            (with_obstacles(scenario_of(params, &team, n, d_safe), statics, dynamic), team, n)
        })
}

#[test]
fn the_paper_objective_is_the_plain_sum_bit_for_bit() {
    let mut runner = runner(1024);
    let (hits_static, hits_robot) = (Cell::new(0u32), Cell::new(0u32));
    let result = runner.run(&crowded(), |(sc, team, n)| {
        let settings = ObjectiveSettings::paper();
        let obj = Evaluator::new(&sc, n, settings).evaluate(&team, &mut Default::default());
        let [length, stat, robot] = plain_paper_terms(&sc, n, &team, &settings);
        prop_assert_eq!(obj.length.to_bits(), length.to_bits());
        prop_assert_eq!(obj.static_.to_bits(), stat.to_bits(), "{} vs {}", obj.static_, stat);
        prop_assert_eq!(obj.robot.to_bits(), robot.to_bits(), "{} vs {}", obj.robot, robot);
        prop_assert_eq!(obj.total.to_bits(), (length + stat + robot).to_bits());
        hits_static.set(hits_static.get() + u32::from(stat > 0.0));
        hits_robot.set(hits_robot.get() + u32::from(robot > 0.0));
        Ok(())
    });
    if let Err(e) = result {
        panic!("{e}");
    }
    assert!(hits_static.get() >= 200, "only {} cases reach an obstacle", hits_static.get());
    assert!(hits_robot.get() >= 100, "only {} cases reach a robot pair", hits_robot.get());
}

/// Greedy selection asks only whether a candidate beats a cutoff: below it the value must
/// be the full one, bit for bit; otherwise anything at or above the cutoff will do.
#[test]
fn a_cutoff_changes_only_values_at_or_above_it() {
    let strategy = (crowded(), 0.0..1.5f64, prop_oneof![Just(false), Just(true)]);
    let mut runner = runner(1024);
    let (below, above) = (Cell::new(0u32), Cell::new(0u32));
    let result = runner.run(&strategy, |((sc, team, n), fraction, sound)| {
        let settings = if sound { ObjectiveSettings::sound(0.1) } else { ObjectiveSettings::paper() };
        let ev = Evaluator::new(&sc, n, settings);
        let full = ev.evaluate(&team, &mut Default::default());
        let cutoff = full.total * fraction;
        let cut = ev.evaluate_below(&team, cutoff, &mut Default::default());
        if full.total < cutoff {
            prop_assert_eq!(cut, full);
            below.set(below.get() + 1);
        } else {
            prop_assert!(cut.total >= cutoff, "{} below the cutoff {}", cut.total, cutoff);
            prop_assert!(cut.total <= full.total, "{} above the full value {}", cut.total, full.total);
            above.set(above.get() + 1);
        }
        Ok(())
    });
    if let Err(e) = result {
        panic!("{e}");
    }
    assert!(below.get() >= 200 && above.get() >= 200, "{} below, {} above", below.get(), above.get());
}

/// Length, static (walls, then segments) and the time terms of the sound objective, summed
/// in the evaluator's order from every sample of every robot, pair and obstacle.
fn sound_reference(sc: &Scenario, n: usize, team: &[Vec2], s: &ObjectiveSettings) -> [f64; 4] {
    let (m, dt, margin) = (sc.robots.len(), s.sample_dt, s.margin);
    let path = |i: usize| &team[i * n..(i + 1) * n];
    let [length, ..] = plain_paper_terms(sc, n, team, s);
    let mut stat = 0.0;
    for (i, r) in sc.robots.iter().enumerate() {
        for &p in path(i) {
            let inner = sc.world.inner_margin(p);
            if inner < r.params.radius {
                stat += (r.params.radius - inner) * s.w_obs;
            }
        }
        let thr = sc.inflation(i) + margin;
        for w in path(i).windows(2) {
            for o in &sc.static_obstacles {
                let d = o.shape.segment_sdf(w[0], w[1]);
                if d < thr {
                    stat += (thr - d) * s.w_obs;
                }
            }
        }
    }
    let trajs: Vec<Trajectory> = (0..m).map(|i| Trajectory::profiled(path(i), &sc.robots[i].params)).collect();
    let samples = |end: f64| (end / dt).ceil() as usize + 1;
    let depth = |a: Vec2, b: Vec2, thr: f64| {
        let d2 = (a - b).norm_sq();
        if d2 < thr * thr { thr - d2.sqrt() } else { 0.0 }
    };
    let mut robot = 0.0;
    for i in 0..m {
        for j in (i + 1)..m {
            let thr = sc.d_min(i, j) + margin;
            let mut acc = 0.0;
            for k in 0..samples(trajs[i].end_time().max(trajs[j].end_time())) {
                let t = k as f64 * dt;
                acc += depth(trajs[i].position(t), trajs[j].position(t), thr);
            }
            robot += acc * s.w_coll * dt;
        }
    }
    let mut dynamic = 0.0;
    for (r, traj) in sc.robots.iter().zip(&trajs) {
        for d in &sc.dynamic_obstacles {
            let thr = r.params.radius + d.radius + (sc.d_safe + margin);
            // The obstacle is sampled until its arrival and holds at its last sample.
            let last = (samples(d.arrival_time()) - 1) as f64 * dt;
            let mut acc = 0.0;
            for k in 0..samples(traj.end_time().max(d.arrival_time())) {
                let t = k as f64 * dt;
                acc += depth(traj.position(t), d.position_at(t.min(last)), thr);
            }
            dynamic += acc * s.w_coll * dt;
        }
    }
    [length, stat, robot, dynamic]
}

/// The sound objective, which samples a robot only in the blocks of time where some pair
/// comes near, against every sample of the motion, bit for bit.
#[test]
fn the_sound_objective_is_the_plain_sum_bit_for_bit() {
    let mut runner = runner(768);
    let hits = [Cell::new(0u32), Cell::new(0u32), Cell::new(0u32)];
    let result = runner.run(&(crowded(), 0.0..0.5f64), |((sc, team, n), margin)| {
        let settings = ObjectiveSettings::sound(margin);
        let obj = Evaluator::new(&sc, n, settings).evaluate(&team, &mut Default::default());
        let [length, stat, robot, dynamic] = sound_reference(&sc, n, &team, &settings);
        prop_assert_eq!(obj.length.to_bits(), length.to_bits());
        prop_assert_eq!(obj.static_.to_bits(), stat.to_bits(), "{} vs {}", obj.static_, stat);
        prop_assert_eq!(obj.robot.to_bits(), robot.to_bits(), "{} vs {}", obj.robot, robot);
        prop_assert_eq!(obj.dynamic.to_bits(), dynamic.to_bits(), "{} vs {}", obj.dynamic, dynamic);
        for (hit, v) in hits.iter().zip([stat, robot, dynamic]) {
            hit.set(hit.get() + u32::from(v > 0.0));
        }
        Ok(())
    });
    if let Err(e) = result {
        panic!("{e}");
    }
    let [s, r, d] = hits.map(|h| h.get());
    assert!(s >= 200 && r >= 100 && d >= 50, "{s} static, {r} robot, {d} dynamic cases");
}
