//! What the simulator's unit tests share: scenarios from a few lines of TOML, plans from
//! lists of points, and runs that keep their trace.

use crate::{Plan, Scenario, SimOptions, Summary, Trace, TraceCollector, simulate};
use coati_planner::{RobotPlan, Vec2};

/// A scenario the test knows to be valid: a world from the origin to `max`, robots of
/// `radius` (max speed 1, max accel 0.5), `d_safe`, then `body`. A problem is a bug in
/// the test.
pub(crate) fn scenario(max: [f64; 2], radius: f64, d_safe: f64, body: &str) -> Scenario {
    let text = format!(
        "name = \"t\"\n[world]\nmin = [0.0, 0.0]\nmax = [{:?}, {:?}]\n[robot]\nradius = {radius:?}\nmax_speed = 1.0\nmax_accel = 0.5\n[safety]\nd_safe = {d_safe:?}\n{body}",
        max[0], max[1]
    );
    match Scenario::parse(&text, "test") {
        Ok(p) => p.scenario,
        Err(e) => panic!("{e}"),
    }
}

/// A `[[robots]]` entry.
pub(crate) fn robot(id: &str, start: [f64; 2], goal: [f64; 2]) -> String {
    format!(
        "[[robots]]\nid = \"{id}\"\nstart = [{:?}, {:?}]\ngoal = [{:?}, {:?}]\n",
        start[0], start[1], goal[0], goal[1]
    )
}

/// One robot's path through `points`, timed when `times` is given.
pub(crate) fn path(id: &str, points: &[[f64; 2]], times: Option<Vec<f64>>) -> RobotPlan {
    RobotPlan::new(id, points.iter().map(|&p| Vec2::from(p)).collect(), times)
}

pub(crate) fn plan(sc: &Scenario, robots: Vec<RobotPlan>) -> Plan {
    Plan::new(&sc.name, robots)
}

/// Every robot straight from its start to its goal, untimed.
pub(crate) fn straight(sc: &Scenario) -> Plan {
    plan(sc, sc.robots.iter().map(|r| RobotPlan::new(&r.id, vec![r.start, r.goal], None)).collect())
}

/// The run's summary and its whole trace.
pub(crate) fn run_with(sc: &Scenario, p: &Plan, opts: &SimOptions) -> (Summary, Trace) {
    let mut collector = TraceCollector::new();
    let summary = match simulate(sc, p, opts, &mut [&mut collector]) {
        Ok(s) => s,
        Err(e) => panic!("{e}"),
    };
    (summary, collector.into_trace())
}

pub(crate) fn run(sc: &Scenario, p: &Plan) -> (Summary, Trace) {
    run_with(sc, p, &SimOptions::default())
}
