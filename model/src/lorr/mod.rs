//! The League of Robot Runners (LoRR) formats: its problems (a JSON file naming a map, an
//! agents file and a tasks file) become grid scenarios ([`import`]), and the output file its
//! simulator writes becomes a timed plan ([`read_plan`]) that keeps the kit's own verdict
//! ([`KitVerdict`]) for the report.
//!
//! - [`problem`] reads the problem file and its agents and tasks files;
//! - [`output`] and [`paths`] read an output file and its path strings (the 2026 segmented
//!   form and the older one-string-per-robot form);
//! - [`replay`] replays the actions under the kit's rules into a cell per robot per tick;
//! - [`meta`] is what a scenario keeps of the problem (its `[lorr]` table).
//!
//! The replay becomes a plan through [`timed_plan`]: one tick is `step_time` steps, and a
//! robot is where the kit puts it at every tick: at its cell's centre, or `c /
//! agentMaxCounter` of a cell along its facing while a forward is under way with counter
//! `c` (so a forward of `agentMaxCounter` ticks drives one cell at an even pace across
//! them; a rotation keeps the robot in place). It is timed by the function that times a
//! LaCAM or EECBS plan ([`crate::mapf::plans::timed_points`]), so with one tick per action
//! and no turns the same cell paths give the same plan from every format.

pub mod meta;
pub mod output;
pub mod paths;
pub mod problem;
pub mod replay;

pub use meta::{DelayConfig, DurationModel, EventModel, GoalSource, LorrInfo};
pub use output::{KitError, LorrOutput, LorrPaths, looks_like};
pub use problem::LorrProblem;
pub use replay::{Replay, TickState};

use crate::input::{InputError, Problem};
use crate::mapf::{Cell, GridMap, plans};
use crate::plan::Plan;
use crate::scenario::Scenario;
use serde::{Deserialize, Serialize};

/// The plan option under which a LoRR plan keeps the kit's verdict.
pub const PLAN_OPTION: &str = "lorr";

/// Most of the kit's `errors` a plan keeps (all are counted).
pub const MAX_KIT_ERRORS: usize = 1000;

/// What the output file says of its own run, carried by the plan into the report.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KitVerdict {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub version: Option<String>,
    /// Which paths were executed (`actual` or `planner`).
    pub paths: LorrPaths,
    pub robots: usize,
    /// The ticks the replay covers.
    pub ticks: u64,
    pub agent_max_counter: u32,
    /// How many entries the file's `errors` has.
    pub error_count: usize,
    /// The entries themselves (the first [`MAX_KIT_ERRORS`]).
    pub errors: Vec<KitError>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub num_planner_errors: Option<u64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub num_schedule_errors: Option<u64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub num_entry_timeouts: Option<u64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub num_task_finished: Option<u64>,
    /// What the file contradicts, each said once with its count.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub notes: Vec<String>,
}

impl KitVerdict {
    /// The verdict a plan carries, if it was read from a LoRR output.
    pub fn of(plan: &Plan) -> Option<KitVerdict> {
        plan.options.get(PLAN_OPTION).and_then(|v| serde_json::from_value(v.clone()).ok())
    }

    /// The pairs of robots (by index, smaller first) the kit's errors name, each with the
    /// first tick it names for them.
    pub fn pairs(&self) -> Vec<((usize, usize), Option<i64>)> {
        let mut pairs: std::collections::BTreeMap<(usize, usize), Option<i64>> = Default::default();
        for e in &self.errors {
            if let [a, b] = e.robots[..]
                && a >= 0
                && b >= 0
                && a != b
            {
                let key = (a.min(b) as usize, a.max(b) as usize);
                let t = pairs.entry(key).or_insert(e.tick);
                *t = match (*t, e.tick) {
                    (Some(x), Some(y)) => Some(x.min(y)),
                    (x, y) => x.or(y),
                };
            }
        }
        pairs.into_iter().collect()
    }
}

/// An output file read and replayed: what [`read_plan`] and [`path_end_goals`] share.
#[derive(Clone, Debug, PartialEq)]
pub struct Replayed {
    pub output: LorrOutput,
    pub replay: Replay,
}

/// A delay model's file (`coati robust --delay-from FILE`, the package's `delay_from`) is a
/// LoRR problem when its text is JSON ([`problem_delay`] reads its `delayConfig`), else a
/// scenario imported from one ([`scenario_delay`] takes its `[lorr.delay]`). The model reads
/// no files: the command line and the package read them and call these.
pub fn is_problem_text(text: &str) -> bool {
    text.trim_start().starts_with('{')
}

/// The `delayConfig` of the problem `text` (the file `source`); `option` names the option in
/// the message when it has none.
pub fn problem_delay(text: &str, source: &str, option: &str) -> Result<DelayConfig, String> {
    let problem = LorrProblem::parse(text, source).map_err(|e| e.to_string())?;
    problem.delay.ok_or_else(|| {
        format!("{source}: delayConfig: missing; {option} takes a LoRR problem with a delayConfig (or a scenario imported from one)")
    })
}

/// The `[lorr.delay]` of `scenario` (read from the file `source`), as [`problem_delay`].
pub fn scenario_delay(scenario: Scenario, source: &str, option: &str) -> Result<DelayConfig, String> {
    scenario.lorr.and_then(|l| l.delay).ok_or_else(|| {
        format!(
            "{source}: lorr.delay: missing; {option} takes a scenario imported from a LoRR problem with a delayConfig (coati import lorr keeps it as [lorr.delay]), or the problem file itself"
        )
    })
}

/// Reads the output file `source` (its text `text`) and replays its `which` paths on a map
/// of `width` x `height` cells.
pub fn read_output(
    text: &str,
    source: &str,
    which: LorrPaths,
    width: u32,
    height: u32,
) -> Result<Replayed, InputError> {
    let output = LorrOutput::parse(text, source, which)?;
    let replay = replay::replay(&output, width, height, source)?;
    Ok(Replayed { output, replay })
}

/// The timed plan of a LoRR output on `scenario` (a grid scenario whose robots are the
/// output's, in its order: `coati import lorr`): each robot at its replayed cell at every
/// tick, one tick per `step_time` steps. A robot's goal is not checked against its path (a
/// LoRR run is lifelong); its start must be the path's first cell.
pub fn read_plan(
    text: &str,
    source: &str,
    scenario: &Scenario,
    which: LorrPaths,
    step_time: f64,
) -> Result<Plan, InputError> {
    let Some(grid) = &scenario.grid else {
        let message = format!(
            "is a LoRR output (paths on grid cells), but scenario {:?} has no [grid]; execute it against the scenario of its problem (coati import lorr)",
            scenario.name
        );
        return Err(InputError::one(source, Problem::new("", message)));
    };
    let r = read_output(text, source, which, grid.map.width, grid.map.height)?;
    let mut problems = Vec::new();
    let (paths, robots) = (r.replay.robots.len(), scenario.robots.len());
    if paths != robots {
        let message = format!(
            "has {paths} robots but scenario {:?} has {robots}; import the scenario from this run's problem with all its robots",
            scenario.name
        );
        problems.push(Problem::new(which.key(), message));
    }
    for (i, (states, robot)) in r.replay.robots.iter().zip(&scenario.robots).enumerate() {
        let first = states[0].cell;
        if grid.cell_at(robot.start) != Some(first) {
            let message = format!(
                "starts at row {}, col {}, but robot {} of the scenario starts at ({}, {}); execute the output against the scenario of its problem",
                first.1, first.0, robot.id, robot.start.x, robot.start.y
            );
            problems.push(Problem::new(format!("start[{i}] (robot {i})"), message));
        }
        if problems.len() >= crate::mapf::MAX_PROBLEMS {
            break;
        }
    }
    InputError::check(source, problems)?;
    let mut plan = timed_plan(scenario, grid, &r.replay, step_time);
    plan.planner = Some("lorr".into());
    plan.options.insert("format".into(), serde_json::json!("lorr"));
    let verdict = verdict(&r);
    plan.options.insert(PLAN_OPTION.into(), serde_json::to_value(&verdict).unwrap_or_default());
    Ok(plan)
}

/// Where the kit puts a robot in state `s`: its cell's centre, moved `forward /
/// agent_max_counter` of a cell along its facing while a forward is under way.
pub fn position(grid: &crate::scenario::GridSource, s: &TickState, agent_max_counter: u32) -> crate::geom::Vec2 {
    let c = grid.center(s.cell);
    if s.forward == 0 || agent_max_counter == 0 {
        return c;
    }
    let f = s.forward as f64 / agent_max_counter as f64 * grid.cell;
    let (dx, dy) = [(1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0)][s.orientation as usize % 4];
    crate::geom::Vec2::new(c.x + dx * f, c.y + dy * f)
}

/// The timed plan of a replay: each robot where the kit puts it ([`position`]) at every
/// tick, tick `t` at time `t · step_time`. Its robots may be between cells at a tick, so
/// the plan says that its MAPF view counts each robot in the cell it last stood on
/// ([`plans::cell_paths`]): the kit's cells.
///
/// A forward still under way when the file ends completes after its last tick, in a cell
/// the run never reaches: its ticks (the last `agentMaxCounter - 1` at most) are left out,
/// the robot staying at its cell, where the run ends and the scenario's goal is
/// ([`path_end_goals`]).
pub fn timed_plan(scenario: &Scenario, grid: &crate::scenario::GridSource, replay: &Replay, step_time: f64) -> Plan {
    let max = replay.agent_max_counter;
    let points: Vec<Vec<crate::geom::Vec2>> = replay
        .robots
        .iter()
        .map(|states| {
            let unfinished = states.iter().rev().take_while(|s| s.forward > 0).count();
            let done = states.len() - unfinished;
            let at = |(t, s): (usize, &TickState)| {
                if t < done { position(grid, s, max) } else { grid.center(s.cell) }
            };
            states.iter().enumerate().map(at).collect()
        })
        .collect();
    let mut plan = plans::timed_points(scenario, &points, step_time);
    if max > 1 {
        plan.options.insert(plans::MAPF_CELLS.into(), serde_json::json!(plans::COMPLETED));
    }
    plan
}

fn verdict(r: &Replayed) -> KitVerdict {
    let o = &r.output;
    KitVerdict {
        version: o.version.clone(),
        paths: o.which,
        robots: r.replay.robots.len(),
        ticks: r.replay.ticks as u64,
        agent_max_counter: o.agent_max_counter,
        error_count: o.errors.len(),
        errors: o.errors.iter().take(MAX_KIT_ERRORS).cloned().collect(),
        num_planner_errors: o.num_planner_errors,
        num_schedule_errors: o.num_schedule_errors,
        num_entry_timeouts: o.num_entry_timeouts,
        num_task_finished: o.num_task_finished,
        notes: r.replay.notes.clone(),
    }
}

/// Each robot's goal where its replayed path ends.
pub fn path_end_goals(r: &Replayed) -> Vec<Cell> {
    r.replay.robots.iter().map(|s| s.last().map_or((0, 0), |s| s.cell)).collect()
}

/// Where `coati import lorr` takes each robot's goal from.
#[derive(Copy, Clone, Debug)]
pub enum Goals<'a> {
    /// The tasks file (its text and its name for messages).
    FirstTask { text: &'a str, source: &'a str },
    /// A LoRR output of this problem: each robot's goal where its `actualPaths` end.
    FromOutput { text: &'a str, source: &'a str },
}

/// A LoRR problem as a grid scenario's robots: each robot's start and goal cell, the
/// description that says where they came from, and what the scenario keeps of the problem.
#[derive(Clone, Debug, PartialEq)]
pub struct Imported {
    /// The scenario's default name: the problem file's stem and the robot count
    /// (`maze-example_40-a5`).
    pub name: String,
    pub pairs: Vec<(Cell, Cell)>,
    pub description: String,
    pub info: LorrInfo,
    /// What the sources contradict or leave unusual, for the user.
    pub warnings: Vec<String>,
}

/// The files behind an import: the problem, its map (read), the agents file.
pub struct ImportSources<'a> {
    pub problem: &'a LorrProblem,
    /// The problem file's name, for the description.
    pub problem_name: &'a str,
    pub map: &'a GridMap,
    pub map_name: &'a str,
    pub agents_text: &'a str,
    pub agents_source: &'a str,
}

/// The robots of a LoRR problem: the first `agents` (all when `None`) of its agents file,
/// their goals from `goals`.
pub fn import(s: &ImportSources<'_>, agents: Option<usize>, goals: Goals<'_>) -> Result<Imported, InputError> {
    let mut starts = problem::parse_agents(s.agents_text, s.agents_source, s.map)?;
    let all = starts.len();
    let n = agents.unwrap_or(all);
    if n == 0 || n > all {
        let message = format!("{n} agents were asked for, but the file has {all}; ask for 1 to {all}");
        return Err(InputError::one(s.agents_source, Problem::new("agents", message)));
    }
    starts.truncate(n);
    let mut warnings = Vec::new();
    if let Some(team) = s.problem.team_size
        && team != all
    {
        warnings.push(format!("{}: teamSize is {team} but the agents file has {all} agents", s.problem_name));
    }
    let some = if n == all { format!("The {n} robots") } else { format!("The first {n} of the {all} robots") };
    // Files are named without their directories in the description: it is kept in the scenario.
    let name = |source: &str| source.rsplit(['/', '\\']).next().unwrap_or(source).to_string();
    let (goal_cells, goal_source, how) = match goals {
        Goals::FirstTask { text, source } => {
            let tasks = problem::parse_tasks(text, source, s.map)?;
            let chosen = problem::first_task_goals(&tasks, n).map_err(|i| {
                let message = format!(
                    "robot {i} finds no task whose first errand is free of the other robots' goals ({} tasks for {n} robots); give more tasks",
                    tasks.len()
                );
                InputError::one(source, Problem::new("tasks", message))
            })?;
            let moved = chosen.iter().enumerate().filter(|(i, (_, task))| i != task).count();
            let mut how = format!(
                "each robot's goal is the first errand of its first task (robot i takes task i of {})",
                name(source)
            );
            if moved > 0 {
                how.push_str(&format!(
                    "; {moved} robot{} whose task's cell was already a goal took the next unused task",
                    if moved == 1 { "" } else { "s" }
                ));
            }
            (chosen.into_iter().map(|(c, _)| c).collect::<Vec<_>>(), GoalSource::FirstTask, how)
        }
        Goals::FromOutput { text, source } => {
            let r = read_output(text, source, LorrPaths::Actual, s.map.width, s.map.height)?;
            let mut problems = Vec::new();
            if r.replay.robots.len() < n {
                let message = format!("has {} robots, fewer than the {n} imported", r.replay.robots.len());
                problems.push(Problem::new("start", message));
            }
            for (i, (states, &start)) in r.replay.robots.iter().zip(&starts).enumerate() {
                let first = states[0].cell;
                if first != start && problems.len() < crate::mapf::MAX_PROBLEMS {
                    let message = format!(
                        "starts at row {}, col {}, but agent {i} of {} starts at row {}, col {}; give the output of this problem",
                        first.1, first.0, s.agents_source, start.1, start.0
                    );
                    problems.push(Problem::new(format!("start[{i}] (robot {i})"), message));
                }
            }
            InputError::check(source, problems)?;
            if r.output.agent_max_counter != s.problem.agent_counter {
                warnings.push(format!(
                    "{source}: agentMaxCounter is {} but the problem's agentCounter is {}; the scenario keeps the problem's",
                    r.output.agent_max_counter, s.problem.agent_counter
                ));
            }
            warnings.extend(r.replay.notes.iter().map(|n| format!("{source}: {n}")));
            let how = format!(
                "each robot's goal is where its actualPaths end in {} after {} ticks (a LoRR run is lifelong; the reports of this run judge contacts and clearances, not arrivals)",
                name(source),
                r.replay.ticks
            );
            let mut ends = path_end_goals(&r);
            ends.truncate(n);
            (ends, GoalSource::PathEnd, how)
        }
    };
    let version = s.problem.version.as_deref().map(|v| format!(" ({v})")).unwrap_or_default();
    let description = format!(
        "{some} of the League of Robot Runners problem {}{version} on {}; {how}. Imported by coati import lorr",
        s.problem_name, s.map_name
    );
    let pairs: Vec<(Cell, Cell)> = starts.into_iter().zip(goal_cells).collect();
    let stem = std::path::Path::new(s.problem_name).file_stem().map(|x| x.to_string_lossy().into_owned());
    let name = format!("{}-a{}", stem.unwrap_or_default(), pairs.len());
    Ok(Imported { name, pairs, description, info: s.problem.info(goal_source), warnings })
}

#[cfg(test)]
mod tests;
