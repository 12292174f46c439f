//! Degenerate but valid inputs: one robot that stays put, no static obstacles in its way,
//! a rectangle touching the world's edge, a dynamic obstacle that never moves, plans of a
//! single segment and plans that wait.

use crate::common::*;

const BODY: &str = r#"[[robots]]
id = "R1"
start = [5.0, 25.0]
goal = [5.0, 25.0]
[[robots]]
id = "R2"
start = [5.0, 5.0]
goal = [35.0, 5.0]
[[static_obstacles]]
shape = "rect"
min = [18.0, 12.0]
max = [22.0, 30.0]
[[dynamic_obstacles]]
id = "D1"
start = [30.0, 20.0]
goal = [30.0, 20.0]
radius = 1.5
speed = 0.5
"#;

fn scenario_file(dir: &std::path::Path) -> String {
    write(dir, "s.toml", &scenario_text("degenerate", [40.0, 30.0], 1.0, BODY))
}

#[test]
fn every_planner_handles_the_degenerate_scenario() {
    let dir = tempdir();
    let sc = scenario_file(dir.path());
    let out = dir.path().join("out");
    let o = coati(&[
        "run",
        &sc,
        "--planner",
        "coa",
        "--planner",
        "astar",
        "--planner",
        "thetastar",
        "--planner",
        "prioritized",
        "--iterations",
        "30",
        "--out",
        out.to_str().unwrap(),
        "--no-rrd",
        "--check",
    ]);
    let text = stdout(&o);
    for planner in ["coa", "astar", "thetastar", "prioritized"] {
        let r = json(&out.join(format!("degenerate-{planner}-s1.report.json")));
        if planner == "coa" {
            // COA moves every intermediate waypoint, R1's too: after 30 iterations its path
            // still wanders a little, but it comes back.
            assert_eq!(r["robots"][0]["arrived"], true, "{planner}");
        } else {
            assert_eq!(r["robots"][0]["arrival_step"], 0, "{planner}: R1 is at its goal from the start");
            assert_eq!(r["robots"][0]["planned_length"], 0.0, "{planner}");
        }
        assert_eq!(r["robots"][1]["arrived"], true, "{planner}: {text}");
        assert_eq!(r["contacts"]["robot_static"], 0, "{planner}");
    }
    assert_eq!(code(&o), 0, "every plan is clean: {text}");
}

#[test]
fn a_single_segment_and_a_plan_that_waits_are_executed() {
    let dir = tempdir();
    let sc = scenario_file(dir.path());
    let cases = [
        ("single", r#"[{"id": "R1", "waypoints": [[5, 25]]}, {"id": "R2", "waypoints": [[5, 5], [35, 5]]}]"#, 0),
        (
            "waiting",
            r#"[{"id": "R1", "waypoints": [[5, 25], [5, 25]], "times": [0, 5]}, {"id": "R2", "waypoints": [[5, 5], [5, 5], [35, 5]], "times": [0, 20, 60]}]"#,
            20,
        ),
    ];
    for (name, robots, leave) in cases {
        let plan = write(
            dir.path(),
            &format!("{name}.json"),
            &format!("{{\"format\": \"coati-plan/1\", \"scenario\": \"degenerate\", \"robots\": {robots}}}"),
        );
        let rep = dir.path().join(format!("{name}.report.json"));
        let trace = dir.path().join(format!("{name}.trace.json"));
        let o = coati(&[
            "sim",
            &sc,
            "--plan",
            &plan,
            "--report",
            rep.to_str().unwrap(),
            "--trace",
            trace.to_str().unwrap(),
            "--no-rrd",
        ]);
        assert_eq!(code(&o), 0, "{name}: {}{}", stdout(&o), stderr(&o));
        let t = json(&trace);
        // R2 is still at its start at the step it was told to wait until.
        let x = t["steps"][leave]["robots"][1]["position"][0].as_f64().unwrap();
        assert!((x - 5.0).abs() < 0.05, "{name}: R2 at x = {x} at step {leave}");
        let r = json(&rep);
        assert!(r["robots"][1]["arrival_step"].as_u64().unwrap() > leave as u64 + 30, "{name}: {r}");
    }
}
