//! LaCAM: Lazy Constraints Addition search for MAPF (Okumura, AAAI 2023), with PIBT as its
//! configuration generator and the anytime refinement of LaCAM* (Okumura, IJCAI 2023).
//!
//! The high-level search runs depth first over *configurations* (one cell per agent). Each
//! high-level node keeps a low-level tree of *constraints* ("agent i moves to cell u"),
//! expanded lazily one agent at a time in the node's priority order; a successor
//! configuration is what PIBT makes of the node's configuration under one constraint set.
//! A configuration met before is not searched again: the edge is added to the graph of
//! known configurations and the costs are propagated (LaCAM*'s Dijkstra rewrite), so a
//! cheaper way to a known configuration, the goal included, improves the solution found.
//!
//! What it guarantees:
//! - **complete**: every constraint set of every reached configuration is eventually tried,
//!   so a solution is found when one exists, given the budget, and when the search runs out
//!   of nodes without one, none exists ([`MapfError::NoSolution`]).
//! - **anytime**: after the first solution it keeps searching, pruning nodes whose cost and
//!   admissible heuristic reach the solution's, until the budget of iterations; when it runs
//!   out of nodes first, the solution is optimal for the sum of loss (the steps at which an
//!   agent is not at its goal or leaves it; at most the sum of costs, equal when no agent
//!   leaves its goal once there).
//! - **deterministic**: the same instance, seed and iteration budget give the same paths. The
//!   clock never decides silently: a deadline that stops the search returns the best
//!   solution with the iterations done ([`Outcome::cut_short`]), and those iterations given
//!   as the budget make the same paths again.
//!
//! Random restarts (LaCAM*'s: a known configuration is re-inserted as the search's root with
//! probability 0.001) are drawn from the seed.

use crate::mapf_grid::distance::Distances;
use crate::mapf_grid::graph::{self, Graph, NONE};
use crate::mapf_grid::physical::PhysicalRule;
use crate::mapf_grid::refine::{self, RefineOptions};
use crate::pibt::Pibt;
use coati_model::control::{Control, Stop};
use coati_model::mapf::{Cell, GridMap, MapfError};
use rand::{Rng, RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::{HashMap, VecDeque};

/// LaCAM's settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LacamOptions {
    /// Seeds PIBT's shuffles, the low-level search's order and the restarts.
    pub seed: u64,
    /// High-level iterations to run; `None`: until a solution is found, then, when the
    /// refinement is off (`refine: Some(0)`), on until iterations × agents reaches
    /// [`DEFAULT_WORK`] or [`DEFAULT_MAX_ITERATIONS`] (or the search is exhausted).
    pub iterations: Option<usize>,
    /// The memory the search may hold, MB (10^6 bytes).
    pub max_memory_mb: u64,
    /// The physical rule's spacing, cells, as in [`crate::pibt::PibtOptions::physical`].
    pub physical: Option<f64>,
    /// Groups of agents the refinement plans again after the search
    /// ([`crate::mapf_grid::refine`]); `None`: its default budget, `Some(0)`: none.
    pub refine: Option<usize>,
}

impl Default for LacamOptions {
    fn default() -> Self {
        LacamOptions { seed: 0, iterations: None, max_memory_mb: 4096, physical: None, refine: None }
    }
}

/// The default budget of LaCAM*'s search after its first solution when the refinement is
/// off, agent moves generated: iterations × agents, at most
/// [`DEFAULT_MAX_ITERATIONS`] iterations (an iteration has a cost of its own whatever the
/// number of agents). About a second on one 2 GHz core.
pub const DEFAULT_WORK: usize = 2_000_000;
/// The most iterations the default budget runs.
pub const DEFAULT_MAX_ITERATIONS: usize = 10_000;

/// Why the search returned before its budget or its end.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CutShort {
    /// The deadline passed (a time limit).
    TimeLimit,
    /// The search's nodes reached the memory budget.
    Memory,
}

impl CutShort {
    pub fn name(self) -> &'static str {
        match self {
            CutShort::TimeLimit => "time_limit",
            CutShort::Memory => "max_memory",
        }
    }
}

/// A solution and how the search ended.
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    /// One path per agent, all of one length.
    pub paths: Vec<Vec<Cell>>,
    /// High-level iterations done: given as [`LacamOptions::iterations`], they make the
    /// same paths again.
    pub iterations: usize,
    /// The iteration at which the first solution was found.
    pub first_solution: usize,
    /// `Some` when the deadline or the memory budget stopped the search.
    pub cut_short: Option<CutShort>,
    /// Whether the search ran out of nodes: the solution is then optimal for the sum of loss.
    pub optimal: bool,
    /// The solution's sum of loss.
    pub sum_of_loss: u64,
    /// The sum over agents of their distances from start to goal.
    pub lower_bound: u64,
    /// High-level nodes (distinct configurations) made.
    pub nodes: usize,
    /// The search's solution's sum of costs, before the refinement.
    pub searched_cost: u64,
    /// What the refinement did; `None` when it did not run (given no groups, or a time
    /// limit or memory budget that stopped the search).
    pub refine: Option<RefineSummary>,
}

/// What the refinement after the search did.
#[derive(Clone, Debug, PartialEq)]
pub struct RefineSummary {
    /// Groups planned again: given as [`LacamOptions::refine`], they make the same paths.
    pub iterations: usize,
    /// Groups whose new paths cost less.
    pub improved: usize,
    /// Space-time A* expansions made.
    pub expansions: u64,
    /// `Some` when the deadline or the memory budget stopped it.
    pub cut_short: Option<CutShort>,
    /// Every agent's cost is its distance: the solution is optimal.
    pub optimal: bool,
}

/// A low-level node: the constraints (agent, cell) of the agents first in the order.
struct Low {
    who: Vec<u32>,
    at: Vec<u32>,
}

/// A high-level node: a configuration, how it was reached and what is left to try from it.
struct Node {
    config: Box<[u32]>,
    parent: u32,
    /// Known configurations one step from this one (either way), in the order found.
    neighbours: Vec<u32>,
    g: u64,
    h: u64,
    /// The agents in the order the low-level search constrains them (and PIBT plans them).
    order: Box<[u32]>,
    /// PIBT's priorities: steps away from the goal, plus a fraction that breaks ties.
    priority: Box<[f32]>,
    tree: VecDeque<Low>,
}

impl Node {
    fn f(&self) -> u64 {
        self.g + self.h
    }
}

/// Bytes a node of `n` agents holds besides its low-level tree.
fn node_bytes(n: usize) -> u64 {
    (n as u64) * (4 + 4 + 4) + 160
}

/// The probability of a restart at a known configuration (LaCAM*'s value).
const RESTART_RATE: f64 = 0.001;

struct Search<'a> {
    g: &'a Graph,
    goal: &'a [u32],
    nodes: Vec<Node>,
    /// Hash of a configuration → its nodes.
    explored: HashMap<u64, Vec<u32>>,
    open: VecDeque<u32>,
    goal_node: u32,
    bytes: u64,
    rng: ChaCha8Rng,
}

fn config_hash(c: &[u32]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &v in c {
        h = (h ^ u64::from(v)).wrapping_mul(0x0000_0100_0000_01b3).rotate_left(17);
    }
    h
}

impl Search<'_> {
    /// The sum-of-loss cost of a step from `a` to `b`: the agents not staying at their goal.
    fn edge_cost(&self, a: &[u32], b: &[u32]) -> u64 {
        a.iter().zip(b).zip(self.goal).filter(|&((x, y), t)| !(x == t && y == t)).count() as u64
    }

    fn find(&self, c: &[u32], hash: u64) -> Option<u32> {
        self.explored.get(&hash)?.iter().copied().find(|&id| *self.nodes[id as usize].config == *c)
    }

    fn add_neighbour(&mut self, a: u32, b: u32) {
        if !self.nodes[a as usize].neighbours.contains(&b) {
            self.nodes[a as usize].neighbours.push(b);
            self.bytes += 4;
        }
        if !self.nodes[b as usize].neighbours.contains(&a) {
            self.nodes[b as usize].neighbours.push(a);
            self.bytes += 4;
        }
    }

    fn goal_f(&self) -> Option<u64> {
        (self.goal_node != NONE).then(|| self.nodes[self.goal_node as usize].f())
    }

    /// LaCAM*'s rewrite: the edge `from`–`to` is known now; costs through it are propagated.
    fn rewrite(&mut self, from: u32, to: u32) {
        self.add_neighbour(from, to);
        let mut queue = VecDeque::from([from]);
        while let Some(a) = queue.pop_front() {
            for k in 0..self.nodes[a as usize].neighbours.len() {
                let b = self.nodes[a as usize].neighbours[k];
                let g = self.nodes[a as usize].g
                    + self.edge_cost(&self.nodes[a as usize].config, &self.nodes[b as usize].config);
                if g < self.nodes[b as usize].g {
                    let nb = &mut self.nodes[b as usize];
                    nb.g = g;
                    nb.parent = a;
                    let f = nb.f();
                    queue.push_back(b);
                    if self.goal_f().is_some_and(|gf| f < gf) {
                        self.open.push_front(b);
                    }
                }
            }
        }
    }

    /// A new node for `config`, reached from `parent` (`NONE`: the root).
    fn node(&mut self, p: &mut Pibt, config: Vec<u32>, parent: u32, hash: u64) -> Result<u32, MapfError> {
        let n = config.len();
        let mut h = 0u64;
        let mut away = vec![0u32; n];
        for (i, &v) in config.iter().enumerate() {
            let d = p.dist.get(self.g, i as u32, v)?;
            away[i] = d;
            h += u64::from(d);
        }
        let priority: Box<[f32]> = if parent == NONE {
            away.iter().map(|&d| d as f32 / n.max(1) as f32).collect()
        } else {
            let pp = &self.nodes[parent as usize].priority;
            (0..n).map(|i| if away[i] != 0 { pp[i] + 1.0 } else { pp[i] - pp[i].floor() }).collect()
        };
        let mut order: Vec<u32> = (0..n as u32).collect();
        // Highest priority first; the agent number breaks exact ties (a stable sort).
        order.sort_by(|&a, &b| priority[b as usize].total_cmp(&priority[a as usize]));
        let g = if parent == NONE {
            0
        } else {
            self.nodes[parent as usize].g + self.edge_cost(&self.nodes[parent as usize].config, &config)
        };
        let id = self.nodes.len() as u32;
        self.nodes.push(Node {
            config: config.into_boxed_slice(),
            parent,
            neighbours: Vec::new(),
            g,
            h,
            order: order.into_boxed_slice(),
            priority,
            tree: VecDeque::from([Low { who: Vec::new(), at: Vec::new() }]),
        });
        self.explored.entry(hash).or_default().push(id);
        self.bytes += node_bytes(n) + 16;
        if parent != NONE {
            self.add_neighbour(parent, id);
        }
        Ok(id)
    }
}

/// Plans `starts` to `goals` (one per agent, cells of `map`) with LaCAM. The paths all have
/// the same length, one cell per step until every agent is at its goal.
pub fn plan(
    map: &GridMap,
    starts: &[Cell],
    goals: &[Cell],
    opts: &LacamOptions,
    control: &Control,
) -> Result<Outcome, MapfError> {
    let n = starts.len();
    let g = Graph::new(map);
    let (start, goal) = graph::endpoints(map, &g, starts, goals)?;
    let limit_bytes = opts.max_memory_mb.saturating_mul(1_000_000);
    // Planning holds PIBT's state and the search's nodes besides the tables: the tables get
    // at most half the budget, the nodes what is left.
    let estimate = crate::pibt::memory_estimate(map, &g, &start, &goal, limit_bytes / 2);
    let fixed = estimate.fixed - estimate.paths;
    let needed = fixed + estimate.tables.bytes + 64 * node_bytes(n);
    if needed > limit_bytes || estimate.tables.bytes > limit_bytes / 2 {
        return Err(MapfError::Memory {
            what: format!(
                "{} for {n} agents, {} MB of map and state and 64 search nodes of {} kB, estimated before planning; the tables may take half the budget",
                estimate.tables.describe(),
                fixed.div_ceil(1_000_000),
                node_bytes(n).div_ceil(1000)
            ),
            needed_mb: needed.max(2 * estimate.tables.bytes).div_ceil(1_000_000),
            limit_mb: opts.max_memory_mb,
        });
    }
    let storage = estimate.tables.storage;
    let rule = opts.physical.map(PhysicalRule::checked).transpose()?;
    let dist = Distances::new(&g, &start, &goal, storage, limit_bytes.saturating_sub(fixed) / 2);
    let mut p = Pibt::new(&g, dist, start.clone(), ChaCha8Rng::seed_from_u64(opts.seed), rule.as_ref());
    let mut lower_bound = 0u64;
    for agent in 0..n {
        control.check()?;
        let d = p.dist.get(&g, agent as u32, start[agent])?;
        if d == NONE {
            return Err(MapfError::Unreachable { agent, start: starts[agent], goal: goals[agent] });
        }
        lower_bound += u64::from(d);
    }
    // A second stream for the low-level search and the restarts, so that PIBT's draws do
    // not depend on how many of them there were.
    let mut seeder = ChaCha8Rng::seed_from_u64(opts.seed ^ 0x1ac4_u64);
    let rng = ChaCha8Rng::seed_from_u64(seeder.random::<u64>());
    let mut s = Search {
        g: &g,
        goal: &goal,
        nodes: Vec::new(),
        explored: HashMap::new(),
        open: VecDeque::new(),
        goal_node: NONE,
        bytes: fixed + p.dist.bytes(),
        rng,
    };
    let root = s.node(&mut p, start.clone(), NONE, config_hash(&start))?;
    s.open.push_front(root);
    let budget = opts.iterations;
    // The default budget: with the refinement, which improves a solution much faster than
    // more search does, the first solution; without it, LaCAM*'s search on after it.
    let default_stop =
        if opts.refine == Some(0) { DEFAULT_WORK.div_ceil(n.max(1)).min(DEFAULT_MAX_ITERATIONS) } else { 0 };
    let mut iterations = 0usize;
    let mut first_solution = 0usize;
    let mut cut_short = None;
    let mut exhausted = false;
    let mut cand = Vec::with_capacity(5);
    loop {
        match budget {
            Some(k) if iterations >= k => break,
            None if s.goal_node != NONE && iterations >= default_stop.max(first_solution) => break,
            _ => {}
        }
        if let Err(stop) = control.check() {
            if stop == Stop::TimeLimit && s.goal_node != NONE {
                cut_short = Some(CutShort::TimeLimit);
                break;
            }
            return Err(MapfError::Stopped(stop));
        }
        let held = s.bytes + p.dist.bytes();
        if held > limit_bytes {
            if s.goal_node != NONE {
                cut_short = Some(CutShort::Memory);
                break;
            }
            return Err(MapfError::Memory {
                what: format!(
                    "{} search nodes of {n} agents without a solution yet, and the distance tables",
                    s.nodes.len()
                ),
                needed_mb: held.div_ceil(1_000_000),
                limit_mb: opts.max_memory_mb,
            });
        }
        let Some(&h) = s.open.front() else {
            exhausted = true;
            break;
        };
        iterations += 1;
        if iterations % 1024 == 0 {
            control.report(|| {
                format!(
                    "LaCAM iteration {iterations}: {} configurations, {}",
                    s.nodes.len(),
                    match s.goal_f() {
                        Some(f) => format!("best sum of loss {f}"),
                        None => "no solution yet".into(),
                    }
                )
            });
        }
        let hn = &s.nodes[h as usize];
        if hn.tree.is_empty() || s.goal_f().is_some_and(|gf| hn.f() >= gf) {
            s.open.pop_front();
            continue;
        }
        if s.goal_node == NONE && *hn.config == *goal {
            s.goal_node = h;
            first_solution = iterations;
            control.report(|| {
                format!("LaCAM: first solution at iteration {iterations}, sum of loss {}", s.nodes[h as usize].g)
            });
            continue;
        }
        let low = s.nodes[h as usize].tree.pop_front().expect("a non-empty tree");
        s.bytes = s.bytes.saturating_sub(8 * low.who.len() as u64 + 48);
        let depth = low.who.len();
        if depth < n {
            let i = s.nodes[h as usize].order[depth];
            let v = s.nodes[h as usize].config[i as usize];
            cand.clear();
            cand.extend(g.neighbours(v));
            cand.push(v);
            for k in (1..cand.len()).rev() {
                let j = (s.rng.next_u32() as usize) % (k + 1);
                cand.swap(k, j);
            }
            for &u in &cand {
                let mut who = Vec::with_capacity(depth + 1);
                who.extend_from_slice(&low.who);
                who.push(i);
                let mut at = Vec::with_capacity(depth + 1);
                at.extend_from_slice(&low.at);
                at.push(u);
                s.bytes += 8 * (depth as u64 + 1) + 48;
                s.nodes[h as usize].tree.push_back(Low { who, at });
            }
        }
        let Some(next) = generate(&mut p, &s.nodes[h as usize], &low)? else { continue };
        let hash = config_hash(&next);
        match s.find(&next, hash) {
            Some(known) => {
                s.rewrite(h, known);
                let insert = if s.rng.random::<f64>() >= RESTART_RATE { known } else { root };
                if s.goal_f().is_none_or(|gf| s.nodes[insert as usize].f() < gf) {
                    s.open.push_front(insert);
                }
            }
            None => {
                let id = s.node(&mut p, next, h, hash)?;
                if s.goal_f().is_none_or(|gf| s.nodes[id as usize].f() < gf) {
                    s.open.push_front(id);
                }
            }
        }
    }
    if s.goal_node == NONE {
        if exhausted {
            return Err(MapfError::NoSolution { agents: n, configurations: s.nodes.len() });
        }
        return Err(MapfError::NoSolutionWithin { iterations, agents: n, configurations: s.nodes.len() });
    }
    let mut chain = Vec::new();
    let mut at = s.goal_node;
    while at != NONE {
        chain.push(at);
        at = s.nodes[at as usize].parent;
    }
    chain.reverse();
    let mut paths: Vec<Vec<u32>> = (0..n).map(|_| Vec::with_capacity(chain.len())).collect();
    for &id in &chain {
        for (path, &v) in paths.iter_mut().zip(s.nodes[id as usize].config.iter()) {
            path.push(v);
        }
    }
    let sum_of_loss = s.nodes[s.goal_node as usize].g;
    let nodes = s.nodes.len();
    drop(s);
    let mut paths: Vec<Vec<u32>> = paths.iter().zip(&goal).map(|(p, &t)| refine::trimmed(p, t)).collect();
    let searched_cost: u64 = paths.iter().map(|p| refine::cost(p) as u64).sum();
    let mut summary = None;
    if cut_short.is_none() && opts.refine != Some(0) {
        let refine_opts = RefineOptions {
            seed: opts.seed,
            iterations: opts.refine,
            group: refine::DEFAULT_GROUP,
            rule: rule.as_ref(),
        };
        // The tables of who is where when: a few words per step of every path.
        let steps: u64 = paths.iter().map(|p| p.len() as u64).sum();
        let needed =
            fixed + p.dist.bytes() + steps * refine::BYTES_PER_STEP + g.free() as u64 * 32 + refine::SEARCH_BYTES;
        if needed > limit_bytes {
            summary = Some(RefineSummary {
                iterations: 0,
                improved: 0,
                expansions: 0,
                cut_short: Some(CutShort::Memory),
                optimal: false,
            });
        } else {
            let r = refine::refine(&g, &mut p.dist, &start, &goal, paths, &refine_opts, control)?;
            summary = Some(RefineSummary {
                iterations: r.iterations,
                improved: r.improved,
                expansions: r.expansions,
                cut_short: r.cut_short.then_some(CutShort::TimeLimit),
                optimal: r.optimal,
            });
            paths = r.paths;
        }
    }
    let makespan = paths.iter().map(|p| p.len()).max().unwrap_or(1);
    let paths = paths
        .iter()
        .map(|p| {
            let mut cells: Vec<Cell> = p.iter().map(|&v| g.cell[v as usize]).collect();
            cells.resize(makespan, cells[cells.len() - 1]);
            cells
        })
        .collect();
    Ok(Outcome {
        paths,
        iterations,
        first_solution,
        cut_short,
        optimal: exhausted,
        sum_of_loss,
        lower_bound,
        nodes,
        searched_cost,
        refine: summary,
    })
}

/// LaCAM's configuration generator: PIBT from `node`'s configuration with the moves of
/// `low` fixed. `None` when the constraints conflict or PIBT cannot place every agent
/// without a vertex or swap conflict (or a physical one, under the rule).
fn generate(p: &mut Pibt, node: &Node, low: &Low) -> Result<Option<Vec<u32>>, MapfError> {
    let n = node.config.len();
    // Clear what the previous generation left.
    for i in 0..n {
        let w = p.next[i];
        if w != NONE {
            p.occ_next[w as usize] = NONE;
            p.next[i] = NONE;
        }
        p.occ_now[p.now[i] as usize] = NONE;
    }
    for (i, &v) in node.config.iter().enumerate() {
        p.now[i] = v;
        p.occ_now[v as usize] = i as u32;
    }
    for (&i, &u) in low.who.iter().zip(&low.at) {
        if p.occ_next[u as usize] != NONE {
            return Ok(None); // two constraints on one cell
        }
        let k = p.occ_now[u as usize];
        if k != NONE && p.next[k as usize] == p.now[i as usize] {
            return Ok(None); // two constraints swap
        }
        p.occ_next[u as usize] = i;
        p.next[i as usize] = u;
    }
    for &i in node.order.iter() {
        if p.next[i as usize] == NONE && !p.plan(i)? {
            return Ok(None);
        }
    }
    // The whole configuration, checked: PIBT's fallback of staying can meet a fixed move.
    for i in 0..n {
        let u = p.next[i];
        if u == NONE || p.occ_next[u as usize] != i as u32 {
            return Ok(None);
        }
        let k = p.occ_now[u as usize];
        if k != NONE && k as usize != i && p.next[k as usize] == p.now[i] {
            return Ok(None);
        }
        if p.closes_rotation(i, u) {
            return Ok(None);
        }
    }
    Ok(Some(p.next.clone()))
}

#[cfg(test)]
mod tests;
