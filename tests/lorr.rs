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
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let r: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    assert_eq!(r["lorr"]["kit"]["error_count"], 0);
    assert_eq!(r["lorr"]["kit"]["ticks"], 300);
    assert_eq!(r["lorr"]["kit"]["robots"], 100);
    assert_eq!(r["lorr"]["physics_pairs"], 0);
    assert_eq!(r["steps_simulated"], 303);
    assert_eq!(r["verdict"]["collision_free"], true);
    assert_eq!(r["verdict"]["margins_ok"], true);
    let static_clearance = r["min_clearance"]["robot_static"].as_f64().unwrap();
    assert!((static_clearance - 0.187).abs() < 0.001, "{static_clearance}");
}

/// `coati robust --delay-from`: the maze output under its problem's own delays (bernoulli
/// 0.0003 per robot per tick, gaussian 5 to 12 ticks), from the problem file and from the
/// scenario that keeps them; the same seed gives the same report bytes, the model and the
/// seed are in it, and the worst trial repeats alone under `coati sim`.
#[test]
fn robust_draws_the_problems_own_delays_deterministically() {
    let dir = tempdir();
    let output = lorr("maze-example_40.output.json");
    let robust = |from: &str, name: &str| {
        let report = dir.path().join(name).display().to_string();
        let o = coati(&[
            "robust",
            &lorr("maze.toml"),
            "--plan",
            &output,
            "--trials",
            "6",
            "--seed",
            "3",
            "--delay-from",
            from,
            "--max-risk",
            "1",
            "--report",
            &report,
        ]);
        assert_eq!(code(&o), 0, "{}", stderr(&o));
        (stdout(&o), std::fs::read_to_string(&report).unwrap())
    };
    let (out, a) = robust(&lorr("maze-example_40.json"), "a.json");
    let (_, b) = robust(&lorr("maze-example_40.json"), "b.json");
    assert_eq!(a, b, "the same seed, the same bytes");
    assert!(
        out.contains("LoRR delays from ")
            && out.contains(
                "maze-example_40.json: bernoulli p 0.0003 per robot per tick, gaussian durations of 5 to 12 ticks (mean 8.5, deviation 1.54)"
            ),
        "{out}"
    );
    let r: serde_json::Value = serde_json::from_str(&a).unwrap();
    assert_eq!(r["seed"], 3);
    assert_eq!(r["trials"], 6);
    assert_eq!(r["lorr_delay"]["min_delay"], 5);
    assert_eq!(r["lorr_delay"]["max_delay"], 12);
    assert_eq!(r["lorr_delay"]["event_model"], "bernoulli");
    assert_eq!(r["lorr_delay"]["p_delay"], 0.0003);
    assert_eq!(r["lorr_delay"]["duration_model"], "gaussian");
    assert_eq!(r["noise"]["delay_from"], lorr("maze-example_40.json"));
    // The ideal run touches nothing; some trial is delayed (2.4 delays expected per trial).
    assert_eq!(r["ideal"]["contacts"]["robot_robot"], 0);
    let worst = &r["worst_trial"];
    assert_ne!(worst["digest"], r["ideal"]["digest"]);
    // The scenario imported from the problem keeps the same model: the same trials.
    let (_, c) = robust(&lorr("maze.toml"), "c.json");
    let from_scenario = c.replace(&lorr("maze.toml").replace('\\', "\\\\"), &lorr("maze-example_40.json"));
    assert_eq!(from_scenario, a);
    // The worst trial alone.
    let report = dir.path().join("worst.json").display().to_string();
    let index = worst["index"].to_string();
    let o = coati(&[
        "sim",
        &lorr("maze.toml"),
        "--plan",
        &output,
        "--delay-from",
        &lorr("maze-example_40.json"),
        "--trial",
        &index,
        "--seed",
        "3",
        "--no-rrd",
        "--report",
        &report,
    ]);
    assert!(code(&o) <= 1, "{}", stderr(&o));
    let s: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    assert_eq!(s["trace_digest"], worst["digest"]);
    assert_eq!(s["execution"]["lorr_delay"]["max_delay"], 12);
}

/// A bad delayConfig, or a file without one: exit 2 naming the file, the key and the fix.
#[test]
fn a_bad_delay_config_exits_2_naming_file_key_and_fix() {
    let dir = tempdir();
    let problem = std::fs::read_to_string(lorr("maze-example_40.json")).unwrap();
    let cases = [
        (
            "model.json",
            problem.replace("\"bernoulli\"", "\"weibull\""),
            "delayConfig.eventModel: unknown model \"weibull\"; the kit's are \"bernoulli\" and \"poisson\"",
        ),
        (
            "range.json",
            problem.replace("\"minDelay\": 5", "\"minDelay\": 20"),
            "delayConfig.maxDelay: is 12, below minDelay 20; make maxDelay at least minDelay",
        ),
        (
            "negative.json",
            problem.replace("\"minDelay\": 5", "\"minDelay\": -5"),
            "delayConfig.minDelay: must be a whole number of ticks of at least 1, got -5; give 1 or more",
        ),
        (
            "p.json",
            problem.replace("\"pDelay\": 0.0003", "\"pDelay\": -0.1"),
            "delayConfig.pDelay: must be from 0 to 1, got -0.1; give a probability per robot per tick",
        ),
        (
            "ratio.json",
            problem.replace("\"gaussMeanRatio\": 0.5", "\"gaussMeanRatio\": 1.5"),
            "delayConfig.gaussMeanRatio: is 1.5; a gaussian mean must lie in the span: give 0 to 1",
        ),
    ];
    for (name, text, message) in cases {
        let file = write(dir.path(), name, &text);
        let o = coati(&[
            "robust",
            &lorr("maze.toml"),
            "--plan",
            &lorr("maze-example_40.output.json"),
            "--trials",
            "2",
            "--delay-from",
            &file,
        ]);
        assert_eq!(code(&o), 2, "{name}: {}", stderr(&o));
        let err = stderr(&o);
        assert!(err.contains(&file) && err.contains(message), "{name}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
    // A scenario that keeps no delay model.
    let minimal = root().join("scenarios/minimal.toml").display().to_string();
    let o = coati(&[
        "robust",
        &lorr("maze.toml"),
        "--plan",
        &lorr("maze-example_40.output.json"),
        "--trials",
        "2",
        "--delay-from",
        &minimal,
    ]);
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    assert!(
        stderr(&o)
            .contains("minimal.toml: lorr.delay: missing; --delay-from takes a scenario imported from a LoRR problem"),
        "{}",
        stderr(&o)
    );
}
