//! Plan format v1 (`coati-plan/1`, JSON): one path per robot, optionally timed.
//!
//! Any planner may write these files; [`Plan::parse`] reads them and [`Plan::check`]
//! says whether a plan fits its scenario, naming the robot and the waypoint when not.

use crate::geom::{Vec2, polyline_length};
use crate::input::{InputError, JsonFormat, Problem, read_json, repeated_ids, write_json};
use crate::scenario::Scenario;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet};

pub const PLAN_FORMAT: &str = "coati-plan/1";
const FORMAT: JsonFormat = JsonFormat { tag: PLAN_FORMAT, what: "plan" };

/// How close (map units) a plan's first and last waypoints must be to the scenario's
/// start and goal: tools that print coordinates rounded to a few decimals still fit.
pub const ENDPOINT_TOLERANCE: f64 = 1e-3;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Plan {
    pub format: String,
    pub scenario: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub planner: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
    /// The planner's settings, free-form; sorted keys keep the bytes stable.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub options: BTreeMap<String, serde_json::Value>,
    pub robots: Vec<RobotPlan>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub objective: Option<Objective>,
    /// Best objective value after each iteration, for iterative planners.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub convergence: Option<Vec<f64>>,
}

/// One robot's path, optionally timed: what every planner returns for each robot.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotPlan {
    pub id: String,
    pub waypoints: Vec<Vec2>,
    /// Step at which the robot is at each waypoint; without it the timing model applies.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub times: Option<Vec<f64>>,
    /// How a timed robot moves between consecutive waypoints: at constant velocity (the
    /// default, not written) or starting and ending each segment at rest. Only with `times`.
    #[serde(default, skip_serializing_if = "Motion::is_constant")]
    pub motion: Motion,
}

/// How a timed path moves between its waypoints.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Motion {
    /// Constant velocity from each waypoint to the next (the velocity jumps at waypoints).
    #[default]
    ConstantVelocity,
    /// From rest to rest on every segment: constant acceleration for the first half of its
    /// duration, the same braking for the second, so the velocity never jumps. Two robots
    /// whose segments share their times keep the relative geometry of constant velocity:
    /// both are the same fraction of the way along at every instant.
    StopAtWaypoints,
}

impl Motion {
    pub fn is_constant(&self) -> bool {
        *self == Motion::ConstantVelocity
    }

    pub fn name(&self) -> &'static str {
        match self {
            Motion::ConstantVelocity => "constant-velocity",
            Motion::StopAtWaypoints => "stop-at-waypoints",
        }
    }
}

impl RobotPlan {
    pub fn new(id: &str, waypoints: Vec<Vec2>, times: Option<Vec<f64>>) -> RobotPlan {
        RobotPlan { id: id.to_string(), waypoints, times, motion: Motion::ConstantVelocity }
    }

    /// The same path moving as `motion` says between its waypoints.
    pub fn with_motion(self, motion: Motion) -> RobotPlan {
        RobotPlan { motion, ..self }
    }

    pub fn length(&self) -> f64 {
        polyline_length(&self.waypoints)
    }
}

/// The terms of an objective value (Eq. 5: length plus penalties).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Objective {
    pub total: f64,
    pub length: f64,
    #[serde(rename = "static")]
    pub static_: f64,
    pub robot: f64,
    pub dynamic: f64,
}

impl Plan {
    /// A plan of `robots` for the scenario named `scenario`, from no planner in particular.
    pub fn new(scenario: &str, robots: Vec<RobotPlan>) -> Plan {
        Plan {
            format: PLAN_FORMAT.to_string(),
            scenario: scenario.to_string(),
            planner: None,
            seed: None,
            options: BTreeMap::new(),
            robots,
            objective: None,
            convergence: None,
        }
    }

    /// Reads a plan file's text. `source` names the file in messages.
    pub fn parse(text: &str, source: &str) -> Result<Plan, InputError> {
        read_json(text, source, FORMAT)
    }

    /// Serialises the plan with two-space indentation; the same plan gives the same bytes.
    pub fn to_json(&self) -> String {
        write_json(self)
    }

    pub fn robot(&self, id: &str) -> Option<&RobotPlan> {
        self.robots.iter().find(|r| r.id == id)
    }

    /// Each robot id's first path, for looking up every robot of a large plan without
    /// searching the list each time ([`Plan::robot`] for each of 10,000 robots compares
    /// 5·10^7 ids).
    pub fn by_id(&self) -> BTreeMap<&str, &RobotPlan> {
        let mut map = BTreeMap::new();
        for rp in &self.robots {
            map.entry(rp.id.as_str()).or_insert(rp);
        }
        map
    }

    /// Whether the plan fits `scenario`: every robot exactly once, paths from its start to its
    /// goal, finite coordinates, times (when given) one per waypoint, finite, not negative
    /// and strictly increasing. `source` names the plan file in messages.
    ///
    /// One function: one pass over the plan's robots collects every problem of the file,
    /// each rule commented where it is checked.
    pub fn check(&self, scenario: &Scenario, source: &str) -> Result<(), InputError> {
        let mut problems = Vec::new();
        let mut bad = |entry: String, message: String| problems.push(Problem { position: None, entry, message });
        if self.scenario != scenario.name {
            bad(
                "scenario".into(),
                format!(
                    "is {:?} but the scenario file is {:?}; run the plan against its own scenario",
                    self.scenario, scenario.name
                ),
            );
        }
        let repeats = repeated_ids(self.robots.iter().map(|rp| rp.id.as_str()));
        let mut scenario_robots = BTreeMap::new();
        for r in &scenario.robots {
            scenario_robots.entry(r.id.as_str()).or_insert(r);
        }
        for (i, rp) in self.robots.iter().enumerate() {
            let entry = format!("robots[{i}] ({})", rp.id);
            if let Some(first) = repeats.get(&i) {
                bad(
                    entry.clone(),
                    format!("robot {} appears twice (also robots[{first}]); give one path per robot", rp.id),
                );
                continue;
            }
            let Some(robot) = scenario_robots.get(rp.id.as_str()) else {
                let known: Vec<&str> = scenario.robots.iter().map(|r| r.id.as_str()).collect();
                bad(entry, format!("unknown robot id {:?}; the scenario's robots are {}", rp.id, known.join(", ")));
                continue;
            };
            if rp.waypoints.is_empty() {
                bad(format!("{entry}.waypoints"), "is empty; a path needs at least its start".into());
                continue;
            }
            for (k, w) in rp.waypoints.iter().enumerate() {
                if !w.is_finite() {
                    bad(format!("{entry}.waypoints[{k}]"), format!("[{}, {}] is not finite", w.x, w.y));
                }
            }
            let (first, last) = (rp.waypoints[0], rp.waypoints[rp.waypoints.len() - 1]);
            if first.dist(robot.start) > ENDPOINT_TOLERANCE {
                bad(
                    format!("{entry}.waypoints[0]"),
                    format!(
                        "[{}, {}] is not the robot's start [{}, {}]; a path begins at its start",
                        first.x, first.y, robot.start.x, robot.start.y
                    ),
                );
            }
            if last.dist(robot.goal) > ENDPOINT_TOLERANCE {
                let k = rp.waypoints.len() - 1;
                bad(
                    format!("{entry}.waypoints[{k}]"),
                    format!(
                        "[{}, {}] is not the robot's goal [{}, {}]; a path ends at its goal",
                        last.x, last.y, robot.goal.x, robot.goal.y
                    ),
                );
            }
            if rp.times.is_none() && !rp.motion.is_constant() {
                // Without times the timing model moves the robot; a motion has nothing to shape.
                bad(
                    format!("{entry}.motion"),
                    format!("is {:?} but the robot has no times; give times, or leave motion out", rp.motion.name()),
                );
            }
            if let Some(times) = &rp.times {
                if times.len() != rp.waypoints.len() {
                    bad(
                        format!("{entry}.times"),
                        format!(
                            "has {} entries for {} waypoints; give one time per waypoint",
                            times.len(),
                            rp.waypoints.len()
                        ),
                    );
                    continue;
                }
                for (k, &t) in times.iter().enumerate() {
                    if !t.is_finite() || t < 0.0 {
                        bad(format!("{entry}.times[{k}]"), format!("{t} must be a finite, non-negative step"));
                    } else if k > 0 && t <= times[k - 1] {
                        bad(
                            format!("{entry}.times[{k}]"),
                            format!(
                                "{t} does not come after {} at waypoint {}; times must increase (repeat a waypoint with a later time to wait)",
                                times[k - 1],
                                k - 1
                            ),
                        );
                    }
                }
            }
        }
        let given: BTreeSet<&str> = self.robots.iter().map(|rp| rp.id.as_str()).collect();
        for robot in &scenario.robots {
            if !given.contains(robot.id.as_str()) {
                bad(
                    "robots".into(),
                    format!("robot {} of the scenario has no path; add an entry with \"id\": {:?}", robot.id, robot.id),
                );
            }
        }
        InputError::check(source, problems)
    }

    /// Paths in the scenario's robot order (call after [`Plan::check`]).
    pub fn ordered<'a>(&'a self, scenario: &Scenario) -> Vec<&'a RobotPlan> {
        let by_id = self.by_id();
        scenario.robots.iter().filter_map(|r| by_id.get(r.id.as_str()).copied()).collect()
    }

    pub fn total_length(&self) -> f64 {
        self.robots.iter().map(RobotPlan::length).sum()
    }
}

/// The paper's Tables 1 and 2 for one plan: each robot's planned length and nominal steps
/// (`ceil(length / max_speed)`), in scenario order, and their totals.
#[derive(Clone, Debug, PartialEq)]
pub struct Nominal {
    /// Per robot, in scenario order: (planned length, nominal steps); a robot the plan has no
    /// path for counts 0.
    pub robots: Vec<(f64, u64)>,
    pub total_length: f64,
    pub total_steps: u64,
}

impl Plan {
    /// The nominal table of this plan for `scenario`'s robots.
    pub fn nominal(&self, scenario: &Scenario) -> Nominal {
        let by_id = self.by_id();
        let robots: Vec<(f64, u64)> = scenario
            .robots
            .iter()
            .map(|r| {
                let len = by_id.get(r.id.as_str()).map(|rp| rp.length()).unwrap_or(0.0);
                (len, nominal_steps(len, r.params.max_speed))
            })
            .collect();
        let (mut total_length, mut total_steps) = (0.0, 0);
        for &(len, steps) in &robots {
            total_length += len;
            total_steps += steps;
        }
        Nominal { robots, total_length, total_steps }
    }
}

/// Steps a robot needs for a path of `length` at `max_speed`, ceil(length / max_speed):
/// the paper's Table 1 (a path a hair's breadth over a whole number of steps counts that
/// number, not one more).
pub fn nominal_steps(length: f64, max_speed: f64) -> u64 {
    (length / max_speed - 1e-9).ceil().max(0.0) as u64
}

/// The name of one run's outputs: `<scenario>-<planner>-s<seed>` (`external` for a plan
/// that names no planner, no `-s<seed>` for one without a seed).
pub fn run_id(scenario: &str, planner: Option<&str>, seed: Option<u64>) -> String {
    let planner = planner.unwrap_or("external");
    match seed {
        Some(s) => format!("{scenario}-{planner}-s{s}"),
        None => format!("{scenario}-{planner}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::with_world;

    fn sc() -> Scenario {
        with_world(
            20.0,
            20.0,
            "[[robots]]\nid = \"R1\"\nstart = [2.0, 2.0]\ngoal = [18.0, 2.0]\n[[robots]]\nid = \"R2\"\nstart = [2.0, 18.0]\ngoal = [18.0, 18.0]\n",
        )
    }

    const GOOD: &str = r#"{"format": "coati-plan/1", "scenario": "t", "robots": [
        {"id": "R1", "waypoints": [[2, 2], [10, 5], [18, 2]], "times": [0, 10, 20]},
        {"id": "R2", "waypoints": [[2, 18], [18, 18]]}]}"#;

    fn problems(text: &str) -> Vec<String> {
        let plan = Plan::parse(text, "p.json").unwrap();
        plan.check(&sc(), "p.json")
            .unwrap_err()
            .problems
            .iter()
            .map(|p| format!("{}: {}", p.entry, p.message))
            .collect()
    }

    #[test]
    fn minimal_plan_fits_and_round_trips() {
        let plan = Plan::parse(GOOD, "p.json").unwrap();
        plan.check(&sc(), "p.json").unwrap();
        assert_eq!(plan.robots[0].waypoints[1], Vec2::new(10.0, 5.0));
        assert_eq!(Plan::parse(&plan.to_json(), "again").unwrap(), plan);
    }

    #[test]
    fn plans_that_do_not_fit_name_robot_and_waypoint() {
        let cases = [
            (
                GOOD.replace("\"R2\"", "\"R9\""),
                "robots[1] (R9): unknown robot id \"R9\"; the scenario's robots are R1, R2",
            ),
            (GOOD.replace("\"R2\"", "\"R9\""), "robots: robot R2 of the scenario has no path"),
            (
                GOOD.replace("[[2, 2], [10, 5]", "[[3, 2], [10, 5]"),
                "robots[0] (R1).waypoints[0]: [3, 2] is not the robot's start [2, 2]",
            ),
            (
                GOOD.replace("[10, 5], [18, 2]]", "[10, 5], [18, 3]]"),
                "robots[0] (R1).waypoints[2]: [18, 3] is not the robot's goal [18, 2]",
            ),
            (
                GOOD.replace("[0, 10, 20]", "[0, 10, 10]"),
                "robots[0] (R1).times[2]: 10 does not come after 10 at waypoint 1",
            ),
            (GOOD.replace("[0, 10, 20]", "[0, 10]"), "robots[0] (R1).times: has 2 entries for 3 waypoints"),
            (
                GOOD.replace("[0, 10, 20]", "[-1, 10, 20]"),
                "robots[0] (R1).times[0]: -1 must be a finite, non-negative step",
            ),
            (
                GOOD.replace("\"scenario\": \"t\"", "\"scenario\": \"other\""),
                "scenario: is \"other\" but the scenario file is \"t\"",
            ),
            (GOOD.replace("\"R2\"", "\"R1\""), "robots[1] (R1): robot R1 appears twice (also robots[0])"),
        ];
        for (text, expected) in cases {
            let got = problems(&text);
            assert!(got.iter().any(|p| p.starts_with(expected)), "expected {expected:?} in {got:#?}");
        }
    }

    #[test]
    fn foreign_and_malformed_files() {
        let e = Plan::parse("{\"format\": \"coati-report/1\"}", "p.json").unwrap_err();
        assert_eq!(
            e.to_string(),
            "p.json: 1 problem\n  p.json: format: is \"coati-report/1\"; expected \"coati-plan/1\" (a plan)"
        );
        let e = Plan::parse("{\"format\": \"coati-plan/1\",\n \"robots\": [}", "p.json").unwrap_err();
        assert!(e.to_string().starts_with("p.json: 1 problem\n  p.json:2:13: malformed JSON"), "{e}");
        let e = Plan::parse(
            "{\"format\": \"coati-plan/1\", \"scenario\": \"t\", \"robots\": [{\"id\": \"R1\", \"waypoint\": []}]}",
            "p.json",
        )
        .unwrap_err();
        assert!(
            e.to_string().contains("unknown field `waypoint`, expected one of `id`, `waypoints`, `times`, `motion`"),
            "{e}"
        );
    }
}
