//! Reports from real simulator runs: verdicts, exit codes of the `sim` gate, and every
//! bundled scenario executed to the end with the planners of the paper.

use crate::common::*;

/// One robot driving through a circle, or around it.
const BODY: &str = r#"[[robots]]
id = "R1"
start = [2.0, 10.0]
goal = [38.0, 10.0]
[[static_obstacles]]
shape = "circle"
center = [20.0, 10.0]
radius = 3.0
"#;

fn report(dir: &std::path::Path, waypoints: &str) -> (i32, serde_json::Value, String) {
    let sc = write(dir, "s.toml", &scenario_text("one-circle", [40.0, 20.0], 1.0, BODY));
    let plan = write(
        dir,
        "p.json",
        &format!(
            "{{\"format\": \"coati-plan/1\", \"scenario\": \"one-circle\", \"robots\": [{{\"id\": \"R1\", \"waypoints\": {waypoints}}}]}}"
        ),
    );
    let rep = dir.join("r.json");
    let o = coati(&["sim", &sc, "--plan", &plan, "--report", rep.to_str().unwrap(), "--no-rrd"]);
    let report = if rep.exists() { json(&rep) } else { serde_json::Value::Null };
    (code(&o), report, stdout(&o) + &stderr(&o))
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

/// Every bundled scenario with the paper's two planners, executed to the end. No robot
/// beats its limits in physics: it cannot arrive before its straight start–goal distance
/// (less the arrival tolerance) at `max_speed` allows, nor drive less than that. A*'s plans
/// are deterministic, and their contact episodes are the known ones (robot-robot,
/// robot-static, robot-dynamic, robot-wall), the same as in the committed baselines.
#[test]
fn every_bundled_scenario_runs_to_the_end_with_the_papers_planners() {
    let astar_contacts = [
        ("seed12", [3, 0, 0, 0]),
        ("akay2023-s1", [2, 0, 0, 0]),
        ("akay2023-s2", [1, 0, 0, 0]),
        ("circle8", [19, 0, 0, 0]),
        ("corridor-swap", [16, 9, 0, 0]),
    ];
    let dir = tempdir();
    for (name, contacts) in astar_contacts {
        let out = dir.path().join(name);
        let file = scenario(name);
        let o =
            coati(&["run", file.to_str().unwrap(), "--out", out.to_str().unwrap(), "--iterations", "50", "--no-rrd"]);
        assert_eq!(code(&o), 0, "{name}: {}", stderr(&o));
        for planner in ["coa", "astar"] {
            let r = json(&out.join(format!("{name}-{planner}-s1.report.json")));
            let plan = json(&out.join(format!("{name}-{planner}-s1.plan.json")));
            for (robot, path) in r["robots"].as_array().unwrap().iter().zip(plan["robots"].as_array().unwrap()) {
                let points = path["waypoints"].as_array().unwrap();
                let xy = |p: &serde_json::Value| (p[0].as_f64().unwrap(), p[1].as_f64().unwrap());
                let ((x0, y0), (x1, y1)) = (xy(&points[0]), xy(&points[points.len() - 1]));
                let straight = ((x1 - x0).powi(2) + (y1 - y0).powi(2)).sqrt();
                let travelled = robot["travelled_length"].as_f64().unwrap();
                assert!(
                    travelled >= straight - 0.5 - 1e-3,
                    "{name} {planner} {}: drove {travelled} of {straight}",
                    robot["id"]
                );
                if let Some(step) = robot["arrival_step"].as_u64() {
                    // Every bundled scenario's robots have max_speed 1.
                    assert!(
                        step as f64 >= straight - 0.5 - 1e-9,
                        "{name} {planner} {}: arrived at {step}, {straight} away",
                        robot["id"]
                    );
                }
            }
            // A contact is in the clearances too: the minimum of its kind is at most its depth,
            // and a depth is below rapier's contact distance (0.02): negative when the two
            // overlapped, a little positive when the solver stopped them just short.
            for e in r["contact_episodes"].as_array().unwrap() {
                let (kind, depth) = (e["kind"].as_str().unwrap(), e["depth"].as_f64().unwrap());
                assert!(depth <= 0.02, "{name} {planner}: {e}");
                if kind != "robot_wall" {
                    let min = r["min_clearance"][kind].as_f64().unwrap();
                    assert!(
                        min <= depth,
                        "{name} {planner}: min clearance {kind} {min} above a contact's depth {depth}"
                    );
                }
            }
            if planner == "astar" {
                let got: Vec<u64> = ["robot_robot", "robot_static", "robot_dynamic", "robot_wall"]
                    .iter()
                    .map(|k| r["contacts"][k].as_u64().unwrap())
                    .collect();
                assert_eq!(got, contacts, "{name} astar");
            }
        }
    }
}
