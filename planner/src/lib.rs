//! coati's planning stage: the planners, `&Scenario -> Plan`.
//!
//! [`plan`](fn@plan) runs a planner named by [`PlannerKind`]: the paper's [`coa`] and grid
//! [`astar`], and the stronger ones, any-angle [`thetastar`], space-time [`prioritized`] and
//! [`pibt`] on grid maps; [`tangent`] gives exact shortest paths and the lower bounds on the
//! total distance ([`bounds`]), [`generate`] random valid scenarios. The data they read and
//! write (scenarios, plans, geometry, the timing model, options) is `coati-model`'s.
//!
//! This crate knows nothing of files, physics, recordings or the command line.

pub mod astar;
pub mod coa;
mod error;
pub mod generate;
pub mod grid;
pub mod lacam;
pub mod mapf_grid;
pub mod objective;
pub mod pibt;
pub mod prioritized;
mod search;
pub mod sipp;
pub mod tangent;
pub mod thetastar;

#[cfg(test)]
mod proptests;
#[cfg(test)]
mod testutil;

#[cfg(test)]
mod tests;

pub use error::PlanError;
pub use objective::{Evaluator, ObjectiveSettings};
pub use tangent::bounds;

use coati_model::mapf;
use coati_model::options::{self, ObjectiveKind};
use coati_model::{Control, Plan, PlanOptions, PlannerKind, Robot, RobotPlan, Scenario, Vec2, timing};
use serde_json::json;
use std::collections::BTreeMap;

/// Everything a planner run depends on besides the scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct PlanRequest {
    pub planner: PlannerKind,
    pub seed: u64,
    pub options: PlanOptions,
}

impl PlanRequest {
    /// The planner with every option at its default.
    pub fn new(planner: PlannerKind, seed: u64) -> Self {
        PlanRequest { planner, seed, options: PlanOptions::default() }
    }
}

/// Runs the requested planner on `scenario`, stopping when `control` says so. The same
/// scenario and request always give the same plan, bit for bit.
pub fn plan(scenario: &Scenario, req: &PlanRequest, control: &Control) -> Result<Plan, PlanError> {
    let o = &req.options;
    o.validate()?;
    let mut options = BTreeMap::new();
    let (robots, objective, convergence) = match req.planner {
        PlannerKind::Coa => {
            let needed_mb = coa_memory_mb(scenario, o, rayon::current_num_threads());
            if needed_mb > o.max_memory {
                return Err(PlanError::Memory {
                    needed_mb,
                    population: o.population,
                    robots: scenario.robots.len(),
                    waypoints: o.waypoints,
                    limit_mb: o.max_memory,
                });
            }
            let settings = ObjectiveSettings::of(o);
            let evaluator = Evaluator::new(scenario, o.waypoints, settings);
            let warm = if o.warm_start > 0 {
                options.insert("warm_start".into(), json!(o.warm_start));
                let paths = thetastar::plan_all(scenario, o, control)?;
                Some(paths.into_iter().map(|p| p.waypoints).collect::<Vec<_>>())
            } else {
                None
            };
            let result = coa::run(scenario, &evaluator, o, warm.as_deref(), req.seed, control)?;
            options.insert("objective".into(), json!(o.objective.name()));
            options.insert("waypoints".into(), json!(o.waypoints));
            options.insert("population".into(), json!(o.population));
            // The iterations done: a time limit that cut the search short is recorded with
            // them, and the plan is made again, byte for byte, by those iterations (an
            // iteration depends on its number, never on how many were asked for).
            let done = result.convergence.len();
            options.insert("iterations".into(), json!(done));
            if done < o.iterations {
                options.insert(
                    "cut_short".into(),
                    json!({"by": "time_limit", "time_limit": o.time_limit, "iterations_asked": o.iterations}),
                );
            }
            options.insert("init".into(), json!(o.init));
            options.insert("randomness".into(), json!(o.randomness()));
            if o.init == options::Init::Line || o.warm_start > 0 {
                options.insert("line_noise".into(), json!(o.line_noise));
            }
            if o.objective == ObjectiveKind::Sound {
                options.insert("margin".into(), json!(settings.margin));
            }
            let n = o.waypoints;
            let robots = scenario
                .robots
                .iter()
                .enumerate()
                .map(|(i, r)| RobotPlan::new(&r.id, result.team[i * n..(i + 1) * n].to_vec(), None))
                .collect();
            (robots, Some(result.objective), Some(result.convergence))
        }
        PlannerKind::Astar => {
            options.insert("grid_resolution".into(), json!(o.grid_resolution));
            (astar::plan_all(scenario, o, control)?, None, None)
        }
        PlannerKind::Thetastar => {
            options.insert("grid_resolution".into(), json!(o.grid_resolution));
            (thetastar::plan_all(scenario, o, control)?, None, None)
        }
        PlannerKind::Pibt => {
            options.insert("step_time".into(), json!(o.step_time));
            if let Some(k) = o.pibt_steps {
                options.insert("pibt_steps".into(), json!(k));
            }
            if o.physical {
                check_physical_step_time(scenario, o.step_time)?;
                options.insert("physical".into(), json!(physical_spacing(scenario)));
            }
            (pibt_plan(scenario, o, req.seed, control)?, None, None)
        }
        PlannerKind::Lacam => {
            options.insert("step_time".into(), json!(o.step_time));
            if o.physical {
                check_physical_step_time(scenario, o.step_time)?;
                options.insert("physical".into(), json!(physical_spacing(scenario)));
            }
            let (grid, starts, goals) = grid_cells(scenario, "lacam")?;
            let opts = lacam::LacamOptions {
                seed: req.seed,
                iterations: o.lacam_iterations,
                max_memory_mb: o.max_memory,
                physical: o.physical.then(|| physical_spacing(scenario)),
                refine: o.lacam_refine,
            };
            let out = lacam::plan(&grid.map, &starts, &goals, &opts, control).map_err(|e| match e {
                mapf::MapfError::Stopped(stop) => PlanError::Stopped(stop),
                other => PlanError::Mapf(other),
            })?;
            // The iterations done make the same plan again; a deadline or the memory budget
            // that stopped the search is recorded with them.
            options.insert("iterations".into(), json!(out.iterations));
            options.insert("first_solution".into(), json!(out.first_solution));
            options.insert("optimal".into(), json!(out.optimal));
            options.insert("sum_of_loss".into(), json!(out.sum_of_loss));
            options.insert("lower_bound".into(), json!(out.lower_bound));
            if let Some(k) = o.lacam_iterations {
                options.insert("lacam_iterations".into(), json!(k));
            }
            if let Some(k) = o.lacam_refine {
                options.insert("lacam_refine".into(), json!(k));
            }
            // What stopped the search or the refinement, with the limit.
            let cut_record = |by: lacam::CutShort| match by {
                lacam::CutShort::TimeLimit => json!({"by": by.name(), "time_limit": o.time_limit}),
                lacam::CutShort::Memory => json!({"by": by.name(), "max_memory": o.max_memory}),
            };
            options.insert("searched_cost".into(), json!(out.searched_cost));
            if let Some(r) = &out.refine {
                // The refined solution's sum of costs (before any timing by the physical rule).
                let mut refine = json!({
                    "sum_of_costs": mapf::sum_of_costs(&out.paths),
                    "iterations": r.iterations,
                    "improved": r.improved,
                    "expansions": r.expansions,
                    "optimal": r.optimal,
                });
                if let Some(by) = r.cut_short {
                    refine["cut_short"] = cut_record(by);
                }
                options.insert("refine".into(), refine);
            }
            if let Some(by) = out.cut_short {
                options.insert("cut_short".into(), cut_record(by));
            }
            let paths = physical_timing(scenario, o, out.paths)?;
            (mapf::plans::timed_plan_moving(scenario, grid, &paths, o.step_time, cell_motion(o)).robots, None, None)
        }
        PlannerKind::Prioritized => {
            options.insert("margin".into(), json!(o.prioritized_margin()));
            options.insert("max_wait".into(), json!(o.max_wait));
            options.insert("retries".into(), json!(o.retries));
            options.insert("distance_weight".into(), json!(o.distance_weight));
            options.insert("max_expansions".into(), json!(o.max_expansions));
            (prioritized::plan_all(scenario, o, control)?, None, None)
        }
    };
    Ok(Plan {
        planner: Some(req.planner.name().to_string()),
        seed: Some(req.seed),
        options,
        objective,
        convergence,
        ..Plan::new(&scenario.name, robots)
    })
}

/// How far, map units, a robot that stops on every cell may be from its reference under
/// the physical rule: the rule keeps the references this much further apart for each of
/// the two robots. Robots that stop on every cell lag their references alike while they
/// move, so what separates two of them from the cell geometry is mostly the overshoot where
/// one stops: the integration tests drive every pair of moves in the simulator and measure
/// at most 0.034 for a pair (0.017 each) at the shortest step time `--physical` allows.
pub const PHYSICAL_TRACKING: f64 = 0.02;

/// The physical rule's spacing for the scenario, cells: the closest two of its robots'
/// references may come, 2 x the largest radius + d_safe, plus the tracking allowance of
/// each, over the cell size.
pub fn physical_spacing(scenario: &Scenario) -> f64 {
    let r = scenario.robots.iter().map(|r| r.params.radius).fold(0.0, f64::max);
    let cell = scenario.grid.as_ref().map_or(1.0, |g| g.cell);
    (2.0 * r + scenario.d_safe + 2.0 * PHYSICAL_TRACKING) / cell
}

/// How the grid planners' robots move from cell to cell: stopping on every cell under the
/// physical rule (so the rule's geometry holds at every instant, not only at cell
/// centres), at constant velocity otherwise.
fn cell_motion(o: &PlanOptions) -> coati_model::Motion {
    if o.physical { coati_model::Motion::StopAtWaypoints } else { coati_model::Motion::ConstantVelocity }
}

/// The shortest solver step, steps, in which every robot of the scenario can move a cell
/// from rest to rest within 80% of its limits (the timing model's headroom: peak speed
/// 2c/T, acceleration 4c/T²), and the robot that needs the most.
pub fn physical_step_time(scenario: &Scenario) -> (f64, Option<&str>) {
    let cell = scenario.grid.as_ref().map_or(1.0, |g| g.cell);
    let model = timing::TimingModel::DEFAULT;
    let need = |p: &coati_model::RobotParams| {
        let by_speed = 2.0 * cell / (model.cruise_fraction * p.max_speed);
        let by_accel = 2.0 * (cell / (model.accel_fraction * p.max_accel)).sqrt();
        by_speed.max(by_accel)
    };
    scenario.robots.iter().fold((0.0, None), |(t, who), r| {
        let n = need(&r.params);
        if n > t { (n, Some(r.id.as_str())) } else { (t, who) }
    })
}

/// Under the physical rule, the grid planner's paths timed again so that no handover the
/// rule forbids happens in one step ([`mapf_grid::physical::retime`]); the paths as they
/// are otherwise.
fn physical_timing(
    scenario: &Scenario,
    o: &PlanOptions,
    paths: Vec<Vec<mapf::Cell>>,
) -> Result<Vec<Vec<mapf::Cell>>, PlanError> {
    if !o.physical {
        return Ok(paths);
    }
    let rule = mapf_grid::physical::PhysicalRule::checked(physical_spacing(scenario))?;
    Ok(mapf_grid::physical::retime(&paths, &rule)?)
}

fn check_physical_step_time(scenario: &Scenario, step_time: f64) -> Result<(), PlanError> {
    match physical_step_time(scenario) {
        (needed, Some(robot)) if step_time < needed => {
            Err(PlanError::PhysicalStepTime { step_time, needed, robot: robot.to_string() })
        }
        _ => Ok(()),
    }
}

/// The scenario's grid and the cells of its robots' starts and goals.
#[allow(clippy::type_complexity)]
fn grid_cells<'a>(
    scenario: &'a Scenario,
    planner: &'static str,
) -> Result<(&'a coati_model::GridSource, Vec<mapf::Cell>, Vec<mapf::Cell>), PlanError> {
    let grid =
        scenario.grid.as_ref().ok_or_else(|| PlanError::NeedsGrid { planner, scenario: scenario.name.clone() })?;
    let cell = |r: &Robot, which: &'static str, p: Vec2| {
        grid.cell_at(p).ok_or_else(|| PlanError::OffCell { robot: r.id.clone(), which, point: [p.x, p.y] })
    };
    let starts = scenario.robots.iter().map(|r| cell(r, "start", r.start)).collect::<Result<Vec<_>, _>>()?;
    let goals = scenario.robots.iter().map(|r| cell(r, "goal", r.goal)).collect::<Result<Vec<_>, _>>()?;
    Ok((grid, starts, goals))
}

/// PIBT on the scenario's grid, robots from the cells of their starts to those of their goals.
fn pibt_plan(scenario: &Scenario, o: &PlanOptions, seed: u64, control: &Control) -> Result<Vec<RobotPlan>, PlanError> {
    let (grid, starts, goals) = grid_cells(scenario, "pibt")?;
    let opts = pibt::PibtOptions {
        seed,
        max_steps: o.pibt_steps,
        max_memory_mb: o.max_memory,
        physical: o.physical.then(|| physical_spacing(scenario)),
    };
    let paths = pibt::plan(&grid.map, &starts, &goals, &opts, control).map_err(|e| match e {
        mapf::MapfError::Stopped(stop) => PlanError::Stopped(stop),
        other => PlanError::Mapf(other),
    })?;
    let paths = physical_timing(scenario, o, paths)?;
    Ok(mapf::plans::timed_plan_moving(scenario, grid, &paths, o.step_time, cell_motion(o)).robots)
}

/// What COA will allocate, MB, rounded up: three teams per member (current, candidate,
/// ground iguana) and, per thread, the sound objective's samples of the longest trajectory
/// the world allows (every segment a diagonal, at cruise speed, stopping at each waypoint).
pub fn coa_memory_mb(scenario: &Scenario, o: &PlanOptions, threads: usize) -> u64 {
    let (m, n) = (scenario.robots.len() as f64, o.waypoints as f64);
    let team = m * n * 16.0;
    let slowest =
        scenario.robots.iter().map(|r| r.params).fold(f64::INFINITY, |a, p| a.min(p.max_speed.min(p.max_accel)));
    let cruise = timing::TimingModel::DEFAULT.cruise_fraction * slowest;
    let horizon =
        (n - 1.0) * (scenario.world.size().norm() / cruise + 2.0 / timing::TimingModel::DEFAULT.accel_fraction);
    let samples = horizon / ObjectiveSettings::paper().sample_dt + 1.0;
    let scratch = m * samples * 16.0 * 1.1;
    let bytes = o.population as f64 * 3.0 * team + threads as f64 * scratch;
    (bytes / 1e6).ceil() as u64
}
