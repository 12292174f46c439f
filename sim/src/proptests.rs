//! Property tests of what the simulator measures: the robot–robot clearance is the same
//! seen from either robot, and the kinematic bodies of dynamic obstacles are where
//! [`coati_planner::DynamicObstacle::position_at`] puts them. Physics runs are slow next to
//! geometry, so each property is tried on a few cases only.

use super::*;
use crate::testutil::straight;
use coati_planner::{Aabb, DynamicObstacle, Robot, RobotParams, Vec2};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};

const WORLD: f64 = 40.0;

/// Rapier works in `f32`: positions of size `WORLD` carry errors of a few 1e-6.
const F32_TOLERANCE: f64 = 1e-4;

fn point(lo: f64, hi: f64) -> impl Strategy<Value = Vec2> {
    (lo..hi, lo..hi).prop_map(|(x, y)| Vec2::new(x, y))
}

fn params() -> impl Strategy<Value = RobotParams> {
    (0.3..1.5f64, 0.5..1.5f64, 0.3..1.0f64).prop_map(|(radius, max_speed, max_accel)| RobotParams {
        radius,
        max_speed,
        max_accel,
    })
}

fn scenario(robots: Vec<Robot>, dynamic_obstacles: Vec<DynamicObstacle>) -> Scenario {
    Scenario {
        name: "prop".into(),
        description: String::new(),
        world: Aabb::new(Vec2::ZERO, Vec2::new(WORLD, WORLD)),
        robot_defaults: robots[0].params,
        d_safe: 0.2,
        robots,
        static_obstacles: Vec::new(),
        dynamic_obstacles,
    }
}

fn robot(id: &str, start: Vec2, goal: Vec2, params: RobotParams) -> Robot {
    Robot { id: id.into(), start, goal, params }
}

/// Two robots whose straight paths often meet (the second one's goal is near the first
/// one's start), starting and ending apart.
fn two_robots() -> impl Strategy<Value = Scenario> {
    (point(3.0, WORLD - 3.0), point(3.0, WORLD - 3.0), point(-4.0, 4.0), params(), params())
        .prop_filter("starts and goals apart", |(a, b, jitter, p, q)| {
            let gap = p.radius + q.radius + 0.5;
            a.dist(*b) > gap && (*a + *jitter).dist(*b) > gap && (a.dist(*b) > 5.0)
        })
        .prop_map(|(a, b, jitter, p, q)| {
            let goal2 = Vec2::new((a.x + jitter.x).clamp(3.0, WORLD - 3.0), (a.y + jitter.y).clamp(3.0, WORLD - 3.0));
            scenario(vec![robot("R1", a, b, p), robot("R2", b, goal2, q)], Vec::new())
        })
        .prop_filter("goals apart", |sc| {
            sc.robots[0].goal.dist(sc.robots[1].goal) > sc.robots[0].params.radius + sc.robots[1].params.radius + 0.5
        })
}

proptest! {
    // A fixed seed: the same cases on every run and machine, so CI cannot fail by chance.
    #![proptest_config(Config { cases: 32, failure_persistence: None, rng_seed: RngSeed::Fixed(12), ..Config::default() })]

    /// With two robots, each one's nearest robot is the other: the clearance recorded for
    /// R1 and for R2 is the same at every step, and it is their centre distance minus both
    /// radii.
    #[test]
    fn robot_clearance_is_the_same_from_both_robots(sc in two_robots()) {
        let opts = SimOptions { max_steps: Some(80), ..SimOptions::default() };
        let mut trace = TraceCollector::new();
        if let Err(e) = simulate(&sc, &straight(&sc), &opts, &mut [&mut trace]) {
            return Err(TestCaseError::fail(e.to_string()));
        }
        let (r1, r2) = (sc.robots[0].params.radius, sc.robots[1].params.radius);
        for rec in &trace.trace.steps {
            let (a, b) = (&rec.robots[0], &rec.robots[1]);
            prop_assert!(
                (a.clearance[Kind::Robot] - b.clearance[Kind::Robot]).abs() <= F32_TOLERANCE,
                "step {}: R1 sees {} and R2 sees {}", rec.step, a.clearance[Kind::Robot], b.clearance[Kind::Robot]
            );
            let geometric = a.position.dist(b.position) - r1 - r2;
            prop_assert!(
                (a.clearance[Kind::Robot] - geometric).abs() <= F32_TOLERANCE,
                "step {}: recorded {} but the centres say {}", rec.step, a.clearance[Kind::Robot], geometric
            );
        }
    }

    /// After every step the kinematic body of each dynamic obstacle is at `position_at` of
    /// that time (to `f32`), the trace records exactly `position_at`, and the robot's
    /// clearance to it is measured from that body.
    #[test]
    fn dynamic_bodies_follow_position_at(
        start in point(3.0, WORLD - 3.0),
        goal in point(3.0, WORLD - 3.0),
        p in params(),
        d_start in point(2.0, WORLD - 2.0),
        d_goal in point(2.0, WORLD - 2.0),
        d_radius in 0.3..2.0f64,
        d_speed in 0.1..1.5f64,
    ) {
        // Ten steps of driving at least, so that the run checks the obstacle's motion.
        prop_assume!(start.dist(goal) > 10.0 * p.max_speed);
        let d = DynamicObstacle { id: "D1".into(), start: d_start, goal: d_goal, radius: d_radius, speed: d_speed };
        let sc = scenario(vec![robot("R1", start, goal, p)], vec![d.clone()]);
        let plan = straight(&sc);
        let opts = SimOptions { max_steps: Some(60), ..SimOptions::default() };
        if let Err(e) = plan.check(&sc, "plan") {
            return Err(TestCaseError::fail(e.to_string()));
        }
        let mut run = Run::new(&sc, &plan, &opts);
        let (mut record, mut finished) = run.first_step();
        let mut step = 0;
        loop {
            let t = step as f64;
            let expected = d.position_at(t);
            let body = world::vec2(run.world.physics.bodies[run.world.dynamics[0]].translation());
            prop_assert!(body.dist(expected) <= F32_TOLERANCE, "step {step}: body at {body:?}, position_at {expected:?}");
            prop_assert_eq!(record.dynamic[0], expected, "step {}", step);
            let robot = &record.robots[0];
            let measured = robot.position.dist(expected) - p.radius - d.radius;
            prop_assert!(
                (robot.clearance[Kind::Dynamic] - measured).abs() <= F32_TOLERANCE,
                "step {step}: clearance {} but position_at gives {measured}", robot.clearance[Kind::Dynamic]
            );
            if finished || step >= run.max_steps {
                break;
            }
            step += 1;
            (record, finished) = run.step(step);
        }
        prop_assert!(step >= 10, "the run lasted {} steps only", step);
    }
}
