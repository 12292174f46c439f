//! The replay of a LoRR output: each robot's cell and facing at every tick, from its start
//! and its actions, under the kit's rules (the 2026 Start-Kit's action model):
//!
//! - a Forward, Clockwise or Counter-clockwise tick advances the robot's counter; when the
//!   counter reaches `agentMaxCounter` it restarts from 0 and the action takes effect (one
//!   cell forward along the facing, or a quarter turn), so `F 6` is two cells;
//! - the action that takes effect is the one under way: once a counter has started, a tick
//!   of another acting letter carries that action on (the kit's "only a wait can pause
//!   it"), so `F 1,R 2` is one cell forward, not a turn;
//! - a Wait (or a planner Timeout) leaves the counter as it is: it pauses the action;
//! - facings are 0 east (+col), 1 south (+row), 2 west, 3 north; Clockwise adds one.
//!
//! The cell changes at the tick the counter completes, as the kit's state does; while a
//! forward is under way with counter c, the kit puts the robot `c / agentMaxCounter` of a
//! cell along its facing ([`TickState::forward`]), and so does coati's timed plan
//! ([`super::timed_plan`]). A rotation moves nothing.
//!
//! What the file says twice and contradicts (segment snapshots against the replay, a start
//! facing written twice, segment ticks against the actions before them) is counted and
//! said once in [`Replay::notes`]; the replay follows the actions.

use super::output::LorrOutput;
use super::paths::{Action, PathForm};
use crate::input::{InputError, Problem};
use crate::mapf::{Cell, Problems};

/// The most robot-ticks a replay holds (16 bytes each): 10,000 robots for 10,000 ticks.
pub const MAX_STATES: u64 = 100_000_000;

/// A robot's state at a tick: its cell `(col, row)`, its facing, and how far a forward under
/// way has come.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub struct TickState {
    pub cell: Cell,
    /// 0 east (+col), 1 south (+row), 2 west, 3 north.
    pub orientation: u8,
    /// The counter of a forward under way (0 when none): the robot is `forward /
    /// agentMaxCounter` of a cell from `cell` along its facing, as the kit places it.
    pub forward: u32,
}

/// Every robot's state at every tick, `robots[i][t]` for t = 0 ..= ticks.
#[derive(Clone, Debug, PartialEq)]
pub struct Replay {
    pub ticks: usize,
    /// Ticks one action takes (the file's `agentMaxCounter`).
    pub agent_max_counter: u32,
    pub robots: Vec<Vec<TickState>>,
    /// What the file contradicts or leaves unusual, each said once with its count.
    pub notes: Vec<String>,
}

impl Replay {
    /// Each robot's cell at every tick: the grid paths of the run.
    pub fn cell_paths(&self) -> Vec<Vec<Cell>> {
        self.robots.iter().map(|r| r.iter().map(|s| s.cell).collect()).collect()
    }
}

/// Counts of what the file contradicts, for the notes.
#[derive(Default)]
struct Tally {
    doubled_starts: usize,
    first_snapshot: usize,
    later_snapshots: usize,
    later_segments: usize,
    snapshot_robots: usize,
    segment_ticks: usize,
    switches: usize,
    shorter: usize,
}

/// Replays `out` on a map of `width` x `height` cells. A robot driven off the map is a
/// problem naming robot, segment and character (`source` names the file); a robot driven
/// into a blocked cell is not (that is for the check and the physics to report).
pub fn replay(out: &LorrOutput, width: u32, height: u32, source: &str) -> Result<Replay, InputError> {
    let ticks = out.paths.iter().map(|p| p.ticks()).max().unwrap_or(0);
    let states = (ticks + 1).saturating_mul(out.paths.len() as u64);
    if states > MAX_STATES {
        let message = format!(
            "{} robots for {ticks} ticks are {states} robot-ticks to replay, more than coati holds ({MAX_STATES}); execute a shorter run",
            out.paths.len()
        );
        return Err(InputError::one(source, Problem::new(out.which.key(), message)));
    }
    let ticks = ticks as usize;
    let max = out.agent_max_counter;
    let mut tally = Tally::default();
    // Capped: a hostile file may drive every robot off the map.
    let mut problems = Problems::default();
    let mut robots = Vec::with_capacity(out.paths.len());
    for (i, (path, start)) in out.paths.iter().zip(&out.starts).enumerate() {
        tally.doubled_starts += start.written_twice as usize;
        let entry = format!("{}[{i}] (robot {i})", out.which.key());
        if start.row >= height as u64 || start.col >= width as u64 {
            let message = format!("row {}, col {} is off the {width} x {height} map", start.row, start.col);
            problems.push(None, format!("start[{i}] (robot {i})"), message);
            continue;
        }
        let mut state =
            TickState { cell: (start.col as u32, start.row as u32), orientation: start.orientation, forward: 0 };
        let mut counter = 0u32;
        let mut acting: Option<Action> = None;
        let mut states = Vec::with_capacity(ticks + 1);
        states.push(state);
        let mut snapshot_disagrees = false;
        let mut next_segment = 0;
        let mut failed = false;
        'runs: for run in &path.runs {
            // A segment's snapshot, checked where its first action begins.
            while next_segment <= run.segment as usize && next_segment < path.snapshots.len() {
                let s = path.snapshots[next_segment];
                let t = states.len() as u64 - 1;
                let here = (state.cell.1 as u64, state.cell.0 as u64, state.orientation as u64, counter as u64);
                let agrees = (s.row, s.col, s.orientation, s.counter) == here;
                if next_segment == 0 {
                    tally.first_snapshot += !agrees as usize;
                } else {
                    tally.later_segments += 1;
                    tally.later_snapshots += !agrees as usize;
                    snapshot_disagrees |= !agrees;
                }
                tally.segment_ticks += (s.tick != t) as usize;
                next_segment += 1;
            }
            for _ in 0..run.ticks {
                if run.action.acts() {
                    // The action under way, if any, is the one the tick carries on.
                    let action = match acting {
                        Some(a) if counter > 0 => {
                            tally.switches += (a != run.action) as usize;
                            a
                        }
                        _ => run.action,
                    };
                    acting = Some(action);
                    counter += 1;
                    state.forward = if action == Action::Forward { counter } else { 0 };
                    if counter == max {
                        counter = 0;
                        acting = None;
                        state.forward = 0;
                        match step(state, action, width, height) {
                            Some(next) => state = next,
                            None => {
                                let entry = format!("{entry}, segment {}", run.segment);
                                let entry = if path.form == PathForm::OneString {
                                    format!("{}[{i}] (robot {i})", out.which.key())
                                } else {
                                    entry
                                };
                                let message = format!(
                                    "character {}: this forward at tick {} drives the robot off the {width} x {height} map (from row {}, col {})",
                                    run.at,
                                    states.len() - 1,
                                    state.cell.1,
                                    state.cell.0
                                );
                                problems.push(None, entry, message);
                                failed = true;
                                break 'runs;
                            }
                        }
                    }
                }
                states.push(state);
            }
        }
        if failed {
            continue;
        }
        tally.snapshot_robots += snapshot_disagrees as usize;
        if states.len() < ticks + 1 {
            tally.shorter += 1;
            states.resize(ticks + 1, state);
        }
        robots.push(states);
    }
    problems.finish(source)?;
    let notes = notes(out, &tally, ticks);
    Ok(Replay { ticks, agent_max_counter: max, robots, notes })
}

/// The state after the action of a completing tick, or `None` off the map.
fn step(s: TickState, action: Action, width: u32, height: u32) -> Option<TickState> {
    let (x, y) = s.cell;
    Some(match action {
        Action::Clockwise => TickState { orientation: (s.orientation + 1) % 4, ..s },
        Action::CounterClockwise => TickState { orientation: (s.orientation + 3) % 4, ..s },
        Action::Forward => {
            let cell = match s.orientation {
                0 => (x.checked_add(1).filter(|&x| x < width)?, y),
                1 => (x, y.checked_add(1).filter(|&y| y < height)?),
                2 => (x.checked_sub(1)?, y),
                _ => (x, y.checked_sub(1)?),
            };
            TickState { cell, ..s }
        }
        Action::Wait | Action::Timeout => s,
    })
}

fn notes(out: &LorrOutput, t: &Tally, ticks: usize) -> Vec<String> {
    let robots = out.paths.len();
    let plural = |n: usize, one: &str, many: &str| if n == 1 { one.to_string() } else { many.to_string() };
    let mut notes = Vec::new();
    if t.doubled_starts > 0 {
        notes.push(format!(
            "{} of {robots} robots have their start facing written twice ([row, col, \"S\", \"W\"], the kit's writer falls through from south to west); the first facing is taken",
            t.doubled_starts
        ));
    }
    if t.first_snapshot > 0 {
        notes.push(format!(
            "{} of {robots} robots' first segment snapshot differs from their start; the replay begins at the start",
            t.first_snapshot
        ));
    }
    if t.later_snapshots > 0 {
        notes.push(format!(
            "{} of {} later segment snapshots ({} of {robots} robots) disagree with the replayed actions (this kit version writes each robot's first snapshot in every segment); the replay follows the actions",
            t.later_snapshots, t.later_segments, t.snapshot_robots
        ));
    }
    if t.segment_ticks > 0 {
        notes.push(format!(
            "{} segment{} at a tick other than the ticks of the actions before {}; the replay follows the actions",
            t.segment_ticks,
            plural(t.segment_ticks, " starts", "s start"),
            plural(t.segment_ticks, "it", "them")
        ));
    }
    if t.switches > 0 {
        notes.push(format!(
            "{} action{} while another is under way (its counter not yet complete); as in the kit, the action under way carries on to its end",
            t.switches,
            plural(t.switches, " begins", "s begin")
        ));
    }
    if t.shorter > 0 {
        notes.push(format!(
            "{} of {robots} robots' paths end before tick {ticks}; they hold their last state to the end",
            t.shorter
        ));
    }
    if let Some(m) = out.makespan
        && m != ticks as u64
    {
        notes.push(format!("the file's makespan is {m} ticks but its {} cover {ticks}", out.which.key()));
    }
    if let Some(n) = out.team_size
        && n != robots
    {
        notes.push(format!("the file's teamSize is {n} but it has {robots} paths"));
    }
    notes
}
