//! Robots that face a direction, through the binary: the bundled differential scenario
//! executed (headings in the trace, heading errors in the report and the table), and bad
//! drive keys refused with exit 2.

use crate::common::{coati, code, json, scenario, stderr, stdout, tempdir, write};

#[test]
fn the_differential_scenario_runs_with_headings_in_trace_and_report() {
    let dir = tempdir();
    let (plan, trace, report) = (dir.path().join("p.json"), dir.path().join("t.json"), dir.path().join("r.json"));
    let sc = scenario("differential").display().to_string();
    let o = coati(&["plan", &sc, "--planner", "prioritized", "-o", plan.to_str().unwrap()]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let args = ["sim", &sc, "--plan", plan.to_str().unwrap(), "--no-rrd"];
    let o = coati(&[&args[..], &["--trace", trace.to_str().unwrap(), "--report", report.to_str().unwrap()]].concat());
    let out = stdout(&o);
    assert_eq!(code(&o), 0, "{out}{}", stderr(&o));
    assert!(out.contains("largest heading error (rad): N "), "{out}");
    let trace = json(&trace);
    let steps = trace["steps"].as_array().unwrap();
    assert!(steps.len() > 20);
    for st in steps {
        for r in st["robots"].as_array().unwrap() {
            let h = r["heading"].as_f64().expect("every robot of it has a heading at every step");
            assert!(h.abs() <= std::f64::consts::PI, "{h}");
        }
    }
    // B faces +x and must go back along -x: it ends facing about -x.
    let last = &steps.last().unwrap()["robots"][3];
    assert!(last["heading"].as_f64().unwrap().abs() > 3.0, "{last}");
    let report = json(&report);
    let overall = report["max_heading_error"].as_f64().unwrap();
    let each: Vec<f64> =
        report["robots"].as_array().unwrap().iter().map(|r| r["max_heading_error"].as_f64().unwrap()).collect();
    assert_eq!(each.iter().copied().fold(0.0, f64::max), overall, "{each:?}");
    // B starts facing away from where it goes: almost a half turn off.
    assert!(each[3] > 3.0, "{each:?}");
}

#[test]
fn omni_runs_have_no_headings() {
    let dir = tempdir();
    let report = dir.path().join("r.json");
    let sc = scenario("minimal").display().to_string();
    let plan = dir.path().join("p.json");
    let o = coati(&["plan", &sc, "--planner", "astar", "-o", plan.to_str().unwrap()]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let o = coati(&["sim", &sc, "--plan", plan.to_str().unwrap(), "--no-rrd", "--report", report.to_str().unwrap()]);
    assert!(!stdout(&o).contains("heading"), "{}", stdout(&o));
    let text = std::fs::read_to_string(&report).unwrap();
    assert!(!text.contains("heading"), "{text}");
}

#[test]
fn bad_drive_keys_exit_2_naming_file_key_and_fix() {
    let dir = tempdir();
    let text = std::fs::read_to_string(scenario("differential")).unwrap();
    let cases = [
        (
            "drive = \"differential\"",
            "drive = \"diff\"",
            "robot.drive: unknown drive \"diff\"; use \"omni\" or \"differential\"",
        ),
        (
            "max_turn_accel = 0.1\n",
            "",
            "robots[0] (N).max_turn_accel: missing; a differential robot needs it: set [robot].max_turn_accel or max_turn_accel in this entry",
        ),
        ("max_turn_rate = 0.3", "max_turn_rate = 0.0", "robot.max_turn_rate: must be positive, got 0"),
        ("heading = 3.141592653589793", "heading = 180.0", "robots[2] (S).heading: 180 is more than a whole turn"),
        (
            "drive = \"differential\"\n",
            "",
            "robots[2] (S).heading: applies to differential robots only; set drive = \"differential\" in this entry or in [robot], or remove it",
        ),
    ];
    for (from, to, expected) in cases {
        assert!(text.contains(from), "{from}");
        let path = write(dir.path(), "bad.toml", &text.replacen(from, to, 1));
        let o = coati(&["plan", &path, "--planner", "astar", "-o", dir.path().join("p.json").to_str().unwrap()]);
        let err = stderr(&o);
        assert_eq!(code(&o), 2, "{err}");
        assert!(err.contains("bad.toml") && err.contains(expected), "expected {expected:?} in {err}");
        assert!(!dir.path().join("p.json").exists(), "nothing is written");
    }
}
