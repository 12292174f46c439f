//! The command line (clap derive). Parsing only: the commands live in `commands/`.

use clap::{Args, Parser, Subcommand, ValueEnum};
use std::path::PathBuf;

#[derive(Parser, Debug)]
#[command(
    name = "coati",
    version,
    about = "Plans multi-robot paths and checks in physics whether they really are collision-free"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Plan with one planner and print the paper's per-robot table.
    Plan(PlanArgs),
    /// Execute a plan from any planner in physics and validate it (exit 1 on a violation).
    Sim(SimArgs),
    /// The main job: plan with each planner, execute, validate, compare side by side.
    Run(RunArgs),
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

/// How plans are executed.
#[derive(Args, Debug, Clone)]
pub struct SimOpts {
    /// Physics steps per step.
    #[arg(long, default_value_t = 10)]
    pub substeps: u32,
    /// Last step to simulate (default: three times the longest nominal arrival).
    #[arg(long)]
    pub max_steps: Option<u64>,
    /// A robot has arrived when its centre is this close to its goal.
    #[arg(long, default_value_t = 0.5)]
    pub arrival_tolerance: f64,
}

/// Where the Rerun recording of each executed plan goes.
#[derive(Args, Debug, Clone)]
pub struct RecordOpts {
    /// Write the Rerun recording here [default: beside the report, named like it
    /// (X.report.json gives X.rrd); `sim` without --report:
    /// recordings/<scenario>-<planner>-s<seed>.rrd]. A directory (existing, or ending in /)
    /// takes the default names, which `run` needs for more than one planner.
    #[arg(long, value_name = "PATH", conflicts_with_all = ["no_rrd", "connect"])]
    pub rrd: Option<PathBuf>,
    /// Write no recording.
    #[arg(long, conflicts_with = "connect")]
    pub no_rrd: bool,
    /// Stream the recording live to a running Rerun viewer instead of writing a file;
    /// `--connect=HOST:PORT` (or a rerun+http:// URL) names another viewer.
    #[arg(
        long,
        value_name = "ADDR",
        num_args = 0..=1,
        require_equals = true,
        default_missing_value = crate::record::DEFAULT_VIEWER
    )]
    pub connect: Option<String>,
}

#[derive(Args, Debug)]
pub struct SimArgs {
    /// Scenario file (format v1, TOML).
    pub scenario: PathBuf,
    /// Plan file (coati-plan/1, JSON), from any planner.
    #[arg(long)]
    pub plan: PathBuf,
    #[command(flatten)]
    pub sim: SimOpts,
    /// Write the validation report (coati-report/1) here.
    #[arg(long)]
    pub report: Option<PathBuf>,
    /// Write the whole trace (every step) as JSON here.
    #[arg(long)]
    pub trace: Option<PathBuf>,
    // The recording goes beside the report (`X.report.json` gives `X.rrd`), without
    // `--report` to recordings/<scenario>-<planner>-s<seed>.rrd (`external` for a plan
    // without a planner, no `-s<seed>` for one without a seed).
    #[command(flatten)]
    pub record: RecordOpts,
}

#[derive(Args, Debug)]
pub struct RunArgs {
    /// Scenario file (format v1, TOML).
    pub scenario: PathBuf,
    /// Planners to compare (repeat the option); default coa and astar.
    #[arg(long = "planner", value_enum)]
    pub planners: Vec<PlannerName>,
    #[command(flatten)]
    pub opts: PlannerOpts,
    #[command(flatten)]
    pub sim: SimOpts,
    /// Directory for the plans, reports and recordings.
    #[arg(long, default_value = "recordings")]
    pub out: PathBuf,
    /// Exit 1 when any plan is not clean in physics (contact, margin, not arrived).
    #[arg(long)]
    pub check: bool,
    // Recordings: OUT/<scenario>-<planner>-s<seed>.rrd, beside the report.
    #[command(flatten)]
    pub record: RecordOpts,
}
