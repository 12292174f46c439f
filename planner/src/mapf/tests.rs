//! Tests across the MAPF modules, on the MovingAI samples in `scenarios/mapf/`.

use super::check::{self, DEFAULT_FINDING_LIMIT};
use super::pibt::{self, PibtOptions};
use super::solvers::{self, SolverFormat};
use super::*;
use crate::control::Control;
use std::sync::atomic::AtomicBool;

const RANDOM_MAP: &str = include_str!("../../../scenarios/mapf/random-32-32-10.map");
const EMPTY_MAP: &str = include_str!("../../../scenarios/mapf/empty-32-32.map");
const WAREHOUSE_MAP: &str = include_str!("../../../scenarios/mapf/warehouse-20-40-10-2-2.map");
const RANDOM_SCEN: &str = include_str!("../../../scenarios/mapf/random-32-32-10-random-1.scen");

fn map(text: &str) -> GridMap {
    match GridMap::parse(text, "sample.map") {
        Ok(p) if p.warnings.is_empty() => p.map,
        Ok(p) => panic!("unexpected warnings: {:?}", p.warnings),
        Err(e) => panic!("{e}"),
    }
}

#[test]
fn sample_maps_and_scenario_parse_exactly() {
    let cases: &[(&str, u32, u32, usize)] =
        &[(RANDOM_MAP, 32, 32, 102), (EMPTY_MAP, 32, 32, 0), (WAREHOUSE_MAP, 340, 164, 17_004)];
    for &(text, w, h, blocked) in cases {
        let m = map(text);
        assert_eq!((m.width, m.height, m.blocked_count()), (w, h, blocked));
    }
    let random = map(RANDOM_MAP);
    assert!(!random.is_free(7, 0) && random.is_free(6, 0), "row 0 is .......@");
    let agents = parse_scen(RANDOM_SCEN, "random-1.scen").unwrap();
    assert_eq!(agents.len(), 461);
    let (first, last) = (&agents[0], &agents[460]);
    assert_eq!(
        (first.bucket, first.map.as_str(), first.start, first.goal),
        (3, "random-32-32-10.map", (11, 6), (7, 18))
    );
    assert_eq!((first.optimal, first.line), (13.65685425, 2));
    assert_eq!((last.bucket, last.start, last.goal, last.optimal, last.line), (2, (14, 0), (5, 0), 9.82842712, 462));
    assert_eq!(check_agents(&agents, &random, "random-1.scen"), Ok(()));
    // The same rows against a map of another size: every row is named (the first 20 shown).
    let e = check_agents(&agents, &map(WAREHOUSE_MAP), "random-1.scen").unwrap_err();
    assert_eq!(e.problems.len(), MAX_PROBLEMS + 1);
    assert!(e.problems[0].message.starts_with("the row was made for a 32 x 32 map but the map is 340 x 164"));
    assert_eq!(e.problems[MAX_PROBLEMS].message, "and 493 more problems not shown");
}

/// One plan of three agents on `random-32-32-10`, as each solver writes it.
const PLAN_LACAM: &str = "agents=3\nmap_file=random-32-32-10.map\nsolver=planner\nsolved=1\nsoc=4\nmakespan=3\n\
starts=(0,0),(2,0),(5,1),\ngoals=(2,0),(3,1),(5,1),\nsolution=\n\
0:(0,0),(2,0),(5,1),\n1:(1,0),(3,0),(5,1),\n2:(2,0),(3,1),(5,1),\n3:(2,0),(3,1),(5,1),\n";
const PLAN_EECBS: &str = "Agent 0: (0,0)->(0,1)->(0,2)->\nAgent 1: (0,2)->(0,3)->(1,3)->\nAgent 2: (1,5)->\n";

#[test]
fn lacam_and_eecbs_files_of_one_plan_give_the_same_paths() {
    let lacam = solvers::parse(PLAN_LACAM, "plan.txt", SolverFormat::Lacam).unwrap();
    let eecbs = solvers::parse(PLAN_EECBS, "paths.txt", SolverFormat::Eecbs).unwrap();
    assert_eq!(
        (solvers::detect(PLAN_LACAM), solvers::detect(PLAN_EECBS)),
        (Some(SolverFormat::Lacam), Some(SolverFormat::Eecbs))
    );
    let steps = lacam.paths[0].len();
    let padded: Vec<Vec<Cell>> =
        eecbs.paths.iter().map(|p| (0..steps).map(|t| *p.get(t).or(p.last()).unwrap()).collect()).collect();
    assert_eq!(padded, lacam.paths);
    assert_eq!(lacam.paths[1], vec![(2, 0), (3, 0), (3, 1), (3, 1)]);
    for p in [&lacam, &eecbs] {
        assert_eq!((sum_of_costs(&p.paths), makespan(&p.paths)), (4, 2), "{:?}", p.format);
        assert!(check::check(&map(RANDOM_MAP), &p.paths, 10).is_valid(), "{:?}", p.format);
    }
    let ends = check::check_endpoints(&eecbs.paths, lacam.starts.as_ref().unwrap(), lacam.goals.as_ref().unwrap(), 10);
    assert!(ends.is_valid(), "{ends:?}");
    // Each written in the other's format reads back as the same paths.
    let again = solvers::to_lacam(&eecbs.paths, &lacam.meta).unwrap();
    let again = solvers::parse(&again, "again.txt", SolverFormat::Lacam).unwrap();
    assert_eq!(
        again.paths,
        lacam.paths.iter().map(|p| p[..3].to_vec()).collect::<Vec<_>>(),
        "to the longest EECBS path"
    );
    assert_eq!(
        solvers::parse(&solvers::to_eecbs(&lacam.paths), "again.txt", SolverFormat::Eecbs).unwrap().paths,
        lacam.paths
    );
}

#[test]
fn costs_follow_the_mapf_conventions() {
    let cases: &[(&[Cell], usize)] = &[
        (&[], 0),
        (&[(1, 1)], 0),
        (&[(1, 1), (1, 1), (1, 1)], 0),
        (&[(0, 0), (1, 0), (1, 0)], 1),
        // Leaving the goal and coming back: the cost is the last arrival.
        (&[(1, 0), (0, 0), (1, 0), (1, 0)], 2),
    ];
    for &(path, cost) in cases {
        assert_eq!(agent_cost(path), cost, "{path:?}");
    }
    let paths: Vec<Vec<Cell>> = cases.iter().map(|c| c.0.to_vec()).collect();
    assert_eq!((sum_of_costs(&paths), makespan(&paths)), (3, 2));
}

/// Plans with PIBT; a plan must pass the checker, start at the starts, end at the goals, and
/// have paths of one length. `None`: PIBT hit its step limit (it is not complete).
fn plan_checked(m: &GridMap, starts: &[Cell], goals: &[Cell], seed: u64) -> Option<Vec<Vec<Cell>>> {
    let opts = PibtOptions { seed, max_steps: None };
    let paths = match pibt::plan(m, starts, goals, &opts, &Control::NONE) {
        Ok(p) => p,
        Err(MapfError::StepLimit { .. }) => return None,
        Err(e) => panic!("seed {seed}, {} agents: {e}", starts.len()),
    };
    let r = check::check(m, &paths, DEFAULT_FINDING_LIMIT);
    assert!(r.is_valid(), "seed {seed}: {:?}", &r.findings[..r.findings.len().min(5)]);
    assert!(check::check_endpoints(&paths, starts, goals, 10).is_valid());
    let len = paths[0].len();
    assert!(paths.iter().all(|p| p.len() == len), "paths of one length");
    assert!(paths.iter().zip(goals).all(|(p, g)| p.last() == Some(g)), "everyone ends at the goal");
    Some(paths)
}

/// PIBT on random instances of two benchmark maps: every plan passes the checker, and its sum
/// of costs is at least its lower bound. How many instances PIBT solves is pinned (it is not
/// complete: dense instances can livelock), so a change in its choices shows here.
#[test]
fn pibt_plans_pass_the_checker_on_random_instances() {
    let cases: &[(&str, usize, u64, usize)] = &[
        (RANDOM_MAP, 1, 10, 10),
        (RANDOM_MAP, 10, 10, 10),
        (RANDOM_MAP, 50, 10, 10),
        (RANDOM_MAP, 100, 10, 8),
        (RANDOM_MAP, 200, 10, 8),
        (WAREHOUSE_MAP, 300, 3, 3),
    ];
    for &(text, agents, instances, solved) in cases {
        let m = map(text);
        let mut n = 0;
        for k in 0..instances {
            let (starts, goals) = pibt::random_instance(&m, agents, k).unwrap();
            let Some(paths) = plan_checked(&m, &starts, &goals, k) else { continue };
            n += 1;
            let bound: usize =
                starts.iter().zip(&goals).map(|(s, g)| (s.0.abs_diff(g.0) + s.1.abs_diff(g.1)) as usize).sum();
            assert!(sum_of_costs(&paths) >= bound, "{agents} agents, instance {k}");
        }
        assert_eq!(n, solved, "{agents} agents: instances solved");
    }
}

/// The first 100 rows of the sample scenario, planned with seed 0: the exact costs are
/// pinned, so a change to the planner's choices shows here.
#[test]
fn pibt_on_the_sample_scenario_is_pinned_and_deterministic() {
    let m = map(RANDOM_MAP);
    let agents = parse_scen(RANDOM_SCEN, "random-1.scen").unwrap();
    let (starts, goals): (Vec<Cell>, Vec<Cell>) = agents[..100].iter().map(|a| (a.start, a.goal)).unzip();
    let a = plan_checked(&m, &starts, &goals, 0).unwrap();
    assert_eq!((sum_of_costs(&a), makespan(&a), a[0].len()), (2994, 61, 62), "pinned costs");
    assert_eq!(plan_checked(&m, &starts, &goals, 0).unwrap(), a, "same seed, same paths");
    let others: Vec<_> = (1..4).map(|s| plan_checked(&m, &starts, &goals, s).map(|p| sum_of_costs(&p))).collect();
    assert_eq!(others, [Some(2935), Some(2971), Some(2932)], "other seeds break ties otherwise");
}

#[test]
fn random_instances_are_distinct_free_and_seeded() {
    let m = map(WAREHOUSE_MAP);
    let (s, g) = pibt::random_instance(&m, 1000, 7).unwrap();
    for cells in [&s, &g] {
        let mut sorted = cells.clone();
        sorted.sort_unstable();
        sorted.dedup();
        assert_eq!(sorted.len(), 1000);
        assert!(cells.iter().all(|c| m.is_free(c.0, c.1)));
    }
    assert_eq!(pibt::random_instance(&m, 1000, 7).unwrap(), (s.clone(), g));
    assert_ne!(pibt::random_instance(&m, 1000, 8).unwrap().0, s);
    // Two free regions of 3 and 1 cells: agents come from the larger one only.
    let split = GridMap::parse("type octile\nheight 1\nwidth 5\nmap\n...@.\n", "s.map").unwrap().map;
    assert_eq!(pibt::random_instance(&split, 4, 0), Err(MapfError::TooManyAgents { agents: 4, free: 3 }));
    let (s, _) = pibt::random_instance(&split, 3, 0).unwrap();
    assert!(s.iter().all(|c| c.0 < 3), "{s:?}");
}

/// Each impossible request, and PIBT's message.
#[test]
fn pibt_errors_name_the_agent_and_the_fix() {
    let m = GridMap::parse("type octile\nheight 3\nwidth 4\nmap\n..@.\n..@.\n....\n", "m.map").unwrap().map;
    let walled = GridMap::parse("type octile\nheight 1\nwidth 3\nmap\n.@.\n", "w.map").unwrap().map;
    let cancel = AtomicBool::new(true);
    type Case<'a> = (&'a GridMap, &'a [Cell], &'a [Cell], Option<usize>, bool, &'a str);
    let cases: &[Case] = &[
        (
            &m,
            &[(0, 0)],
            &[(1, 0), (0, 1)],
            None,
            false,
            "1 starts but 2 goals; give every agent one start and one goal",
        ),
        (&m, &[(0, 0), (4, 0)], &[(1, 0), (0, 1)], None, false, "agent 1: its start (4, 0) is outside the 4 x 3 map"),
        (
            &m,
            &[(0, 0), (1, 0)],
            &[(1, 1), (2, 1)],
            None,
            false,
            "agent 1: its goal (2, 1) is a blocked cell; move it to a free cell",
        ),
        (
            &m,
            &[(0, 0), (1, 0)],
            &[(3, 0), (3, 0)],
            None,
            false,
            "agents 0 and 1 share the goal (3, 0); every agent needs a goal of its own",
        ),
        (
            &walled,
            &[(0, 0)],
            &[(2, 0)],
            None,
            false,
            "agent 0: its goal (2, 0) cannot be reached from its start (0, 0) (they lie in different free regions of the map)",
        ),
        (
            &m,
            &[(0, 0)],
            &[(3, 0)],
            Some(3),
            false,
            "PIBT reached its step limit of 3 with 1 of 1 agents not at their goals (PIBT is not complete: agents can keep giving way to each other); raise the step limit (pibt_steps), try another seed, or plan this instance with a complete solver such as LaCAM",
        ),
        (&m, &[(0, 0)], &[(3, 0)], None, true, "planning stopped: cancelled"),
    ];
    for &(m, starts, goals, max_steps, cancelled, expected) in cases {
        let control = if cancelled { Control::NONE.with_cancel(&cancel) } else { Control::NONE };
        let r = pibt::plan(m, starts, goals, &PibtOptions { seed: 0, max_steps }, &control);
        assert_eq!(r.map_err(|e| e.to_string()), Err(expected.to_string()));
    }
    // The shortest way round the wall is 7 steps: a limit of 7 is enough.
    let ok =
        pibt::plan(&m, &[(0, 0)], &[(3, 0)], &PibtOptions { seed: 0, max_steps: Some(7) }, &Control::NONE).unwrap();
    assert_eq!(ok[0].len(), 8);
}

/// PIBT is not complete: two agents swapping the ends of a corridor with one side pocket
/// livelock (the one with the higher priority pushes the other into the dead end and waits
/// for it there forever), whatever the seed, and the step limit reports both as away.
#[test]
fn pibt_livelock_in_a_corridor_ends_at_the_step_limit() {
    let m = GridMap::parse("type octile\nheight 2\nwidth 5\nmap\n.....\n@@.@@\n", "c.map").unwrap().map;
    for seed in 0..4 {
        let r = pibt::plan(
            &m,
            &[(0, 0), (4, 0)],
            &[(4, 0), (0, 0)],
            &PibtOptions { seed, max_steps: None },
            &Control::NONE,
        );
        assert_eq!(r, Err(MapfError::StepLimit { limit: 4 * 4 + 5 + 2, remaining: 2, agents: 2 }), "seed {seed}");
    }
}
