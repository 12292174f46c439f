//! Reports from real simulator runs: verdicts, exit codes of the `sim` gate, and every
//! bundled scenario executed to the end with the planners of the paper.

use crate::common::*;

/// One robot driving through a circle, or around it.
const SCENARIO: &str = r#"name = "one-circle"
[world]
min = [0.0, 0.0]
max = [40.0, 20.0]
[robot]
radius = 1.0
max_speed = 1.0
max_accel = 0.5
[safety]
d_safe = 1.0
[[robots]]
id = "R1"
start = [2.0, 10.0]
goal = [38.0, 10.0]
[[static_obstacles]]
shape = "circle"
center = [20.0, 10.0]
radius = 3.0
"#;

fn report(dir: &std::path::Path, waypoints: &str) -> (i32, serde_json::Value, String) {
    let sc = write(dir, "s.toml", SCENARIO);
    let plan = write(
        dir,
        "p.json",
        &format!(
            "{{\"format\": \"coati-plan/1\", \"scenario\": \"one-circle\", \"robots\": [{{\"id\": \"R1\", \"waypoints\": {waypoints}}}]}}"
        ),
    );
    let rep = dir.join("r.json");
    let o = coati(&["sim", &sc, "--plan", &plan, "--report", rep.to_str().unwrap(), "--no-rrd"]);
    let json =
        std::fs::read_to_string(&rep).map(|t| serde_json::from_str(&t).unwrap()).unwrap_or(serde_json::Value::Null);
    (code(&o), json, stdout(&o) + &stderr(&o))
}

#[test]
fn a_known_robot_static_contact_fails_the_gate_and_a_clean_plan_passes() {
    let dir = tempdir();
    let (code1, r, text) = report(dir.path(), "[[2, 10], [38, 10]]");
    assert_eq!(code1, 1, "{text}");
    assert_eq!(r["verdict"]["collision_free"], false);
    assert_eq!(r["contacts"]["robot_static"], 1);
    assert!(
        r["events"]
            .as_array()
            .unwrap()
            .iter()
            .any(|e| e["kind"] == "contact_started" && e["a"] == "R1" && e["b"] == "S1"),
        "{r}"
    );
    assert!(text.contains("VIOLATION"), "{text}");

    let (code2, r, text) = report(dir.path(), "[[2, 10], [14, 17.5], [26, 17.5], [38, 10]]");
    assert_eq!(code2, 0, "{text}");
    assert_eq!(r["verdict"], serde_json::json!({"collision_free": true, "margins_ok": true, "all_arrived": true}));
    assert_eq!(r["contacts"]["robot_static"], 0);
    assert!(r["min_clearance"]["robot_static"].as_f64().unwrap() >= 1.0, "{r}");
    assert_eq!(r["scenario"], "one-circle");
    assert_eq!(r["planner"], "external");
}

#[test]
fn reports_repeat_exactly_but_for_the_timings() {
    let dir = tempdir();
    let (_, a, _) = report(dir.path(), "[[2, 10], [14, 17.5], [26, 17.5], [38, 10]]");
    let (_, b, _) = report(dir.path(), "[[2, 10], [14, 17.5], [26, 17.5], [38, 10]]");
    let strip = |mut v: serde_json::Value| {
        v.as_object_mut().unwrap().remove("timing_ms");
        v
    };
    assert_eq!(strip(a.clone()), strip(b));
    assert_eq!(a["trace_digest"].as_str().unwrap().len(), 64);
}

#[test]
fn every_bundled_scenario_runs_to_the_end_with_the_papers_planners() {
    let dir = tempdir();
    for name in ["seed12", "akay2023-s1", "akay2023-s2", "circle8", "corridor-swap"] {
        let out = dir.path().join(name);
        let o = coati(&[
            "run",
            scenario(name).to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--iterations",
            "50",
            "--no-rrd",
        ]);
        assert_eq!(code(&o), 0, "{name}: {}", stderr(&o));
        for planner in ["coa", "astar"] {
            let r: serde_json::Value = serde_json::from_str(
                &std::fs::read_to_string(out.join(format!("{name}-{planner}-s1.report.json"))).unwrap(),
            )
            .unwrap();
            let steps = r["steps_simulated"].as_u64().unwrap();
            assert!(steps > 0, "{name} {planner}");
            for robot in r["robots"].as_array().unwrap() {
                if robot["arrived"] == true {
                    assert!(robot["arrival_step"].as_u64().unwrap() <= steps);
                }
            }
        }
    }
}
