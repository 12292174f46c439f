//! PIBT, Priority Inheritance with Backtracking (Okumura, Machida, Défago, Tamura, "Priority
//! inheritance with backtracking for iterative multi-agent path finding", AIJ 310, 2022):
//! plans every agent one step at a time, on 4-connected moves and waits, with no vertex or
//! swap conflict by construction.
//!
//! Each step, agents in decreasing priority pick the free neighbouring cell (or their own)
//! nearest their goal; an agent whose wanted cell is occupied *inherits* its priority to the
//! occupant, which must move away first, and when the occupant cannot, the asker *backtracks*
//! to its next candidate (the paper's Algorithm 1, `PIBT(a_i, a_j)`). Priorities follow the
//! one-shot variant of the reference implementation (`pibt2`): steps since the agent was last
//! at its goal, then its initial distance, then a random tie-breaker. Candidates are shuffled
//! before the stable sort by distance (ties prefer an unoccupied cell), so ties do not follow
//! the map's order; the tie-breakers and the shuffles come from one ChaCha8 stream of the seed,
//! and the same seed gives the same paths on every machine. The recursion of Algorithm 1 runs
//! on an explicit stack, so a long chain of agents giving way cannot overflow the thread's.
//!
//! Distances to each goal come from [`crate::mapf_grid::distance`]: searches that run only as
//! far as the queries need, shared by agents with the same goal, dense tables of `u16` per
//! free cell when they fit (1000 agents on the 340 × 164 warehouse map, 38,756 free cells,
//! take 78 MB) and sparse ones near the agents' routes when they do not. What planning will
//! hold is estimated before it starts ([`memory_estimate`]) and refused over the budget
//! (`max_memory_mb`), and what it holds is counted as it grows.
//!
//! PIBT alone is not complete for one-shot MAPF: agents can keep giving way to each other and
//! never be at their goals all at once, typically around dead ends (two agents swapping the
//! ends of a corridor with one side pocket livelock for every seed; on `random-32-32-10` it
//! solves 8 of 10 random instances of 100 agents, on the warehouse map all we tried). Planning therefore stops after a step limit, by default
//! [`default_step_limit`] (4 × the longest start-goal distance, plus width + height), and says
//! how many agents were still away; a user raises the limit, tries another seed, or hands the
//! instance to a complete solver such as LaCAM (which uses PIBT inside a complete search).

use crate::mapf_grid::distance::{Distances, Layout};
use crate::mapf_grid::graph::{self, Graph, NONE};
use crate::mapf_grid::physical::{self, PhysicalRule};
use coati_model::control::Control;
use coati_model::mapf::{Cell, GridMap, MapfError};
use rand::{Rng, RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::VecDeque;

/// PIBT's settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PibtOptions {
    /// Seeds the tie-breaking priorities and candidate shuffles.
    pub seed: u64,
    /// Most steps to plan; `None`: [`default_step_limit`].
    pub max_steps: Option<usize>,
    /// The memory planning may hold, MB (10^6 bytes). It never changes the plan: planning
    /// is refused, or stops, when it would pass it.
    pub max_memory_mb: u64,
    /// The physical rule's spacing, cells (2r + d_safe over the cell size): `Some` forbids
    /// the pairs of moves [`PhysicalRule`] derives for it.
    pub physical: Option<f64>,
}

impl Default for PibtOptions {
    fn default() -> Self {
        PibtOptions { seed: 0, max_steps: None, max_memory_mb: 4096, physical: None }
    }
}

/// The default step limit: 4 × the makespan's lower bound (the longest distance from an
/// agent's start to its goal) plus the map's width and height, room for the detours and waits
/// of a congested instance; PIBT's makespans on the benchmark maps stay well within it.
pub fn default_step_limit(lower_bound: usize, map: &GridMap) -> usize {
    4 * lower_bound + map.width as usize + map.height as usize
}

/// One call of Algorithm 1's `PIBT(a_i, ·)`: the agent, its sorted candidates and the next one
/// to try.
#[derive(Clone, Copy)]
struct Frame {
    agent: u32,
    cand: [u32; 5],
    len: u8,
    next: u8,
}

/// One step of PIBT for every agent: the state Algorithm 1 reads and writes. LaCAM's
/// configuration generator is the same step with some agents' moves fixed beforehand.
pub(crate) struct Pibt<'a> {
    pub g: &'a Graph,
    pub dist: Distances,
    pub now: Vec<u32>,
    pub next: Vec<u32>,
    pub occ_now: Vec<u32>,
    pub occ_next: Vec<u32>,
    pub rng: ChaCha8Rng,
    stack: Vec<Frame>,
    pub rule: Option<&'a PhysicalRule>,
}

impl<'a> Pibt<'a> {
    /// The state with the agents at `now` and no move planned.
    pub fn new(g: &'a Graph, dist: Distances, now: Vec<u32>, rng: ChaCha8Rng, rule: Option<&'a PhysicalRule>) -> Self {
        let mut occ_now = vec![NONE; g.free()];
        for (i, &v) in now.iter().enumerate() {
            occ_now[v as usize] = i as u32;
        }
        let n = now.len();
        Pibt {
            g,
            dist,
            now,
            next: vec![NONE; n],
            occ_now,
            occ_next: vec![NONE; g.free()],
            rng,
            stack: Vec::new(),
            rule,
        }
    }

    /// Whether agent `i` moving to `u` would close a rotation under the physical rule
    /// (always `false` without one, or when the rule forbids no handover): following the
    /// planned moves from `u` (its occupant's next cell, that cell's occupant's next, ...)
    /// leads back to `i`'s own cell. A rotation is the one thing the rule's timing
    /// ([`crate::mapf_grid::physical::retime`]) cannot fix; every other handover it forbids
    /// waits a step there instead, so the planners keep their moves.
    #[inline]
    pub fn closes_rotation(&self, i: usize, u: u32) -> bool {
        if !self.rule.is_some_and(PhysicalRule::forbids_rotations) {
            return false;
        }
        physical::closes_rotation(self.now[i], u, self.now.len(), |w| {
            let k = self.occ_now[w as usize];
            (k != NONE && self.next[k as usize] != NONE).then(|| self.next[k as usize])
        })
    }

    /// Agent `i`'s candidates: its neighbours and its own cell, shuffled, then sorted by
    /// distance to its goal, unoccupied cells first among equals.
    fn frame(&mut self, i: u32) -> Result<Frame, MapfError> {
        let v = self.now[i as usize];
        let mut cand = [NONE; 5];
        let mut len = 0;
        for &w in self.g.adj[v as usize].iter().filter(|&&w| w != NONE).chain([v].iter()) {
            cand[len] = w;
            len += 1;
        }
        for k in (1..len).rev() {
            let j = (self.rng.next_u32() as usize) % (k + 1);
            cand.swap(k, j);
        }
        let mut key = [(0u32, false); 5];
        for k in 0..len {
            key[k] = (self.dist.get(self.g, i, cand[k])?, self.occ_now[cand[k] as usize] != NONE);
        }
        // Insertion sort: stable, so the shuffle decides between equal keys.
        for k in 1..len {
            let mut j = k;
            while j > 0 && key[j - 1] > key[j] {
                key.swap(j - 1, j);
                cand.swap(j - 1, j);
                j -= 1;
            }
        }
        Ok(Frame { agent: i, cand, len: len as u8, next: 0 })
    }

    /// Algorithm 1 from `root`, with the recursion on `self.stack`: whether `root` got a
    /// cell other than by the fallback of staying.
    pub fn plan(&mut self, root: u32) -> Result<bool, MapfError> {
        let f = self.frame(root)?;
        self.stack.push(f);
        // What the call just finished returned to its caller.
        let mut returned: Option<bool> = None;
        while let Some(mut f) = self.stack.pop() {
            let i = f.agent as usize;
            if returned.take() == Some(true) {
                // The occupant moved away: `i` keeps the cell it reserved.
                returned = Some(true);
                continue;
            }
            let mut outcome = None;
            while f.next < f.len {
                let u = f.cand[f.next as usize];
                f.next += 1;
                if self.occ_next[u as usize] != NONE {
                    continue; // a vertex conflict
                }
                let k = self.occ_now[u as usize];
                if k != NONE && self.next[k as usize] == self.now[i] {
                    continue; // a swap conflict
                }
                if self.closes_rotation(i, u) {
                    continue; // disks would meet although MAPF allows it
                }
                self.occ_next[u as usize] = i as u32;
                self.next[i] = u;
                if k != NONE && k as usize != i && self.next[k as usize] == NONE {
                    // Priority inheritance: the occupant plans first, and `i` resumes after.
                    self.stack.push(f);
                    let child = self.frame(k)?;
                    self.stack.push(child);
                    outcome = Some(None);
                    break;
                }
                outcome = Some(Some(true));
                break;
            }
            match outcome {
                Some(None) => {}
                Some(Some(ok)) => returned = Some(ok),
                None => {
                    // No candidate: stay, and tell the caller to try its next one.
                    let v = self.now[i];
                    self.occ_next[v as usize] = i as u32;
                    self.next[i] = v;
                    returned = Some(false);
                }
            }
        }
        Ok(returned == Some(true))
    }
}

/// Plans `starts` to `goals` (one per agent, cells of `map`). The paths all have the same
/// length, one cell per step from step 0 until the step at which every agent is at its goal.
///
/// One function: the loop over time steps holds the agents' order, the occupancy and the
/// distance tables borrowed at once, and is the planner's hot path; its parts are
/// commented where they start.
pub fn plan(
    map: &GridMap,
    starts: &[Cell],
    goals: &[Cell],
    opts: &PibtOptions,
    control: &Control,
) -> Result<Vec<Vec<Cell>>, MapfError> {
    let n = starts.len();
    let g = Graph::new(map);
    let (start, goal) = graph::endpoints(map, &g, starts, goals)?;
    let limit_bytes = opts.max_memory_mb.saturating_mul(1_000_000);
    let estimate = memory_estimate(map, &g, &start, &goal, limit_bytes);
    if estimate.total() > limit_bytes {
        return Err(estimate.refusal(opts.max_memory_mb));
    }
    let mut rng = ChaCha8Rng::seed_from_u64(opts.seed);
    let mut dist = Distances::new(&g, &start, &goal, estimate.tables.storage, limit_bytes - estimate.fixed);
    let mut init_d = Vec::with_capacity(n);
    for agent in 0..n {
        // One search can cover a large map: check before each.
        control.check()?;
        let d = dist.get(&g, agent as u32, start[agent])?;
        if d == NONE {
            return Err(MapfError::Unreachable { agent, start: starts[agent], goal: goals[agent] });
        }
        init_d.push(d);
    }
    let lower_bound = init_d.iter().copied().max().unwrap_or(0) as usize;
    let limit = opts.max_steps.unwrap_or_else(|| default_step_limit(lower_bound, map));
    let tie: Vec<u64> = (0..n).map(|_| rng.random::<u64>()).collect();
    let rule = opts.physical.map(PhysicalRule::checked).transpose()?;
    let mut p = Pibt::new(&g, dist, start, rng, rule.as_ref());
    let mut elapsed = vec![0u32; n];
    let mut order: Vec<u32> = (0..n as u32).collect();
    let mut history: Vec<u32> = p.now.clone();
    let mut arrived = (0..n).filter(|&i| p.now[i] == goal[i]).count();
    let mut step = 0;
    while arrived < n {
        if step == limit {
            return Err(MapfError::StepLimit { limit, remaining: n - arrived, agents: n });
        }
        control.check()?;
        if step % 64 == 0 {
            control.report(|| format!("PIBT step {step}: {arrived} of {n} agents at their goals"));
        }
        let key = |i: u32| (elapsed[i as usize], init_d[i as usize], tie[i as usize]);
        order.sort_unstable_by(|&a, &b| key(b).cmp(&key(a)).then(a.cmp(&b)));
        for &i in &order {
            if p.next[i as usize] == NONE {
                p.plan(i)?;
            }
        }
        arrived = 0;
        for i in 0..n {
            p.occ_now[p.now[i] as usize] = NONE;
        }
        for i in 0..n {
            let v = p.next[i];
            p.now[i] = v;
            p.occ_now[v as usize] = i as u32;
            p.occ_next[v as usize] = NONE;
            p.next[i] = NONE;
            if v == goal[i] {
                elapsed[i] = 0;
                arrived += 1;
            } else {
                elapsed[i] += 1;
            }
        }
        history.extend_from_slice(&p.now);
        step += 1;
        // The history, and the paths it becomes, grow with the steps: counted with the tables.
        let paths = (history.len() as u64 * PATH_BYTES_PER_AGENT_STEP).max(estimate.paths);
        let held = estimate.fixed - estimate.paths + paths + p.dist.bytes();
        if held > limit_bytes {
            return Err(MapfError::Memory {
                what: format!("{n} agents' paths of {step} steps and the distance tables"),
                needed_mb: held.div_ceil(1_000_000),
                limit_mb: opts.max_memory_mb,
            });
        }
    }
    let mut paths: Vec<Vec<Cell>> = (0..n).map(|_| Vec::with_capacity(step + 1)).collect();
    for config in history.chunks_exact(n.max(1)) {
        for (path, &v) in paths.iter_mut().zip(config) {
            path.push(g.cell[v as usize]);
        }
    }
    Ok(paths)
}

/// Bytes per agent and step of the history and of the paths made of it (a free number, then
/// a cell of two `u32`).
const PATH_BYTES_PER_AGENT_STEP: u64 = 4 + 8;

/// What PIBT will hold, bytes, estimated before it starts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MemoryEstimate {
    /// What does not depend on the search: the graph, the occupancy, the per-agent state,
    /// and the history and paths of a plan as long as the makespan's Manhattan bound.
    pub fixed: u64,
    /// The part of `fixed` that is the history and paths.
    pub paths: u64,
    /// The distance tables (see [`Distances::layout`]).
    pub tables: Layout,
    pub agents: usize,
}

impl MemoryEstimate {
    pub fn total(&self) -> u64 {
        self.fixed + self.tables.bytes
    }

    fn refusal(&self, limit_mb: u64) -> MapfError {
        MapfError::Memory {
            what: format!(
                "{} for {} agents and {} MB of map, state and paths, estimated before planning",
                self.tables.describe(),
                self.agents,
                self.fixed.div_ceil(1_000_000)
            ),
            needed_mb: self.total().div_ceil(1_000_000),
            limit_mb,
        }
    }
}

/// What PIBT on `map` for the agents from `start` to `goal` (free numbers) will hold, the
/// tables laid out within what `limit` bytes leave them.
pub(crate) fn memory_estimate(map: &GridMap, g: &Graph, start: &[u32], goal: &[u32], limit: u64) -> MemoryEstimate {
    let n = start.len() as u64;
    let bound = start.iter().zip(goal).map(|(&s, &t)| g.manhattan(s, t)).max().unwrap_or(0) as u64 + 1;
    let paths = n * bound * PATH_BYTES_PER_AGENT_STEP;
    let fixed = Graph::bytes(map.cells(), g.free()) + 2 * 4 * g.free() as u64 + n * 40 + paths;
    let tables = Distances::layout(g, start, goal, limit.saturating_sub(fixed));
    MemoryEstimate { fixed, paths, tables, agents: start.len() }
}

/// `agents` distinct starts and distinct goals drawn from the largest connected region of
/// free cells (the first in row-major order among equals), so that every goal is reachable:
/// the same seed gives the same instance.
pub fn random_instance(map: &GridMap, agents: usize, seed: u64) -> Result<(Vec<Cell>, Vec<Cell>), MapfError> {
    let g = Graph::new(map);
    let mut label = vec![NONE; g.cell.len()];
    let mut best: Vec<u32> = Vec::new();
    let mut queue = VecDeque::new();
    for root in 0..g.cell.len() as u32 {
        if label[root as usize] != NONE {
            continue;
        }
        let mut region = vec![root];
        label[root as usize] = root;
        queue.push_back(root);
        while let Some(u) = queue.pop_front() {
            for &w in g.adj[u as usize].iter().filter(|&&w| w != NONE) {
                if label[w as usize] == NONE {
                    label[w as usize] = root;
                    region.push(w);
                    queue.push_back(w);
                }
            }
        }
        if region.len() > best.len() {
            best = region;
        }
    }
    if agents > best.len() {
        return Err(MapfError::TooManyAgents { agents, free: best.len() });
    }
    best.sort_unstable();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut draw = |cells: &mut Vec<u32>| -> Vec<Cell> {
        // A partial Fisher-Yates shuffle: the first `agents` cells of a random order.
        for k in 0..agents {
            let j = k + (rng.next_u64() % (cells.len() - k) as u64) as usize;
            cells.swap(k, j);
        }
        cells[..agents].iter().map(|&v| g.cell[v as usize]).collect()
    };
    let starts = draw(&mut best.clone());
    let goals = draw(&mut best);
    Ok((starts, goals))
}

#[cfg(test)]
mod tests;
