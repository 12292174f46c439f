//! The command line (clap derive). Parsing only: the commands live in `commands/`.

use clap::{Args, Parser, Subcommand, ValueEnum};
use coati_model::PlanFormat;
use coati_model::options::GridRobots;
use coati_model::{NoiseOptions, PlanOptions, PlannerKind, SimOptions};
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

impl Cli {
    /// The `--threads` of the commands that run physics, when given.
    pub fn threads(&self) -> Option<usize> {
        match &self.command {
            Command::Sim(a) => a.threads.threads,
            Command::Run(a) => a.threads.threads,
            Command::Robust(a) => a.threads.threads,
            Command::Regress(a) => a.threads.threads,
            Command::Compare(a) => a.threads.threads,
            _ => None,
        }
    }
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
    /// Combine the results of `regress --shard` runs into one results file and JUnit file,
    /// or the shard files of `robust --shard` into the report of the whole batch.
    Merge(MergeArgs),
    /// Draw each run's contacts and minimum clearances over the nights of a history file.
    Trend(TrendArgs),
    /// Execute a plan many times in physics under delays and noise: how likely is a contact?
    /// (exit 1 when the share of trials with a contact exceeds --max-risk).
    Robust(RobustArgs),
    /// Many runs of many planners on many scenarios, executed and summarised.
    Compare(CompareArgs),
    /// Write a random valid scenario.
    Gen(GenArgs),
    /// Write a scenario from another tool's files.
    #[command(subcommand)]
    Import(ImportCommand),
}

#[derive(Subcommand, Debug)]
pub enum ImportCommand {
    /// A grid scenario from a MovingAI map and scenario file (.map, .scen): the first N
    /// agents, each a robot from its start cell's centre to its goal cell's.
    Movingai(ImportMovingaiArgs),
    /// A grid scenario from a League of Robot Runners problem (its JSON file, which names
    /// the map, agents and tasks files): each robot from its start to its first task's
    /// first errand, or to where its path ends in an output of the problem.
    Lorr(ImportLorrArgs),
}

#[derive(Args, Debug)]
pub struct ImportLorrArgs {
    /// The problem file (JSON, as the kit's examples).
    pub problem: PathBuf,
    /// Import the first N agents [default: all of them].
    #[arg(long)]
    pub agents: Option<usize>,
    /// Where each robot's goal comes from: `first-task` (the first errand of its first task)
    /// or `from-output OUTPUT.json` (where its actualPaths end in an output of this problem,
    /// for executing that output).
    #[arg(long, num_args = 1..=2, value_names = ["KIND", "OUTPUT"], default_values_t = ["first-task".to_string()])]
    pub goals: Vec<String>,
    #[command(flatten)]
    pub robots: GridRobots,
    /// The scenario's name [default: the problem file's name and the number of agents].
    #[arg(long)]
    pub name: Option<String>,
    /// Write the scenario here (its map is named relative to this file's directory) instead
    /// of standard output.
    #[arg(short = 'o', long)]
    pub output: Option<PathBuf>,
}

#[derive(Args, Debug)]
pub struct ImportMovingaiArgs {
    /// The map (.map).
    pub map: PathBuf,
    /// The scenario file (.scen) of the map.
    pub scen: PathBuf,
    /// Import the first N agents [default: all of them].
    #[arg(long)]
    pub agents: Option<usize>,
    #[command(flatten)]
    pub robots: GridRobots,
    /// The scenario's name [default: the scenario file's name and the number of agents].
    #[arg(long)]
    pub name: Option<String>,
    /// Write the scenario here (its map is named relative to this file's directory) instead
    /// of standard output (relative to the current directory).
    #[arg(short = 'o', long)]
    pub output: Option<PathBuf>,
}

/// The seed and the planners' options ([`PlanOptions`], their one definition).
#[derive(Args, Debug, Clone)]
pub struct PlannerOpts {
    /// Seed of the random generator (recorded in every plan and report).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    #[command(flatten)]
    pub options: PlanOptions,
}

#[derive(Args, Debug)]
pub struct PlanArgs {
    /// Scenario file (format v1, TOML).
    pub scenario: PathBuf,
    #[arg(long, value_enum)]
    pub planner: PlannerKind,
    #[command(flatten)]
    pub opts: PlannerOpts,
    /// Where to write the plan (default: recordings/<scenario>-<planner>-s<seed>.plan.json).
    #[arg(short = 'o', long)]
    pub output: Option<PathBuf>,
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

/// A plan file of any format `coati sim` reads, and how to read it.
#[derive(Args, Debug, Clone)]
pub struct PlanFile {
    /// Plan file, from any planner: coati-plan/1 (JSON), a LaCAM result file, an EECBS
    /// paths file or a League of Robot Runners output (told apart by their content).
    #[arg(long)]
    pub plan: PathBuf,
    /// The plan file's format, instead of telling it from the content.
    #[arg(long, value_enum)]
    pub plan_format: Option<PlanFormat>,
    /// Steps of the simulation per solver time step, for LaCAM and EECBS files (per tick
    /// for a LoRR output).
    #[arg(long, default_value_t = 1.0)]
    pub step_time: f64,
    /// The paths of a LoRR output to execute: `actual` (what the kit executed) or `planner`.
    #[arg(long, value_enum, default_value_t)]
    pub lorr_paths: coati_model::lorr::LorrPaths,
}

/// How many threads run the physics and the per-step work of a run (rapier's step, the
/// clearance queries, the controllers). The result is the same bytes for any number.
#[derive(Args, Debug, Clone, Copy, Default)]
pub struct ThreadsOpt {
    /// Threads for the physics and everything else parallel [default: RAYON_NUM_THREADS, else
    /// one per core]; traces, reports and digests do not depend on it.
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,
}

#[derive(Args, Debug, Clone)]
pub struct SimArgs {
    /// Scenario file (format v1, TOML).
    pub scenario: PathBuf,
    #[command(flatten)]
    pub input: PlanFile,
    #[command(flatten)]
    pub sim: SimOptions,
    #[command(flatten)]
    pub threads: ThreadsOpt,
    /// Run trial K of `coati robust` (its noise drawn from --seed and K): the same trace
    /// digest as that trial. With noise options but without --trial, trial 0.
    #[arg(long, value_name = "K")]
    pub trial: Option<u64>,
    /// The seed of the trial's noise (as `coati robust --seed`).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    #[command(flatten)]
    pub noise: NoiseOptions,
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

#[derive(Args, Debug, Clone)]
pub struct RobustArgs {
    /// Scenario file (format v1, TOML).
    pub scenario: PathBuf,
    #[command(flatten)]
    pub input: PlanFile,
    /// Trials: executions of the plan, each with its own noise.
    #[arg(long, default_value_t = 1000)]
    pub trials: u64,
    /// The seed of the noise: trial K draws from (seed, K), so `coati sim --trial K --seed S`
    /// repeats it alone.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    #[command(flatten)]
    pub sim: SimOptions,
    #[command(flatten)]
    pub threads: ThreadsOpt,
    #[command(flatten)]
    pub noise: NoiseOptions,
    /// Exit 1 when the share of trials with a contact of any kind is above this (0 to 1).
    #[arg(long, default_value_t = 0.0)]
    pub max_risk: f64,
    /// Write the report (coati-robust/1, JSON) here.
    #[arg(long)]
    pub report: Option<PathBuf>,
    /// Write the Rerun recording of the worst trial (lowest clearance) here: the only
    /// recording written.
    #[arg(long, value_name = "PATH")]
    pub rrd_worst: Option<PathBuf>,
    /// Also draw the share of trials with a contact against the delay probability (0 to
    /// P of --delay in five steps, both policies, the same trials each) as SVG here.
    #[arg(long, value_name = "DIR", requires = "delay", conflicts_with = "shard")]
    pub plot: Option<PathBuf>,
    /// Run only the K-th of N disjoint slices of the trials (trial k belongs to shard
    /// k mod N + 1) and write them to --results, for `coati merge`.
    #[arg(long, requires = "results")]
    pub shard: Option<String>,
    /// The shard's results file (coati-robust-shard/1).
    #[arg(long, requires = "shard")]
    pub results: Option<PathBuf>,
}

#[derive(Args, Debug)]
pub struct RunArgs {
    /// Scenario file (format v1, TOML).
    pub scenario: PathBuf,
    /// Planners to compare (repeat the option); default coa and astar.
    #[arg(long = "planner", value_enum)]
    pub planners: Vec<PlannerKind>,
    #[command(flatten)]
    pub opts: PlannerOpts,
    #[command(flatten)]
    pub sim: SimOptions,
    #[command(flatten)]
    pub threads: ThreadsOpt,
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
    /// The results file (coati-regress/2; default OUT/results.json), input of `coati merge`.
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
    /// A plan or trace digest that differs from the baseline's fails the run (without it,
    /// a changed digest is only reported).
    #[arg(long)]
    pub exact: bool,
    /// Which runs get Rerun recordings in OUT: a regressed run gets OUT/<id>.rrd and, from
    /// its baseline's plan, OUT/<id>.baseline.rrd (open both together); `all` also records
    /// every other run (OUT/<id>.rrd).
    #[arg(long, value_enum, default_value_t = RrdChoice::Regressed)]
    pub rrd: RrdChoice,
    /// Also write a Markdown summary here (counts, the regressed runs with their diffs and
    /// recordings, how to reproduce each).
    #[arg(long, value_name = "FILE")]
    pub summary: Option<PathBuf>,
    /// Run only the run with this id (repeat the option for several).
    #[arg(long = "only", value_name = "RUN")]
    pub only: Vec<String>,
    #[command(flatten)]
    pub threads: ThreadsOpt,
}

/// Which runs of `coati regress` are recorded.
#[derive(Copy, Clone, Debug, PartialEq, Eq, ValueEnum)]
pub enum RrdChoice {
    /// Every run (and a regressed one's baseline).
    All,
    /// Each regressed run and its baseline.
    Regressed,
    /// None.
    None,
}

#[derive(Args, Debug)]
pub struct MergeArgs {
    /// The results files of the shards.
    #[arg(required = true)]
    pub inputs: Vec<PathBuf>,
    /// Where to write the merged results (for shards of `coati robust`: the report of the
    /// whole batch, byte for byte what one machine writes with --report).
    #[arg(long)]
    pub results: PathBuf,
    /// Also write the merged JUnit XML here.
    #[arg(long)]
    pub junit: Option<PathBuf>,
    /// Write zeros for the timings in the JUnit file.
    #[arg(long)]
    pub no_timings: bool,
    /// Also write a Markdown summary of the whole suite here.
    #[arg(long, value_name = "FILE")]
    pub summary: Option<PathBuf>,
    /// Append the night to this history file (coati-history/1, one line per run; created if
    /// missing; a night already in it is replaced).
    #[arg(long, value_name = "FILE", requires_all = ["date", "commit"])]
    pub history: Option<PathBuf>,
    /// The night's date, YYYY-MM-DD (with --history).
    #[arg(long, requires = "history")]
    pub date: Option<String>,
    /// The commit the night ran (with --history).
    #[arg(long, requires = "history")]
    pub commit: Option<String>,
    /// Draw each run's trend over the history's nights as SVG here (with --history).
    #[arg(long, value_name = "DIR", requires = "history")]
    pub plot: Option<PathBuf>,
    /// The baselines the shards compared with, when here: which regressed runs have their
    /// baseline's plan (for the summary), and each run's gate (for the trend).
    #[arg(long, default_value = "scenarios/baselines")]
    pub baseline: PathBuf,
}

#[derive(Args, Debug)]
pub struct TrendArgs {
    /// The history file (coati-history/1), as `coati merge --history` writes it.
    pub history: PathBuf,
    /// Draw each run's contacts and minimum clearances over the nights as SVG here.
    #[arg(long, value_name = "DIR")]
    pub plot: PathBuf,
    /// The committed baselines, when here: each figure draws its run's gate (the baseline's
    /// contacts, its clearances less the tolerance) as dashed lines.
    #[arg(long, default_value = "scenarios/baselines")]
    pub baseline: PathBuf,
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
    /// coa:warm-start=5 (repeat the option) [default: every planner that plans every scenario given: pibt only on grid scenarios].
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
    #[command(flatten)]
    pub threads: ThreadsOpt,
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
    /// Place the robots on a MovingAI map instead: distinct random start and goal cells in
    /// its largest connected region, robots as `coati import movingai` makes them.
    #[arg(long, value_name = "MAP", conflicts_with_all = ["statics", "dynamics", "world"])]
    pub map: Option<PathBuf>,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Write the scenario here instead of standard output.
    #[arg(short = 'o', long)]
    pub output: Option<PathBuf>,
}
