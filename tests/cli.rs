//! The commands end to end: plans on every bundled scenario, determinism, exit codes and
//! the messages of bad input.

use crate::common::*;

const BUNDLED: [&str; 5] = ["seed12", "akay2023-s1", "akay2023-s2", "circle8", "corridor-swap"];

#[test]
fn plan_works_on_every_bundled_scenario_with_both_planners_and_objectives() {
    let dir = tempdir();
    for name in BUNDLED {
        let sc = scenario(name);
        for args in [
            vec!["--planner", "astar"],
            vec!["--planner", "coa", "--objective", "paper"],
            vec!["--planner", "coa", "--objective", "sound"],
        ] {
            let out = dir.path().join(format!("{name}-{}.json", args.join("-")));
            let mut a = vec!["plan", sc.to_str().unwrap(), "-o", out.to_str().unwrap()];
            a.extend(&args);
            let o = coati(&a);
            assert_eq!(code(&o), 0, "{name} {args:?}: {}", stderr(&o));
            let text = stdout(&o);
            assert!(text.contains("Travel distance per robot (planned)"), "{text}");
            let plan: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
            assert_eq!(plan["format"], "coati-plan/1");
            assert_eq!(plan["scenario"], name);
            if args.contains(&"coa") {
                assert_eq!(plan["convergence"].as_array().unwrap().len(), 1000);
            }
        }
    }
}

#[test]
fn same_seed_gives_identical_plan_bytes() {
    let dir = tempdir();
    let sc = scenario("akay2023-s1");
    let mut files = Vec::new();
    for (k, seed) in [(0, "7"), (1, "7"), (2, "8")] {
        let out = dir.path().join(format!("p{k}.json"));
        let o = coati(&[
            "plan",
            sc.to_str().unwrap(),
            "--planner",
            "coa",
            "--seed",
            seed,
            "--iterations",
            "200",
            "-o",
            out.to_str().unwrap(),
        ]);
        assert_eq!(code(&o), 0, "{}", stderr(&o));
        files.push(std::fs::read(&out).unwrap());
    }
    assert_eq!(files[0], files[1]);
    assert_ne!(files[0], files[2]);
}

#[test]
fn run_prints_the_comparison_and_writes_plans_and_reports() {
    let dir = tempdir();
    let out = dir.path().join("out");
    let o = coati(&[
        "run",
        scenario("seed12").to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--iterations",
        "100",
        "--no-rrd",
    ]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let text = stdout(&o);
    for needle in [
        "Steps per robot (nominal: ceil(length / max_speed))",
        "Arrival step in physics",
        "Contact episodes in physics",
        "Minimum clearance in physics",
        "Verdict",
        "The paper's published totals, for its own layout",
        "astar        paper  670.9000",
        "coa          paper  617.8355",
    ] {
        assert!(text.contains(needle), "missing {needle:?} in\n{text}");
    }
    for planner in ["coa", "astar"] {
        for ext in ["plan.json", "report.json"] {
            let f = out.join(format!("seed12-{planner}-s1.{ext}"));
            assert!(f.exists(), "{} was not written", f.display());
        }
    }
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("seed12-astar-s1.report.json")).unwrap()).unwrap();
    assert_eq!(report["format"], "coati-report/1");
    assert_eq!(report["robots"].as_array().unwrap().len(), 12);
}

#[test]
fn bad_scenarios_exit_2_with_every_problem() {
    let dir = tempdir();
    let text = std::fs::read_to_string(scenario("akay2023-s1"))
        .unwrap()
        .replacen("radius = 4.0", "radius = -4.0", 1)
        .replacen("speed = 0.5", "speed = nan", 1);
    let path = write(dir.path(), "bad.toml", &text);
    let o = coati(&["plan", &path, "--planner", "astar"]);
    assert_eq!(code(&o), 2);
    let err = stderr(&o);
    assert!(err.contains("bad.toml: 2 problems"), "{err}");
    assert!(err.contains("static_obstacles[0] (S1).radius: must be positive, got -4"), "{err}");
    assert!(err.contains("dynamic_obstacles[0] (D1).speed: must be a finite number"), "{err}");
    let o = coati(&["plan", "no/such/file.toml", "--planner", "astar"]);
    assert_eq!(code(&o), 2);
    assert!(stderr(&o).contains("no/such/file.toml: cannot read"), "{}", stderr(&o));
    let o = coati(&["plan", &path, "--planner", "rrt"]);
    assert_eq!(code(&o), 2, "usage errors exit 2");
}

#[test]
fn plans_that_do_not_fit_exit_2_naming_robot_and_waypoint() {
    let dir = tempdir();
    let plan = r#"{"format": "coati-plan/1", "scenario": "akay2023-s1", "robots": [
        {"id": "R1", "waypoints": [[5, 95], [40, 13]]}, {"id": "R2", "waypoints": [[25, 10], [25, 97]]},
        {"id": "R3", "waypoints": [[45, 75], [10, 55]], "times": [0, 0]}, {"id": "R4", "waypoints": [[95, 95], [65, 15]]},
        {"id": "R5", "waypoints": [[85, 40], [40, 40]]}, {"id": "R9", "waypoints": [[95, 5], [65, 75]]}]}"#;
    let p = write(dir.path(), "plan.json", plan);
    let o = coati(&["sim", scenario("akay2023-s1").to_str().unwrap(), "--plan", &p]);
    assert_eq!(code(&o), 2);
    let err = stderr(&o);
    assert!(err.contains("robots[2] (R3).times[1]: 0 does not come after 0 at waypoint 0"), "{err}");
    assert!(err.contains("robots[5] (R9): unknown robot id \"R9\""), "{err}");
    assert!(err.contains("robot R6 of the scenario has no path"), "{err}");
    let foreign = write(dir.path(), "report.json", "{\"format\": \"coati-report/1\"}");
    let o = coati(&["sim", scenario("akay2023-s1").to_str().unwrap(), "--plan", &foreign]);
    assert_eq!(code(&o), 2);
    assert!(stderr(&o).contains("format: is \"coati-report/1\"; expected \"coati-plan/1\" (a plan)"), "{}", stderr(&o));
}
