//! A League of Robot Runners output file (what the kit's simulator writes after a run):
//! the start states, the executed (`actualPaths`) or planned (`plannerPaths`) actions of
//! each robot, and the kit's own verdict (`errors`, `numPlannerErrors`, …).
//!
//! Only the paths asked for are read (a 10,000-robot file holds two sets). Anything the
//! replay needs that is malformed is a problem naming the robot, the segment and the
//! character; what coati does not use is not checked.

use super::paths::{self, RobotPath};
use crate::input::{InputError, Problem};
use crate::mapf::MAX_PROBLEMS;
use serde::de::IgnoredAny;
use serde::{Deserialize, Serialize};

/// Which paths of an output file to execute.
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
#[serde(rename_all = "kebab-case")]
pub enum LorrPaths {
    /// `actualPaths`: what the kit executed, its delays and its own stops included.
    #[default]
    Actual,
    /// `plannerPaths`: what the planner asked for.
    Planner,
}

impl LorrPaths {
    pub fn name(self) -> &'static str {
        match self {
            LorrPaths::Actual => "actual",
            LorrPaths::Planner => "planner",
        }
    }

    /// The output file's key of these paths.
    pub fn key(self) -> &'static str {
        match self {
            LorrPaths::Actual => "actualPaths",
            LorrPaths::Planner => "plannerPaths",
        }
    }
}

/// A robot's start: row, column and facing (0 east (+col), 1 south (+row), 2 west, 3 north).
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub struct Start {
    pub row: u64,
    pub col: u64,
    pub orientation: u8,
    /// The facing was written twice (`[row, col, "S", "W"]`, the 2026 kit's writer, which
    /// falls through from south to west); the first is taken.
    pub written_twice: bool,
}

/// One entry of the kit's `errors`: the kit writes `[agent1, agent2, tick, message]`; an
/// entry of another shape keeps its numbers and text as they are.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KitError {
    /// The robots the kit names (two for a collision).
    pub robots: Vec<i64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tick: Option<i64>,
    pub message: String,
}

/// An output file, with the paths of one kind.
#[derive(Clone, Debug, PartialEq)]
pub struct LorrOutput {
    pub version: Option<String>,
    pub team_size: Option<usize>,
    /// Ticks an action takes (`agentMaxCounter`; 1 when absent, as in the older files).
    pub agent_max_counter: u32,
    pub makespan: Option<u64>,
    pub num_task_finished: Option<u64>,
    pub num_planner_errors: Option<u64>,
    pub num_schedule_errors: Option<u64>,
    pub num_entry_timeouts: Option<u64>,
    pub starts: Vec<Start>,
    pub which: LorrPaths,
    pub paths: Vec<RobotPath>,
    pub errors: Vec<KitError>,
}

/// The file's keys; `A` and `P` are the types the actual and the planner paths are read
/// into: the kind asked for into values, the other skipped (a 10,000-robot file holds both).
#[derive(Deserialize)]
#[serde(rename_all = "camelCase")]
struct RawOutput<A, P> {
    action_model: Option<String>,
    version: Option<String>,
    team_size: Option<u64>,
    agent_max_counter: Option<u64>,
    makespan: Option<u64>,
    num_task_finished: Option<u64>,
    num_planner_errors: Option<u64>,
    num_schedule_errors: Option<u64>,
    num_entry_timeouts: Option<u64>,
    start: Option<Vec<serde_json::Value>>,
    actual_paths: Option<A>,
    planner_paths: Option<P>,
    errors: Option<Vec<serde_json::Value>>,
}

impl<A, P> RawOutput<A, P> {
    /// The same keys with these paths.
    fn with_paths<X, Y>(self, actual_paths: Option<X>, planner_paths: Option<Y>) -> RawOutput<X, Y> {
        RawOutput {
            action_model: self.action_model,
            version: self.version,
            team_size: self.team_size,
            agent_max_counter: self.agent_max_counter,
            makespan: self.makespan,
            num_task_finished: self.num_task_finished,
            num_planner_errors: self.num_planner_errors,
            num_schedule_errors: self.num_schedule_errors,
            num_entry_timeouts: self.num_entry_timeouts,
            start: self.start,
            actual_paths,
            planner_paths,
            errors: self.errors,
        }
    }
}

/// Whether `text` looks like a LoRR output file: JSON with the kit's keys.
pub fn looks_like(text: &str) -> bool {
    let head = text.trim_start();
    head.starts_with('{') && (text.contains("\"actualPaths\"") || text.contains("\"actionModel\""))
}

impl LorrOutput {
    /// Reads an output file and its `which` paths; `source` names it in messages.
    pub fn parse(text: &str, source: &str, which: LorrPaths) -> Result<LorrOutput, InputError> {
        let fail = |e: serde_json::Error| {
            let position = (e.line() > 0).then(|| (e.line(), e.column()));
            let kind = if e.is_eof() { "truncated JSON (the file ends too early)" } else { "not a LoRR output file" };
            InputError::one(source, Problem::at(position, "", format!("{kind}: {e}")))
        };
        type Paths = Vec<serde_json::Value>;
        let raw: RawOutput<Paths, Paths> = match which {
            LorrPaths::Actual => {
                let mut r: RawOutput<Paths, IgnoredAny> = serde_json::from_str(text).map_err(fail)?;
                let actual = r.actual_paths.take();
                r.with_paths(actual, None)
            }
            LorrPaths::Planner => {
                let mut r: RawOutput<IgnoredAny, Paths> = serde_json::from_str(text).map_err(fail)?;
                let planner = r.planner_paths.take();
                r.with_paths(None, planner)
            }
        };
        let mut problems = Vec::new();
        match raw.action_model.as_deref() {
            Some("MAPF_T") | None => {}
            Some(other) => problems.push(Problem::new(
                "actionModel",
                format!("is {other:?}; coati replays the MAPF_T action model (robots that face a direction and turn)"),
            )),
        }
        let agent_max_counter = match raw.agent_max_counter {
            None => 1,
            Some(n) if (1..=u32::MAX as u64).contains(&n) => n as u32,
            Some(n) => {
                problems.push(Problem::new("agentMaxCounter", format!("must be at least 1 tick, got {n}")));
                1
            }
        };
        let Some(start) = raw.start else {
            problems.push(Problem::new("start", "missing; the replay begins at each robot's start"));
            return Err(InputError { source: source.into(), problems });
        };
        let starts: Vec<Start> = start
            .iter()
            .enumerate()
            .filter_map(|(i, v)| {
                read_start(v).map_err(|m| push(&mut problems, format!("start[{i}] (robot {i})"), m)).ok()
            })
            .collect();
        let list = match which {
            LorrPaths::Actual => raw.actual_paths,
            LorrPaths::Planner => raw.planner_paths,
        };
        let Some(list) = list else {
            problems.push(Problem::new(which.key(), "missing; the file has no paths of this kind"));
            return Err(InputError { source: source.into(), problems: capped(problems) });
        };
        if list.len() != start.len() {
            let message =
                format!("has {} paths but start has {} robots; give one path per robot", list.len(), start.len());
            problems.push(Problem::new(which.key(), message));
        }
        let mut paths = Vec::with_capacity(list.len());
        for (i, v) in list.iter().enumerate() {
            let entry = format!("{}[{i}] (robot {i})", which.key());
            let Some(s) = v.as_str() else {
                push(&mut problems, entry, format!("expected a path string, found {}", kind_of(v)));
                continue;
            };
            match paths::parse_path(s) {
                Ok(p) => paths.push(p),
                Err(e) => {
                    let entry = match e.segment {
                        Some(k) => format!("{entry}, segment {k}"),
                        None => entry,
                    };
                    push(&mut problems, entry, e.message);
                }
            }
        }
        let errors = raw.errors.unwrap_or_default().iter().map(kit_error).collect();
        InputError::check(source, capped(problems))?;
        Ok(LorrOutput {
            version: raw.version,
            team_size: raw.team_size.map(|n| n as usize),
            agent_max_counter,
            makespan: raw.makespan,
            num_task_finished: raw.num_task_finished,
            num_planner_errors: raw.num_planner_errors,
            num_schedule_errors: raw.num_schedule_errors,
            num_entry_timeouts: raw.num_entry_timeouts,
            starts,
            which,
            paths,
            errors,
        })
    }
}

/// At most [`MAX_PROBLEMS`] problems, and a last line saying how many more there were
/// (every error of this reader goes through it: a file whose starts are all malformed and
/// whose paths are missing has as many problems as robots).
fn capped(mut problems: Vec<Problem>) -> Vec<Problem> {
    if problems.len() > MAX_PROBLEMS {
        let more = problems.len() - MAX_PROBLEMS;
        problems.truncate(MAX_PROBLEMS);
        let s = if more == 1 { "" } else { "s" };
        problems.push(Problem::new("", format!("and {more} more problem{s} not shown")));
    }
    problems
}

fn push(problems: &mut Vec<Problem>, entry: String, message: String) {
    // Count past the cap so the last line can say how many were left out.
    problems.push(Problem::new(entry, message));
}

fn kind_of(v: &serde_json::Value) -> &'static str {
    match v {
        serde_json::Value::Null => "null",
        serde_json::Value::Bool(_) => "a boolean",
        serde_json::Value::Number(_) => "a number",
        serde_json::Value::String(_) => "a string",
        serde_json::Value::Array(_) => "an array",
        serde_json::Value::Object(_) => "an object",
    }
}

/// `[row, col, facing]` (and the 2026 kit's `[row, col, "S", "W"]` for a robot facing south).
fn read_start(v: &serde_json::Value) -> Result<Start, String> {
    let shape = "expected [row, col, \"E\" | \"S\" | \"W\" | \"N\"]";
    let Some(items) = v.as_array() else { return Err(format!("{shape}, found {}", kind_of(v))) };
    let whole = |x: Option<&serde_json::Value>| x.and_then(|x| x.as_u64());
    let (Some(row), Some(col)) = (whole(items.first()), whole(items.get(1))) else {
        return Err(format!("{shape}: row and col are whole numbers"));
    };
    let facing = |x: Option<&serde_json::Value>| match x.and_then(|x| x.as_str()) {
        Some("E") => Some(0),
        Some("S") => Some(1),
        Some("W") => Some(2),
        Some("N") => Some(3),
        _ => None,
    };
    let Some(orientation) = facing(items.get(2)) else {
        return Err(format!("{shape}, found {} as the facing", items.get(2).map_or("nothing", kind_of)));
    };
    match items.len() {
        3 => Ok(Start { row, col, orientation, written_twice: false }),
        4 if facing(items.get(3)).is_some() => Ok(Start { row, col, orientation, written_twice: true }),
        n => Err(format!("{shape}, found {n} elements")),
    }
}

/// An `errors` entry: its numbers (robots, then the tick as the last one when there are
/// three or more) and its text.
fn kit_error(v: &serde_json::Value) -> KitError {
    let items = v.as_array().cloned().unwrap_or_else(|| vec![v.clone()]);
    let numbers: Vec<i64> = items.iter().filter_map(|x| x.as_i64()).collect();
    let message = items.iter().filter_map(|x| x.as_str()).collect::<Vec<_>>().join("; ");
    match numbers.as_slice() {
        // The kit's own shape, [agent1, agent2, tick, message].
        [a, b, t] => KitError { robots: vec![*a, *b], tick: Some(*t), message },
        // [task, agent1, agent2, tick, message], as some notes on the format describe it.
        [_, a, b, t] => KitError { robots: vec![*a, *b], tick: Some(*t), message },
        other => KitError { robots: other.to_vec(), tick: None, message },
    }
}
