//! The command line (clap derive). Parsing only: the commands live in `commands/`.

use clap::{Args, Parser, Subcommand, ValueEnum};
use std::path::PathBuf;

#[derive(Parser, Debug)]
#[command(name = "coati", version, about = "Plans multi-robot paths and checks in physics whether they really are collision-free")]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Plan with one planner and print the paper's per-robot table.
    Plan(PlanArgs),
}

#[derive(Copy, Clone, Debug, PartialEq, Eq, ValueEnum)]
pub enum PlannerName {
    Coa,
    Astar,
}

#[derive(Copy, Clone, Debug, PartialEq, Eq, ValueEnum)]
pub enum ObjectiveName {
    /// Eq. 2 to 5 of the paper: waypoints only, at equal indices.
    Paper,
    /// The same terms on the continuous, timed motion.
    Sound,
}

#[derive(Copy, Clone, Debug, PartialEq, Eq, ValueEnum)]
pub enum InitName {
    Uniform,
    Line,
}

#[derive(Copy, Clone, Debug, PartialEq, Eq, ValueEnum)]
pub enum RandomnessName {
    PerDimension,
    PerCoati,
}

/// Settings of the planners.
#[derive(Args, Debug, Clone)]
pub struct PlannerOpts {
    /// Seed of the random generator (recorded in every plan and report).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// COA's objective.
    #[arg(long, value_enum, default_value_t = ObjectiveName::Sound)]
    pub objective: ObjectiveName,
    /// COA: waypoints per robot, start and goal included.
    #[arg(long, default_value_t = 10)]
    pub waypoints: usize,
    /// COA: iterations T.
    #[arg(long, default_value_t = 1000)]
    pub iterations: usize,
    /// COA: population size.
    #[arg(long, default_value_t = 30)]
    pub population: usize,
    /// COA: initial population.
    #[arg(long, value_enum, default_value_t = InitName::Line)]
    pub init: InitName,
    /// COA: noise of the line initialisation, as a fraction of the world's size.
    #[arg(long, default_value_t = 0.05)]
    pub line_noise: f64,
    /// COA: draw r and K once per dimension or once per coati and phase.
    #[arg(long, value_enum, default_value_t = RandomnessName::PerDimension)]
    pub randomness: RandomnessName,
    /// Sound objective: clearance required beyond d_safe, map units.
    #[arg(long, default_value_t = coati_planner::DEFAULT_SOUND_MARGIN)]
    pub margin: f64,
    /// Grid planners: map units per cell.
    #[arg(long, default_value_t = 1.0)]
    pub grid_resolution: f64,
    /// Grid planners: the most grid nodes a search may allocate.
    #[arg(long, default_value_t = 16_000_000)]
    pub max_cells: usize,
}

#[derive(Args, Debug)]
pub struct PlanArgs {
    /// Scenario file (format v1, TOML).
    pub scenario: PathBuf,
    #[arg(long, value_enum)]
    pub planner: PlannerName,
    #[command(flatten)]
    pub opts: PlannerOpts,
    /// Where to write the plan (default: recordings/<scenario>-<planner>-s<seed>.plan.json).
    #[arg(short = 'o', long)]
    pub output: Option<PathBuf>,
}
