//! coati's planning stage: the domain types every later stage reads, and the planners.
//!
//! - [`Scenario`] (format v1, TOML) is the world, robots and obstacles; [`Plan`]
//!   (`coati-plan/1`, JSON) is one path per robot, optionally timed.
//! - [`geom`] is the exact geometry, [`timing`] the execution timing model and
//!   [`DynamicObstacle::position_at`] the one motion model of dynamic obstacles: the
//!   simulator and the validator call the same functions.
//! - [`plan`](fn@plan) runs a planner: the paper's [`coa`] and grid [`astar`], and two
//!   stronger ones, any-angle [`thetastar`] and space-time [`prioritized`]; [`tangent`]
//!   gives exact shortest paths and the lower bounds on the total distance.
//!
//! Data flows in one direction: `&Scenario -> Plan`. This crate reads text through serde
//! only; it knows nothing of files, physics, recordings or the command line.

pub mod astar;
pub mod coa;
pub mod control;
pub mod generate;
pub mod geom;
pub mod grid;
pub mod input;
pub mod mapf;
pub mod objective;
pub mod options;
pub mod plan;
pub mod prioritized;
pub mod scenario;
mod search;
pub mod sipp;
pub mod tangent;
pub mod thetastar;
pub mod timing;

#[cfg(test)]
mod proptests;
#[cfg(test)]
mod testutil;

pub use control::{Control, Stop};
pub use geom::{Aabb, Shape, Vec2};
pub use input::{InputError, Problem};
pub use objective::{Evaluator, ObjectiveKind, ObjectiveSettings};
pub use options::{OptionError, OptionNames, PlanOptions};
pub use plan::{Objective, PLAN_FORMAT, Plan, RobotPlan};
pub use scenario::{DynamicObstacle, GridSource, Parsed, Robot, RobotParams, Scenario, StaticObstacle};
pub use timing::Trajectory;

use serde_json::json;
use std::collections::BTreeMap;
use std::fmt;

/// A planner that ran and could not produce a plan, was asked for something impossible,
/// or was stopped.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanError {
    #[error("robot {robot}: {planner} found no path to the goal: {detail}")]
    Unreachable { robot: String, planner: &'static str, detail: String },
    #[error("{}", self.describe(OptionNames::Keys))]
    GridTooLarge { cells: usize, nx: usize, ny: usize, limit: usize, resolution: f64 },
    #[error("{}", self.describe(OptionNames::Keys))]
    NoFreeCell { robot: String, which: &'static str, point: [f64; 2], resolution: f64 },
    #[error(transparent)]
    Option(#[from] OptionError),
    #[error("{}", self.describe(OptionNames::Keys))]
    Memory { needed_mb: u64, population: usize, robots: usize, waypoints: usize, limit_mb: u64 },
    /// A grid planner's error (PIBT).
    #[error("{}", self.describe(OptionNames::Keys))]
    Mapf(#[from] mapf::MapfError),
    /// The planner works on grid scenarios only.
    #[error("{planner} plans on grid scenarios ([grid] with a MovingAI map); scenario {scenario:?} has no grid")]
    NeedsGrid { planner: &'static str, scenario: String },
    /// A robot of a grid planner does not stand on a cell's centre.
    #[error("robot {robot}: its {which} [{}, {}] is not the centre of a grid cell; grid planners move robots from cell centre to cell centre", point[0], point[1])]
    OffCell { robot: String, which: &'static str, point: [f64; 2] },
    /// The scenario is too large for the way the planner works.
    #[error("{}", self.describe(OptionNames::Keys))]
    TooLarge { planner: &'static str, what: String, count: usize, limit: usize },
    /// Prioritized planning found no order that fits a robot in.
    #[error("{}", self.describe(OptionNames::Keys))]
    Blocked { robot: String, times: usize, why: String },
    /// Cancelled, or out of time.
    #[error("planning stopped: {0}")]
    Stopped(#[from] Stop),
}

impl PlanError {
    /// The message, naming options as `names` says (the binary names them as flags).
    pub fn describe(&self, names: OptionNames) -> String {
        let o = |key: &str| names.name(key);
        match self {
            PlanError::GridTooLarge { cells, nx, ny, limit, resolution } => format!(
                "the grid would have {cells} nodes ({nx} x {ny} at {resolution} map units per cell), more than the limit of {limit}; use a coarser {} or raise {}",
                o("grid_resolution"),
                o("max_cells")
            ),
            PlanError::NoFreeCell { robot, which, point, resolution } => format!(
                "robot {robot}: its {which} [{}, {}] has no free grid node nearby at {resolution} map units per cell; use a finer {}",
                point[0],
                point[1],
                o("grid_resolution")
            ),
            PlanError::Option(e) => e.describe(names),
            PlanError::Memory { needed_mb, population, robots, waypoints, limit_mb } => format!(
                "COA would need about {needed_mb} MB ({population} members of {robots} robots x {waypoints} waypoints, and the sampled trajectories), more than {} {limit_mb} MB; lower {} or {}, or raise {}",
                o("max_memory"),
                o("population"),
                o("waypoints"),
                o("max_memory")
            ),
            PlanError::Mapf(mapf::MapfError::StepLimit { limit, remaining, agents }) => format!(
                "PIBT reached its step limit of {limit} with {remaining} of {agents} agents not at their goals (PIBT is not complete: agents can keep giving way to each other); raise {}, try another {}, or plan this instance with a complete solver such as LaCAM",
                o("pibt_steps"),
                o("seed")
            ),
            PlanError::TooLarge { planner, what, count, limit } => format!(
                "{planner} would work on {count} {what}, more than its limit of {limit}; plan a grid map with pibt or astar, or a scenario with fewer static obstacles"
            ),
            PlanError::Blocked { robot, times, why } => format!(
                "robot {robot}: prioritized found no order that fits it in: it was blocked {times} times ({why}); raise {} or {}, or lower {}",
                o("max_wait"),
                o("retries"),
                o("margin")
            ),
            other => other.to_string(),
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
pub enum PlannerKind {
    /// The paper's Coati Optimization Algorithm.
    Coa,
    /// The paper's grid A* baseline.
    Astar,
    /// Any-angle Theta* on the same grid: the single-robot shortest-path baseline.
    Thetastar,
    /// Robots planned one after another in space and time, waiting for each other.
    Prioritized,
    /// Priority Inheritance with Backtracking on a grid map: one cell per step, no vertex
    /// or swap conflicts.
    Pibt,
}

impl PlannerKind {
    pub const ALL: [PlannerKind; 5] =
        [PlannerKind::Coa, PlannerKind::Astar, PlannerKind::Thetastar, PlannerKind::Prioritized, PlannerKind::Pibt];

    pub fn name(self) -> &'static str {
        match self {
            PlannerKind::Coa => "coa",
            PlannerKind::Astar => "astar",
            PlannerKind::Thetastar => "thetastar",
            PlannerKind::Prioritized => "prioritized",
            PlannerKind::Pibt => "pibt",
        }
    }

    pub fn from_name(name: &str) -> Option<PlannerKind> {
        PlannerKind::ALL.into_iter().find(|p| p.name() == name)
    }

    /// Whether the planner draws random numbers (and so is run with several seeds).
    pub fn is_stochastic(self) -> bool {
        matches!(self, PlannerKind::Coa | PlannerKind::Pibt)
    }

    /// The names of every planner, for messages: `coa, astar, thetastar, prioritized`.
    pub fn names() -> String {
        PlannerKind::ALL.map(PlannerKind::name).join(", ")
    }
}

impl fmt::Display for PlannerKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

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
            let settings = o.objective_settings();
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
            options.insert("iterations".into(), json!(o.iterations));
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
            (pibt_plan(scenario, o, req.seed, control)?, None, None)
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

/// PIBT on the scenario's grid, robots from the cells of their starts to those of their goals.
fn pibt_plan(scenario: &Scenario, o: &PlanOptions, seed: u64, control: &Control) -> Result<Vec<RobotPlan>, PlanError> {
    let grid = scenario
        .grid
        .as_ref()
        .ok_or_else(|| PlanError::NeedsGrid { planner: "pibt", scenario: scenario.name.clone() })?;
    let cell = |r: &Robot, which: &'static str, p: Vec2| {
        grid.cell_at(p).ok_or_else(|| PlanError::OffCell { robot: r.id.clone(), which, point: [p.x, p.y] })
    };
    let starts = scenario.robots.iter().map(|r| cell(r, "start", r.start)).collect::<Result<Vec<_>, _>>()?;
    let goals = scenario.robots.iter().map(|r| cell(r, "goal", r.goal)).collect::<Result<Vec<_>, _>>()?;
    let opts = mapf::pibt::PibtOptions { seed, max_steps: o.pibt_steps };
    let paths = mapf::pibt::plan(&grid.map, &starts, &goals, &opts, control).map_err(|e| match e {
        mapf::MapfError::Stopped(stop) => PlanError::Stopped(stop),
        other => PlanError::Mapf(other),
    })?;
    Ok(mapf::plans::timed_plan(scenario, grid, &paths, o.step_time).robots)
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
