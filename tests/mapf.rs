//! Grid scenarios and MAPF plans end to end: importing a MovingAI benchmark, executing the
//! plan files of LaCAM and EECBS, PIBT, and the messages of files that do not fit.

use crate::common::*;

fn report(path: &std::path::Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).expect("the report was written")).expect("a JSON report")
}

/// The bundled hand-written plan, as LaCAM and as EECBS write it: the same paths, so the
/// same motion, the same trace digest (pinned), the MAPF facts of the plan, and the plan
/// digests of two different files.
#[test]
fn a_lacam_file_and_an_eecbs_file_of_one_plan_give_the_same_trace() {
    let dir = tempdir();
    let mut reports = Vec::new();
    for format in ["lacam", "eecbs"] {
        let plan = root().join(format!("scenarios/mapf/follow.{format}.txt"));
        let out = dir.path().join(format!("{format}.report.json"));
        let o = coati(&[
            "sim",
            scenario("mapf-follow").to_str().unwrap(),
            "--plan",
            plan.to_str().unwrap(),
            "--report",
            out.to_str().unwrap(),
            "--no-rrd",
        ]);
        // A2 stops at its goal next to the map's edge harder than its acceleration allows.
        assert_eq!(code(&o), 1, "{}", stderr(&o));
        let text = stdout(&o);
        assert!(text.contains("as MAPF (1.000 steps per solver step): sum of costs 13, makespan 5, valid"), "{text}");
        reports.push(report(&out));
    }
    let (lacam, eecbs) = (&reports[0], &reports[1]);
    assert_eq!(lacam["trace_digest"], "d6245f742d7fa748a134a9da624b261087e5b3625e8316a5f63121edcb6349e0");
    assert_eq!(lacam["trace_digest"], eecbs["trace_digest"]);
    assert_ne!(lacam["plan_digest"], eecbs["plan_digest"]);
    assert_eq!(lacam["planner"], "hand-written");
    assert_eq!(eecbs["planner"], "eecbs");
    for r in [lacam, eecbs] {
        assert_eq!(r["mapf"]["sum_of_costs"], 13);
        assert_eq!(r["mapf"]["makespan"], 5);
        assert_eq!(r["mapf"]["valid"], true);
        assert_eq!(r["contacts"]["robot_wall"], 1, "{}", r["contacts"]);
        assert_eq!(r["contacts"]["robot_robot"], 0);
    }
    // Forcing the wrong format is a parse error that names the line.
    let plan = root().join("scenarios/mapf/follow.eecbs.txt");
    let o = coati(&[
        "sim",
        scenario("mapf-follow").to_str().unwrap(),
        "--plan",
        plan.to_str().unwrap(),
        "--plan-format",
        "lacam",
        "--no-rrd",
    ]);
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    assert!(stderr(&o).contains("follow.eecbs.txt:1:1: expected key=value (LaCAM's result file)"), "{}", stderr(&o));
}

/// A file whose agents do not fit the scenario is refused, naming the agent and the step;
/// a plan that breaks the MAPF rules is executed and its findings reported.
#[test]
fn solver_files_that_do_not_fit_are_refused_and_invalid_plans_are_reported() {
    let dir = tempdir();
    let sc = scenario("mapf-follow");
    let sim = |plan: &str| {
        coati(&["sim", sc.to_str().unwrap(), "--plan", plan, "--report", &format!("{plan}.json"), "--no-rrd"])
    };
    // A2 starts one cell off.
    let wrong = write(
        dir.path(),
        "wrong.txt",
        "Agent 0: (1,1)->(1,2)->(1,3)->(1,4)->(1,5)->\nAgent 1: (1,0)->(1,1)->(1,2)->(1,3)->(1,4)->\nAgent 2: (5,3)->(4,3)->(3,3)->(2,3)->(1,3)->(0,3)->\n",
    );
    let o = sim(&wrong);
    assert_eq!(code(&o), 2);
    assert!(
        stderr(&o).contains("agent 2 (A2): is at (3, 5) at step 0, but robot A2 starts at (3, 4)"),
        "{}",
        stderr(&o)
    );
    // Two agents, not three.
    let short = write(dir.path(), "short.txt", "Agent 0: (1,1)->(1,2)->\nAgent 1: (1,0)->(1,1)->\n");
    let o = sim(&short);
    assert_eq!(code(&o), 2);
    assert!(stderr(&o).contains("has 2 agents but scenario \"mapf-follow\" has 3 robots"), "{}", stderr(&o));
    // A1 runs into A0, which waits at (2, 1): a vertex conflict at step 2.
    let invalid = write(
        dir.path(),
        "invalid.txt",
        "Agent 0: (1,1)->(1,2)->(1,2)->(1,3)->(1,4)->(1,5)->\nAgent 1: (1,0)->(1,1)->(1,2)->(1,1)->(1,2)->(1,3)->(1,4)->\nAgent 2: (4,3)->(3,3)->(3,3)->(2,3)->(1,3)->(0,3)->\n",
    );
    let o = sim(&invalid);
    assert_eq!(code(&o), 1, "{}", stderr(&o));
    let text = stdout(&o);
    assert!(text.contains("INVALID: 1 vertex"), "{text}");
    assert!(text.contains("step 2: agents 0 and 1 are both at (2, 1) (A0, A1)"), "{text}");
    let r = report(std::path::Path::new(&format!("{invalid}.json")));
    assert_eq!(r["mapf"]["valid"], false);
    assert_eq!(r["mapf"]["counts"]["vertex"], 1);
    assert_eq!(r["mapf"]["findings"][0]["robots"], serde_json::json!(["A0", "A1"]));
    assert_eq!(r["mapf"]["findings"][0]["step"], 2);
    assert!(r["contacts"]["robot_robot"].as_u64().unwrap() >= 1, "{}", r["contacts"]);
    let episodes = r["contact_episodes"].as_array().unwrap();
    let first = episodes.iter().find(|e| e["kind"] == "robot_robot").expect("A0 and A1 touch");
    assert_eq!((&first["a"], &first["b"], &first["motion"]), (&"A0".into(), &"A1".into(), &"vertex conflict".into()));
    // Neither JSON nor a solver's file.
    let junk = write(dir.path(), "junk.txt", "hello\n");
    let o = sim(&junk);
    assert_eq!(code(&o), 2);
    assert!(stderr(&o).contains("junk.txt: is neither a coati-plan/1 file"), "{}", stderr(&o));
}

/// `coati import movingai` writes a scenario that names its map relative to itself, so it
/// loads from any directory; PIBT plans it and its plan reads as MAPF.
#[test]
fn an_imported_benchmark_loads_from_anywhere_and_pibt_plans_it() {
    let dir = tempdir();
    std::fs::create_dir_all(dir.path().join("nested/deeper")).unwrap();
    let out = dir.path().join("nested/deeper/r20.toml");
    let map = root().join("scenarios/mapf/random-32-32-10.map");
    let scen = root().join("scenarios/mapf/random-32-32-10-random-1.scen");
    let o = coati(&[
        "import",
        "movingai",
        map.to_str().unwrap(),
        scen.to_str().unwrap(),
        "--agents",
        "20",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert!(stderr(&o).contains("20 robots on a 32 x 32 map, 102 blocked cells as 81 rectangles"), "{}", stderr(&o));
    let text = std::fs::read_to_string(&out).unwrap();
    // The bundled import, made by the same command, is the same scenario but for the map's path.
    let bundled = std::fs::read_to_string(scenario("random-32-32-10-a20")).unwrap();
    let path_line = |t: &str| t.lines().find(|l| l.starts_with("map = ")).unwrap().to_string();
    assert_eq!(text.replace(&path_line(&text), ""), bundled.replace(&path_line(&bundled), ""));
    assert!(path_line(&text).starts_with("map = \"../../"), "{}", path_line(&text));
    assert!(text.contains("start = [11.5, 6.5]\ngoal = [7.5, 18.5]"), "{text}");
    // From another directory: planned with PIBT and executed.
    let plan = dir.path().join("p.json");
    let o = coati_in(dir.path(), &["plan", out.to_str().unwrap(), "--planner", "pibt", "-o", plan.to_str().unwrap()]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let rep = dir.path().join("p.report.json");
    let o = coati_in(
        &dir.path().join("nested"),
        &[
            "sim",
            out.to_str().unwrap(),
            "--plan",
            plan.to_str().unwrap(),
            "--report",
            rep.to_str().unwrap(),
            "--no-rrd",
        ],
    );
    assert!(code(&o) <= 1, "{}", stderr(&o));
    let r = report(&rep);
    assert_eq!(r["mapf"]["valid"], true);
    assert_eq!(r["mapf"]["sum_of_costs"], 478);
    assert_eq!(r["mapf"]["makespan"], 53);
    // Every robot-robot contact of a valid PIBT plan comes from a motion MAPF allows.
    for e in r["contact_episodes"].as_array().unwrap().iter().filter(|e| e["kind"] == "robot_robot") {
        assert_eq!(e["motion"], "following at a right angle", "{e}");
    }
    // Too many agents, and a radius that does not fit a cell.
    let o = coati(&["import", "movingai", map.to_str().unwrap(), scen.to_str().unwrap(), "--agents", "5000"]);
    assert_eq!(code(&o), 2);
    assert!(stderr(&o).contains("--agents: is 5000, but"), "{}", stderr(&o));
    let o = coati(&["import", "movingai", map.to_str().unwrap(), scen.to_str().unwrap(), "--radius", "0.6"]);
    assert_eq!(code(&o), 2);
    assert!(stderr(&o).contains("more than a cell (1)"), "{}", stderr(&o));
}

/// Grid planners refuse scenarios without a grid, and `gen --map` places robots on a map.
#[test]
fn pibt_needs_a_grid_and_gen_places_robots_on_a_map() {
    let dir = tempdir();
    let o = coati(&["plan", scenario("seed12").to_str().unwrap(), "--planner", "pibt", "-o", "/dev/null"]);
    assert_eq!(code(&o), 2);
    assert!(
        stderr(&o)
            .contains("pibt plans on grid scenarios ([grid] with a MovingAI map); scenario \"seed12\" has no grid")
    );
    let map = root().join("scenarios/mapf/warehouse-20-40-10-2-2.map");
    let out = dir.path().join("w.toml");
    let o =
        coati(&["gen", "--map", map.to_str().unwrap(), "--robots", "300", "--seed", "3", "-o", out.to_str().unwrap()]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert!(
        stderr(&o).contains("300 robots on a 340 x 164 map, 17004 blocked cells as 804 rectangles"),
        "{}",
        stderr(&o)
    );
    let plan = dir.path().join("w.json");
    let o = coati(&["plan", out.to_str().unwrap(), "--planner", "pibt", "-o", plan.to_str().unwrap()]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let o = coati(&["gen", "--map", map.to_str().unwrap(), "--robots", "100000"]);
    assert_eq!(code(&o), 2);
    assert!(stderr(&o).contains("--robots:"), "{}", stderr(&o));
}

/// `coati plan --planner lacam` with a time limit that ends the refinement says so and names
/// what makes the plan again; given that budget and no limit, the plan's paths are the same.
#[test]
fn a_time_limited_lacam_plan_says_what_makes_it_again() {
    let dir = tempdir();
    let sc = scenario("random-32-32-10-a150");
    let (cut, full) = (dir.path().join("cut.json"), dir.path().join("full.json"));
    let o = coati(&[
        "plan",
        sc.to_str().unwrap(),
        "--planner",
        "lacam",
        "--time-limit",
        "0.5",
        "--lacam-refine",
        "100000000",
        "-o",
        cut.to_str().unwrap(),
    ]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let out = stdout(&o);
    let line = out.lines().find(|l| l.contains("reached in the refinement")).unwrap_or_else(|| panic!("{out}"));
    let groups: usize =
        line.split("--lacam-refine ").nth(1).and_then(|r| r.split(' ').next()).unwrap().parse().unwrap();
    assert!(line.starts_with("the time limit of 0.5 s reached in the refinement after "), "{line}");
    let o = coati(&[
        "plan",
        sc.to_str().unwrap(),
        "--planner",
        "lacam",
        "--lacam-refine",
        &groups.to_string(),
        "-o",
        full.to_str().unwrap(),
    ]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let robots = |p: &std::path::Path| report(p)["robots"].clone();
    assert_eq!(robots(&cut), robots(&full));
}
