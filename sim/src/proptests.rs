//! Property tests of what the simulator measures: the robot–robot clearance is the same
//! seen from either robot, and the kinematic bodies of dynamic obstacles are where
//! [`coati_model::DynamicObstacle::position_at`] puts them. Physics runs are slow next to
//! geometry, so each property is tried on a few cases only.

use super::*;
use crate::run::Run;
use crate::testutil::{passing, step_clearance_ok, straight};
use coati_model::Kind;
use coati_model::{Aabb, DynamicObstacle, Robot, RobotParams, Vec2};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};

const WORLD: f64 = 40.0;

/// Rapier works in `f32`: positions of size `WORLD` carry errors of a few 1e-6.
const F32_TOLERANCE: f64 = 1e-4;

/// Dense sampling misses the exact minimum by at most half a sample's spacing: a physics
/// step moves two bodies at most 0.3 relative to each other here, 200 samples leave 7.5e-4.
const SAMPLED_TOLERANCE: f64 = 1e-3;

/// The smallest distance between two bodies moving in straight lines between their
/// positions at consecutive physics steps, sampled 200 times per physics step.
fn dense_min(a: &[Vec2], b: &[Vec2]) -> f64 {
    let mut best = f64::INFINITY;
    for k in 0..a.len() - 1 {
        for s in 0..=200 {
            let f = s as f64 / 200.0;
            best = best.min(a[k].lerp(a[k + 1], f).dist(b[k].lerp(b[k + 1], f)));
        }
    }
    best
}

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
        grid: None,
        lorr: None,
    }
}

fn robot(id: &str, start: Vec2, goal: Vec2, params: RobotParams) -> Robot {
    Robot { id: id.into(), start, goal, params, drive: Default::default() }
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
    /// R1 and for R2 is the same at every step, and it is the smallest centre distance minus
    /// both radii during the step, against dense sampling of the motion between physics
    /// steps (200 samples each).
    #[test]
    fn robot_clearance_is_the_same_from_both_robots(sc in two_robots()) {
        let opts = SimOptions { max_steps: Some(80), ..SimOptions::default() };
        let plan = straight(&sc);
        let exec = Execution::new(&sc, &plan, &opts, &NoiseOptions::default()).unwrap_or_else(|e| panic!("{e}"));
        let mut run = Run::new(&exec, &NoiseOptions::default(), Trial::default());
        let (r1, r2) = (sc.robots[0].params.radius, sc.robots[1].params.radius);
        let (mut rec, mut finished) = run.first_step();
        let mut step = 0;
        loop {
            let (a, b) = (&rec.robots[0], &rec.robots[1]);
            prop_assert!(
                (a.clearance[Kind::Robot] - b.clearance[Kind::Robot]).abs() <= F32_TOLERANCE,
                "step {}: R1 sees {} and R2 sees {}", rec.step, a.clearance[Kind::Robot], b.clearance[Kind::Robot]
            );
            let sampled = dense_min(run.motion.robot(0), run.motion.robot(1)) - r1 - r2;
            let end = a.position.dist(b.position) - r1 - r2;
            let checked = step_clearance_ok(a.clearance[Kind::Robot], sampled, end, sc.d_safe, SAMPLED_TOLERANCE);
            prop_assert!(checked.is_ok(), "step {}: {:?}", rec.step, checked);
            if finished || step >= run.max_steps {
                break;
            }
            step += 1;
            (rec, finished) = run.step(step);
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
        let exec = Execution::new(&sc, &plan, &opts, &NoiseOptions::default()).unwrap_or_else(|e| panic!("{e}"));
        let mut run = Run::new(&exec, &NoiseOptions::default(), Trial::default());
        let (mut record, mut finished) = run.first_step();
        let mut step = 0;
        loop {
            let t = step as f64;
            let expected = d.position_at(t);
            let body = world::vec2(run.world.physics.bodies[run.world.dynamics[0]].translation());
            prop_assert!(body.dist(expected) <= F32_TOLERANCE, "step {step}: body at {body:?}, position_at {expected:?}");
            prop_assert_eq!(record.dynamic[0], expected, "step {}", step);
            let robot = &record.robots[0];
            // The obstacle between physics steps, from position_at itself.
            let n = opts.substeps as usize;
            let t0 = (step.max(1) - 1) as f64;
            let track: Vec<Vec2> =
                (0..=n).map(|k| if step == 0 { d.start } else { d.position_at(t0 + k as f64 / n as f64) }).collect();
            let measured = dense_min(run.motion.robot(0), &track) - p.radius - d.radius;
            let end = robot.position.dist(expected) - p.radius - d.radius;
            let checked = step_clearance_ok(robot.clearance[Kind::Dynamic], measured, end, sc.d_safe, SAMPLED_TOLERANCE);
            prop_assert!(checked.is_ok(), "step {step}: {checked:?}");
            if finished || step >= run.max_steps {
                break;
            }
            step += 1;
            (record, finished) = run.step(step);
        }
        prop_assert!(step >= 10, "the run lasted {} steps only", step);
    }

    /// Two robots passing each other fast, closest at a random moment within step 20:
    /// their smallest clearance is the nominal motion's exact closest approach, and the
    /// margin episode has its minimum in the physics step that holds that moment.
    #[test]
    fn a_pass_at_any_phase_of_a_step_is_measured_at_its_closest(offset in 2.05..4.0f64, phase in 0.0..1.0f64) {
        let s = passing(offset, phase);
        let c = s.robots[0].min_clearance[Kind::Robot];
        prop_assert!((c - (offset - 2.0)).abs() < crate::tests::PASS_TOLERANCE, "offset {offset}, phase {phase}: {c}");
        prop_assert!(s.episodes.is_empty());
        if offset < 3.0 {
            let m = s.margin_episodes.iter().find(|m| m.kind == Kind::Robot).expect("the margin is broken");
            prop_assert_eq!(m.min_step, 20);
            let k = (phase * 10.0).ceil().max(1.0) as u32;
            // At a boundary between two physics steps either one holds the moment.
            prop_assert!(m.min_substep == k || m.min_substep + 1 == k || m.min_substep == k + 1, "phase {phase}: {m:?}");
        }
    }
}
