//! LaCAM on small maps and the MovingAI samples: valid plans, completeness (it solves what
//! PIBT cannot and says when nothing can be solved), optimality where the search ends,
//! determinism, and the budgets.

use super::{self as lacam, *};
use crate::mapf_grid::physical::{PhysicalRule, retime};
use crate::pibt::{self, PibtOptions};
use coati_model::mapf::check::{self, DEFAULT_FINDING_LIMIT, Motion};
use coati_model::mapf::{GridMap, sum_of_costs};

const RANDOM_MAP: &str = include_str!("../../../scenarios/mapf/random-32-32-10.map");
const WAREHOUSE_MAP: &str = include_str!("../../../scenarios/mapf/warehouse-20-40-10-2-2.map");

fn map(text: &str) -> GridMap {
    GridMap::parse(text, "sample.map").unwrap_or_else(|e| panic!("{e}")).map
}

/// Plans with LaCAM; the plan must pass the checker, start at the starts and end at the goals.
fn plan_checked(m: &GridMap, starts: &[Cell], goals: &[Cell], opts: &LacamOptions) -> Outcome {
    let out = lacam::plan(m, starts, goals, opts, &Control::NONE).unwrap_or_else(|e| panic!("{e}"));
    let r = check::check(m, &out.paths, DEFAULT_FINDING_LIMIT);
    assert!(r.is_valid(), "{:?}", &r.findings[..r.findings.len().min(5)]);
    assert!(check::check_endpoints(&out.paths, starts, goals, 10).is_valid());
    let len = out.paths[0].len();
    assert!(out.paths.iter().all(|p| p.len() == len), "paths of one length");
    out
}

/// The corridor with one side pocket where PIBT livelocks whatever the seed: LaCAM solves
/// it, and its search ends, so the solution is optimal: one agent waits in the pocket while
/// the other passes, 5 + 6 = 11 steps (the pocket costs its agent 2 steps, and the other
/// cannot pass the pocket's cell before step 3, so one wait).
#[test]
fn lacam_solves_the_corridor_pibt_livelocks_in_optimally() {
    let m = map("type octile\nheight 2\nwidth 5\nmap\n.....\n@@.@@\n");
    let (starts, goals) = ([(0, 0), (4, 0)], [(4, 0), (0, 0)]);
    assert!(matches!(
        pibt::plan(&m, &starts, &goals, &PibtOptions::default(), &Control::NONE),
        Err(MapfError::StepLimit { .. })
    ));
    for seed in 0..4 {
        // The search alone, without the refinement, on after its first solution.
        let out = plan_checked(&m, &starts, &goals, &LacamOptions { seed, refine: Some(0), ..Default::default() });
        assert!(out.optimal, "seed {seed}: the search ends on so small an instance");
        assert_eq!((sum_of_costs(&out.paths), out.sum_of_loss, out.lower_bound), (11, 11, 8), "seed {seed}");
        assert_eq!(out.cut_short, None);
    }
}

/// Without the pocket no swap is possible: the search runs out of configurations and says
/// that no solution exists.
#[test]
fn lacam_says_when_no_solution_exists() {
    let m = map("type octile\nheight 1\nwidth 5\nmap\n.....\n");
    let r = lacam::plan(&m, &[(0, 0), (4, 0)], &[(4, 0), (0, 0)], &LacamOptions::default(), &Control::NONE);
    // Two agents in order on five cells: 10 configurations.
    assert_eq!(r, Err(MapfError::NoSolution { agents: 2, configurations: 10 }));
    assert_eq!(
        r.unwrap_err().to_string(),
        "no solution exists: LaCAM tried every configuration the 2 agents can reach (10) and none has every agent at its goal"
    );
    // A budget that ends first says so and names the option.
    let m = map("type octile\nheight 2\nwidth 5\nmap\n.....\n@@.@@\n");
    let opts = LacamOptions { iterations: Some(2), ..Default::default() };
    let e = lacam::plan(&m, &[(0, 0), (4, 0)], &[(4, 0), (0, 0)], &opts, &Control::NONE).unwrap_err();
    assert!(matches!(e, MapfError::NoSolutionWithin { iterations: 2, agents: 2, .. }), "{e}");
    assert!(e.to_string().contains("raise lacam_iterations"), "{e}");
}

/// LaCAM solves every random instance of the sample maps that PIBT fails (PIBT's own test
/// pins how many it solves) within 2000 iterations, and its sums of costs are at least the
/// lower bound.
#[test]
fn lacam_solves_the_instances_pibt_fails() {
    let cases: &[(&str, usize, u64)] = &[(RANDOM_MAP, 100, 10), (RANDOM_MAP, 200, 10), (WAREHOUSE_MAP, 300, 2)];
    let mut pibt_failed = 0;
    for &(text, agents, instances) in cases {
        let m = map(text);
        for k in 0..instances {
            let (starts, goals) = pibt::random_instance(&m, agents, k).unwrap();
            let opts = LacamOptions { seed: k, iterations: Some(2000), refine: Some(20), ..Default::default() };
            let out = plan_checked(&m, &starts, &goals, &opts);
            let soc = sum_of_costs(&out.paths) as u64;
            assert!(soc >= out.lower_bound && out.sum_of_loss <= out.searched_cost, "{soc} {}", out.lower_bound);
            assert!(soc <= out.searched_cost, "the refinement never raises the cost: {soc} {}", out.searched_cost);
            match pibt::plan(&m, &starts, &goals, &PibtOptions { seed: k, ..Default::default() }, &Control::NONE) {
                Ok(_) => {}
                Err(MapfError::StepLimit { .. }) => pibt_failed += 1,
                Err(e) => panic!("{e}"),
            }
        }
    }
    assert_eq!(pibt_failed, 4, "PIBT's test pins 2 failures at 100 and 2 at 200 agents");
}

/// The same seed and budget give the same paths, and the iterations a plan records make it
/// again when given as the budget.
#[test]
fn lacam_is_deterministic_and_its_iterations_make_the_plan_again() {
    let m = map(RANDOM_MAP);
    let (starts, goals) = pibt::random_instance(&m, 60, 7).unwrap();
    let opts = LacamOptions { seed: 7, iterations: Some(3000), ..Default::default() };
    let a = plan_checked(&m, &starts, &goals, &opts);
    let b = plan_checked(&m, &starts, &goals, &opts);
    assert_eq!(a, b);
    let again = plan_checked(&m, &starts, &goals, &LacamOptions { iterations: Some(a.iterations), ..opts });
    assert_eq!(again.paths, a.paths);
    // Refinement after the first solution never makes it worse.
    let first = plan_checked(&m, &starts, &goals, &LacamOptions { iterations: Some(a.first_solution), ..opts });
    assert!(a.sum_of_loss <= first.sum_of_loss, "{} {}", a.sum_of_loss, first.sum_of_loss);
    let other = plan_checked(&m, &starts, &goals, &LacamOptions { seed: 8, ..opts });
    assert_ne!(other.paths, a.paths, "the seed is used");
}

/// A memory budget the search's nodes reach returns the solution found, marked as cut short
/// by it; a budget below what planning needs at all is refused before it starts, naming the
/// estimate.
#[test]
fn lacam_memory_budget_cuts_short_or_refuses() {
    let m = map(WAREHOUSE_MAP);
    let (starts, goals) = pibt::random_instance(&m, 200, 1).unwrap();
    let opts = LacamOptions { seed: 1, max_memory_mb: 40, refine: Some(0), ..Default::default() };
    let out = plan_checked(&m, &starts, &goals, &opts);
    assert_eq!(out.cut_short, Some(CutShort::Memory));
    let e = lacam::plan(&m, &starts, &goals, &LacamOptions { max_memory_mb: 1, ..opts }, &Control::NONE).unwrap_err();
    assert!(matches!(e, MapfError::Memory { limit_mb: 1, .. }), "{e}");
    assert!(e.to_string().contains("estimated before planning"), "{e}");
}

/// Under the physical rule at a spacing of 0.9 cells LaCAM's plan, timed again by the rule,
/// has no right-angle following (the one allowed MAPF move that brings centres closer than a
/// cell), is valid, keeps each agent's cells in order, and costs a few steps more.
#[test]
fn lacam_under_the_physical_rule_never_follows_around_a_corner() {
    let m = map(RANDOM_MAP);
    let (starts, goals) = pibt::random_instance(&m, 50, 3).unwrap();
    let plain = plan_checked(&m, &starts, &goals, &LacamOptions { seed: 3, ..Default::default() });
    let turns = |paths: &[Vec<Cell>]| {
        let mut count = 0;
        for t in 1..paths[0].len() {
            for a in 0..paths.len() {
                for b in a + 1..paths.len() {
                    let (ma, mb) = ((paths[a][t - 1], paths[a][t]), (paths[b][t - 1], paths[b][t]));
                    if check::classify(ma, mb) == Motion::FollowTurn {
                        count += 1;
                    }
                }
            }
        }
        count
    };
    assert!(turns(&plain.paths) > 0, "the plain plan follows around corners");
    let safe = plan_checked(&m, &starts, &goals, &LacamOptions { seed: 3, physical: Some(0.9), ..Default::default() });
    let rule = PhysicalRule::new(0.9).unwrap();
    let timed = retime(&safe.paths, &rule).unwrap();
    assert_eq!(turns(&timed), 0);
    assert!(check::check(&m, &timed, timed[0].len()).is_valid());
    let cells = |p: &[Cell]| {
        let mut c = p.to_vec();
        c.dedup();
        c
    };
    for (a, (before, after)) in safe.paths.iter().zip(&timed).enumerate() {
        assert_eq!(cells(before), cells(after), "agent {a}");
    }
    let (before, after) = (sum_of_costs(&safe.paths), sum_of_costs(&timed));
    assert!(after.abs_diff(before) * 20 < before, "sum of costs {before} -> {after}");
}

/// PIBT's plans under the rule, timed again, on three instances: valid, and no two agents
/// make a move pair the rule forbids at any step (the plans before timing do).
#[test]
fn retimed_plans_keep_the_rule_at_every_step() {
    let m = map(RANDOM_MAP);
    let rule = PhysicalRule::new(0.95).unwrap();
    let forbidden = |paths: &[Vec<Cell>]| {
        let mut count = 0;
        for t in 1..paths[0].len() {
            for a in 0..paths.len() {
                for b in 0..paths.len() {
                    count += usize::from(
                        a != b && rule.forbids((paths[a][t - 1], paths[a][t]), (paths[b][t - 1], paths[b][t])),
                    );
                }
            }
        }
        count
    };
    let mut before = 0;
    for seed in 1..=3 {
        let (starts, goals) = pibt::random_instance(&m, 60, seed).unwrap();
        let opts = PibtOptions { seed, physical: Some(0.95), ..Default::default() };
        let paths = pibt::plan(&m, &starts, &goals, &opts, &Control::NONE).unwrap();
        let timed = retime(&paths, &rule).unwrap();
        assert!(check::check(&m, &timed, timed[0].len()).is_valid(), "seed {seed}");
        assert_eq!(forbidden(&timed), 0, "seed {seed}");
        assert_eq!(timed.iter().map(|p| *p.last().unwrap()).collect::<Vec<_>>(), goals, "seed {seed}");
        before += forbidden(&paths);
    }
    assert!(before > 0, "the plans before timing follow round corners");
}

/// The refinement after the search, on 150 agents of the random sample map: its plan is
/// valid, costs well below the search's (4,352 to 3,447 in 300 groups), is made
/// again by the same seed and groups, and no refinement leaves the search's plan.
#[test]
fn refinement_lowers_the_search_cost_and_is_deterministic() {
    let m = map(RANDOM_MAP);
    let (starts, goals) = pibt::random_instance(&m, 150, 5).unwrap();
    let opts = LacamOptions { seed: 5, refine: Some(300), ..Default::default() };
    let a = plan_checked(&m, &starts, &goals, &opts);
    assert_eq!(a, plan_checked(&m, &starts, &goals, &opts));
    let r = a.refine.clone().expect("the refinement ran");
    assert_eq!((r.iterations, r.cut_short), (300, None));
    let soc = sum_of_costs(&a.paths) as u64;
    assert_eq!((a.searched_cost, soc), (4352, 3447));
    assert!(soc >= a.lower_bound);
    // The same search without the refinement (which would otherwise search on).
    let none =
        plan_checked(&m, &starts, &goals, &LacamOptions { refine: Some(0), iterations: Some(a.iterations), ..opts });
    assert_eq!((sum_of_costs(&none.paths) as u64, none.refine), (a.searched_cost, None));
    assert_ne!(plan_checked(&m, &starts, &goals, &LacamOptions { seed: 6, ..opts }).paths, a.paths);
}

/// Under the physical rule the refinement plans no rotation: the refined plans of dense
/// instances are timed by the rule without an error, valid, and cheaper than the search's.
#[test]
fn refined_plans_under_the_physical_rule_can_be_timed() {
    let m = map(RANDOM_MAP);
    let rule = PhysicalRule::new(0.9).unwrap();
    for seed in 1..=3 {
        let (starts, goals) = pibt::random_instance(&m, 200, seed).unwrap();
        let opts = LacamOptions { seed, physical: Some(0.9), refine: Some(200), ..Default::default() };
        let out = plan_checked(&m, &starts, &goals, &opts);
        assert!((sum_of_costs(&out.paths) as u64) < out.searched_cost, "seed {seed}");
        let timed = retime(&out.paths, &rule).unwrap_or_else(|e| panic!("seed {seed}: {e}"));
        assert!(check::check(&m, &timed, DEFAULT_FINDING_LIMIT).is_valid(), "seed {seed}");
    }
}
