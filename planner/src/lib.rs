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
pub mod mapf;
pub mod objective;
pub mod plan;
pub mod prioritized;
pub mod scenario;
pub mod tangent;
pub mod thetastar;
pub mod timing;

#[cfg(test)]
mod proptests;
#[cfg(test)]
mod testutil;

pub use control::{Control, Stop};
pub use geom::{Aabb, Shape, Vec2};
pub use objective::{Evaluator, ObjectiveKind, ObjectiveSettings};
pub use plan::{Objective, PLAN_FORMAT, Plan, RobotPlan};
pub use scenario::{
    DynamicObstacle, InputError, Parsed, Problem, Robot, RobotParams, Scenario, StaticObstacle, repeated_ids,
};
pub use timing::Trajectory;

use serde_json::json;
use std::collections::BTreeMap;

/// A planner that ran and could not produce a plan, or was asked for something impossible.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanError {
    #[error("robot {robot}: {planner} found no path to the goal: {detail}")]
    Unreachable { robot: String, planner: &'static str, detail: String },
    #[error(
        "the grid would have {cells} nodes ({nx} x {ny} at {resolution} map units per cell), more than the limit of {limit}; use a coarser --grid-resolution or raise --max-cells"
    )]
    GridTooLarge { cells: usize, nx: usize, ny: usize, limit: usize, resolution: f64 },
    #[error("robot {robot}: its {which} [{}, {}] has no free grid node nearby at {resolution} map units per cell; use a finer --grid-resolution", point[0], point[1])]
    NoFreeCell { robot: String, which: &'static str, point: [f64; 2], resolution: f64 },
    #[error("{option}: {message}")]
    Option { option: String, message: String },
    #[error(
        "COA would need about {needed_mb} MB ({population} members of {robots} robots x {waypoints} waypoints, and the sampled trajectories), more than --max-memory {limit_mb} MB; lower --population or --waypoints, or raise --max-memory"
    )]
    Memory { needed_mb: u64, population: usize, robots: usize, waypoints: usize, limit_mb: u64 },
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum PlannerKind {
    /// The paper's Coati Optimization Algorithm ([`coa`]).
    Coa,
    /// The paper's grid A* baseline ([`astar`]).
    Astar,
    /// Any-angle Theta* on the same grid ([`thetastar`]).
    Thetastar,
    /// Robots one after another in space and time ([`prioritized`]).
    Prioritized,
}

impl PlannerKind {
    pub const ALL: [PlannerKind; 4] =
        [PlannerKind::Coa, PlannerKind::Astar, PlannerKind::Thetastar, PlannerKind::Prioritized];

    pub fn name(self) -> &'static str {
        match self {
            PlannerKind::Coa => "coa",
            PlannerKind::Astar => "astar",
            PlannerKind::Thetastar => "thetastar",
            PlannerKind::Prioritized => "prioritized",
        }
    }

    pub fn from_name(name: &str) -> Option<PlannerKind> {
        PlannerKind::ALL.into_iter().find(|p| p.name() == name)
    }

    /// Whether the planner draws random numbers (and so is run with several seeds).
    pub fn is_stochastic(self) -> bool {
        matches!(self, PlannerKind::Coa)
    }
}

/// Everything a planner run depends on besides the scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct PlanRequest {
    pub planner: PlannerKind,
    pub seed: u64,
    pub objective: ObjectiveSettings,
    pub coa: coa::CoaOptions,
    /// COA: members of the initial population seeded from the `thetastar` paths.
    pub warm_start: usize,
    pub grid: grid::GridOptions,
    pub prioritized: prioritized::PrioritizedOptions,
    /// The memory a planner may plan to use, MB (checked before it allocates).
    pub max_memory_mb: u64,
}

impl PlanRequest {
    pub fn new(planner: PlannerKind, seed: u64) -> Self {
        PlanRequest {
            planner,
            seed,
            objective: ObjectiveSettings::sound(DEFAULT_SOUND_MARGIN),
            coa: coa::CoaOptions::default(),
            warm_start: 0,
            grid: grid::GridOptions::default(),
            prioritized: prioritized::PrioritizedOptions::default(),
            max_memory_mb: 4096,
        }
    }
}

/// Extra clearance the sound objective asks for beyond `d_safe` by default, map units:
/// room for the controller's tracking error in physics.
pub const DEFAULT_SOUND_MARGIN: f64 = 0.25;

/// Runs the requested planner on `scenario`. The same scenario and request always give
/// the same plan, bit for bit.
pub fn plan(scenario: &Scenario, req: &PlanRequest) -> Result<Plan, PlanError> {
    let mut options = BTreeMap::new();
    let (robots, objective, convergence) = match req.planner {
        PlannerKind::Coa => {
            let c = &req.coa;
            if c.waypoints < 2 {
                return Err(PlanError::Option {
                    option: "--waypoints".into(),
                    message: format!("must be at least 2 (start and goal), got {}", c.waypoints),
                });
            }
            if c.population < 2 {
                return Err(PlanError::Option {
                    option: "--population".into(),
                    message: format!("must be at least 2, got {}", c.population),
                });
            }
            let needed_mb = coa_memory_mb(scenario, c, rayon::current_num_threads());
            if needed_mb > req.max_memory_mb {
                return Err(PlanError::Memory {
                    needed_mb,
                    population: c.population,
                    robots: scenario.robots.len(),
                    waypoints: c.waypoints,
                    limit_mb: req.max_memory_mb,
                });
            }
            let evaluator = Evaluator::new(scenario, c.waypoints, req.objective);
            let mut c = c.clone();
            if req.warm_start > 0 {
                if req.warm_start > c.population {
                    return Err(PlanError::Option {
                        option: "--warm-start".into(),
                        message: format!("seeds {} members but the population has {}", req.warm_start, c.population),
                    });
                }
                c.warm_paths = Some(thetastar::plan_all(scenario, &req.grid)?);
                c.warm_members = req.warm_start;
                options.insert("warm_start".into(), json!(req.warm_start));
            }
            let c = &c;
            let result = coa::run(scenario, &evaluator, c, req.seed);
            options.insert("objective".into(), json!(req.objective.kind.name()));
            options.insert("waypoints".into(), json!(c.waypoints));
            options.insert("population".into(), json!(c.population));
            options.insert("iterations".into(), json!(c.iterations));
            options.insert(
                "init".into(),
                json!(match c.init {
                    coa::Init::Uniform => "uniform",
                    coa::Init::Line => "line",
                }),
            );
            options.insert(
                "randomness".into(),
                json!(match c.randomness {
                    coa::Randomness::PerDimension => "per-dimension",
                    coa::Randomness::PerCoati => "per-coati",
                }),
            );
            if c.init == coa::Init::Line || c.warm_members > 0 {
                options.insert("line_noise".into(), json!(c.line_noise));
            }
            if req.objective.kind == ObjectiveKind::Sound {
                options.insert("margin".into(), json!(req.objective.margin));
            }
            let robots = scenario
                .robots
                .iter()
                .enumerate()
                .map(|(i, r)| RobotPlan {
                    id: r.id.clone(),
                    waypoints: result.team[i * c.waypoints..(i + 1) * c.waypoints].to_vec(),
                    times: None,
                })
                .collect();
            (robots, Some(result.objective), Some(result.convergence))
        }
        PlannerKind::Astar => {
            options.insert("grid_resolution".into(), json!(req.grid.resolution));
            let paths = astar::plan_all(scenario, &req.grid)?;
            let robots = scenario
                .robots
                .iter()
                .zip(paths)
                .map(|(r, p)| RobotPlan { id: r.id.clone(), waypoints: p.points, times: Some(p.times) })
                .collect();
            (robots, None, None)
        }
        PlannerKind::Thetastar => {
            options.insert("grid_resolution".into(), json!(req.grid.resolution));
            let paths = thetastar::plan_all(scenario, &req.grid)?;
            let robots = scenario
                .robots
                .iter()
                .zip(paths)
                .map(|(r, p)| RobotPlan { id: r.id.clone(), waypoints: p, times: None })
                .collect();
            (robots, None, None)
        }
        PlannerKind::Prioritized => {
            let p = &req.prioritized;
            options.insert("margin".into(), json!(p.margin));
            options.insert("max_wait".into(), json!(p.max_wait));
            options.insert("retries".into(), json!(p.retries));
            let paths = prioritized::plan_all(scenario, p)?;
            let robots = scenario
                .robots
                .iter()
                .zip(paths)
                .map(|(r, (pts, times))| RobotPlan { id: r.id.clone(), waypoints: pts, times: Some(times) })
                .collect();
            (robots, None, None)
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

/// What COA will allocate, MB, rounded up: three teams per member (current, candidate,
/// ground iguana) and, per thread, the sound objective's samples of the longest trajectory
/// the world allows (every segment a diagonal, at cruise speed, stopping at each waypoint).
pub fn coa_memory_mb(scenario: &Scenario, c: &coa::CoaOptions, threads: usize) -> u64 {
    let (m, n) = (scenario.robots.len() as f64, c.waypoints as f64);
    let team = m * n * 16.0;
    let slowest =
        scenario.robots.iter().map(|r| r.params).fold(f64::INFINITY, |a, p| a.min(p.max_speed.min(p.max_accel)));
    let cruise = timing::TimingModel::DEFAULT.cruise_fraction * slowest;
    let horizon =
        (n - 1.0) * (scenario.world.size().norm() / cruise + 2.0 / timing::TimingModel::DEFAULT.accel_fraction);
    let samples = horizon / ObjectiveSettings::paper().sample_dt + 1.0;
    let scratch = m * samples * 16.0 * 1.1;
    let bytes = c.population as f64 * 3.0 * team + threads as f64 * scratch;
    (bytes / 1e6).ceil() as u64
}
