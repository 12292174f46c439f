//! Trials: noise off is the ideal run, a trial repeats alone, delays stop the reference
//! within the robot's limits, and the Action Dependency Graph is acyclic, never deadlocks
//! and keeps collision-free plans collision-free under delays.

use super::*;
use crate::testutil::{self, plan, robot};
use coati_model::Policy;
use coati_model::mapf::GridMap;
use coati_model::trace::{Kind, TraceCollector};
use coati_model::{PlanOptions, PlannerKind, RobotPlan, Vec2};
use coati_planner::generate::{GenOptions, generate};
use coati_planner::{PlanRequest, pibt};

fn bundled(name: &str) -> Scenario {
    let text = match name {
        "seed12" => include_str!("../../scenarios/seed12.toml"),
        "akay2023-s1" => include_str!("../../scenarios/akay2023-s1.toml"),
        "circle8" => include_str!("../../scenarios/circle8.toml"),
        "corridor-swap" => include_str!("../../scenarios/corridor-swap.toml"),
        "random-32-32-10-a20" => include_str!("../../scenarios/random-32-32-10-a20.toml"),
        other => panic!("no bundled scenario {other}"),
    };
    let maps = |_: &str| Ok(("random-32-32-10.map".to_string(), MAP.to_string()));
    Scenario::parse_with(text, name, &maps).unwrap_or_else(|e| panic!("{e}")).scenario
}

/// The map of the bundled grid scenario.
const MAP: &str = include_str!("../../scenarios/mapf/random-32-32-10.map");

fn planned(sc: &Scenario, planner: PlannerKind) -> Plan {
    // COA with a tenth of its iterations: enough for a plan of its shape, quick to test.
    let options = PlanOptions { iterations: 100, ..PlanOptions::default() };
    coati_planner::plan(sc, &PlanRequest { planner, seed: 1, options }, &Control::NONE)
        .unwrap_or_else(|e| panic!("{} {}: {e}", sc.name, planner.name()))
}

fn delays(text: &str) -> NoiseOptions {
    NoiseOptions { delay: Some(text.parse().unwrap_or_else(|e| panic!("{e}"))), ..NoiseOptions::default() }
}

fn adg() -> SimOptions {
    SimOptions { policy: Policy::Adg, ..SimOptions::default() }
}

fn trial(index: u64) -> Trial {
    Trial { seed: 1, index }
}

fn run(exec: &Execution, index: u64) -> Summary {
    exec.run(trial(index), &mut [], &Control::NONE).unwrap_or_else(|e| panic!("{e}"))
}

fn robot_contacts(s: &Summary) -> usize {
    s.contacts(Kind::Robot).count()
}

#[test]
fn without_noise_every_trial_is_the_ideal_run() {
    let sc = bundled("akay2023-s1");
    let p = planned(&sc, PlannerKind::Astar);
    let ideal = simulate(&sc, &p, &SimOptions::default(), &mut [], &Control::NONE).unwrap();
    let exec = Execution::new(&sc, &p, &SimOptions::default(), &NoiseOptions::default()).unwrap();
    for index in [0, 7, u64::MAX] {
        let s = exec.run(Trial { seed: 99, index }, &mut [], &Control::NONE).unwrap();
        assert_eq!(s, ideal, "trial {index}");
    }
    let noisy = Execution::new(&sc, &p, &SimOptions::default(), &delays("0.1:1-3")).unwrap();
    assert_eq!(noisy.run_ideal(&mut [], &Control::NONE).unwrap(), ideal);
}

#[test]
fn a_trial_repeats_alone_and_differs_from_the_next() {
    let sc = bundled("seed12");
    let p = testutil::straight(&sc);
    let noise = NoiseOptions {
        delay: Some("0.05:1-5".parse().unwrap()),
        actuation_noise: 0.05,
        obstacle_jitter: Some("3:0.1".parse().unwrap()),
        start_noise: 0.3,
        ..Default::default()
    };
    for opts in [SimOptions::default(), adg()] {
        let digest = |index: u64| {
            let exec = Execution::new(&sc, &p, &opts, &noise).unwrap();
            run(&exec, index).digest
        };
        let exec = Execution::new(&sc, &p, &opts, &noise).unwrap();
        let batch: Vec<String> = (0..4).map(|k| run(&exec, k).digest).collect();
        assert_eq!(digest(2), batch[2], "{}: trial 2 alone", opts.policy);
        assert_ne!(batch[2], batch[3]);
        let ideal = exec.run_ideal(&mut [], &Control::NONE).unwrap().digest;
        assert!(batch.iter().all(|d| *d != ideal));
    }
}

#[test]
fn a_delayed_reference_stands_and_keeps_to_the_limits() {
    let sc = testutil::scenario([40.0, 20.0], 1.0, 1.0, &robot("R1", [5.0, 10.0], [35.0, 10.0]));
    let p = testutil::straight(&sc);
    let ideal = simulate(&sc, &p, &SimOptions::default(), &mut [], &Control::NONE).unwrap();
    let exec = Execution::new(&sc, &p, &SimOptions::default(), &delays("0.2:2-4")).unwrap();
    let mut collector = TraceCollector::new();
    let s = exec.run(trial(1), &mut [&mut collector], &Control::NONE).unwrap();
    let steps = collector.into_trace().steps;
    let refs: Vec<f64> = steps.iter().map(|r| r.robots[0].reference.x).collect();
    let speeds: Vec<f64> = refs.windows(2).map(|w| w[1] - w[0]).collect();
    // Never backwards, never faster than the cruise speed (0.8), speed changes of at most
    // 0.8 × max_accel = 0.4 per step.
    assert!(speeds.iter().all(|&v| (-1e-9..=0.8 + 1e-9).contains(&v)), "{speeds:?}");
    assert!(speeds.windows(2).all(|w| (w[1] - w[0]).abs() <= 0.4 + 1e-9), "{speeds:?}");
    // It stood (at least 2 whole steps at a time) and arrived later; the controller kept up.
    let standing = speeds.windows(2).filter(|w| w[0].abs() < 1e-9 && w[1].abs() < 1e-9).count();
    assert!(standing >= 2, "{speeds:?}");
    let (a0, a1) = (ideal.robots[0].arrival_step.unwrap(), s.robots[0].arrival_step.unwrap());
    assert!(a1 >= a0 + 4, "{a0} -> {a1}");
    assert!(s.robots[0].max_tracking_error < 0.1, "{}", s.robots[0].max_tracking_error);
    assert!(s.robots[0].max_tracking_error >= ideal.robots[0].max_tracking_error);
}

/// The plans of every bundled planner on two bundled scenarios (one with dynamic obstacles,
/// one without).
fn bundled_plans() -> Vec<(Scenario, PlannerKind, Plan)> {
    let mut out = Vec::new();
    for name in ["akay2023-s1", "circle8"] {
        let sc = bundled(name);
        // PIBT and LaCAM plan grid scenarios only.
        for planner in PlannerKind::ALL.into_iter().filter(|&p| !p.grid_only()) {
            let p = planned(&sc, planner);
            out.push((sc.clone(), planner, p));
        }
    }
    let grid = bundled("random-32-32-10-a20");
    let p = planned(&grid, PlannerKind::Pibt);
    out.push((grid, PlannerKind::Pibt, p));
    out
}

#[test]
fn the_adg_of_every_planner_is_acyclic_and_never_deadlocks() {
    // Plans whose robots meet at the same time (astar on circle8 sends all eight through the
    // centre together) are executed one piece after another there, slowly: room to finish.
    let opts = SimOptions { max_steps: Some(4000), ..adg() };
    for (sc, planner, p) in bundled_plans() {
        let exec = Execution::new(&sc, &p, &opts, &delays("0.05:1-5")).unwrap();
        let g = exec.adg().unwrap();
        let order = g.topological_order().unwrap_or_else(|n| panic!("{} {planner:?}: cycle through {n:?}", sc.name));
        assert_eq!(order.len(), (0..g.robots()).map(|i| g.pieces(i).len()).sum::<usize>());
        for k in 0..3 {
            let mut collector = TraceCollector::new();
            let s = exec.run(trial(k), &mut [&mut collector], &Control::NONE).unwrap();
            let last = collector.into_trace().steps.pop().unwrap();
            for (i, r) in s.robots.iter().enumerate() {
                // No robot's reference is held back for good: it arrived, or its reference
                // reached the goal and something physical (a dynamic obstacle) holds it.
                let done = r.arrived || last.robots[i].reference == sc.robots[i].goal;
                assert!(done, "{} {planner:?} trial {k}: {} is stuck on the graph", sc.name, r.id);
                if sc.dynamic_obstacles.is_empty() && planner == PlannerKind::Prioritized {
                    assert!(r.arrived, "{} {planner:?} trial {k}: {} did not arrive", sc.name, r.id);
                }
            }
        }
    }
}

#[test]
fn adg_costs_a_clean_plan_at_most_a_step_without_noise() {
    // Prioritized plans keep 0.5 beyond d_safe, more than the graph's margin of 0.25: no
    // place is shared at overlapping times, so no robot waits for long.
    for name in ["akay2023-s1", "circle8", "corridor-swap"] {
        let sc = bundled(name);
        let p = planned(&sc, PlannerKind::Prioritized);
        let time = simulate(&sc, &p, &SimOptions::default(), &mut [], &Control::NONE).unwrap();
        let graph = simulate(&sc, &p, &adg(), &mut [], &Control::NONE).unwrap();
        let makespan = |s: &Summary| s.robots.iter().map(|r| r.arrival_step).max().flatten();
        let (t, g) = (makespan(&time).unwrap(), makespan(&graph).unwrap());
        assert!(g >= t && g <= t + 1, "{name}: {t} -> {g}");
        assert_eq!((robot_contacts(&time), robot_contacts(&graph)), (0, 0), "{name}");
    }
}

#[test]
fn a_collision_free_plan_stays_collision_free_under_adg_with_delays() {
    // Generated worlds planned by prioritized; each one collision-free between robots in
    // the ideal run, then executed under delays with both policies.
    let (mut plans, mut time_hits, mut trials) = (0, 0, 0);
    for seed in 1..=24 {
        let sc = generate(&GenOptions { robots: 10, statics: 4, dynamics: 0, world: 45.0, seed }, &Control::NONE)
            .unwrap_or_else(|e| panic!("{e}"));
        let Ok(p) = coati_planner::plan(&sc, &PlanRequest::new(PlannerKind::Prioritized, 1), &Control::NONE) else {
            continue;
        };
        let ideal = simulate(&sc, &p, &SimOptions::default(), &mut [], &Control::NONE).unwrap();
        if robot_contacts(&ideal) > 0 {
            continue;
        }
        plans += 1;
        let noise = delays(["0.02:1-5", "0.05:1-5", "0.1:2-10"][seed as usize % 3]);
        let under_adg = Execution::new(&sc, &p, &adg(), &noise).unwrap();
        let under_time = Execution::new(&sc, &p, &SimOptions::default(), &noise).unwrap();
        for k in 0..8 {
            let s = run(&under_adg, k);
            assert_eq!(robot_contacts(&s), 0, "world {seed} trial {k}: {:?}", s.contacts(Kind::Robot).next());
            assert!(s.robots.iter().all(|r| r.arrived), "world {seed} trial {k}");
            time_hits += usize::from(robot_contacts(&run(&under_time, k)) > 0);
            trials += 1;
        }
    }
    assert!(plans >= 20, "only {plans} plans were collision-free once");
    // The same delays under the plan's clock: robots touch in most trials.
    assert!(time_hits * 2 > trials, "{time_hits} of {trials}");
}

/// A PIBT plan on an empty 12 × 12 grid, its robots (radius 0.3, d_safe 0.2) driving one
/// cell per step between cell centres.
fn grid_plan() -> (Scenario, Plan) {
    let rows = "............\n".repeat(12);
    let map = GridMap::parse(&format!("type octile\nheight 12\nwidth 12\nmap\n{rows}"), "grid.map")
        .unwrap_or_else(|e| panic!("{e}"))
        .map;
    let (starts, goals) = pibt::random_instance(&map, 14, 3).unwrap();
    let paths = pibt::plan(
        &map,
        &starts,
        &goals,
        &pibt::PibtOptions { seed: 3, max_steps: None, ..Default::default() },
        &Control::NONE,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let centre = |(x, y): (u32, u32)| [x as f64 + 0.5, y as f64 + 0.5];
    let mut body = String::new();
    for (k, (s, g)) in starts.iter().zip(&goals).enumerate() {
        body.push_str(&robot(&format!("R{}", k + 1), centre(*s), centre(*g)));
    }
    let text = format!(
        "name = \"grid\"\n[world]\nmin = [0.0, 0.0]\nmax = [12.0, 12.0]\n[robot]\nradius = 0.3\nmax_speed = 2.0\nmax_accel = 4.0\n[safety]\nd_safe = 0.2\n{body}"
    );
    let sc = Scenario::parse(&text, "grid").unwrap_or_else(|e| panic!("{e}")).scenario;
    let robots = paths
        .iter()
        .enumerate()
        .map(|(k, cells)| {
            let points: Vec<Vec2> = cells.iter().map(|&c| Vec2::from(centre(c))).collect();
            let times = (0..points.len()).map(|t| t as f64).collect();
            RobotPlan::new(&format!("R{}", k + 1), points, Some(times))
        })
        .collect();
    (sc.clone(), plan(&sc, robots))
}

#[test]
fn a_grid_plan_under_adg_by_cells_keeps_its_order_under_delays() {
    let (sc, p) = grid_plan();
    let cells = SimOptions { policy: Policy::Adg, place_cell: Some(1.0), ..SimOptions::default() };
    let exec = Execution::new(&sc, &p, &cells, &delays("0.1:1-3")).unwrap();
    assert!(exec.adg().unwrap().topological_order().is_ok());
    let time = Execution::new(&sc, &p, &SimOptions::default(), &delays("0.1:1-3")).unwrap();
    let mut time_hits = 0;
    for k in 0..6 {
        let s = run(&exec, k);
        assert_eq!(robot_contacts(&s), 0, "trial {k}: {:?}", s.contacts(Kind::Robot).next());
        assert!(s.robots.iter().all(|r| r.arrived), "trial {k}");
        time_hits += usize::from(robot_contacts(&run(&time, k)) > 0);
    }
    assert!(time_hits >= 3, "{time_hits}");
}
