//! Differential drive: robots that face a direction, turn within their limits and push
//! only along their heading.
//!
//! The body of a differential robot is the same disk as an omni robot's, free to turn in
//! rapier (an omni robot's rotation is locked). Every physics step the position controller
//! ([`crate::controller::Controller`]) says which velocity it wants; the drive law
//! ([`differential_change`]) turns that into what such a robot can do:
//!
//! - heading error `e` = the angle from the heading to the wanted velocity; while the
//!   wanted speed is below [`TURN_DEADBAND`] × `max_speed` (the robot is where its reference
//!   is and the reference stands), the angle to the direction the reference faces
//!   ([`coati_model::Trajectory::direction`]: its next move, so a plan's wait before a move
//!   in a new direction is a turn in place, as a rotation of a grid plan is; after its
//!   last move, that move's), so a robot holding its goal does not spin about a point it
//!   already stands on;
//! - turn rate wanted `ω* = sign(e) · min(max_turn_rate, √(2 · max_turn_accel · |e|), gain · |e|)`:
//!   proportional near the heading, braking in time not to overshoot it, capped at the
//!   rate; the change of the turn rate in a physics step of `dt` is capped at
//!   `max_turn_accel · dt`;
//! - forward speed wanted, along the heading `h'` the robot will have at the end of the
//!   physics step: `s* = |w| · g(a)`, `a` the angle from `h'` to the wanted velocity `w`
//!   and `g(a) = max(0, (cos a − cos A) / (1 − cos A))` with `A` = [`DRIVE_ALIGN`] (30°):
//!   full speed on course, less as the course is off and none from 30° off, so a robot
//!   that must go sideways stands and turns first, and drives off once it nearly faces
//!   where it should go (`g(a) ≤ cos a`: never more than `w` projected on the heading). It
//!   never backs up to go somewhere; only while `w` is too small to steer by does it take
//!   `s* = w · h'`, forwards or backwards, so that it settles on its reference along its
//!   heading while it turns in place;
//! - the change of the speed along `h'` is capped at `max_accel · dt`, as an omni robot's
//!   change of velocity is; the wheels' grip takes away the velocity across `h'` (it never
//!   creates any), also by at most `max_accel · dt`, so a robot that turns keeps its
//!   velocity on its heading and one pushed sideways slides until the grip stops it.
//!
//! A robot on course and not turning thus asks exactly what an omni robot asks.
//! Both changes are applied as impulses (linear and angular), never by setting a velocity,
//! so a contact still pushes the robot. Contacts are frictionless, so they never turn it.
//! Angles use [`portable_atan2`] and the rotation's own cosine and sine, so headings are
//! the same on every machine.

use crate::world::{self, World};
use coati_model::geom::portable_atan2;
use coati_model::{DiffDrive, Drive, RobotParams, Vec2};

/// Below this share of `max_speed`, the wanted velocity gives no direction to turn to.
pub const TURN_DEADBAND: f64 = 0.05;

/// From this angle (radians) between its heading and the wanted velocity, a robot does not
/// push forwards: it turns first ([`forward_share`] takes its cosine).
pub const DRIVE_ALIGN: f64 = std::f64::consts::FRAC_PI_6;

/// What a differential robot asks for in one physics step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DriveChange {
    /// Velocity change, map units per step.
    pub dv: Vec2,
    /// Turn rate change, radians per step.
    pub domega: f64,
}

/// The drive law of the module's documentation, for a robot whose unit heading is
/// `heading`, turning at `omega` (radians per step) and moving at `velocity`, that wants
/// `wanted` (already capped at `max_speed`) and whose reference faces `facing` (a unit
/// vector; `None` for a reference that never moves), in a physics step of `dt` steps.
/// A `parked` robot (arrived, holding its goal) never steers by `wanted`: it faces
/// `facing` and settles along its heading, rather than turning about to mend an overshoot
/// of a few hundredths.
#[allow(clippy::too_many_arguments)]
pub fn differential_change(
    drive: &DiffDrive,
    params: &RobotParams,
    gain: f64,
    dt: f64,
    heading: Vec2,
    omega: f64,
    velocity: Vec2,
    wanted: Vec2,
    facing: Option<Vec2>,
    parked: bool,
) -> DriveChange {
    let steer = !parked && wanted.norm() >= TURN_DEADBAND * params.max_speed;
    let e = if steer { angle_between(heading, wanted) } else { facing.map_or(0.0, |f| angle_between(heading, f)) };
    let rate = drive.max_turn_rate.min((2.0 * drive.max_turn_accel * e.abs()).sqrt()).min(gain * e.abs());
    let omega_wanted = if e < 0.0 { -rate } else { rate };
    let max_domega = drive.max_turn_accel * dt;
    let domega = (omega_wanted - omega).clamp(-max_domega, max_domega);
    let ahead = rotated(heading, (omega + domega) * dt);
    let forward = if steer { wanted.norm() * forward_share(ahead, wanted) } else { wanted.dot(ahead) };
    let cap = params.max_accel * dt;
    let along = (forward - velocity.dot(ahead)).clamp(-cap, cap);
    let across = velocity.dot(ahead.perp()).clamp(-cap, cap);
    DriveChange { dv: ahead * along - ahead.perp() * across, domega }
}

/// `g(a)` of the module's documentation for unit heading `heading` and a nonzero `wanted`:
/// 1 on course, falling to 0 at [`DRIVE_ALIGN`] off and beyond. Without trigonometry
/// (`cos a` is a dot product), so it is the same on every machine.
pub fn forward_share(heading: Vec2, wanted: Vec2) -> f64 {
    let align = 0.866_025_403_784_438_6; // cos DRIVE_ALIGN = √3 / 2
    ((heading.dot(wanted) / wanted.norm() - align) / (1.0 - align)).clamp(0.0, 1.0)
}

/// Unit vector `v` turned by the small angle `theta` (radians; a physics step's turn, at most
/// a few hundredths), by the series of its cosine and sine, renormalized: portable, and
/// exact for `theta` = 0.
fn rotated(v: Vec2, theta: f64) -> Vec2 {
    if theta == 0.0 {
        return v;
    }
    let t2 = theta * theta;
    let (c, s) = (1.0 - t2 / 2.0 + t2 * t2 / 24.0, theta * (1.0 - t2 / 6.0 + t2 * t2 / 120.0));
    Vec2::new(v.x * c - v.y * s, v.x * s + v.y * c).normalized()
}

/// The signed angle from `from` to `to`, radians in (−π, π].
pub fn angle_between(from: Vec2, to: Vec2) -> f64 {
    portable_atan2(from.cross(to), from.dot(to))
}

/// Robot `i`'s heading as a unit vector (the body's rotation, its cosine and sine).
fn heading_vector(world: &World, i: usize) -> Vec2 {
    let rotation = world.physics.bodies[world.robots[i].body].rotation();
    Vec2::new(rotation.cos() as f64, rotation.sin() as f64)
}

/// Robot `i`'s heading, radians in (−π, π], if it is differential.
pub(crate) fn heading(world: &World, i: usize, drive: &Drive) -> Option<f64> {
    drive.differential().map(|_| {
        let h = heading_vector(world, i);
        portable_atan2(h.y, h.x)
    })
}

/// How far robot `i`'s heading is from the direction of `reference_velocity`, radians in
/// [0, π]; `None` while the reference stands (it has no direction).
pub(crate) fn heading_error(world: &World, i: usize, reference_velocity: Vec2) -> Option<f64> {
    (reference_velocity.norm() > REFERENCE_MOVING)
        .then(|| angle_between(heading_vector(world, i), reference_velocity).abs())
}

/// Below this speed (map units per step) a reference stands.
const REFERENCE_MOVING: f64 = 1e-6;

/// Drives differential robot `i` for one physics step of `dt` towards `wanted` (the
/// velocity its position controller asks for), facing `facing` while that is too small to
/// steer by or the robot is `parked`: the law's two changes, as impulses.
#[allow(clippy::too_many_arguments)]
pub(crate) fn push(
    world: &mut World,
    i: usize,
    drive: &DiffDrive,
    params: &RobotParams,
    gain: f64,
    dt: f64,
    wanted: Vec2,
    facing: Option<Vec2>,
    parked: bool,
) {
    let heading = heading_vector(world, i);
    let body = &mut world.physics.bodies[world.robots[i].body];
    let (omega, velocity) = (body.angvel() as f64, world::vec2(body.linvel()));
    let change = differential_change(drive, params, gain, dt, heading, omega, velocity, wanted, facing, parked);
    let mass = body.mass() as f64;
    let inertia = body.mass_properties().effective_angular_inertia() as f64;
    body.apply_impulse(world::vector(change.dv * mass), true);
    body.apply_torque_impulse((change.domega * inertia) as f32, true);
}

#[cfg(test)]
mod tests {
    use super::*;

    const P: RobotParams = RobotParams { radius: 0.5, max_speed: 1.0, max_accel: 0.5 };
    const D: DiffDrive = DiffDrive { max_turn_rate: 0.3, max_turn_accel: 0.1, heading: 0.0 };
    const EAST: Vec2 = Vec2::new(1.0, 0.0);

    #[test]
    fn sideways_turns_in_place_at_the_turn_acceleration() {
        // Facing +x at rest, asked to go +y at full speed: no push, the turn rate grows by
        // max_turn_accel · dt.
        let c = differential_change(&D, &P, 1.0, 0.1, EAST, 0.0, Vec2::ZERO, Vec2::new(0.0, 1.0), None, false);
        assert_eq!(c.dv, Vec2::ZERO);
        assert!((c.domega - 0.01).abs() < 1e-15, "{c:?}");
        // The other way round turns the other way.
        let c = differential_change(&D, &P, 1.0, 0.1, EAST, 0.0, Vec2::ZERO, Vec2::new(0.0, -1.0), None, false);
        assert!((c.domega + 0.01).abs() < 1e-15, "{c:?}");
    }

    #[test]
    fn the_turn_rate_is_capped_and_brakes_before_the_heading() {
        // Far from the heading and already at the cap: no change.
        let c = differential_change(&D, &P, 1.0, 0.1, EAST, 0.3, Vec2::ZERO, Vec2::new(-0.1, 1.0), None, false);
        assert!(c.domega.abs() < 1e-15, "{c:?}");
        // 0.2 rad to go: the braking curve allows √(2 · 0.1 · 0.2) = 0.2, so from 0.3 the
        // rate drops by the most a physics step allows.
        let w = Vec2::new(0.2f64.cos(), 0.2f64.sin());
        let c = differential_change(&D, &P, 1.0, 0.1, EAST, 0.3, Vec2::ZERO, w, None, false);
        assert!((c.domega + 0.01).abs() < 1e-12, "{c:?}");
        // Near the heading the proportional term rules: 0.01 rad asks 0.01 rad per step.
        let w = Vec2::new(0.01f64.cos(), 0.01f64.sin());
        let c = differential_change(&D, &P, 1.0, 0.1, EAST, 0.0, Vec2::ZERO, w, None, false);
        assert!((c.domega - 0.01).abs() < 1e-12, "{c:?}");
    }

    #[test]
    fn forward_speed_falls_to_none_at_30_degrees_and_grip_cancels_slip() {
        // 45° and 30° off: no push, the robot turns first; 20° off:
        // (cos 20° − cos 30°) / (1 − cos 30°) = 0.5499 of the wanted speed; on course, all.
        let at = |deg: f64| forward_share(EAST, Vec2::new(deg.to_radians().cos(), deg.to_radians().sin()) * 0.8);
        assert!(at(45.0) == 0.0 && at(30.0) < 1e-12 && at(-30.0) < 1e-12, "{} {}", at(45.0), at(30.0));
        assert!((at(20.0) - 0.5499).abs() < 1e-4 && (at(-20.0) - 0.5499).abs() < 1e-4, "{}", at(20.0));
        assert_eq!((at(0.0), at(180.0)), (1.0, 0.0));
        // On course and not turning: all of the wanted speed, as an omni robot would ask.
        let c = differential_change(&D, &P, 1.0, 10.0, EAST, 0.0, Vec2::ZERO, EAST * 0.7, None, false);
        assert_eq!(c, DriveChange { dv: EAST * 0.7, domega: 0.0 });
        // Turning at 0.3 rad per step while driving at 0.8 along its heading: the velocity
        // turns with the heading it will have after the physics step (0.03 rad on), at
        // the same speed.
        let w = Vec2::new(0.1f64.cos(), 0.1f64.sin()) * 0.8;
        let c = differential_change(&D, &P, 1.0, 0.1, EAST, 0.3, EAST * 0.8, w, None, false);
        let turn = (0.3 + c.domega) * 0.1;
        let (v, ahead) = (EAST * 0.8 + c.dv, Vec2::new(turn.cos(), turn.sin()));
        assert!((c.domega + 0.01).abs() < 1e-12, "braking the turn: {c:?}");
        assert!(v.cross(ahead).abs() < 1e-9 && (v.norm() - 0.8).abs() < 0.05, "{c:?} {v:?}");
        // Sliding sideways at 0.2 while on course at full speed: the grip takes the slip
        // away within the acceleration cap.
        let c = differential_change(&D, &P, 1.0, 10.0, EAST, 0.0, Vec2::new(1.0, 0.2), EAST, None, false);
        assert!(c.dv.x.abs() < 1e-12 && (c.dv.y + 0.2).abs() < 1e-12, "{c:?}");
        let c = differential_change(&D, &P, 1.0, 0.1, EAST, 0.0, Vec2::new(1.0, 0.2), EAST, None, false);
        assert!((c.dv.norm() - 0.05).abs() < 1e-12, "{c:?}");
        // Behind the robot: it does not back up.
        let c = differential_change(&D, &P, 1.0, 10.0, EAST, 0.0, Vec2::ZERO, Vec2::new(-1.0, 0.1), None, false);
        assert_eq!(c.dv, Vec2::ZERO);
    }

    #[test]
    fn a_small_wanted_velocity_does_not_turn_the_robot() {
        let c = differential_change(&D, &P, 1.0, 0.1, EAST, 0.0, Vec2::ZERO, Vec2::new(0.0, 0.04), None, false);
        assert_eq!(c.domega, 0.0);
        assert_eq!(c.dv, Vec2::ZERO);
        // Too small to steer by, but along the heading: the robot settles on its reference
        // forwards or backwards.
        let c = differential_change(&D, &P, 1.0, 10.0, EAST, 0.0, Vec2::ZERO, Vec2::new(-0.03, 0.02), None, false);
        assert!((c.dv.x + 0.03).abs() < 1e-15 && c.dv.y == 0.0, "{c:?}");
        // Parked past its goal: it backs up along its heading rather than turning about.
        let w = Vec2::new(-0.11, 0.0);
        let c = differential_change(&D, &P, 1.0, 10.0, EAST, 0.0, Vec2::ZERO, w, Some(EAST), true);
        assert_eq!(c, DriveChange { dv: w, domega: 0.0 });
        let c = differential_change(&D, &P, 1.0, 10.0, EAST, 0.0, Vec2::ZERO, w, Some(EAST), false);
        assert!(c.domega.abs() > 0.29 && c.dv == Vec2::ZERO, "not parked, it turns about: {c:?}");
        // Unless the reference faces another way while it stands: then the robot turns in
        // place towards it (a rotation of a grid plan), still without a push.
        let c =
            differential_change(&D, &P, 1.0, 0.1, EAST, 0.0, Vec2::ZERO, Vec2::ZERO, Some(Vec2::new(0.0, -1.0)), false);
        assert!((c.domega + 0.01).abs() < 1e-15 && c.dv == Vec2::ZERO, "{c:?}");
        // A wanted velocity large enough to steer by wins over the direction the reference faces.
        let c = differential_change(
            &D,
            &P,
            1.0,
            0.1,
            EAST,
            0.0,
            Vec2::ZERO,
            Vec2::new(0.0, 1.0),
            Some(Vec2::new(0.0, -1.0)),
            false,
        );
        assert!((c.domega - 0.01).abs() < 1e-15, "{c:?}");
    }
}

/// Differential robots driven through whole runs: the trace's headings and velocities.
#[cfg(test)]
mod runs {
    use crate::testutil::{self, path, plan, robot, run};
    use coati_model::trace::Trace;
    use coati_model::{Scenario, Vec2};
    use std::f64::consts::FRAC_PI_2;

    /// A 30 × 30 world of robots of radius 0.5 (max speed 1, max accel 0.5), `d_safe` 0.2,
    /// then `body`.
    fn scenario(body: &str) -> Scenario {
        testutil::scenario([30.0, 30.0], 0.5, 0.2, body)
    }

    /// The keys of a differential robot facing `heading` (0.3 rad per step, 0.1 per step²).
    fn differential(heading: f64) -> String {
        format!("drive = \"differential\"\nmax_turn_rate = 0.3\nmax_turn_accel = 0.1\nheading = {heading:?}\n")
    }

    /// Robot `i`'s velocity across its heading at the end of every step.
    fn lateral_speeds(trace: &Trace, i: usize) -> Vec<f64> {
        trace
            .steps
            .iter()
            .map(|s| {
                let r = &s.robots[i];
                let h = r.heading.expect("a differential robot has a heading");
                r.velocity.dot(Vec2::new(-h.sin(), h.cos())).abs()
            })
            .collect()
    }

    #[test]
    fn a_robot_that_must_go_sideways_turns_first() {
        // R1 faces +x and must drive 10 up +y; R2, omni, does the same far away.
        let body = format!(
            "{}{}{}",
            robot("R1", [5.0, 5.0], [5.0, 15.0]),
            differential(0.0),
            robot("R2", [20.0, 5.0], [20.0, 15.0])
        );
        let sc = scenario(&body);
        let (s, trace) = run(&sc, &testutil::straight(&sc));
        assert!(s.robots.iter().all(|r| r.arrived), "{:?}", s.robots);
        // Its velocity never has a component across its heading worth the name (the grip
        // takes it away along the heading the body will have after each physics step; what
        // is left is rounding, about 1e-7, against 0.02 when it took it away along the
        // heading before the turn).
        let lateral = lateral_speeds(&trace, 0).into_iter().fold(0.0, f64::max);
        assert!(lateral < 1e-4, "largest lateral speed {lateral}");
        // It turns before it goes: while it faces more than 30° away from +y it has not
        // moved 0.05 from its start, and it never strays 0.25 sideways (in x).
        for st in &trace.steps {
            let r = &st.robots[0];
            let off = (FRAC_PI_2 - r.heading.unwrap()).abs();
            let moved = r.position.dist(Vec2::new(5.0, 5.0));
            assert!(
                off <= std::f64::consts::FRAC_PI_6 || moved < 0.05,
                "step {}: {off} rad off after {moved}",
                st.step
            );
            assert!((r.position.x - 5.0).abs() < 0.25, "step {}: x {}", st.step, r.position.x);
        }
        let last = &trace.steps.last().unwrap().robots[0];
        assert!((last.heading.unwrap() - FRAC_PI_2).abs() < 0.01, "{last:?}");
        // The omni robot has no heading, in the trace or the summary; R1's largest heading
        // error is the quarter turn it started with, less what it turned by step 1.
        assert!(trace.steps.iter().all(|st| st.robots[1].heading.is_none()));
        assert_eq!(s.robots[1].max_heading_error, None);
        let e = s.robots[0].max_heading_error.unwrap();
        assert!(e > 1.5 && e < FRAC_PI_2, "{e}");
    }

    /// Grid-plan moves (one cell of 2 units per tick of 10 steps) from `start`: `F` one cell
    /// along `dir` (which `R` turns a quarter counter-clockwise), `W` a tick in place, as a
    /// timed path. A rotation is a tick in place too: the plan only says where a robot is.
    fn moves(start: [f64; 2], dir: [f64; 2], actions: &str) -> (Vec<[f64; 2]>, Vec<f64>) {
        let (mut p, mut d) = (start, dir);
        let (mut points, mut times) = (vec![p], vec![0.0]);
        for (k, a) in actions.chars().enumerate() {
            match a {
                'F' => p = [p[0] + 2.0 * d[0], p[1] + 2.0 * d[1]],
                'R' => d = [-d[1], d[0]],
                _ => {}
            }
            points.push(p);
            times.push(10.0 * (k + 1) as f64);
        }
        (points, times)
    }

    #[test]
    fn rotations_in_place_keep_the_positions_of_the_ticks_without_turns() {
        // With rotations: A faces +x and turns to +y before driving up; C drives two cells
        // along +x, turns at the corner, drives two up. Without: A faces +y already and
        // waits that tick; C's path is the same, driven by an omni robot, for which the
        // rotation is a wait.
        let (a_start, c_start) = ([5.0, 5.0], [15.0, 5.0]);
        let turning = format!(
            "{}{}{}{}",
            robot("A", a_start, [5.0, 11.0]),
            differential(0.0),
            robot("C", c_start, [19.0, 9.0]),
            differential(0.0)
        );
        let straight = format!(
            "{}{}{}",
            robot("A", a_start, [5.0, 11.0]),
            differential(FRAC_PI_2),
            robot("C", c_start, [19.0, 9.0])
        );
        let (a_turns, _) = moves(a_start, [1.0, 0.0], "RFFFW");
        let (a_waits, _) = moves(a_start, [0.0, 1.0], "WFFFW");
        let (c_path, times) = moves(c_start, [1.0, 0.0], "FFRFF");
        assert_eq!(a_turns, a_waits, "the same positions at every tick");
        let go = |body: &str, a: &[[f64; 2]]| {
            let sc = scenario(body);
            let p = plan(&sc, vec![path("A", a, Some(times.clone())), path("C", &c_path, Some(times.clone()))]);
            run(&sc, &p)
        };
        let (s1, with) = go(&turning, &a_turns);
        let (s2, without) = go(&straight, &a_waits);
        assert!(s1.robots.iter().chain(&s2.robots).all(|r| r.arrived));
        // Ticks 0..=5 end at steps 0, 10, ..., 50; A turns during tick 1 (steps 0-10), C
        // during tick 3 (steps 20-30). At the ends of the other ticks, and at every step of
        // them, both runs have the robots in the same places.
        let mut largest: f64 = 0.0;
        for (x, y) in with.steps.iter().zip(&without.steps) {
            let turning = (1..10).contains(&x.step) || (21..30).contains(&x.step);
            if turning {
                continue;
            }
            for (a, b) in x.robots.iter().zip(&y.robots) {
                largest = largest.max(a.position.dist(b.position));
            }
        }
        assert!(largest < 0.005, "positions differ by up to {largest}");
        // While A turns it stands where it is: less than 0.01 from its start.
        for st in &with.steps[..=10] {
            assert!(st.robots[0].position.dist(Vec2::from(a_start)) < 0.01, "{:?}", st.robots[0]);
        }
        // And both turns are done by the end of their ticks: within 0.05 rad of +y.
        for (st, i) in [(&with.steps[10], 0), (&with.steps[30], 1)] {
            let h = st.robots[i].heading.unwrap();
            assert!((h - FRAC_PI_2).abs() < 0.05, "robot {i} at step {}: heading {h}", st.step);
        }
    }
}
