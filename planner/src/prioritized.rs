//! `prioritized`: robots planned one after another in space and time, each avoiding the
//! trajectories reserved before it, so that plans are free of robot–robot conflicts.
//!
//! Each robot's path is its exact shortest path among the static obstacles inflated by
//! `radius + d_safe + margin` ([`crate::tangent`]). Its timing is the timing model with
//! stops: the search tries, in order of arrival time, to wait at the start, then to also
//! wait at one of the path's corners, then the same on a path that avoids the goals of the
//! robots already planned (which park there for good). A candidate is accepted when, sampled
//! every quarter step until both have stopped, it keeps D_min + margin from every reserved
//! robot and `radius + r_d + d_safe + margin` from every dynamic obstacle's motion.
//!
//! The order is a documented rule: longest shortest path first (ties in scenario order),
//! since long trips are the hardest to fit in later. When a robot cannot be fitted, it is
//! moved to the front and the whole team is planned again, up to `retries` times; an
//! order that was already tried is replaced by a shuffled one (a fixed seed, so the result
//! is still deterministic). Every order is first tried with waits alone, which keep each
//! path shortest; only then may robots take detours.
//!
//! Every accepted trajectory is written as waypoints with `times` (see
//! [`Trajectory::densified`]) and checked in exactly that form, the form the simulator
//! follows.

use crate::PlanError;
use crate::geom::{Shape, Vec2};
use crate::scenario::{Scenario, StaticObstacle};
use crate::tangent::Map;
use crate::timing::Trajectory;
use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use std::collections::BTreeSet;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PrioritizedOptions {
    /// Clearance required beyond `d_safe`, map units: room for tracking error in physics.
    pub margin: f64,
    /// Longest wait tried at one place, steps.
    pub max_wait: f64,
    /// Wait durations tried are multiples of this, steps.
    pub wait_step: f64,
    /// Orders tried after the first one fails.
    pub retries: usize,
}

impl Default for PrioritizedOptions {
    fn default() -> Self {
        PrioritizedOptions { margin: 0.5, max_wait: 400.0, wait_step: 1.0, retries: 10 }
    }
}

/// A robot's timed path: its waypoints and the step at which it reaches each.
type TimedPath = (Vec<Vec2>, Vec<f64>);

/// Sampling interval of the conflict check, steps.
const CHECK_DT: f64 = 0.25;
/// Largest interval between the points written for an accelerating stretch, steps.
const DENSE_DT: f64 = 0.5;

/// A timed path per robot, in scenario order.
pub fn plan_all(scenario: &Scenario, opts: &PrioritizedOptions) -> Result<Vec<TimedPath>, PlanError> {
    let m = scenario.robots.len();
    let mut paths = Vec::with_capacity(m);
    for i in 0..m {
        paths.push(shortest(scenario, i, opts.margin, &[])?);
    }
    let first: Vec<usize> = {
        let mut order: Vec<usize> = (0..m).collect();
        order.sort_by(|&a, &b| length(&paths[b]).total_cmp(&length(&paths[a])).then(a.cmp(&b)));
        order
    };
    // Waiting alone keeps every path shortest, so every order is tried that way before
    // any robot may take a detour.
    let mut last_failure = None;
    for detours in [false, true] {
        let mut order = first.clone();
        let mut tried = BTreeSet::new();
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        for _attempt in 0..=opts.retries {
            tried.insert(order.clone());
            match plan_order(scenario, &order, &paths, opts, detours) {
                Ok(out) => return Ok(out),
                Err(robot) => {
                    last_failure = Some(robot);
                    order.retain(|&r| r != robot);
                    order.insert(0, robot);
                    // Two robots that each fail behind the other would swap forever:
                    // an order already tried gives way to a shuffled one.
                    for _ in 0..100 {
                        if !tried.contains(&order) {
                            break;
                        }
                        order.shuffle(&mut rng);
                    }
                }
            }
        }
    }
    let robot = last_failure.unwrap_or(0);
    Err(PlanError::Unreachable {
        robot: scenario.robots[robot].id.clone(),
        planner: "prioritized",
        detail: format!(
            "no order of {} tried fits it in: waits of up to {} steps at its start and at corners, on its shortest path and on detours, were all in conflict; raise --max-wait or lower --margin",
            opts.retries + 1,
            opts.max_wait
        ),
    })
}

fn length(p: &[Vec2]) -> f64 {
    p.windows(2).map(|w| w[0].dist(w[1])).sum()
}

/// The shortest path with the margin, or without it when the margin closes every way.
fn shortest(scenario: &Scenario, i: usize, margin: f64, extra: &[StaticObstacle]) -> Result<Vec<Vec2>, PlanError> {
    let r = &scenario.robots[i];
    let with_extra = |infl: f64| {
        let mut sc = scenario.clone();
        // A place to avoid that holds the robot's own start or goal is a matter of timing
        // (it leaves before, or arrives after), not of geometry.
        let keeps_ends = |o: &&StaticObstacle| o.shape.sdf(r.start) > 0.0 && o.shape.sdf(r.goal) > 0.0;
        sc.static_obstacles.extend(extra.iter().filter(keeps_ends).cloned());
        Map::new(&sc, r.params.radius, infl, &[r.start, r.goal]).shortest(r.start, r.goal)
    };
    with_extra(scenario.inflation(i) + margin)
        .or_else(|| with_extra(scenario.inflation(i)))
        .map(|p| p.points)
        .ok_or_else(|| PlanError::Unreachable {
            robot: r.id.clone(),
            planner: "prioritized",
            detail: "no path among the static obstacles inflated by radius + d_safe".into(),
        })
}

/// Plans robots in `order`; on failure, the robot that could not be fitted in.
fn plan_order(
    scenario: &Scenario,
    order: &[usize],
    paths: &[Vec<Vec2>],
    opts: &PrioritizedOptions,
    detours: bool,
) -> Result<Vec<TimedPath>, usize> {
    let m = scenario.robots.len();
    let mut reserved: Vec<(usize, Trajectory)> = Vec::with_capacity(m);
    let mut out: Vec<Option<TimedPath>> = vec![None; m];
    for &i in order {
        let (pts, times) = fit(scenario, i, &paths[i], &reserved, opts, detours).ok_or(i)?;
        reserved.push((i, Trajectory::timed(&pts, &times)));
        out[i] = Some((pts, times));
    }
    Ok(out.into_iter().flatten().collect())
}

/// The first timing of robot `i` free of conflicts: a wait at the start (shortest first),
/// else a wait at one of a few corners combined with a shorter wait at the start, else the
/// same on a path around the robots already parked at their goals.
fn fit(
    scenario: &Scenario,
    i: usize,
    path: &[Vec2],
    reserved: &[(usize, Trajectory)],
    opts: &PrioritizedOptions,
    detours: bool,
) -> Option<TimedPath> {
    let try_waits = |path: &[Vec2]| -> Option<TimedPath> {
        let steps = (opts.max_wait / opts.wait_step).floor() as usize;
        let wait = |k: usize| k as f64 * opts.wait_step;
        for k in 0..=steps {
            if let Some(found) = candidate(scenario, i, path, &[(0, wait(k))], reserved, opts.margin) {
                return Some(found);
            }
        }
        // Corners spread along the path (arcs have many vertices; a few are enough).
        let interior = path.len().saturating_sub(2);
        let corners: Vec<usize> =
            (1..=CORNERS.min(interior)).map(|c| 1 + (c - 1) * interior / CORNERS.min(interior)).collect();
        for wc in 1..=steps.min(CORNER_WAITS) {
            for &corner in &corners {
                for w0 in (0..=steps.min(CORNER_WAITS)).step_by(5) {
                    if let Some(found) =
                        candidate(scenario, i, path, &[(0, wait(w0)), (corner, wait(wc))], reserved, opts.margin)
                    {
                        return Some(found);
                    }
                }
            }
        }
        None
    };
    // Detours: around the robots and dynamic obstacles parked at their goals, then around
    // where the plain trajectory first meets someone, one more place per round.
    let parked_robots = reserved.iter().map(|&(j, _)| (scenario.robots[j].goal, scenario.robots[j].params.radius));
    let parked_dynamic = scenario.dynamic_obstacles.iter().map(|d| (d.goal, d.radius));
    let mut extra: Vec<StaticObstacle> = parked_robots
        .chain(parked_dynamic)
        .map(|(center, radius)| StaticObstacle { id: "parked".into(), shape: Shape::Circle { center, radius } })
        .collect();
    if let Some(found) = try_waits(path) {
        return Some(found);
    }
    if !detours {
        return None;
    }
    let mut path = path.to_vec();
    for window in [None, Some(0), Some(0), Some(CONFLICT_WINDOW), Some(CONFLICT_WINDOW)] {
        if let Some(w) = window {
            extra.extend(conflict_places(scenario, i, &path, reserved, opts.margin, w)?);
        }
        let next = shortest(scenario, i, opts.margin, &extra).ok()?;
        if next == path {
            continue;
        }
        path = next;
        if let Some(found) = try_waits(&path) {
            return Some(found);
        }
    }
    None
}

/// The places to go around for the first conflict of `path` driven without waiting (the
/// clearances of [`candidate`]): where the other party is from `window` steps before to as
/// long after, every step, as circles of its radius. The first detour goes around the
/// meeting point only; when that only moves the meeting, later ones go around a stretch
/// of the other's track, so that the robot passes beside it.
fn conflict_places(
    scenario: &Scenario,
    i: usize,
    path: &[Vec2],
    reserved: &[(usize, Trajectory)],
    margin: f64,
    window: usize,
) -> Option<Vec<StaticObstacle>> {
    let robot = &scenario.robots[i];
    let (pts, times) = Trajectory::profiled(path, &robot.params).densified(DENSE_DT);
    let traj = Trajectory::timed(&pts, &times);
    let mut horizon = traj.end_time();
    for (_, o) in reserved {
        horizon = horizon.max(o.end_time());
    }
    for d in &scenario.dynamic_obstacles {
        horizon = horizon.max(d.arrival_time());
    }
    let around = |t: f64, radius: f64, at: &dyn Fn(f64) -> Vec2| -> Vec<StaticObstacle> {
        let steps = window as i64;
        (-steps..=steps)
            .map(|k| StaticObstacle {
                id: "conflict".into(),
                shape: Shape::Circle { center: at((t + k as f64).max(0.0)), radius },
            })
            .collect()
    };
    let n = (horizon / CHECK_DT).ceil() as usize;
    for k in 0..=n {
        let t = k as f64 * CHECK_DT;
        let p = traj.position(t);
        for (j, o) in reserved {
            if p.dist(o.position(t)) < scenario.d_min(i, *j) + margin {
                return Some(around(t, scenario.robots[*j].params.radius, &|s| o.position(s)));
            }
        }
        for d in &scenario.dynamic_obstacles {
            if p.dist(d.position_at(t)) < robot.params.radius + d.radius + scenario.d_safe + margin {
                return Some(around(t, d.radius, &|s| d.position_at(s)));
            }
        }
    }
    None
}

/// Steps before and after a conflict whose part of the other's track the later detours
/// avoid.
const CONFLICT_WINDOW: usize = 10;

/// How many corners are tried for a wait on the way, and the longest such wait (in
/// multiples of the wait step).
const CORNERS: usize = 6;
const CORNER_WAITS: usize = 60;

/// The trajectory of `path` with `waits`, in its written form, if it is free of conflicts.
fn candidate(
    scenario: &Scenario,
    i: usize,
    path: &[Vec2],
    waits: &[(usize, f64)],
    reserved: &[(usize, Trajectory)],
    margin: f64,
) -> Option<TimedPath> {
    let robot = &scenario.robots[i];
    let (pts, times) = Trajectory::profiled_with_waits(path, waits, &robot.params).densified(DENSE_DT);
    let traj = Trajectory::timed(&pts, &times);
    for (j, other) in reserved {
        let thr = scenario.d_min(i, *j) + margin;
        if !apart(&traj, other, thr) {
            return None;
        }
    }
    for d in &scenario.dynamic_obstacles {
        let thr = robot.params.radius + d.radius + scenario.d_safe + margin;
        let end = traj.end_time().max(d.arrival_time());
        let n = (end / CHECK_DT).ceil() as usize;
        if (0..=n).any(|k| {
            let t = k as f64 * CHECK_DT;
            traj.position(t).dist(d.position_at(t)) < thr
        }) {
            return None;
        }
    }
    Some((pts, times))
}

/// Whether two trajectories keep `thr` between them until both have stopped.
fn apart(a: &Trajectory, b: &Trajectory, thr: f64) -> bool {
    let end = a.end_time().max(b.end_time());
    let n = (end / CHECK_DT).ceil() as usize;
    (0..=n).all(|k| {
        let t = k as f64 * CHECK_DT;
        a.position(t).dist(b.position(t)) >= thr
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::with_world;

    #[test]
    fn crossing_robots_are_timed_apart() {
        // Two robots whose straight paths cross at (20, 20) at the same moment.
        let sc = with_world(
            40.0,
            40.0,
            "[[robots]]\nid = \"R1\"\nstart = [5.0, 20.0]\ngoal = [35.0, 20.0]\n[[robots]]\nid = \"R2\"\nstart = [20.0, 5.0]\ngoal = [20.0, 35.0]\n",
        );
        let opts = PrioritizedOptions::default();
        let plans = plan_all(&sc, &opts).unwrap();
        let t1 = Trajectory::timed(&plans[0].0, &plans[0].1);
        let t2 = Trajectory::timed(&plans[1].0, &plans[1].1);
        // Both drive straight (equal lengths: R1 first by the tie rule); R2 waits.
        assert_eq!(plans[0].0.first(), Some(&Vec2::new(5.0, 20.0)));
        assert_eq!(plans[0].1[0], 0.0);
        let r2_leaves =
            plans[1].1.iter().zip(&plans[1].0).find(|(_, p)| **p != Vec2::new(20.0, 5.0)).map(|(t, _)| *t).unwrap();
        assert!(r2_leaves > 1.0, "R2 should wait, leaves at {r2_leaves}");
        let mut closest = f64::INFINITY;
        for k in 0..2000 {
            let t = k as f64 * 0.05;
            closest = closest.min(t1.position(t).dist(t2.position(t)));
        }
        assert!(closest >= 3.0 + 0.5 - 0.01, "closest approach {closest}");
    }

    #[test]
    fn times_are_what_the_sim_follows() {
        let sc = with_world(
            40.0,
            40.0,
            "[[robots]]\nid = \"R1\"\nstart = [5.0, 20.0]\ngoal = [35.0, 20.0]\n[[static_obstacles]]\nshape = \"circle\"\ncenter = [20.0, 20.0]\nradius = 3.0\n",
        );
        let plans = plan_all(&sc, &PrioritizedOptions::default()).unwrap();
        let (pts, times) = &plans[0];
        assert_eq!(pts.len(), times.len());
        assert!(times.windows(2).all(|w| w[1] > w[0]));
        assert_eq!(*pts.last().unwrap(), Vec2::new(35.0, 20.0));
        // The path wraps the circle inflated by 1 + 1 + 0.5.
        for w in pts.windows(2) {
            assert!(sc.static_obstacles[0].shape.segment_sdf(w[0], w[1]) >= 2.5 - 1e-6);
        }
    }
}
