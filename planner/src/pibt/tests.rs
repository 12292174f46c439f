//! PIBT on the MovingAI samples in `scenarios/mapf/`: plans pass the MAPF check, pinned
//! results, errors that name the agent and the fix.

use super::{self as pibt, *};
use coati_model::mapf::check::{self, DEFAULT_FINDING_LIMIT};
use coati_model::mapf::{Cell, GridMap, MapfError, makespan, parse_scen, sum_of_costs};
use std::sync::atomic::AtomicBool;

const RANDOM_MAP: &str = include_str!("../../../scenarios/mapf/random-32-32-10.map");
const WAREHOUSE_MAP: &str = include_str!("../../../scenarios/mapf/warehouse-20-40-10-2-2.map");
const RANDOM_SCEN: &str = include_str!("../../../scenarios/mapf/random-32-32-10-random-1.scen");

fn map(text: &str) -> GridMap {
    match GridMap::parse(text, "sample.map") {
        Ok(p) if p.warnings.is_empty() => p.map,
        Ok(p) => panic!("unexpected warnings: {:?}", p.warnings),
        Err(e) => panic!("{e}"),
    }
}

/// Plans with PIBT; a plan must pass the checker, start at the starts, end at the goals, and
/// have paths of one length. `None`: PIBT hit its step limit (it is not complete).
fn plan_checked(m: &GridMap, starts: &[Cell], goals: &[Cell], seed: u64) -> Option<Vec<Vec<Cell>>> {
    let opts = PibtOptions { seed, max_steps: None, ..Default::default() };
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
        let r = pibt::plan(m, starts, goals, &PibtOptions { seed: 0, max_steps, ..Default::default() }, &control);
        assert_eq!(r.map_err(|e| e.to_string()), Err(expected.to_string()));
    }
    // The shortest way round the wall is 7 steps: a limit of 7 is enough.
    let ok = pibt::plan(
        &m,
        &[(0, 0)],
        &[(3, 0)],
        &PibtOptions { seed: 0, max_steps: Some(7), ..Default::default() },
        &Control::NONE,
    )
    .unwrap();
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
            &PibtOptions { seed, max_steps: None, ..Default::default() },
            &Control::NONE,
        );
        assert_eq!(r, Err(MapfError::StepLimit { limit: 4 * 4 + 5 + 2, remaining: 2, agents: 2 }), "seed {seed}");
    }
}

/// The distance tables: `u16` on a map of more than 65,535 free cells whose distances are
/// short, sparse when dense ones do not fit, and the same distances in every storage (so the
/// storage never changes PIBT's choices); a budget below what
/// planning needs is refused before it starts, with the estimate.
#[test]
fn pibt_tables_fit_the_budget_and_never_change_the_plan() {
    use crate::mapf_grid::distance::{Distances, Storage};
    use crate::mapf_grid::graph::{self, Graph};
    let side = 300;
    let text =
        format!("type octile\nheight {side}\nwidth {side}\nmap\n{}", format!("{}\n", ".".repeat(side)).repeat(side));
    let m = map(&text);
    let g = Graph::new(&m);
    assert_eq!((g.free(), g.distance_bound()), (90_000, 2 * 598));
    let (starts, goals) = pibt::random_instance(&m, 20, 5).unwrap();
    let (s, t) = graph::endpoints(&m, &g, &starts, &goals).unwrap();
    let dense = Distances::layout(&g, &s, &t, 10_000_000);
    assert_eq!((dense.storage, dense.bytes), (Storage::Narrow, 20 * 90_000 * 2));
    let sparse = Distances::layout(&g, &s, &t, 3_000_000);
    assert_eq!(sparse.storage, Storage::Sparse);
    assert!(sparse.bytes < 3_000_000, "{sparse:?}");
    // Every storage holds the exact distances: the same for every cell asked, in any order.
    let mut tables =
        [Storage::Narrow, Storage::Wide, Storage::Sparse].map(|storage| Distances::new(&g, &s, &t, storage, u64::MAX));
    for agent in 0..20u32 {
        for v in (0..g.free() as u32).step_by(997).chain([s[agent as usize]]) {
            let d = tables.each_mut().map(|table| table.get(&g, agent, v).unwrap());
            assert!(d[0] == d[1] && d[1] == d[2], "agent {agent}, cell {v}: {d:?}");
            let (c, goal) = (g.cell[v as usize], g.cell[t[agent as usize] as usize]);
            assert_eq!(d[0], c.0.abs_diff(goal.0) + c.1.abs_diff(goal.1), "an empty map's distance is Manhattan");
        }
    }
    let plan = |mb| {
        pibt::plan(
            &m,
            &starts,
            &goals,
            &PibtOptions { seed: 5, max_memory_mb: mb, ..Default::default() },
            &Control::NONE,
        )
    };
    assert!(plan(100).is_ok());
    let e = plan(1).unwrap_err().to_string();
    assert!(e.starts_with("planning needs about ") && e.contains("estimated before planning"), "{e}");
    assert!(e.contains("more than the memory budget of 1 MB; raise max_memory"), "{e}");
}
