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
    /// Run the regression suite and compare each report with its baseline (exit 1 on a regression).
    Regress(RegressArgs),
    /// Combine the results of `regress --shard` runs into one results file and JUnit file.
    Merge(MergeArgs),
    /// Many runs of many planners on many scenarios, executed and summarised.
    Compare(CompareArgs),
    /// Write a random valid scenario.
    Gen(GenArgs),
}

#[derive(Copy, Clone, Debug, PartialEq, Eq, ValueEnum)]
pub enum PlannerName {
    /// The paper's Coati Optimization Algorithm.
    Coa,
    /// The paper's grid A* baseline.
    Astar,
    /// Any-angle Theta* on the same grid: the single-robot shortest-path baseline.
    Thetastar,
    /// Robots planned one after another in space and time, waiting for each other.
    Prioritized,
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
    /// COA: draw r and K once per dimension or once per coati and phase
    /// [default: per-coati with the paper objective, per-dimension with the sound one].
    #[arg(long, value_enum)]
    pub randomness: Option<RandomnessName>,
    /// COA: members of the initial population seeded from the thetastar paths (0: none).
    #[arg(long, default_value_t = 0)]
    pub warm_start: usize,
    /// Clearance planned beyond d_safe, map units (sound objective and prioritized)
    /// [default: 0.25 for coa, 0.5 for prioritized].
    #[arg(long)]
    pub margin: Option<f64>,
    /// Prioritized: the longest wait tried at one place, steps.
    #[arg(long, default_value_t = 400.0)]
    pub max_wait: f64,
    /// Prioritized: orders tried after the first fails.
    #[arg(long, default_value_t = 10)]
    pub retries: usize,
    /// Grid planners: map units per cell.
    #[arg(long, default_value_t = 1.0)]
    pub grid_resolution: f64,
    /// The memory COA may plan to use, MB.
    #[arg(long, default_value_t = 4096)]
    pub max_memory: u64,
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
        default_missing_value = coati_record::DEFAULT_VIEWER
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

#[derive(Args, Debug)]
pub struct RegressArgs {
    /// The suite: which scenarios, planners, options and seeds to run.
    #[arg(long, default_value = "scenarios/suite.toml")]
    pub suite: PathBuf,
    /// Directory of the committed baseline reports.
    #[arg(long, default_value = "scenarios/baselines")]
    pub baseline: PathBuf,
    /// Directory for this run's plans and reports.
    #[arg(long, default_value = "recordings/regress")]
    pub out: PathBuf,
    /// The results file (coati-regress/1; default OUT/results.json), input of `coati merge`.
    #[arg(long)]
    pub results: Option<PathBuf>,
    /// Also write JUnit XML here, one test case per run.
    #[arg(long)]
    pub junit: Option<PathBuf>,
    /// Run only the K-th of N disjoint slices of the suite, e.g. 2/3.
    #[arg(long)]
    pub shard: Option<String>,
    /// Rewrite the baselines with this run's reports instead of comparing.
    #[arg(long)]
    pub bless: bool,
    /// How far a minimum clearance may drop (map units) before it is a regression.
    #[arg(long, default_value_t = coati_validate::regress::DEFAULT_CLEARANCE_TOLERANCE)]
    pub tolerance: f64,
    /// Write zeros for the timings, so that results files compare byte for byte.
    #[arg(long)]
    pub no_timings: bool,
}

#[derive(Args, Debug)]
pub struct MergeArgs {
    /// The results files of the shards.
    #[arg(required = true)]
    pub inputs: Vec<PathBuf>,
    /// Where to write the merged results.
    #[arg(long)]
    pub results: PathBuf,
    /// Also write the merged JUnit XML here.
    #[arg(long)]
    pub junit: Option<PathBuf>,
    /// Write zeros for the timings in the JUnit file.
    #[arg(long)]
    pub no_timings: bool,
}

#[derive(Copy, Clone, Debug, PartialEq, Eq, ValueEnum)]
pub enum CompareFormat {
    Table,
    Markdown,
    Csv,
    Json,
}

#[derive(Args, Debug)]
pub struct CompareArgs {
    /// Scenario files.
    #[arg(required = true)]
    pub scenarios: Vec<PathBuf>,
    /// Planners, each NAME or NAME:key=value,... with the options of `coati run`, e.g.
    /// coa:warm-start=5 (repeat the option) [default: every planner].
    #[arg(long = "planner")]
    pub planners: Vec<String>,
    /// Runs (seeds) of each stochastic planner; deterministic ones run once.
    #[arg(long, default_value_t = 30)]
    pub runs: usize,
    /// The first seed; runs use consecutive seeds from it.
    #[arg(long, default_value_t = 1)]
    pub first_seed: u64,
    #[arg(long, value_enum, default_value_t = CompareFormat::Table)]
    pub format: CompareFormat,
    /// Also draw the figures (paths, distance per robot, convergence) as SVG here.
    #[arg(long)]
    pub plot: Option<PathBuf>,
}

#[derive(Args, Debug)]
pub struct GenArgs {
    #[arg(long)]
    pub robots: usize,
    /// Static obstacles (two circles for every rectangle).
    #[arg(long = "static", default_value_t = 0)]
    pub statics: usize,
    /// Dynamic obstacles.
    #[arg(long = "dynamic", default_value_t = 0)]
    pub dynamics: usize,
    /// Side of the square world, map units.
    #[arg(long, default_value_t = 100.0)]
    pub world: f64,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Write the scenario here instead of standard output.
    #[arg(short = 'o', long)]
    pub output: Option<PathBuf>,
}
