//! Scenarios small enough to reason about, each checked against numbers worked out by hand
//! or from the planner's own trajectory and geometry functions.

use super::*;
use crate::run::Run;
use crate::testutil::{self, passing, path, plan, robot, run, run_with, step_clearance_ok, straight};
use coati_model::timing::TimingModel;
use coati_model::trace::{DemandKind, Event, Kind, StepRecord, Trace};
use coati_model::{Aabb, Control, Shape, Vec2};
use coati_model::{OptionNames, Trajectory};

/// A 60 × 60 world of robots of radius 0.5 and `d_safe` 0.2, then `body`.
fn scenario(body: &str) -> Scenario {
    testutil::scenario([60.0, 60.0], 0.5, 0.2, body)
}

/// Robot R1's position at the step before each step of `trace` (at step 0, its start).
fn before(trace: &Trace) -> Vec<Vec2> {
    let first = trace.steps[0].robots[0].position;
    std::iter::once(first).chain(trace.steps.iter().map(|r| r.robots[0].position)).collect()
}

/// First time (sampled every 0.01 steps) at which `f` holds.
fn first_time(mut f: impl FnMut(f64) -> bool) -> f64 {
    (0..100_000).map(|k| k as f64 * 0.01).find(|&t| f(t)).unwrap_or(f64::INFINITY)
}

#[test]
fn a_straight_path_through_a_circle_hits_it_and_a_bent_one_does_not() {
    // The circle sits slightly off the line, so the robot is pushed around it rather than
    // pinned against it.
    let body = format!(
        "{}[[static_obstacles]]\nshape = \"circle\"\ncenter = [30.0, 30.3]\nradius = 2.0\n",
        robot("R1", [10.0, 30.0], [50.0, 30.0])
    );
    let sc = scenario(&body);
    let (s, _) = run(&sc, &straight(&sc));
    let hits: Vec<_> = s.contacts(Kind::Static).collect();
    assert_eq!(hits.len(), 1, "{:?}", s.episodes);
    assert_eq!((hits[0].a.as_str(), hits[0].b.as_str()), ("R1", "S1"));
    // Where they touch is on the circle's surface, on the robot's side.
    let d = hits[0].point.dist(Vec2::new(30.0, 30.3));
    assert!((d - 2.0).abs() < 0.05, "contact point {:?} is {d} from the centre", hits[0].point);
    assert!(hits[0].point.x < 30.0);
    // The robot reaches the circle (2.5 from its centre) after 17.5 of its 40 units.
    let traj = Trajectory::for_plan(&straight(&sc).robots[0], &sc.robots[0].params);
    let t_touch = first_time(|t| traj.position(t).dist(Vec2::new(30.0, 30.3)) <= 2.5);
    assert!((hits[0].start_step as f64 - t_touch).abs() <= 2.0, "{} vs {t_touch}", hits[0].start_step);
    let r = &s.robots[0];
    assert_eq!(r.contacts[Kind::Static], 1);
    assert!(r.min_clearance[Kind::Static] <= 0.0, "{:?}", r.min_clearance);
    assert!(r.arrived, "pushed around the circle, it still arrives");

    // Bent around the circle; the robot follows the polyline closely.
    let points = [[10.0, 30.0], [30.0, 34.5], [50.0, 30.0]];
    let bent = plan(&sc, vec![path("R1", &points, None)]);
    let circle = sc.static_obstacles[0].shape;
    let planned =
        bent.robots[0].waypoints.windows(2).map(|w| circle.segment_sdf(w[0], w[1])).fold(f64::INFINITY, f64::min) - 0.5;
    let (s, _) = run(&sc, &bent);
    assert!(s.episodes.is_empty(), "{:?}", s.episodes);
    let r = &s.robots[0];
    assert!((r.min_clearance[Kind::Static] - planned).abs() < 0.1, "{:?} vs {planned}", r.min_clearance);
    assert!(s.margin_episodes.is_empty());
    assert!(r.arrived);
}

#[test]
fn head_on_robots_collide_once_and_offset_ones_keep_their_margin() {
    let body = format!("{}{}", robot("R1", [15.0, 30.0], [45.0, 30.0]), robot("R2", [45.0, 30.0], [15.0, 30.0]));
    let sc = scenario(&body);
    let p = straight(&sc);
    let opts = SimOptions { max_steps: Some(80), ..SimOptions::default() };
    let (s, trace) = run_with(&sc, &p, &opts);
    let hits: Vec<_> = s.contacts(Kind::Robot).collect();
    // Exactly on one line the two push straight against each other: one episode that lasts
    // to the end, because neither can get past.
    assert_eq!(hits.len(), 1, "{:?}", s.episodes);
    assert_eq!((hits[0].a.as_str(), hits[0].b.as_str()), ("R1", "R2"));
    let t1 = Trajectory::for_plan(&p.robots[0], &sc.robots[0].params);
    let t2 = Trajectory::for_plan(&p.robots[1], &sc.robots[1].params);
    // Disks of radius 0.5 touch when the centres are 1 apart: 14.5 units each from the start.
    let t_meet = first_time(|t| t1.position(t).dist(t2.position(t)) <= 1.0);
    assert!((hits[0].start_step as f64 - t_meet).abs() <= 1.5, "{} vs {t_meet}", hits[0].start_step);
    assert_eq!(hits[0].end_step, None);
    assert!((hits[0].point.x - 30.0).abs() < 0.05 && (hits[0].point.y - 30.0).abs() < 1e-3, "{:?}", hits[0].point);
    assert_eq!(s.robots[0].contacts[Kind::Robot], 1);
    assert_eq!(s.robots[1].contacts[Kind::Robot], 1);
    assert!(!s.finished && s.robots.iter().all(|r| !r.arrived));
    assert_eq!(s.steps_simulated, 80);
    assert_eq!(trace.steps.len(), 81);
    // The margin went first, then the contact.
    let m = s.margin_episodes.iter().find(|m| m.robot == "R1" && m.kind == Kind::Robot);
    let m = m.expect("a robot margin episode");
    assert!(m.start_step <= hits[0].start_step && m.other == "R2" && m.min <= 0.0, "{m:?}");

    // Offset by D_min + 0.3 = 1.5: they pass each other at 1.5 between centres.
    let d_min = sc.d_min(0, 1);
    let y = 30.0 + d_min + 0.3;
    let body = format!("{}{}", robot("R1", [15.0, 30.0], [45.0, 30.0]), robot("R2", [45.0, y], [15.0, y]));
    let sc = scenario(&body);
    let (s, _) = run(&sc, &straight(&sc));
    assert!(s.episodes.is_empty(), "{:?}", s.episodes);
    assert!(s.margin_episodes.is_empty(), "{:?}", s.margin_episodes);
    for r in &s.robots {
        assert!(r.min_clearance[Kind::Robot] >= sc.d_safe, "{:?}", r.min_clearance);
        // Measured once per step: closing at 1.6 per step, the samples straddle the
        // closest approach by up to 0.4 on each side, sqrt(1.5² + 0.4²) - 1 = 0.552.
        assert!(
            r.min_clearance[Kind::Robot] >= 0.5 - 1e-3 && r.min_clearance[Kind::Robot] < 0.56,
            "{:?}",
            r.min_clearance
        );
    }
    assert!(s.finished);
}

#[test]
fn a_dynamic_obstacle_crossing_at_the_wrong_moment_hits_and_twenty_steps_later_does_not() {
    let r1 = robot("R1", [10.0, 30.0], [50.0, 30.0]);
    let sc0 = scenario(&r1);
    let p = straight(&sc0);
    let traj = Trajectory::for_plan(&p.robots[0], &sc0.robots[0].params);
    let t_cross = first_time(|t| traj.position(t).x >= 30.0);
    let speed = 0.5;
    let crossing = |delay: f64| {
        let start_y = 30.0 - speed * (t_cross + delay);
        scenario(&format!(
            "{r1}[[dynamic_obstacles]]\nid = \"D1\"\nstart = [30.0, {start_y:?}]\ngoal = [30.0, 58.0]\nradius = 1.0\nspeed = {speed:?}\n"
        ))
    };

    let sc = crossing(0.0);
    let (s, trace) = run(&sc, &p);
    let hits: Vec<_> = s.contacts(Kind::Dynamic).collect();
    assert_eq!(hits.len(), 1, "{:?}", s.episodes);
    assert_eq!((hits[0].a.as_str(), hits[0].b.as_str()), ("R1", "D1"));
    // Touching starts when the centres are 1.5 apart, a little before the crossing time.
    assert!(
        hits[0].start_step as f64 <= t_cross + 1.0 && hits[0].start_step as f64 >= t_cross - 4.0,
        "{hits:?} {t_cross}"
    );
    assert!(s.robots[0].min_clearance[Kind::Dynamic] < 0.0);
    // The records carry the obstacle exactly where the one motion function puts it.
    for rec in &trace.steps {
        assert_eq!(rec.dynamic[0], sc.dynamic_obstacles[0].position_at(rec.step as f64));
    }
    // The contact really moved the robot off its reference, and it recovered.
    let worst = trace.steps.iter().map(|r| r.robots[0].position.dist(r.robots[0].reference)).fold(0.0, f64::max);
    assert!(worst > 0.5, "pushed at most {worst} off the reference");
    let r = &s.robots[0];
    assert!(r.arrived && s.finished, "{r:?}");
    assert!(r.travelled > 40.0 && r.travelled < 45.0, "{}", r.travelled);
    let last = &trace.steps[trace.steps.len() - 1].robots[0];
    assert!(last.position.dist(Vec2::new(50.0, 30.0)) < 0.05, "{last:?}");

    // The same obstacle 20 steps later: the robot is 8 or more units past the crossing.
    let sc = crossing(20.0);
    let (s, _) = run(&sc, &p);
    assert!(s.episodes.is_empty(), "{:?}", s.episodes);
    assert!(s.robots[0].min_clearance[Kind::Dynamic] > sc.d_safe, "{:?}", s.robots[0].min_clearance);
}

#[test]
fn straight_paths_arrive_on_time_and_clearance_matches_the_geometry() {
    // L = 30 along y = 30, a circle of radius 2 centred 5 above the path.
    let body = format!(
        "{}[[static_obstacles]]\nshape = \"circle\"\ncenter = [30.0, 35.0]\nradius = 2.0\n",
        robot("R1", [15.0, 30.0], [45.0, 30.0])
    );
    let sc = scenario(&body);
    let params = sc.robots[0].params;
    let l = 30.0;

    // Untimed: the timing model cruises at 0.8 max_speed and accelerates at 0.8 max_accel.
    // Asserted: ceil(L / max_speed) <= arrival <= ceil(L / (0.8 max_speed)) + 3.
    let (s, trace) = run(&sc, &straight(&sc));
    let m = TimingModel::DEFAULT;
    let arrival = s.robots[0].arrival_step.expect("arrives");
    let bound = (l / (m.cruise_fraction * params.max_speed)).ceil() as u64 + 3;
    assert!(arrival >= (l / params.max_speed).ceil() as u64 && arrival <= bound, "arrived at {arrival}, bound {bound}");
    // Closest approach: 5 - 2 - 0.5.
    let c = s.robots[0].min_clearance;
    assert!((c[Kind::Static] - 2.5).abs() < 0.05, "{c:?}");
    let circle = Shape::Circle { center: Vec2::new(30.0, 35.0), radius: 2.0 };
    let world = Aabb::new(Vec2::new(0.0, 0.0), Vec2::new(60.0, 60.0));
    for (rec, prev) in trace.steps.iter().zip(before(&trace)) {
        let st = &rec.robots[0];
        // A step's clearance is its smallest during the step: along the straight stretch
        // driven since the last step.
        let exact = circle.segment_sdf(prev, st.position) - 0.5;
        let end = circle.sdf(st.position) - 0.5;
        let checked = step_clearance_ok(st.clearance[Kind::Static], exact, end, sc.d_safe, 1e-3);
        assert!(checked.is_ok(), "step {}: static: {checked:?}", rec.step);
        let wall = world.inner_margin(st.position).min(world.inner_margin(prev)) - 0.5;
        let checked =
            step_clearance_ok(st.clearance[Kind::Wall], wall, world.inner_margin(st.position) - 0.5, sc.d_safe, 1e-3);
        assert!(checked.is_ok(), "step {}: wall: {checked:?}", rec.step);
        assert_eq!(st.clearance[Kind::Robot], f64::INFINITY);
        assert_eq!(st.clearance[Kind::Dynamic], f64::INFINITY);
    }
    assert!(s.episodes.is_empty() && s.margin_episodes.is_empty());
    assert!((s.robots[0].travelled - l).abs() < 0.1, "{}", s.robots[0].travelled);

    // Timed at max_speed: the robot needs max_speed / max_accel = 2 steps to get up to
    // speed, so it trails by 1 unit. Asserted: L / max_speed <= arrival <= ceil(L / max_speed) + 3.
    let timed = plan(&sc, vec![path("R1", &[[15.0, 30.0], [45.0, 30.0]], Some(vec![0.0, l / params.max_speed]))]);
    let (s, trace) = run(&sc, &timed);
    let arrival = s.robots[0].arrival_step.expect("arrives");
    assert!((30..=33).contains(&arrival), "arrived at {arrival}");
    assert!(s.robots[0].demands.is_empty(), "{:?}", s.robots[0].demands);
    let top = trace.steps.iter().map(|r| r.robots[0].velocity.norm()).fold(0.0, f64::max);
    assert!(top <= params.max_speed + 1e-4 && top > 0.99, "top speed {top}");
}

/// A robot driving diagonally past the corner (30, 32) of a long box, its path `d` from
/// the corner.
fn corner_run(d: f64) -> (Summary, Trace, Shape) {
    let rect = Shape::Rect { min: Vec2::new(10.0, 28.0), max: Vec2::new(30.0, 32.0) };
    let corner = Vec2::new(30.0, 32.0);
    let n = Vec2::new(1.0, 1.0).normalized();
    let u = Vec2::new(1.0, -1.0).normalized();
    let p0 = corner + n * d;
    let (a, b) = (p0 - u * 12.0, p0 + u * 12.0);
    let body = format!(
        "{}[[static_obstacles]]\nshape = \"rect\"\nmin = [10.0, 28.0]\nmax = [30.0, 32.0]\n",
        robot("R1", [a.x, a.y], [b.x, b.y])
    );
    let sc = scenario(&body);
    let (s, t) = run(&sc, &straight(&sc));
    (s, t, rect)
}

#[test]
fn a_box_corner_is_its_real_boundary_not_a_bounding_circle() {
    let rect = Shape::Rect { min: Vec2::new(10.0, 28.0), max: Vec2::new(30.0, 32.0) };
    let (centre, bounding) = rect.bounding();

    // 1.5 from the corner: 1.0 of clearance to the box, but the line is 9.98 from the
    // centre, inside the bounding circle (10.2) plus the robot's radius.
    let d = 1.5;
    let p0 = Vec2::new(30.0, 32.0) + Vec2::new(1.0, 1.0).normalized() * d;
    let u = Vec2::new(1.0, -1.0).normalized();
    let to_line = coati_model::geom::point_segment_distance(centre, p0 - u * 12.0, p0 + u * 12.0);
    assert!(to_line < bounding + 0.5, "the bounding circle would be hit: {to_line} < {}", bounding + 0.5);
    let (s, trace, rect) = corner_run(d);
    assert!(s.episodes.is_empty(), "{:?}", s.episodes);
    let c = s.robots[0].min_clearance[Kind::Static];
    assert!((c - 1.0).abs() < 0.05, "{c}");
    for (rec, prev) in trace.steps.iter().zip(before(&trace)) {
        let st = &rec.robots[0];
        let exact = rect.segment_sdf(prev, st.position) - 0.5;
        let end = rect.sdf(st.position) - 0.5;
        let checked = step_clearance_ok(st.clearance[Kind::Static], exact, end, 0.2, 1e-3);
        assert!(checked.is_ok(), "step {}: {checked:?}", rec.step);
    }

    // 0.3 from the corner: the robot (radius 0.5) clips the corner itself.
    let (s, _, _) = corner_run(0.3);
    let hits: Vec<_> = s.contacts(Kind::Static).collect();
    assert_eq!(hits.len(), 1, "{:?}", s.episodes);
    // Coming down towards the box, the disk meets the top face just before the corner.
    let q = hits[0].point;
    assert!((q.y - 32.0).abs() < 0.01 && q.x > 29.85 && q.x <= 30.0 + 1e-3, "touches at the corner, not at {q:?}");
    assert!(s.robots[0].arrived);
}

fn crowd() -> (Scenario, Plan) {
    // Four robots crossing through the middle, a box and a dynamic obstacle in the way.
    let body = format!(
        "{}{}{}{}[[static_obstacles]]\nshape = \"rect\"\nmin = [28.0, 20.0]\nmax = [32.0, 24.0]\n\
         [[dynamic_obstacles]]\nid = \"D1\"\nstart = [5.0, 5.0]\ngoal = [55.0, 55.0]\nradius = 1.0\nspeed = 1.2\n",
        robot("R1", [10.0, 30.0], [50.0, 30.0]),
        robot("R2", [50.0, 31.0], [10.0, 29.0]),
        robot("R3", [30.0, 10.0], [30.4, 50.0]),
        robot("R4", [29.0, 50.0], [30.0, 10.0]),
    );
    let sc = scenario(&body);
    let p = straight(&sc);
    (sc, p)
}

#[test]
fn the_same_run_twice_gives_the_same_trace_and_digest() {
    let (sc, p) = crowd();
    let (s1, t1) = run(&sc, &p);
    let (s2, t2) = run(&sc, &p);
    assert!(!s1.episodes.is_empty(), "the crowd should collide");
    assert_eq!(s1.digest, s2.digest);
    assert_eq!(s1.digest.len(), 64);
    assert!(t1 == t2, "traces differ");
    // Anything else gives another digest.
    let opts = SimOptions { substeps: 11, ..SimOptions::default() };
    let (s3, _) = run_with(&sc, &p, &opts);
    assert_ne!(s1.digest, s3.digest);
    // Every step reached the observer, step 0 first, at the starts.
    assert_eq!(t1.steps.len() as u64, s1.steps_simulated + 1);
    for (k, rec) in t1.steps.iter().enumerate() {
        assert_eq!(rec.step, k as u64);
    }
    for (st, r) in t1.steps[0].robots.iter().zip(&sc.robots) {
        assert!(st.position.dist(r.start) < 1e-5);
    }
    // The summary's events are the records' events, in order.
    let flat: Vec<_> = t1.steps.iter().flat_map(|r| r.events.iter().cloned()).collect();
    assert_eq!(flat, s1.events);
    assert_eq!(t1.summary.as_ref(), Some(&s1));
}

/// A run on a worker of a pool of several threads (a run of a batch) steps on a thread of
/// its own: the same trace, records and summary as on the calling thread, every record
/// handed to the observer, and an observer that fails ends the run with its error.
#[test]
fn a_run_on_a_pool_worker_is_the_same_run_and_its_observers_see_every_step() {
    let (sc, p) = crowd();
    let (s1, t1) = run(&sc, &p);
    let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().expect("a pool");
    // Both workers run one at the same time, as a batch does.
    let runs: Vec<(Summary, Trace)> = pool.install(|| {
        use rayon::prelude::*;
        (0..2).into_par_iter().map(|_| run(&sc, &p)).collect()
    });
    for (s2, t2) in &runs {
        assert_eq!(s2.digest, s1.digest);
        assert!(*t2 == t1, "traces differ");
        assert_eq!(t2.steps.len() as u64, s1.steps_simulated + 1);
    }

    struct FailAt(u64, u64);
    impl Observer for FailAt {
        fn step(&mut self, record: &StepRecord) -> Result<(), coati_model::ObserverError> {
            self.1 += 1;
            if record.step == self.0 { Err(format!("full at step {}", record.step).into()) } else { Ok(()) }
        }
        fn finish(&mut self, _: &Summary) -> Result<(), coati_model::ObserverError> {
            Err("finish must not be called after a failed step".into())
        }
    }
    let outcome = pool.install(|| {
        let mut fail = FailAt(5, 0);
        let r = simulate(&sc, &p, &SimOptions::default(), &mut [&mut fail], &Control::NONE);
        (r.map(|s| s.digest).map_err(|e| e.to_string()), fail.1)
    });
    let (result, seen) = outcome;
    let message = result.expect_err("the observer failed");
    assert!(message.contains("full at step 5"), "{message}");
    assert_eq!(seen, 6, "steps 0 to 5 reached the observer");
}

/// Equal up to the last bit or two of each number: serde_json's default float parser is
/// not always exact to the last bit.
fn same_json(a: &serde_json::Value, b: &serde_json::Value, at: &str) {
    use serde_json::Value;
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => {
            let (x, y) = (x.as_f64().unwrap_or(f64::NAN), y.as_f64().unwrap_or(f64::NAN));
            assert!((x - y).abs() <= 1e-14 * x.abs().max(1.0), "{at}: {x} vs {y}");
        }
        (Value::Array(x), Value::Array(y)) => {
            assert_eq!(x.len(), y.len(), "{at}");
            for (k, (x, y)) in x.iter().zip(y).enumerate() {
                same_json(x, y, &format!("{at}[{k}]"));
            }
        }
        (Value::Object(x), Value::Object(y)) => {
            assert_eq!(x.keys().collect::<Vec<_>>(), y.keys().collect::<Vec<_>>(), "{at}");
            for (k, v) in x {
                same_json(v, &y[k], &format!("{at}.{k}"));
            }
        }
        _ => assert_eq!(a, b, "{at}"),
    }
}

#[test]
fn the_trace_round_trips_through_json() {
    let (sc, p) = crowd();
    let (_, trace) = run(&sc, &p);
    let text = serde_json::to_string(&trace).expect("serialises");
    let back: Trace = serde_json::from_str(&text).expect("reads back");
    let (a, b) = (serde_json::to_value(&back).expect("value"), serde_json::to_value(&trace).expect("value"));
    same_json(&a, &b, "trace");
    assert_eq!(back.steps.len(), trace.steps.len());
    assert_eq!(back.summary.as_ref().map(|s| &s.digest), trace.summary.as_ref().map(|s| &s.digest));
    // A lone robot has no other robot and no static obstacle: infinities, written as
    // null and read back as infinity.
    let sc1 = scenario(&robot("R1", [15.0, 30.0], [45.0, 30.0]));
    let (_, lone) = run(&sc1, &straight(&sc1));
    let text = serde_json::to_string(&lone.steps[0]).expect("serialises");
    assert!(text.contains("\"robot_robot\":null") && text.contains("\"robot_static\":null"), "{text}");
    let back: StepRecord = serde_json::from_str(&text).expect("reads back");
    assert_eq!(back.robots[0].clearance[Kind::Robot], f64::INFINITY);
    assert!(serde_json::to_string(&trace).expect("serialises").contains("\"robot_static\""));
}

#[test]
fn a_timed_plan_too_fast_for_the_robot_is_executed_and_flagged() {
    let sc = scenario(&robot("R1", [15.0, 30.0], [45.0, 30.0]));
    // 30 units in 10 steps asks for speed 3 with max_speed 1.
    let p = plan(&sc, vec![path("R1", &[[15.0, 30.0], [45.0, 30.0]], Some(vec![0.0, 10.0]))]);
    let (s, trace) = run(&sc, &p);
    let r = &s.robots[0];
    let speed = r.demands.iter().find(|d| d.kind == DemandKind::Speed).expect("a speed demand");
    assert_eq!((speed.segment, speed.required, speed.limit), (0, 3.0, 1.0));
    assert!(r.demands.iter().any(|d| d.kind == DemandKind::Accel && d.segment == 0), "{:?}", r.demands);
    // Physics allows max_speed: 30 units take at least 30 steps.
    assert!(r.arrived);
    let arrival = r.arrival_step.unwrap_or(0);
    assert!((30..=34).contains(&arrival), "arrived at {arrival}");
    let top = trace.steps.iter().map(|st| st.robots[0].velocity.norm()).fold(0.0, f64::max);
    assert!(top <= 1.0 + 1e-4, "{top}");
    // An untimed plan asks nothing.
    let (s, _) = run(&sc, &straight(&sc));
    assert!(s.robots[0].demands.is_empty());
}

#[test]
fn bad_options_and_plans_are_errors_that_name_the_problem() {
    let sc = scenario(&robot("R1", [15.0, 30.0], [45.0, 30.0]));
    let p = straight(&sc);
    let error = |opts: SimOptions| {
        simulate(&sc, &p, &opts, &mut [], &Control::NONE).err().map(|e| e.to_string()).unwrap_or_default()
    };
    assert_eq!(
        error(SimOptions { substeps: 0, ..SimOptions::default() }),
        "substeps: must be at least 1 (physics steps per step), got 0"
    );
    assert_eq!(
        error(SimOptions { arrival_tolerance: f64::NAN, ..SimOptions::default() }),
        "arrival_tolerance: must be a positive finite number, got NaN"
    );
    let e = simulate(&sc, &p, &SimOptions { max_steps: Some(0), ..SimOptions::default() }, &mut [], &Control::NONE)
        .unwrap_err();
    assert_eq!(
        e.describe(OptionNames::Flags),
        "--max-steps: must be at least 1, got 0; leave it unset for the default"
    );
    let wrong = plan(&sc, vec![path("R1", &[[15.0, 30.0], [40.0, 30.0]], None)]);
    let e = simulate(&sc, &wrong, &SimOptions::default(), &mut [], &Control::NONE);
    assert!(matches!(&e, Err(SimError::Plan(_))), "{e:?}");
    assert!(e.err().map(|e| e.to_string()).unwrap_or_default().contains("goal"));
}

#[test]
fn a_robot_against_a_wall_is_a_wall_contact_and_the_run_stops_at_rest() {
    // Goal right at the wall's reach: the path ends with the disk touching x = 60.
    let sc = scenario(&robot("R1", [50.0, 30.0], [59.5, 30.0]));
    let (s, trace) = run(&sc, &straight(&sc));
    let walls: Vec<_> = s.contacts(Kind::Wall).collect();
    assert_eq!(walls.len(), 1, "{:?}", s.episodes);
    assert_eq!(walls[0].b, "wall-xmax");
    assert!((walls[0].point.x - 60.0).abs() < 0.05, "{:?}", walls[0].point);
    assert!(s.finished && s.robots[0].arrived);
    let last = &trace.steps[trace.steps.len() - 1].robots[0];
    assert!(last.velocity.norm() < SimOptions::default().rest_speed);
    // A wall is not held to d_safe.
    assert!(s.margin_episodes.is_empty(), "{:?}", s.margin_episodes);
    assert!(
        s.steps_simulated
            < default_max_steps(&[Trajectory::for_plan(&straight(&sc).robots[0], &sc.robots[0].params)], 0.0)
    );
}

#[test]
fn a_pair_that_touches_again_within_one_step_is_one_episode() {
    use crate::world::{Body, Touch};
    let body = format!("{}{}", robot("R1", [15.0, 30.0], [45.0, 30.0]), robot("R2", [15.0, 40.0], [45.0, 40.0]));
    let sc = scenario(&body);
    let p = straight(&sc);
    let opts = SimOptions::default(); // 10 physics steps per step
    let exec = Execution::new(&sc, &p, &opts, &NoiseOptions::default()).unwrap_or_else(|e| panic!("{e}"));
    let mut run = Run::new(&exec, &NoiseOptions::default(), Trial::default());
    let _ = run.first_step();
    let pair = (Body::Robot(0), Body::Robot(1));
    let touch = |started: bool| Touch { started, pair, point: Some(Vec2::new(1.0, 2.0)) };
    let mut events = Vec::new();
    let at = |run: &mut Run, g: u64, started: bool, events: &mut Vec<Event>| {
        run.touch(g.div_ceil(10), g, touch(started), events);
    };
    at(&mut run, 3, true, &mut events); // step 1
    at(&mut run, 8, false, &mut events);
    at(&mut run, 18, true, &mut events); // 10 physics steps later: the same episode
    at(&mut run, 25, false, &mut events); // step 3
    let (rec, _) = run.end_step(3, std::mem::take(&mut events));
    assert!(rec.events.iter().all(|e| !matches!(e, Event::ContactEnded { .. })), "{:?}", rec.events);
    // At the end of step 4, 15 physics steps after the separation, it is final.
    let (rec, _) = run.end_step(4, Vec::new());
    let ended: Vec<_> = rec.events.iter().filter(|e| matches!(e, Event::ContactEnded { .. })).collect();
    assert_eq!(ended.len(), 1, "{:?}", rec.events);
    assert_eq!(ended[0].step(), 3);
    at(&mut run, 47, true, &mut events); // step 5: a new episode
    assert_eq!(run.contacts.episodes.len(), 2, "{:?}", run.contacts.episodes);
    assert_eq!((run.contacts.episodes[0].start_step, run.contacts.episodes[0].end_step), (1, Some(3)));
    assert_eq!((run.contacts.episodes[1].start_step, run.contacts.episodes[1].end_step), (5, None));
    assert_eq!(run.contacts.episodes[0].point, Vec2::new(1.0, 2.0));
    assert_eq!(run.contacts.counts[0][Kind::Robot], 2);
    assert_eq!(run.contacts.counts[1][Kind::Robot], 2);
    // 11 physics steps apart is no longer within one step.
    at(&mut run, 50, false, &mut events);
    at(&mut run, 61, true, &mut events);
    assert_eq!(run.contacts.episodes.len(), 3);
    assert_eq!(run.contacts.episodes[1].end_step, Some(5));
}

/// How far the measured closest approach of a pass may be from the nominal motion's. Both
/// robots track a timed reference with a feed-forward velocity and a proportional
/// correction (gain 1 per step): they lag behind it while they accelerate at the start,
/// by the same amount, and the lag decays as e^-t once they are up to speed, so 19 steps
/// later it is below 1e-6; laterally they follow the reference exactly. What is left is
/// rapier's f32 positions (about 1e-5 at these coordinates) and the solver's nudges.
pub(crate) const PASS_TOLERANCE: f64 = 1e-3;

// Found when clearances were measured once per step: two robots passing fast were
// closest between two measurements, so a margin broken by 0.1 (2.9 apart: 0.9 of
// clearance against d_safe = 1) was reported as 1.068 and the plan passed as clean, and a
// pass that touched (1.9 apart) was reported as a contact with a clearance of 0.147.
#[test]
fn a_pass_between_two_measurements_is_seen_at_its_closest() {
    for (offset, margin_broken) in [(2.9, true), (2.5, true), (2.05, true), (3.05, false)] {
        let s = passing(offset, 0.55);
        let c = s.robots[0].min_clearance[Kind::Robot];
        assert!((c - (offset - 2.0)).abs() < PASS_TOLERANCE, "offset {offset}: {c}");
        assert_eq!(s.robots[1].min_clearance[Kind::Robot], c, "offset {offset}: the same from both");
        assert!(s.episodes.is_empty(), "offset {offset}: {:?}", s.episodes);
        let margins: Vec<_> = s.margin_episodes.iter().filter(|m| m.kind == Kind::Robot).collect();
        assert_eq!(margins.len(), if margin_broken { 2 } else { 0 }, "offset {offset}: {margins:?}");
        if margin_broken {
            // 0.55 of the way through step 20: its sixth physics step, for both robots.
            assert_eq!((margins[0].min_step, margins[0].min_substep), (20, 6), "{margins:?}");
            assert!((margins[0].min - c).abs() < 1e-12);
        }
    }
    // 1.9 apart they overlap: one contact, and the clearance it reports is its depth.
    let s = passing(1.9, 0.55);
    assert_eq!(s.episodes.len(), 1, "{:?}", s.episodes);
    let (depth, c) = (s.episodes[0].depth, s.robots[0].min_clearance[Kind::Robot]);
    assert!(depth < 0.0 && c <= depth, "depth {depth}, clearance {c}");
}
