//! [`PlanError`]: why a planner gave no plan, in words that name the option to change.

use coati_model::Stop;
use coati_model::mapf;
use coati_model::options::{OptionError, OptionNames};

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
    /// Under the physical rule robots stop on every cell; the solver step is too short
    /// for that within the robots' limits.
    #[error("{}", self.describe(OptionNames::Keys))]
    PhysicalStepTime { step_time: f64, needed: f64, robot: String },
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
            PlanError::Mapf(mapf::MapfError::Memory { what, needed_mb, limit_mb }) => format!(
                "planning needs about {needed_mb} MB ({what}), more than the memory budget of {} {limit_mb} MB; raise {}, or plan fewer agents",
                o("max_memory"),
                o("max_memory")
            ),
            PlanError::Mapf(mapf::MapfError::NoSolutionWithin { iterations, agents, configurations }) => format!(
                "LaCAM found no solution within its budget of {iterations} iterations ({configurations} configurations of {agents} agents tried); raise {}, or leave it unset to search until a solution is found",
                o("lacam_iterations")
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
            PlanError::PhysicalStepTime { step_time, needed, robot } => format!(
                "{} {step_time} is too short for the physical rule: its robots stop on every cell, and robot {robot} needs at least {needed:.3} steps per cell to do so within 80% of its max_speed and max_accel; use {} {} or more",
                o("step_time"),
                o("step_time"),
                (needed * 100.0).ceil() / 100.0
            ),
            other => other.to_string(),
        }
    }
}
