use super::*;
use crate::scenario::GridSource;

const PROBLEM: &str = include_str!("../../../scenarios/lorr/maze-example_40.json");
const MAP: &str = include_str!("../../../scenarios/lorr/maps/maze-32-32-2.map");
const AGENTS: &str = include_str!("../../../scenarios/lorr/agents/maze-example_40.agents");
const TASKS: &str = include_str!("../../../scenarios/lorr/tasks/maze-example_40.tasks");
const OUTPUT: &str = include_str!("../../../scenarios/lorr/maze-example_40.output.json");

fn maze() -> GridMap {
    GridMap::parse(MAP, "maze.map").unwrap().map
}

/// The scenario `coati import lorr` makes of `pairs` on `map`.
fn scenario_of(map: GridMap, pairs: &[(Cell, Cell)]) -> Scenario {
    let grid = GridSource { path: "m.map".into(), cell: 1.0, map, rects: 0 };
    let o = crate::options::GridRobots::default();
    Scenario::on_grid("s".into(), String::new(), grid, o.params(), o.d_safe, pairs)
}

/// An independent replay, written from the format's rules alone: each path string expanded
/// into one letter per tick, then a counter per robot that the acting letters advance and
/// that completes at `max` (W and T leave it); once started, the action is the one that
/// began (the kit's rule: only a wait pauses it). Returns (row, col, facing, counter of a
/// forward under way) per tick.
type Rules = (i64, i64, i64, i64);

fn rules_replay(start: (i64, i64, i64), path: &str, max: u32, ticks: usize) -> Vec<Rules> {
    let mut letters = Vec::new();
    if path.starts_with('[') {
        for segment in path.split('[').filter(|s| !s.is_empty()) {
            let actions = segment.split_once(":(").unwrap().1.trim_end_matches(']').trim_end_matches(')');
            for item in actions.split(',').filter(|s| !s.is_empty()) {
                let (a, d) = item.split_once(' ').unwrap();
                letters.extend(std::iter::repeat_n(a.as_bytes()[0], d.parse().unwrap()));
            }
        }
    } else {
        letters.extend(path.split(',').filter(|s| !s.trim().is_empty()).map(|s| s.trim().as_bytes()[0]));
    }
    let (mut row, mut col, mut facing) = start;
    let mut counter = 0;
    let mut acting = b'W';
    let mut out = vec![(start.0, start.1, start.2, 0)];
    for a in letters {
        if matches!(a, b'F' | b'R' | b'C') {
            if counter == 0 {
                acting = a;
            }
            counter += 1;
            if counter == max {
                counter = 0;
                match acting {
                    b'F' => {
                        let (dr, dc) = [(0, 1), (1, 0), (0, -1), (-1, 0)][facing as usize];
                        row += dr;
                        col += dc;
                    }
                    b'R' => facing = (facing + 1) % 4,
                    _ => facing = (facing + 3) % 4,
                }
            }
        }
        let forward = if counter > 0 && acting == b'F' { counter as i64 } else { 0 };
        out.push((row, col, facing, forward));
    }
    while out.len() < ticks + 1 {
        out.push(*out.last().unwrap());
    }
    out
}

fn facing_of(s: &str) -> i64 {
    ["E", "S", "W", "N"].iter().position(|f| *f == s).unwrap() as i64
}

/// Every robot's state at every tick of `text`'s `key` paths, by [`rules_replay`].
fn rules_replay_file(text: &str, key: &str) -> Vec<Vec<Rules>> {
    let v: serde_json::Value = serde_json::from_str(text).unwrap();
    let max = v.get("agentMaxCounter").and_then(|m| m.as_u64()).unwrap_or(1) as u32;
    let paths = v[key].as_array().unwrap();
    let starts = v["start"].as_array().unwrap();
    let mut all: Vec<Vec<Rules>> = starts
        .iter()
        .zip(paths)
        .map(|(s, p)| {
            let start = (s[0].as_i64().unwrap(), s[1].as_i64().unwrap(), facing_of(s[2].as_str().unwrap()));
            rules_replay(start, p.as_str().unwrap(), max, 0)
        })
        .collect();
    let ticks = all.iter().map(|r| r.len()).max().unwrap();
    for r in &mut all {
        let last = *r.last().unwrap();
        r.resize(ticks, last);
    }
    all
}

fn replay_states(r: &Replay) -> Vec<Vec<Rules>> {
    r.robots
        .iter()
        .map(|s| s.iter().map(|t| (t.cell.1 as i64, t.cell.0 as i64, t.orientation as i64, t.forward as i64)).collect())
        .collect()
}

/// Where the rules put a robot on cells of 1: its cell's centre, `forward / max` of a cell
/// along its facing during a forward (the kit's interpolated location).
fn rules_position(&(row, col, facing, forward): &Rules, max: u32) -> crate::geom::Vec2 {
    let f = forward as f64 / max as f64;
    let (dr, dc) = [(0.0, 1.0), (1.0, 0.0), (0.0, -1.0), (-1.0, 0.0)][facing as usize];
    crate::geom::Vec2::new(col as f64 + 0.5 + dc * f, row as f64 + 0.5 + dr * f)
}

#[test]
fn the_maze_output_replays_as_the_rules_say_at_every_tick() {
    let map = maze();
    for which in [LorrPaths::Actual, LorrPaths::Planner] {
        let r = read_output(OUTPUT, "out.json", which, map.width, map.height).unwrap();
        let expected = rules_replay_file(OUTPUT, which.key());
        assert_eq!(r.replay.robots.len(), 40);
        assert_eq!(r.replay.ticks, 200);
        assert_eq!(replay_states(&r.replay), expected, "{}", which.key());
        // Every robot stays on free cells of the maze (the kit's run has no errors).
        for states in &r.replay.robots {
            assert!(states.iter().all(|s| map.is_free(s.cell.0, s.cell.1)));
        }
        // This kit version repeats the first snapshot in every segment: said once, counted.
        assert_eq!(
            r.replay.notes,
            vec![
                "40 of 40 later segment snapshots (40 of 40 robots) disagree with the replayed actions (this kit version writes each robot's first snapshot in every segment); the replay follows the actions"
                    .to_string()
            ]
        );
    }
    // Robot 0: counter-clockwise from east to north, then two cells up: row 31 -> 29 at tick 9.
    let r = read_output(OUTPUT, "out.json", LorrPaths::Actual, map.width, map.height).unwrap();
    let a0 = &r.replay.robots[0];
    assert_eq!((a0[2].cell, a0[2].orientation), ((13, 31), 0));
    assert_eq!((a0[3].cell, a0[3].orientation), ((13, 31), 3));
    assert_eq!((a0[5].cell, a0[6].cell, a0[8].cell, a0[9].cell), ((13, 31), (13, 30), (13, 30), (13, 29)));
    let kit = read_plan_of_maze();
    assert_eq!((kit.error_count, kit.num_planner_errors, kit.ticks, kit.robots), (0, Some(0), 200, 40));
}

fn read_plan_of_maze() -> KitVerdict {
    let r = read_output(OUTPUT, "out.json", LorrPaths::Actual, 32, 32).unwrap();
    let pairs: Vec<(Cell, Cell)> = r.replay.robots.iter().map(|s| (s[0].cell, s.last().unwrap().cell)).collect();
    let sc = scenario_of(maze(), &pairs);
    let plan = read_plan(OUTPUT, "out.json", &sc, LorrPaths::Actual, 2.0).unwrap();
    plan.check(&sc, "out.json").unwrap();
    // Every robot is where the independent replay puts it at every tick, two steps per
    // tick, a forward under way included: 1/3 of a cell per tick of its 3.
    let mut expected = rules_replay_file(OUTPUT, "actualPaths");
    // A forward still under way at the last tick never completes in the file: the robot
    // stays at its cell (the scenario's goal) for those ticks.
    let mut unfinished = 0;
    for states in &mut expected {
        for s in states.iter_mut().rev().take_while(|s| s.3 > 0) {
            s.3 = 0;
            unfinished += 1;
        }
    }
    assert!(unfinished > 0 && unfinished < 80, "{unfinished}");
    let ordered = plan.ordered(&sc);
    let mut within = 0;
    for (i, rp) in ordered.iter().enumerate() {
        let t = crate::Trajectory::for_plan(rp, &sc.robots[i].params);
        for (tick, state) in expected[i].iter().enumerate() {
            let (p, want) = (t.position(tick as f64 * 2.0), rules_position(state, 3));
            assert!(p.dist(want) < 1e-9, "robot {i} tick {tick}: {p:?}, the rules say {want:?} ({state:?})");
            within += (state.3 > 0) as usize;
        }
    }
    assert!(within > 1000, "robot-ticks within a forward: {within}");
    // The report's MAPF view counts each robot in the kit's cell (the one it last stood on).
    assert_eq!(plan.options.get(crate::mapf::plans::MAPF_CELLS), Some(&serde_json::json!("completed")));
    assert_eq!(crate::mapf::plans::cell_paths(&sc, &plan), Some(r.replay.cell_paths()));
    KitVerdict::of(&plan).unwrap()
}

#[test]
fn the_older_one_string_form_and_a_start_written_twice() {
    let text = r#"{"actionModel":"MAPF_T","start":[[0,0,"E"],[0,2,"S","W"]],
        "actualPaths":["F,F,R,F","W,F,C,F"],"plannerPaths":["F,F,R,F","W,F,C,F"],
        "errors":[[0,1,3,"incorrect vector size"]],"numPlannerErrors":1,"makespan":4}"#;
    let r = read_output(text, "old.json", LorrPaths::Actual, 4, 3).unwrap();
    let rows: Vec<Vec<Rules>> = replay_states(&r.replay);
    assert_eq!(rows, rules_replay_file(text, "actualPaths"));
    assert_eq!(
        rows,
        vec![
            vec![(0, 0, 0, 0), (0, 1, 0, 0), (0, 2, 0, 0), (0, 2, 1, 0), (1, 2, 1, 0)],
            vec![(0, 2, 1, 0), (0, 2, 1, 0), (1, 2, 1, 0), (1, 2, 0, 0), (1, 3, 0, 0)]
        ]
    );
    assert_eq!(
        r.replay.notes,
        vec![
            "1 of 2 robots have their start facing written twice ([row, col, \"S\", \"W\"], the kit's writer falls through from south to west); the first facing is taken"
                .to_string()
        ]
    );
    assert_eq!(
        r.output.errors,
        vec![KitError { robots: vec![0, 1], tick: Some(3), message: "incorrect vector size".into() }]
    );
}

#[test]
fn contradictions_are_counted_once_and_the_replay_goes_on() {
    // Snapshots that disagree (robot 0's first one, robot 1's second), a segment that starts
    // at the wrong tick, a path shorter than the others, a makespan that is not the ticks.
    let text = r#"{"actionModel":"MAPF_T","agentMaxCounter":2,"makespan":9,"teamSize":3,
        "start":[[0,0,"E"],[1,0,"E"]],
        "actualPaths":["[(0,0,1,0,0):(F 4)][(5,0,2,0,0):(F 2)]","[(0,1,0,0,0):(F 1,R 1)][(2,1,0,0,0):(W 1)]"]}"#;
    let r = read_output(text, "c.json", LorrPaths::Actual, 5, 5).unwrap();
    assert_eq!(replay_states(&r.replay), rules_replay_file(text, "actualPaths"));
    assert_eq!(r.replay.robots[0].last().unwrap().cell, (3, 0));
    assert_eq!(
        r.replay.notes,
        vec![
            "1 of 2 robots' first segment snapshot differs from their start; the replay begins at the start",
            "1 of 2 later segment snapshots (1 of 2 robots) disagree with the replayed actions (this kit version writes each robot's first snapshot in every segment); the replay follows the actions",
            "1 segment starts at a tick other than the ticks of the actions before it; the replay follows the actions",
            "1 action begins while another is under way (its counter not yet complete); as in the kit, the action under way carries on to its end",
            "1 of 2 robots' paths end before tick 6; they hold their last state to the end",
            "the file's makespan is 9 ticks but its actualPaths cover 6",
            "the file's teamSize is 3 but it has 2 paths",
        ]
    );
    // F then R with a counter of 2: the forward under way carries on (the kit's rule), so
    // robot 1 is half a cell on at tick 1 and one cell east at tick 2, facing east still.
    assert_eq!(r.replay.robots[1][1], TickState { cell: (0, 1), orientation: 0, forward: 1 });
    assert_eq!(r.replay.robots[1][2], TickState { cell: (1, 1), orientation: 0, forward: 0 });
}

/// A forward of counter k moves 1/k of a cell per tick, a wait within it holds the robot
/// where it is, a rotation moves nothing; the timed plan is at those positions at every
/// tick (three steps per tick), and its MAPF view counts the robot in the cell it left.
#[test]
fn a_forward_of_counter_k_moves_one_kth_of_a_cell_per_tick() {
    let text = r#"{"actionModel":"MAPF_T","agentMaxCounter":4,"start":[[1,0,"E"]],
        "actualPaths":["[(0,1,0,0,0):(F 2,W 2,F 2,R 4,F 4)]"]}"#;
    let r = read_output(text, "k.json", LorrPaths::Actual, 6, 4).unwrap();
    let sc = scenario_of(
        GridMap::parse(
            "type octile
height 4
width 6
map
......
......
......
......
",
            "m",
        )
        .unwrap()
        .map,
        &[((0, 1), (1, 2))],
    );
    let plan = read_plan(text, "k.json", &sc, LorrPaths::Actual, 3.0).unwrap();
    let t = crate::Trajectory::for_plan(&plan.robots[0], &sc.robots[0].params);
    let at = |tick: f64| {
        let p = t.position(tick * 3.0);
        ((p.x * 1e9).round() / 1e9, (p.y * 1e9).round() / 1e9)
    };
    // Ticks 0-2: a quarter of a cell east per tick; 2-4: waits, held at half a cell;
    // 4-6: the forward completes at col 1; 6-10: a quarter turn in place (to face south);
    // 10-14: a quarter of a cell south per tick.
    let want = [
        (0.5, 1.5),
        (0.75, 1.5),
        (1.0, 1.5),
        (1.0, 1.5),
        (1.0, 1.5),
        (1.25, 1.5),
        (1.5, 1.5),
        (1.5, 1.5),
        (1.5, 1.5),
        (1.5, 1.5),
        (1.5, 1.5),
        (1.5, 1.75),
        (1.5, 2.0),
        (1.5, 2.25),
        (1.5, 2.5),
    ];
    for (tick, &w) in want.iter().enumerate() {
        assert_eq!(at(tick as f64), w, "tick {tick}");
    }
    // Between ticks the motion is even: half way through tick 0, an eighth of a cell.
    assert_eq!(at(0.5), (0.625, 1.5));
    let cells: Vec<Cell> = crate::mapf::plans::cell_paths(&sc, &plan).unwrap().remove(0);
    let kit: Vec<Cell> = r.replay.robots[0].iter().map(|s| s.cell).collect();
    assert_eq!(cells, kit);
    assert_eq!(&cells[..7], &[(0, 1), (0, 1), (0, 1), (0, 1), (0, 1), (0, 1), (1, 1)]);
    assert_eq!(cells[14], (1, 2));
}

#[test]
fn malformed_outputs_name_robot_segment_and_character() {
    let cases = [
        (
            r#"{"start":[[0,0,"E"]],"actualPaths":["[(0,0,0,0,0):(F 3,Q 1)]"]}"#,
            "bad.json: actualPaths[0] (robot 0), segment 0: character 19: expected an action F, R, C, W or T, found 'Q'",
        ),
        (
            r#"{"start":[[0,0,"E"],[1,1,"X"]],"actualPaths":["F","F"]}"#,
            "bad.json: start[1] (robot 1): expected [row, col, \"E\" | \"S\" | \"W\" | \"N\"], found a string as the facing",
        ),
        (
            r#"{"start":[[0,0,"N"]],"actualPaths":["[(0,0,0,3,0):(W 2)][(2,0,0,3,0):(F 1)]"]}"#,
            "bad.json: actualPaths[0] (robot 0), segment 1: character 34: this forward at tick 2 drives the robot off the 4 x 4 map (from row 0, col 0)",
        ),
        (
            r#"{"start":[[0,0,"E"]],"actualPaths":[7]}"#,
            "bad.json: actualPaths[0] (robot 0): expected a path string, found a number",
        ),
        (r#"{"start":[[0,0,"E"]],"actualPaths":["F"],"#, "bad.json:1:41: truncated JSON (the file ends too early)"),
        (r#"{"start":[[0,0,"E"]]}"#, "bad.json: actualPaths: missing; the file has no paths of this kind"),
        (
            r#"{"actionModel":"MAPF","start":[[0,0,"E"]],"actualPaths":["F"]}"#,
            "bad.json: actionModel: is \"MAPF\"; coati replays the MAPF_T action model",
        ),
    ];
    for (text, message) in cases {
        let e = read_output(text, "bad.json", LorrPaths::Actual, 4, 4).unwrap_err().to_string();
        assert!(e.contains(message), "{text}\n{e}");
    }
}

#[test]
fn the_maze_problem_imports_with_first_task_goals_and_keeps_its_timing() {
    let problem = LorrProblem::parse(PROBLEM, "maze-example_40.json").unwrap();
    assert_eq!((problem.agent_counter, problem.agent_size, problem.team_size), (3, 1.0, Some(40)));
    let map = maze();
    let sources = ImportSources {
        problem: &problem,
        problem_name: "maze-example_40.json",
        map: &map,
        map_name: "maze-32-32-2.map",
        agents_text: AGENTS,
        agents_source: "a.agents",
    };
    let im = import(&sources, Some(3), Goals::FirstTask { text: TASKS, source: "t.tasks" }).unwrap();
    // Agents 1005, 345, 439 on a 32-wide map; tasks 203,453 / 769,71 / ...
    assert_eq!(im.pairs[0], ((1005 % 32, 1005 / 32), (203 % 32, 203 / 32)));
    assert_eq!(im.pairs[1], ((345 % 32, 345 / 32), (769 % 32, 769 / 32)));
    assert!(im.description.starts_with("The first 3 of the 40 robots of the League of Robot Runners problem maze-example_40.json (2026 LoRR) on maze-32-32-2.map; each robot's goal is the first errand of its first task"), "{}", im.description);
    let delay = im.info.delay.clone().unwrap();
    assert_eq!(
        (delay.min_delay, delay.max_delay, delay.event_model, delay.duration_model),
        (5, 12, EventModel::Bernoulli, DurationModel::Gaussian)
    );
    assert_eq!((delay.p_delay, delay.gauss_mean_ratio, delay.gauss_std_ratio), (0.0003, Some(0.5), Some(0.22)));
    // The scenario keeps it through its TOML.
    let mut sc = scenario_of(map.clone(), &im.pairs);
    sc.lorr = Some(im.info.clone());
    let text = sc.to_toml();
    assert!(text.contains("[lorr]\nagent_counter = 3\nagent_size = 1.0\ngoals = \"first-task\""), "{text}");
    let back = Scenario::parse_with(&text, "s.toml", &|_| Ok(("m.map".into(), MAP.into()))).unwrap().scenario;
    assert_eq!(back.lorr, Some(im.info));
    // From the output: goals where the actual paths end, said in the description.
    let im = import(&sources, None, Goals::FromOutput { text: OUTPUT, source: "o.json" }).unwrap();
    let r = read_output(OUTPUT, "o.json", LorrPaths::Actual, 32, 32).unwrap();
    assert_eq!(im.pairs.iter().map(|p| p.1).collect::<Vec<_>>(), path_end_goals(&r));
    assert_eq!(im.info.goals, GoalSource::PathEnd);
    assert!(im.description.contains("where its actualPaths end in o.json after 200 ticks"), "{}", im.description);
    let e = import(&sources, Some(41), Goals::FirstTask { text: TASKS, source: "t.tasks" }).unwrap_err().to_string();
    assert!(e.contains("a.agents: agents: 41 agents were asked for, but the file has 40; ask for 1 to 40"), "{e}");
}

#[test]
fn warehouse_cells_e_and_s_are_free_at_and_t_blocked() {
    let text = "type octile\nheight 2\nwidth 4\nmap\nE.S@\nT.EE\n";
    let m = GridMap::parse(text, "w.map").unwrap().map;
    assert_eq!(m.blocked, vec![false, false, false, true, true, false, false, false]);
}

#[test]
fn a_plan_whose_starts_are_not_the_scenarios_is_refused() {
    let text = r#"{"start":[[0,0,"E"]],"actualPaths":["F"]}"#;
    let map = GridMap { width: 3, height: 1, blocked: vec![false; 3] };
    let sc = scenario_of(map, &[((1, 0), (2, 0))]);
    let e = read_plan(text, "o.json", &sc, LorrPaths::Actual, 1.0).unwrap_err().to_string();
    assert!(
        e.contains(
            "o.json: start[0] (robot 0): starts at row 0, col 0, but robot A0 of the scenario starts at (1.5, 0.5)"
        ),
        "{e}"
    );
}

#[test]
fn a_file_that_drives_every_robot_off_the_map_reports_a_bounded_number_of_problems() {
    let starts: Vec<String> = (0..30).map(|i| format!("[0,{i},\"N\"]")).collect();
    let paths: Vec<&str> = vec!["F"; 30];
    let text =
        format!(r#"{{"start":[{}],"actualPaths":{}}}"#, starts.join(","), serde_json::to_string(&paths).unwrap());
    let e = read_output(&text, "off.json", LorrPaths::Actual, 30, 2).unwrap_err();
    assert_eq!(e.problems.len(), crate::mapf::MAX_PROBLEMS + 1);
    assert_eq!(e.problems.last().unwrap().message, "and 10 more problems not shown");
    assert!(
        e.problems[0]
            .message
            .contains("this forward at tick 0 drives the robot off the 30 x 2 map (from row 0, col 0)"),
        "{e}"
    );
}

/// Found by fuzzing (`lorr_output`): a file whose starts are all malformed and which has no
/// paths of the kind asked for returned every start's problem, past the cap.
#[test]
fn malformed_starts_and_missing_paths_report_a_bounded_number_of_problems() {
    let starts: Vec<&str> = vec!["[6,319,14,1]"; 30];
    let text = format!(r#"{{"start":[{}],"plannerPaths":[]}}"#, starts.join(","));
    let e = read_output(&text, "starts.json", LorrPaths::Actual, 32, 32).unwrap_err();
    assert_eq!(e.problems.len(), crate::mapf::MAX_PROBLEMS + 1, "{e}");
    assert_eq!(e.problems[0].entry, "start[0] (robot 0)", "{e}");
    assert_eq!(e.problems.last().unwrap().message, "and 11 more problems not shown", "{e}");
}
