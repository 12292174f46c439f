//! Grid paths and timed plans, both ways: a MAPF plan (a cell per time step per agent, from a
//! solver's file or from [`super::pibt`]) becomes a `coati-plan/1` plan through cell
//! centres, one solver time step per `step_time` steps, a wait as a repeated waypoint; and a
//! plan on a grid scenario whose robots stand on cell centres at every solver step is read
//! back as grid paths, so that its report can speak MAPF (validity, sum of costs, the class of
//! each contact).

use super::{Cell, SolverPlan};
use crate::geom::Vec2;
use crate::input::{InputError, Problem};
use crate::plan::{Motion, Plan, RobotPlan};
use crate::scenario::{GridSource, Scenario};
use crate::timing::Trajectory;
use serde_json::json;

/// The timed plan of `paths` (one per robot of `scenario`, in its order) on the scenario's
/// grid: through cell centres, solver step `t` at time `t · step_time`. Runs of equal cells
/// become one wait and straight runs one segment, so the plan is small and its motion the
/// same.
///
/// Every path runs to the makespan: an agent whose path ends before the last one's holds
/// its last cell until then. Solvers' files differ here (LaCAM's repeat the goal to the
/// makespan, EECBS's end each path at its goal, LoRR's at the end of the run), and without
/// the hold the same cell paths would execute differently: a robot counts as arrived only
/// once its reference is on its last leg, and a path without the hold has its last move as
/// that leg. So the same cell paths give the same timed plan from every format.
pub fn timed_plan(scenario: &Scenario, grid: &GridSource, paths: &[Vec<Cell>], step_time: f64) -> Plan {
    timed_plan_moving(scenario, grid, paths, step_time, Motion::ConstantVelocity)
}

/// [`timed_plan`] with the robots moving as `motion` says between cell centres. With
/// [`Motion::StopAtWaypoints`] every move is its own segment (a straight run is not merged
/// into one), so each robot starts and ends every solver step at rest on a cell centre and
/// all robots that move in the same solver step are the same fraction of the way along at
/// every instant: the closest two robots come is that of constant velocity
/// ([`super::check::closest_approach`]), which is what the grid planners' physical rule
/// reasons about.
pub fn timed_plan_moving(
    scenario: &Scenario,
    grid: &GridSource,
    paths: &[Vec<Cell>],
    step_time: f64,
    motion: Motion,
) -> Plan {
    let points: Vec<Vec<Vec2>> = paths.iter().map(|p| p.iter().map(|&c| grid.center(c)).collect()).collect();
    timed_points_moving(scenario, &points, step_time, motion)
}

/// The timed plan of `paths` given as points, one per solver step per robot (solver step
/// `t` at time `t · step_time`), each path held at its last point to the makespan: what
/// [`timed_plan`] does with cell centres, and the LoRR reader with the kit's positions
/// within a forward ([`crate::lorr::timed_plan`]).
pub fn timed_points(scenario: &Scenario, paths: &[Vec<Vec2>], step_time: f64) -> Plan {
    timed_points_moving(scenario, paths, step_time, Motion::ConstantVelocity)
}

/// [`timed_points`] with the robots moving as `motion` says between the points.
fn timed_points_moving(scenario: &Scenario, paths: &[Vec<Vec2>], step_time: f64, motion: Motion) -> Plan {
    let steps = paths.iter().map(Vec::len).max().unwrap_or(0);
    let merges = |d: Vec2| d == Vec2::ZERO || motion == Motion::ConstantVelocity;
    let robots = scenario
        .robots
        .iter()
        .zip(paths)
        .map(|(r, path)| {
            let (mut points, mut times): (Vec<Vec2>, Vec<f64>) = (Vec::new(), Vec::new());
            // The per-step move of the stretch that ends at the last point, if it can grow.
            let mut stretch: Option<Vec2> = None;
            let held = path.last().map(|&last| std::iter::repeat_n(last, steps - path.len()));
            for (t, p) in path.iter().copied().chain(held.into_iter().flatten()).enumerate() {
                let at = t as f64 * step_time;
                let step = points.last().map(|&last| p - last);
                match (stretch, step) {
                    // The same move (or wait) as the step before: the stretch grows.
                    (Some(d), Some(s)) if d == s && merges(d) => {
                        let n = points.len();
                        points[n - 1] = p;
                        times[n - 1] = at;
                        continue;
                    }
                    _ => {}
                }
                stretch = step;
                points.push(p);
                times.push(at);
            }
            if points.len() == 1 {
                // A robot that never moves still holds its cell for a step.
                points.push(points[0]);
                times.push(step_time);
            }
            RobotPlan::new(&r.id, points, Some(times)).with_motion(motion)
        })
        .collect();
    let mut plan = Plan::new(&scenario.name, robots);
    plan.options.insert("step_time".into(), json!(step_time));
    plan
}

/// A solver's plan on `scenario` (a grid scenario; `source` names the plan's file): each
/// agent the scenario's robot of the same position, its first cell the robot's start, its
/// last its goal. Every mismatch is a problem naming the agent and the step.
pub fn from_solver(scenario: &Scenario, solver: &SolverPlan, step_time: f64, source: &str) -> Result<Plan, InputError> {
    let Some(grid) = &scenario.grid else {
        let message = format!(
            "is a {} plan of grid cells, but scenario {:?} has no [grid]; execute it against the grid scenario of its map (coati import movingai)",
            solver.format.name(),
            scenario.name
        );
        return Err(InputError::one(source, Problem::new("", message)));
    };
    let mut problems = Vec::new();
    let (agents, robots) = (solver.paths.len(), scenario.robots.len());
    if agents != robots {
        let message = format!(
            "has {agents} agents but scenario {:?} has {robots} robots; give one path per robot, in the scenario's order",
            scenario.name
        );
        problems.push(Problem::new("agents", message));
    }
    for (i, (path, robot)) in solver.paths.iter().zip(&scenario.robots).enumerate() {
        let entry = format!("agent {i} ({})", robot.id);
        let cell_of = |p| grid.cell_at(p);
        let (Some(start), Some(goal)) = (cell_of(robot.start), cell_of(robot.goal)) else {
            let message = format!("robot {} does not start and end on cell centres of the grid", robot.id);
            problems.push(Problem::new(entry, message));
            continue;
        };
        let Some((&first, &last)) = path.first().zip(path.last()) else {
            problems.push(Problem::new(entry, "has an empty path"));
            continue;
        };
        let shown = |c: Cell| format!("({}, {})", c.0, c.1);
        if first != start {
            let message =
                format!("is at {} at step 0, but robot {} starts at {}", shown(first), robot.id, shown(start));
            problems.push(Problem::new(entry.clone(), message));
        }
        if last != goal {
            let message = format!(
                "ends at {} at step {}, but robot {}'s goal is {}",
                shown(last),
                path.len() - 1,
                robot.id,
                shown(goal)
            );
            problems.push(Problem::new(entry.clone(), message));
        }
        for (which, given, cells) in [("starts", start, &solver.starts), ("goals", goal, &solver.goals)] {
            if let Some(c) = cells.as_ref().and_then(|c| c.get(i))
                && *c != given
            {
                let message =
                    format!("is {} in the file's {which} line, but the scenario says {}", shown(*c), shown(given));
                problems.push(Problem::new(format!("{entry}.{which}"), message));
            }
        }
    }
    InputError::check(source, problems)?;
    let mut plan = timed_plan(scenario, grid, &solver.paths, step_time);
    let solver_name = solver.meta.get("solver").cloned().unwrap_or_else(|| solver.format.name().to_string());
    plan.planner = Some(solver_name);
    plan.options.insert("format".into(), json!(solver.format.name()));
    Ok(plan)
}

/// The solver time step of a plan: its `step_time` option, else 1.
pub fn step_time_of(plan: &Plan) -> f64 {
    plan.options.get("step_time").and_then(|v| v.as_f64()).filter(|t| *t > 0.0).unwrap_or(1.0)
}

/// The plan option of a plan whose robots may be between cells at a solver step, each
/// counted in the cell it last stood on until it reaches the next (a LoRR output, whose
/// forwards move across their ticks): `"mapf_cells": "completed"`.
pub const MAPF_CELLS: &str = "mapf_cells";
pub const COMPLETED: &str = "completed";

/// The grid paths of `plan` on `scenario`, if every robot stands on a cell centre at every
/// solver step until the last one arrives (a plan from a MAPF solver or PIBT); else `None`.
/// A plan with `"mapf_cells": "completed"` may have a robot between the centres of its cell
/// and a neighbour's (on the line between them) at a step: it is in the cell it last stood
/// on, as the kit's state keeps a robot's cell until its forward completes.
pub fn cell_paths(scenario: &Scenario, plan: &Plan) -> Option<Vec<Vec<Cell>>> {
    let grid = scenario.grid.as_ref()?;
    let step_time = step_time_of(plan);
    let completed = plan.options.get(MAPF_CELLS).and_then(|v| v.as_str()) == Some(COMPLETED);
    let ordered = plan.ordered(scenario);
    let trajectories: Vec<Trajectory> =
        scenario.robots.iter().zip(&ordered).map(|(r, rp)| Trajectory::for_plan(rp, &r.params)).collect();
    let end = trajectories.iter().map(Trajectory::end_time).fold(0.0, f64::max);
    let steps = (end / step_time - 1e-9).ceil().max(0.0) as usize;
    trajectories
        .iter()
        .map(|t| {
            let mut last: Option<Cell> = None;
            (0..=steps)
                .map(|k| {
                    let p = t.position(k as f64 * step_time);
                    let cell = grid.cell_at(p).or_else(|| last.filter(|&c| completed && between(grid, c, p)))?;
                    last = Some(cell);
                    Some(cell)
                })
                .collect::<Option<Vec<Cell>>>()
        })
        .collect()
}

/// Whether `p` lies strictly between the centre of `cell` and that of one of its four
/// neighbours, on the line joining them (within a thousandth of a cell).
fn between(grid: &GridSource, cell: Cell, p: Vec2) -> bool {
    let c = grid.center(cell);
    let (dx, dy) = ((p.x - c.x) / grid.cell, (p.y - c.y) / grid.cell);
    let tol = 1e-3;
    let along = |a: f64, b: f64| b.abs() <= tol && a.abs() > tol && a.abs() < 1.0 - tol;
    along(dx, dy) || along(dy, dx)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mapf::solvers::{self, SolverFormat};

    fn grid_scenario(robots: &str) -> Scenario {
        let map = "type octile\nheight 3\nwidth 4\nmap\n....\n.@..\n....\n".to_string();
        let text = format!(
            "name = \"g\"\n[grid]\nmap = \"m.map\"\n[robot]\nradius = 0.3\nmax_speed = 1.5\nmax_accel = 2.0\n[safety]\nd_safe = 0.1\n{robots}"
        );
        Scenario::parse_with(&text, "g.toml", &|p| Ok((p.to_string(), map.clone()))).unwrap().scenario
    }

    const TWO: &str = "[[robots]]\nid = \"A0\"\nstart = [0.5, 0.5]\ngoal = [3.5, 0.5]\n[[robots]]\nid = \"A1\"\nstart = [0.5, 2.5]\ngoal = [0.5, 1.5]\n";

    #[test]
    fn a_solver_plan_becomes_a_timed_plan_through_cell_centres_and_back() {
        let sc = grid_scenario(TWO);
        let lacam = "agents=2\nsolver=planner\nstarts=(0,0),(0,2),\ngoals=(3,0),(0,1),\nsolution=\n0:(0,0),(0,2),\n1:(1,0),(0,2),\n2:(2,0),(0,1),\n3:(3,0),(0,1),\n";
        let solver = solvers::parse(lacam, "p.txt", SolverFormat::Lacam).unwrap();
        let plan = from_solver(&sc, &solver, 2.0, "p.txt").unwrap();
        plan.check(&sc, "p.txt").unwrap();
        // A0 drives straight at one cell per solver step: one segment of 3 steps of 2.
        assert_eq!(plan.robots[0].waypoints, vec![Vec2::new(0.5, 0.5), Vec2::new(3.5, 0.5)]);
        assert_eq!(plan.robots[0].times, Some(vec![0.0, 6.0]));
        // A1 waits one step, moves one, then holds its goal.
        assert_eq!(
            plan.robots[1].waypoints,
            vec![Vec2::new(0.5, 2.5), Vec2::new(0.5, 2.5), Vec2::new(0.5, 1.5), Vec2::new(0.5, 1.5)]
        );
        assert_eq!(plan.robots[1].times, Some(vec![0.0, 2.0, 4.0, 6.0]));
        assert_eq!((plan.planner.as_deref(), step_time_of(&plan)), (Some("planner"), 2.0));
        assert_eq!(cell_paths(&sc, &plan), Some(solver.paths.clone()));
    }

    /// The same cell paths as LaCAM writes them (every agent to the makespan) and as EECBS
    /// does (each path ends at its goal): the same timed plan, robot for robot, so the same
    /// motion; only the plan's record of its source differs.
    #[test]
    fn the_same_cell_paths_give_the_same_timed_plan_from_every_format() {
        let sc = grid_scenario(TWO);
        let lacam = "agents=2\nstarts=(0,0),(0,2),\ngoals=(3,0),(0,1),\nsolution=\n0:(0,0),(0,2),\n1:(1,0),(0,1),\n2:(2,0),(0,1),\n3:(3,0),(0,1),\n";
        let eecbs = "Agent 0: (0,0)->(0,1)->(0,2)->(0,3)->\nAgent 1: (2,0)->(1,0)->\n";
        let plans: Vec<Plan> = [(lacam, SolverFormat::Lacam), (eecbs, SolverFormat::Eecbs)]
            .into_iter()
            .map(|(text, format)| {
                from_solver(&sc, &solvers::parse(text, "p.txt", format).unwrap(), 1.5, "p.txt").unwrap()
            })
            .collect();
        assert_eq!(plans[0].robots, plans[1].robots);
        // A1 arrives at step 1 and holds its goal to the makespan, 3 steps of 1.5.
        assert_eq!(plans[1].robots[1].waypoints, vec![Vec2::new(0.5, 2.5), Vec2::new(0.5, 1.5), Vec2::new(0.5, 1.5)]);
        assert_eq!(plans[1].robots[1].times, Some(vec![0.0, 1.5, 4.5]));
        let source = |p: &Plan| (p.planner.clone(), p.options.get("format").cloned());
        assert_eq!(source(&plans[0]), (Some("lacam".into()), Some(json!("lacam"))));
        assert_eq!(source(&plans[1]), (Some("eecbs".into()), Some(json!("eecbs"))));
        let (mut a, mut b) = (plans[0].clone(), plans[1].clone());
        for p in [&mut a, &mut b] {
            p.planner = None;
            p.options.remove("format");
        }
        assert_eq!(serde_json::to_string(&a).unwrap(), serde_json::to_string(&b).unwrap());
    }

    #[test]
    fn a_plan_that_does_not_fit_the_scenario_names_the_agent_and_the_step() {
        let sc = grid_scenario(TWO);
        let eecbs = "Agent 0: (0,0)->(0,1)->(0,2)->\nAgent 1: (2,0)->(2,1)->\n";
        let solver = solvers::parse(eecbs, "p.txt", SolverFormat::Eecbs).unwrap();
        let e = from_solver(&sc, &solver, 1.0, "p.txt").unwrap_err().to_string();
        assert!(e.contains("p.txt: agent 0 (A0): ends at (2, 0) at step 2, but robot A0's goal is (3, 0)"), "{e}");
        assert!(e.contains("agent 1 (A1): ends at (1, 2) at step 1, but robot A1's goal is (0, 1)"), "{e}");
        let three = "Agent 0: (0,0)->(0,1)->(0,2)->(0,3)->\nAgent 1: (2,0)->(1,0)->\nAgent 2: (2,2)->\n";
        let solver = solvers::parse(three, "p.txt", SolverFormat::Eecbs).unwrap();
        let e = from_solver(&sc, &solver, 1.0, "p.txt").unwrap_err().to_string();
        assert!(e.contains("agents: has 3 agents but scenario \"g\" has 2 robots"), "{e}");
    }
}
