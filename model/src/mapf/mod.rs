//! Multi-agent path finding (MAPF) on 4-connected grids: the benchmark files, the plans of
//! MAPF solvers, their validity check, and a fast planner of our own.
//!
//! Data comes in as text: [`GridMap::parse`] reads a MovingAI `.map`, [`parse_scen`] a
//! `.scen` file's agent rows ([`check_agents`] checks them against the map), and
//! [`solvers::parse`] the result files of LaCAM and EECBS into a [`SolverPlan`] (one cell per
//! time step per agent). [`check::check`] turns a plan into [`Finding`]s (vertex and swap
//! conflicts, jumps, blocked cells), and [`check::classify`] names the relative motion of two
//! agents in a step, so that a contact found later in physics can be traced to the MAPF
//! assumption behind it. [`pibt::plan`] computes plans itself (Priority Inheritance with
//! Backtracking), and [`solvers::to_lacam`] writes them for other tools. Everything here is a
//! pure function of text and plain data: no files, no printing. Parse problems are
//! [`InputError`]s naming line and column; planning failures are
//! [`MapfError`]s.
//!
//! Cells are `(x, y)` = (column, row from the top), as MovingAI, LaCAM and the `.scen` files
//! write them (EECBS writes `(row, column)`; its reader swaps them). Time steps are whole
//! numbers, one move or wait per step, and after its last step an agent stays at its last
//! cell: the MAPF conventions of Stern et al., SoCS 2019.

pub mod check;
pub mod import;
pub mod movingai;
pub mod plans;
pub mod scen;
pub mod solvers;

#[cfg(test)]
mod tests;

pub use check::{CheckReport, Finding, FindingKind, Motion};
pub use movingai::{GridMap, ParsedMap};
pub use scen::{ScenAgent, check_agents, parse_scen};
pub use solvers::{SolverFormat, SolverPlan};

use crate::control::Stop;
use crate::input::{InputError, Problem};

/// A grid cell, `(x, y)` = (column, row from the top).
pub type Cell = (u32, u32);

/// Why a MAPF planner produced no plan.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum MapfError {
    #[error("{starts} starts but {goals} goals; give every agent one start and one goal")]
    AgentCount { starts: usize, goals: usize },
    #[error("agent {agent}: its {which} ({}, {}) is outside the {width} x {height} map", cell.0, cell.1)]
    OutOfMap { agent: usize, which: &'static str, cell: Cell, width: u32, height: u32 },
    #[error("agent {agent}: its {which} ({}, {}) is a blocked cell; move it to a free cell", cell.0, cell.1)]
    Blocked { agent: usize, which: &'static str, cell: Cell },
    #[error(
        "agents {first} and {second} share the {which} ({}, {}); every agent needs a {which} of its own",
        cell.0,
        cell.1
    )]
    Shared { which: &'static str, first: usize, second: usize, cell: Cell },
    #[error(
        "agent {agent}: its goal ({}, {}) cannot be reached from its start ({}, {}) (they lie in different free regions of the map)",
        goal.0,
        goal.1,
        start.0,
        start.1
    )]
    Unreachable { agent: usize, start: Cell, goal: Cell },
    #[error(
        "PIBT reached its step limit of {limit} with {remaining} of {agents} agents not at their goals (PIBT is not complete: agents can keep giving way to each other); raise the step limit (pibt_steps), try another seed, or plan this instance with a complete solver such as LaCAM"
    )]
    StepLimit { limit: usize, remaining: usize, agents: usize },
    #[error("{agents} agents were asked for, but the largest free region of the map has {free} cells")]
    TooManyAgents { agents: usize, free: usize },
    #[error(
        "the map has {free} free cells; PIBT numbers them with 32 bits, so it plans on maps of fewer than 2^32 - 1"
    )]
    MapTooLarge { free: usize },
    /// A grid planner would pass its memory budget (`max_memory`): refused before it
    /// starts when the estimate is over, or stopped when what it holds grows past it.
    #[error(
        "planning needs about {needed_mb} MB ({what}), more than the memory budget of {limit_mb} MB; raise max_memory, or plan fewer agents"
    )]
    Memory { what: String, needed_mb: u64, limit_mb: u64 },
    /// The physical rule cannot be kept on a grid: robots on neighbouring cells are one cell
    /// apart, less than the spacing.
    #[error(
        "robots need {spacing} cells between centres (2 x radius + d_safe over the cell size), more than a cell: robots waiting on neighbouring cells would already be too close; lower the radius or d_safe"
    )]
    Spacing { spacing: String },
    /// A complete search (LaCAM) ran out of configurations: the instance has no solution.
    #[error(
        "no solution exists: LaCAM tried every configuration the {agents} agents can reach ({configurations}) and none has every agent at its goal"
    )]
    NoSolution { agents: usize, configurations: usize },
    /// LaCAM's iteration budget ended before a solution was found.
    #[error(
        "LaCAM found no solution within its budget of {iterations} iterations ({configurations} configurations of {agents} agents tried); raise lacam_iterations, or leave it unset to search until a solution is found"
    )]
    NoSolutionWithin { iterations: usize, agents: usize, configurations: usize },
    #[error("agent {agent} has an empty path; a path needs at least the agent's start cell")]
    EmptyPath { agent: usize },
    /// A plan given to be timed again has two agents in one cell.
    #[error("agents {} and {} are both in cell ({}, {}) from step {step}: the plan is not a valid MAPF plan", agents.0, agents.1, cell.0, cell.1)]
    Conflict { agents: (usize, usize), cell: Cell, step: usize },
    /// Agents that rotate (each entering the cell the next one leaves, round a cycle, in one
    /// step) cannot be timed to keep the physical rule: a closed loop turns somewhere.
    #[error(
        "agents {agents:?} (and maybe others) rotate round a cycle in one step; under the physical rule each would have to wait for the next, so no timing keeps them apart"
    )]
    Rotation { agents: Vec<usize> },
    #[error("planning stopped: {0}")]
    Stopped(#[from] Stop),
}

/// The cost of one agent's path in the usual MAPF convention: the step at which it arrives at
/// its last cell and stays there (0 for a path of one cell or none).
pub fn agent_cost(path: &[Cell]) -> usize {
    match path.last() {
        Some(goal) => path.iter().rposition(|c| c != goal).map_or(0, |t| t + 1),
        None => 0,
    }
}

/// Sum of costs: the sum of [`agent_cost`] over the agents. Trailing waits at the goal cost
/// nothing, so a plan padded to a common length has the sum of costs of the unpadded one.
pub fn sum_of_costs(paths: &[Vec<Cell>]) -> usize {
    paths.iter().map(|p| agent_cost(p)).sum()
}

/// Makespan: the largest [`agent_cost`], the step at which the last agent arrives for good.
/// (LaCAM's `makespan=` is its number of steps minus one; the two differ only when every
/// agent waits at its goal during the final steps.)
pub fn makespan(paths: &[Vec<Cell>]) -> usize {
    paths.iter().map(|p| agent_cost(p)).max().unwrap_or(0)
}

/// Most problems one input file reports; the rest are counted in one last line, so that a
/// hostile file cannot make the report as large as itself.
pub const MAX_PROBLEMS: usize = 20;

/// Problems of one file, capped at [`MAX_PROBLEMS`], in the order found.
#[derive(Debug, Default)]
pub(crate) struct Problems {
    list: Vec<Problem>,
    more: usize,
}

impl Problems {
    pub(crate) fn at(&mut self, line: usize, col: usize, entry: impl Into<String>, message: impl Into<String>) {
        self.push(Some((line, col)), entry.into(), message.into());
    }

    pub(crate) fn push(&mut self, position: Option<(usize, usize)>, entry: String, message: String) {
        if self.list.len() < MAX_PROBLEMS {
            self.list.push(Problem { position, entry, message });
        } else {
            self.more += 1;
        }
    }

    pub(crate) fn is_empty(&self) -> bool {
        self.list.is_empty()
    }

    /// `Ok` when nothing was found, else the error of `source` with every problem kept.
    pub(crate) fn finish(self, source: &str) -> Result<(), InputError> {
        if self.list.is_empty() { Ok(()) } else { Err(self.into_error(source)) }
    }

    /// The error of `source`, for a caller that has just recorded a problem.
    pub(crate) fn into_error(mut self, source: &str) -> InputError {
        if self.more > 0 {
            let n = self.more;
            self.list.push(Problem {
                position: None,
                entry: String::new(),
                message: format!("and {n} more problem{} not shown", if n == 1 { "" } else { "s" }),
            });
        }
        InputError { source: source.to_string(), problems: self.list }
    }
}

/// A character as messages show it: `'x'`, with escapes for controls (`'\t'`).
pub(crate) fn shown(c: char) -> String {
    format!("{c:?}")
}

/// The 1-based column of byte `offset` in `line`, counted in characters.
pub(crate) fn column(line: &str, offset: usize) -> usize {
    match line.get(..offset) {
        Some(before) => before.chars().count() + 1,
        None => offset + 1,
    }
}

/// The lines of `text` without their `\n` or `\r\n`, numbered from 1; a final newline does
/// not start another line.
pub(crate) fn lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    let body = text.strip_suffix('\n').unwrap_or(text);
    let empty = text.is_empty();
    body.split('\n')
        .filter(move |_| !empty)
        .map(|l| l.strip_suffix('\r').unwrap_or(l))
        .enumerate()
        .map(|(i, l)| (i + 1, l))
}
