//! A League of Robot Runners problem: its JSON file (which names the map, the agents file
//! and the tasks file, and holds the team's timing and delay model) and the agents and
//! tasks files it names.
//!
//! The agents and tasks files start with comment lines (`#`), then a count, then one line
//! per agent (its start location) or per task (its errand locations, comma-separated, in
//! order). A location is `row * width + col` on the map.

use super::meta::{DelayConfig, DurationModel, EventModel, GoalSource, LorrInfo};
use crate::input::{InputError, Problem};
use crate::mapf::{Cell, GridMap, Problems, lines};
use serde::Deserialize;

/// The problem file, as far as coati uses it.
#[derive(Clone, Debug, PartialEq)]
pub struct LorrProblem {
    /// The map, agents and tasks files, relative to the problem file.
    pub map_file: String,
    pub agent_file: String,
    pub task_file: String,
    /// The robots the kit runs (`teamSize`), when given.
    pub team_size: Option<usize>,
    /// Ticks one Forward or Rotate action takes (`agentCounter`, 1 when absent).
    pub agent_counter: u32,
    /// Side of a robot's safety square, cells (`agentSize`, 1 when absent).
    pub agent_size: f64,
    pub delay: Option<DelayConfig>,
    pub version: Option<String>,
}

#[derive(Deserialize)]
#[serde(rename_all = "camelCase")]
struct RawProblem {
    map_file: Option<String>,
    agent_file: Option<String>,
    task_file: Option<String>,
    team_size: Option<i64>,
    agent_counter: Option<i64>,
    agent_size: Option<f64>,
    delay_config: Option<RawDelay>,
    version: Option<String>,
}

#[derive(Deserialize)]
#[serde(rename_all = "camelCase")]
struct RawDelay {
    seed: Option<i64>,
    min_delay: Option<i64>,
    max_delay: Option<i64>,
    event_model: Option<String>,
    p_delay: Option<f64>,
    duration_model: Option<String>,
    gauss_mean_ratio: Option<f64>,
    gauss_std_ratio: Option<f64>,
}

impl LorrProblem {
    /// Reads a problem file; `source` names it in messages. Every problem of the file comes
    /// in one error, each naming its key.
    pub fn parse(text: &str, source: &str) -> Result<LorrProblem, InputError> {
        let raw: RawProblem = serde_json::from_str(text).map_err(|e| {
            let position = (e.line() > 0).then(|| (e.line(), e.column()));
            let message =
                format!("is not a LoRR problem file (a JSON object with mapFile, agentFile, taskFile, …): {e}");
            InputError::one(source, Problem::at(position, "", message))
        })?;
        let mut problems = Vec::new();
        let mut need = |key: &str, v: Option<String>| {
            if v.is_none() {
                problems.push(Problem::new(key, "missing; a LoRR problem names its map, agents and tasks files"));
            }
            v.unwrap_or_default()
        };
        let (map_file, agent_file, task_file) =
            (need("mapFile", raw.map_file), need("agentFile", raw.agent_file), need("taskFile", raw.task_file));
        let team_size = match raw.team_size {
            Some(n) if n >= 1 => Some(n as usize),
            Some(n) => {
                problems.push(Problem::new("teamSize", format!("must be at least 1, got {n}")));
                None
            }
            None => None,
        };
        let agent_counter = match raw.agent_counter {
            None => 1,
            Some(n) if (1..=u32::MAX as i64).contains(&n) => n as u32,
            Some(n) => {
                problems.push(Problem::new(
                    "agentCounter",
                    format!("must be a whole number of ticks of at least 1, got {n}"),
                ));
                1
            }
        };
        let agent_size = match raw.agent_size {
            None => 1.0,
            Some(x) if x.is_finite() && x > 0.0 => x,
            Some(x) => {
                problems.push(Problem::new("agentSize", format!("must be a positive number of cells, got {x}")));
                1.0
            }
        };
        let delay = raw.delay_config.and_then(|d| read_delay(d, &mut problems));
        InputError::check(source, problems)?;
        Ok(LorrProblem {
            map_file,
            agent_file,
            task_file,
            team_size,
            agent_counter,
            agent_size,
            delay,
            version: raw.version,
        })
    }

    /// What a scenario keeps of this problem, its goals taken from `goals`.
    pub fn info(&self, goals: GoalSource) -> LorrInfo {
        LorrInfo { agent_counter: self.agent_counter, agent_size: self.agent_size, goals, delay: self.delay.clone() }
    }
}

/// `delayConfig`, checked as the kit checks it (`minDelay` at least 1, `maxDelay` not
/// below it, `pDelay` from 0 to 1, the gaussian ratios not negative).
fn read_delay(d: RawDelay, problems: &mut Vec<Problem>) -> Option<DelayConfig> {
    let mut bad = |key: &str, message: String| problems.push(Problem::new(format!("delayConfig.{key}"), message));
    let ticks = |key: &str, v: Option<i64>, bad: &mut dyn FnMut(&str, String)| match v {
        Some(n) if (1..=u32::MAX as i64).contains(&n) => Some(n as u32),
        Some(n) => {
            bad(key, format!("must be a whole number of ticks of at least 1, got {n}; give 1 or more"));
            None
        }
        None => {
            bad(key, "missing".into());
            None
        }
    };
    let min_delay = ticks("minDelay", d.min_delay, &mut bad);
    let max_delay = ticks("maxDelay", d.max_delay, &mut bad);
    if let (Some(lo), Some(hi)) = (min_delay, max_delay)
        && hi < lo
    {
        bad("maxDelay", format!("is {hi}, below minDelay {lo}; make maxDelay at least minDelay"));
    }
    let seed = match d.seed {
        Some(s) if (0..=u32::MAX as i64).contains(&s) => Some(s as u64),
        Some(s) => {
            bad("seed", format!("must be a whole number from 0 to {}, got {s}", u32::MAX));
            None
        }
        None => Some(0),
    };
    let event_model = match d.event_model.as_deref() {
        Some(name) => EventModel::from_name(name).or_else(|| {
            bad("eventModel", format!("unknown model {name:?}; the kit's are \"bernoulli\" and \"poisson\""));
            None
        }),
        None => Some(EventModel::Bernoulli),
    };
    let duration_model = match d.duration_model.as_deref() {
        Some(name) => DurationModel::from_name(name).or_else(|| {
            bad("durationModel", format!("unknown model {name:?}; the kit's are \"uniform\" and \"gaussian\""));
            None
        }),
        None => Some(DurationModel::Uniform),
    };
    let p_delay = match d.p_delay {
        Some(p) if (0.0..=1.0).contains(&p) => Some(p),
        Some(p) => {
            bad("pDelay", format!("must be from 0 to 1, got {p}; give a probability per robot per tick"));
            None
        }
        None => {
            bad("pDelay", "missing".into());
            None
        }
    };
    for (key, v) in [("gaussMeanRatio", d.gauss_mean_ratio), ("gaussStdRatio", d.gauss_std_ratio)] {
        if let Some(x) = v
            && !(x.is_finite() && x >= 0.0)
        {
            bad(key, format!("must not be negative, got {x}; give a ratio of the span maxDelay - minDelay"));
        }
    }
    // The kit refuses a gaussian mean outside the span.
    if duration_model == Some(DurationModel::Gaussian)
        && let Some(x) = d.gauss_mean_ratio
        && x.is_finite()
        && x > 1.0
    {
        bad("gaussMeanRatio", format!("is {x}; a gaussian mean must lie in the span: give 0 to 1"));
    }
    let ok = |x: Option<f64>| x.filter(|x| x.is_finite() && *x >= 0.0);
    Some(DelayConfig {
        seed: seed?,
        min_delay: min_delay?,
        max_delay: max_delay?,
        event_model: event_model?,
        p_delay: p_delay?,
        duration_model: duration_model?,
        gauss_mean_ratio: ok(d.gauss_mean_ratio),
        gauss_std_ratio: ok(d.gauss_std_ratio),
    })
    .filter(|d| d.max_delay >= d.min_delay)
}

/// The cell `(col, row)` of location `row * width + col`, if it is on the map.
pub fn location_cell(map: &GridMap, location: u64) -> Option<Cell> {
    let w = map.width.max(1) as u64;
    let (row, col) = (location / w, location % w);
    (row < map.height as u64).then_some((col as u32, row as u32))
}

/// The data lines of an agents or tasks file after its comments and count: each with its
/// line number. The count must match the lines that follow.
fn counted_lines<'a>(text: &'a str, source: &str, what: &str) -> Result<Vec<(usize, &'a str)>, InputError> {
    let mut data = lines(text).filter(|(_, l)| !l.trim_start().starts_with('#') && !l.trim().is_empty());
    let Some((n, count_line)) = data.next() else {
        let message =
            format!("has no count line; a LoRR {what} file is comment lines (#), a count, then one line per {what}");
        return Err(InputError::one(source, Problem::new("", message)));
    };
    let Ok(count) = count_line.trim().parse::<usize>() else {
        let message = format!("expected the number of {what}s, found {:?}", count_line.trim());
        return Err(InputError::one(source, Problem::at(Some((n, 1)), "count", message)));
    };
    let rest: Vec<(usize, &str)> = data.collect();
    if rest.len() != count {
        let message = format!("says {count} {what}s but {} lines follow; correct the count", rest.len());
        return Err(InputError::one(source, Problem::at(Some((n, 1)), "count", message)));
    }
    Ok(rest)
}

/// Reads an agents file: each agent's start location, checked against `map` (on it, on a
/// free cell, no two agents on one cell).
pub fn parse_agents(text: &str, source: &str, map: &GridMap) -> Result<Vec<Cell>, InputError> {
    let mut problems = Problems::default();
    let mut starts = Vec::new();
    let mut seen = std::collections::BTreeMap::new();
    for (i, (n, line)) in counted_lines(text, source, "agent")?.into_iter().enumerate() {
        let entry = format!("agent {i}");
        let Some(cell) = read_location(&mut problems, n, line.trim(), &entry, map) else { continue };
        if let Some(first) = seen.insert(cell, i) {
            problems.at(n, 1, &entry, format!("starts on the cell of agent {first} (row {}, col {})", cell.1, cell.0));
        }
        starts.push(cell);
    }
    problems.finish(source)?;
    Ok(starts)
}

/// Reads a tasks file: each task's errand cells, in order, each on a free cell of `map`.
pub fn parse_tasks(text: &str, source: &str, map: &GridMap) -> Result<Vec<Vec<Cell>>, InputError> {
    let mut problems = Problems::default();
    let mut tasks = Vec::new();
    for (i, (n, line)) in counted_lines(text, source, "task")?.into_iter().enumerate() {
        let entry = format!("task {i}");
        let errands: Vec<Option<Cell>> =
            line.split(',').map(|part| read_location(&mut problems, n, part.trim(), &entry, map)).collect();
        tasks.push(errands.into_iter().flatten().collect());
    }
    problems.finish(source)?;
    Ok(tasks)
}

/// One location of line `n`: a whole number on the map and on a free cell.
fn read_location(problems: &mut Problems, n: usize, s: &str, entry: &str, map: &GridMap) -> Option<Cell> {
    let cells = map.width as u64 * map.height as u64;
    let Ok(location) = s.parse::<u64>() else {
        problems.at(n, 1, entry, format!("expected a location (row * width + col), found {s:?}"));
        return None;
    };
    let cell = location_cell(map, location).filter(|_| location < cells);
    let Some(cell) = cell else {
        problems.at(
            n,
            1,
            entry,
            format!(
                "location {location} is off the {} x {} map (locations 0 to {})",
                map.width,
                map.height,
                cells.saturating_sub(1)
            ),
        );
        return None;
    };
    if !map.is_free(cell.0, cell.1) {
        problems.at(n, 1, entry, format!("location {location} (row {}, col {}) is a blocked cell", cell.1, cell.0));
        return None;
    }
    Some(cell)
}

/// Each robot's goal from its first task: robot i takes the first errand of task i (the
/// kit hands out tasks in file order); where that cell is already an earlier robot's goal,
/// the robot takes the first errand of the next task no robot has taken whose cell is free of
/// goals, as a lifelong run would hand it the next task. Returns each goal with the task it
/// came from, or the robot that found no task.
pub fn first_task_goals(tasks: &[Vec<Cell>], robots: usize) -> Result<Vec<(Cell, usize)>, usize> {
    let mut taken = std::collections::BTreeSet::new();
    let mut next = robots;
    let mut goals = Vec::with_capacity(robots);
    for i in 0..robots {
        let own = tasks.get(i).and_then(|t| t.first()).filter(|c| !taken.contains(*c)).map(|&c| (c, i));
        let goal = own.or_else(|| {
            while next < tasks.len() {
                let k = next;
                next += 1;
                if let Some(&c) = tasks[k].first().filter(|c| !taken.contains(*c)) {
                    return Some((c, k));
                }
            }
            None
        });
        let Some((cell, task)) = goal else { return Err(i) };
        taken.insert(cell);
        goals.push((cell, task));
    }
    Ok(goals)
}
