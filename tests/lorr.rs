//! League of Robot Runners files through the binary: a problem imported, its output executed
//! with the kit's verdict beside physics', hostile files refused with exit 2.

use crate::common::{coati, code, root, stderr, stdout, tempdir, write};

fn lorr(name: &str) -> String {
    root().join("scenarios/lorr").join(name).display().to_string()
}

/// The maze problem imported with the goals where its output ends, then that output
/// executed: exit 0 or 1 by contacts alone (arrivals are not judged), the kit's counts and
/// the pairs each side found in the report.
#[test]
fn the_maze_output_executes_against_its_imported_problem() {
    let dir = tempdir();
    let sc = dir.path().join("maze.toml").display().to_string();
    let o = coati(&[
        "import",
        "lorr",
        &lorr("maze-example_40.json"),
        "--goals",
        "from-output",
        &lorr("maze-example_40.output.json"),
        "-o",
        &sc,
    ]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let text = std::fs::read_to_string(&sc).unwrap();
    assert!(text.contains("[lorr]\nagent_counter = 3\nagent_size = 1.0\ngoals = \"path-end\""), "{text}");
    assert!(
        text.contains("[lorr.delay]\nseed = 0\nmin_delay = 5\nmax_delay = 12\nevent_model = \"bernoulli\""),
        "{text}"
    );
    assert!(text.contains("where its actualPaths end in"), "{text}");
    assert_eq!(text.matches("[[robots]]").count(), 40);
    let report = dir.path().join("maze.report.json").display().to_string();
    let o = coati(&["sim", &sc, "--plan", &lorr("maze-example_40.output.json"), "--report", &report, "--no-rrd"]);
    assert!(code(&o) == 0 || code(&o) == 1, "{}", stderr(&o));
    let err = stderr(&o);
    assert!(err.contains("note: ") && err.contains("40 of 40 later segment snapshots"), "{err}");
    let out = stdout(&o);
    assert!(out.contains("LoRR run (actual paths, 40 robots, 200 ticks, 3 ticks per action): the kit found 0 errors (0 planner errors"), "{out}");
    let r: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    assert_eq!(r["planner"], "lorr");
    assert_eq!(r["verdict"]["arrivals_judged"], false);
    assert_eq!(r["lorr"]["kit"]["error_count"], 0);
    assert_eq!(r["lorr"]["kit"]["ticks"], 200);
    assert_eq!(r["lorr"]["kit_pairs"], 0);
    let physics = r["contact_episodes"].as_array().unwrap().iter().filter(|e| e["kind"] == "robot_robot").count();
    assert!(r["lorr"]["physics_pairs"].as_u64().unwrap() as usize <= physics);
    assert_eq!(
        code(&o),
        if r["verdict"]["collision_free"] == true && r["verdict"]["margins_ok"] == true { 0 } else { 1 }
    );
    // 200 ticks at one step each.
    assert_eq!(r["steps_simulated"].as_u64().unwrap() >= 200, true, "{}", r["steps_simulated"]);
}

/// The first-task import: the description says what was taken.
#[test]
fn a_problem_imports_with_first_task_goals() {
    let dir = tempdir();
    let sc = dir.path().join("m.toml").display().to_string();
    let o = coati(&["import", "lorr", &lorr("maze-example_40.json"), "--agents", "5", "-o", &sc]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let text = std::fs::read_to_string(&sc).unwrap();
    assert!(text.contains("first errand of its first task"), "{text}");
    assert!(text.contains("goals = \"first-task\""), "{text}");
    assert_eq!(text.matches("[[robots]]").count(), 5);
    let o = coati(&["import", "lorr", &lorr("maze-example_40.json"), "--goals", "nearest"]);
    assert_eq!(code(&o), 2);
    assert!(stderr(&o).contains("--goals nearest: use `first-task` or `from-output OUTPUT.json`"), "{}", stderr(&o));
}

/// Hostile outputs: exit 2, the robot, segment and character named; no panic.
#[test]
fn hostile_outputs_exit_2_naming_robot_segment_and_character() {
    let dir = tempdir();
    let sc = dir.path().join("maze.toml").display().to_string();
    let o = coati(&[
        "import",
        "lorr",
        &lorr("maze-example_40.json"),
        "--goals",
        "from-output",
        &lorr("maze-example_40.output.json"),
        "-o",
        &sc,
    ]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let good = std::fs::read_to_string(lorr("maze-example_40.output.json")).unwrap();
    let bad_char = good.replacen("(C 3,F 6", "(C 3,X 6", 1);
    let truncated = &good[..good.len() / 2];
    let huge = good.replacen("(C 3,F 6", "(C 3,F 99999999999999999999", 1);
    for (name, text, message) in [
        (
            "char.json",
            bad_char.as_str(),
            "actualPaths[0] (robot 0), segment 0: character 21: expected an action F, R, C, W or T, found 'X'",
        ),
        ("short.json", truncated, "truncated JSON (the file ends too early)"),
        (
            "huge.json",
            huge.as_str(),
            "actualPaths[0] (robot 0), segment 0: character 23: expected the action's ticks (a whole number) below 2^64",
        ),
    ] {
        let plan = write(dir.path(), name, text);
        let o = coati(&["sim", &sc, "--plan", &plan, "--plan-format", "lorr", "--no-rrd"]);
        assert_eq!(code(&o), 2, "{name}: {}", stderr(&o));
        assert!(stderr(&o).contains(message), "{name}: {}", stderr(&o));
        assert!(!stderr(&o).contains("panicked"), "{}", stderr(&o));
    }
}

/// The warehouse example (the kit's map with `E` cells, 100 robots, 300 ticks): imported
/// with the goals where its output ends, executed at one step per tick; the kit's verdict
/// and physics' as the table of docs/lorr.md gives them.
#[test]
fn the_warehouse_output_executes_against_its_imported_problem() {
    let dir = tempdir();
    let sc = dir.path().join("warehouse.toml").display().to_string();
    let output = lorr("fulfill-example_100.output.json");
    let o = coati(&["import", "lorr", &lorr("fulfill-example_100.json"), "--goals", "from-output", &output, "-o", &sc]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert!(
        stderr(&o).contains("(100 robots on a 500 x 140 map, 31357 blocked cells as 2292 rectangles)"),
        "{}",
        stderr(&o)
    );
    // The map's warning about its 'S' cells, once (the scenario's read-back does not repeat it).
    assert_eq!(stderr(&o).matches("28144 cells 'S' read as free").count(), 1, "{}", stderr(&o));
    let text = std::fs::read_to_string(&sc).unwrap();
    assert!(text.contains("event_model = \"poisson\""), "{text}");
    assert_eq!(text.matches("[[robots]]").count(), 100);
    let report = dir.path().join("warehouse.report.json").display().to_string();
    let o = coati(&["sim", &sc, "--plan", &output, "--report", &report, "--no-rrd"]);
    assert_eq!(code(&o), 1, "{}", stderr(&o));
    let r: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    assert_eq!(r["lorr"]["kit"]["error_count"], 0);
    assert_eq!(r["lorr"]["kit"]["ticks"], 300);
    assert_eq!(r["lorr"]["kit"]["robots"], 100);
    assert_eq!(r["lorr"]["physics_pairs"], 0);
    assert_eq!(r["steps_simulated"], 304);
    assert_eq!(r["verdict"]["collision_free"], true);
    assert_eq!(r["verdict"]["margins_ok"], false);
    let static_clearance = r["min_clearance"]["robot_static"].as_f64().unwrap();
    assert!((static_clearance - 0.049).abs() < 0.001, "{static_clearance}");
}
