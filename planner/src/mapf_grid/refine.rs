//! Refinement of a MAPF solution by large neighbourhoods, in the manner of MAPF-LNS (Li, Chen,
//! Harabor, Stuckey, Koenig, "Anytime multi-agent path finding via large neighborhood
//! search", IJCAI 2021): a group of agents is taken out of the solution and planned again,
//! one after another in a random order, each by space-time A* around the paths of every
//! other agent. The group's new paths are kept when their sum of costs is no higher than
//! the old ones', so the solution's sum of costs never rises.
//!
//! The first group is every agent, in a random order: prioritized planning within the
//! solution's cost, which is often much cheaper where agents are sparse and fails (the
//! solution stays) where they are dense. After it, a group is chosen in one of three ways,
//! drawn by adaptive weights (a way's weight follows the improvements per agent it has
//! brought):
//! - **delayed**: the agent furthest behind its distance (cost − distance) that no recent
//!   group held, with the agents in the way of its shortest route: those on that route's
//!   cells at the steps it would pass them, then those that pass those cells at all;
//! - **crossing**: the agents that pass a random cell where three or more ways meet, and
//!   the cells around it, nearest first;
//! - **random**: agents drawn uniformly.
//!
//! Under a physical rule that forbids handovers (following round a corner), no rotation is
//! planned, which the rule's timing could not keep apart; and the groups after the first
//! plan no handover the rule forbids either. A group's old paths then cost their steps plus
//! one for each such handover they take part in (the wait the timing would add), so a group
//! that plans the waits itself is kept when it costs no more than that.
//!
//! What it guarantees: every path stays valid (no vertex or swap conflict with any other,
//! and under the rule no rotation); the sum of costs never rises (under the rule, the sum of
//! costs with a step for each forbidden handover, the wait the timing adds for it at least);
//! the same paths, seed and iterations give the same result. The deadline stops it between
//! groups or within one, whose old paths then stay; the groups done, given as the budget,
//! make the same paths again. An agent's cost is the step at which it reaches its goal for
//! good, as in [`coati_model::mapf`]. When every agent's cost is its distance (and, under the
//! rule, no forbidden handover is left), the solution is optimal and refinement stops.

use crate::mapf_grid::distance::Distances;
use crate::mapf_grid::graph::{CellHashing, Graph, NONE};
use crate::mapf_grid::physical::{PhysicalRule, closes_rotation};
use coati_model::control::{Control, Stop};
use coati_model::mapf::{Cell, MapfError};
use rand::{Rng, RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap, HashSet, VecDeque};

/// The refiner's settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RefineOptions<'a> {
    pub seed: u64,
    /// Groups to plan again; `None`: until [`DEFAULT_WORK`] A* expansions have been made, at
    /// most [`DEFAULT_MAX_ITERATIONS`] groups.
    pub iterations: Option<usize>,
    /// Agents per group.
    pub group: usize,
    /// The physical rule: when it forbids handovers, no rotation (a cycle of agents handing
    /// cells on in one step) is planned, which its timing could not keep apart, and the
    /// groups after the first plan none of the handovers it forbids.
    pub rule: Option<&'a PhysicalRule>,
}

/// The default budget, space-time A* expansions: about a second on one core.
pub const DEFAULT_WORK: u64 = 4_000_000;
/// The most groups the default budget plans.
pub const DEFAULT_MAX_ITERATIONS: usize = 20_000;
/// Agents per group by default (MAPF-LNS's value).
pub const DEFAULT_GROUP: usize = 8;
/// The most expansions one agent's search may make before the group is given up.
const SEARCH_LIMIT: usize = 200_000;
/// What the tables of who is where hold per step of a path, bytes, at most: a hashed entry
/// (key, agent and the table's slack) and a visit.
pub const BYTES_PER_STEP: u64 = 64;
/// What one agent's search may hold at most, bytes: its nodes (up to five children of each
/// expansion) and its closed set.
pub const SEARCH_BYTES: u64 = SEARCH_LIMIT as u64 * (5 * 16 + 16);
/// Groups after which an agent may be the delayed one again.
const TABU: usize = 16;

/// The refined paths and what the refinement did.
#[derive(Clone, Debug, PartialEq)]
pub struct Refined {
    /// One path per agent, from its start to the step it reaches its goal for good.
    pub paths: Vec<Vec<u32>>,
    /// Groups planned again: given as [`RefineOptions::iterations`], they make the same paths.
    pub iterations: usize,
    /// Groups whose new paths cost less.
    pub improved: usize,
    /// Space-time A* expansions made.
    pub expansions: u64,
    /// The deadline stopped it.
    pub cut_short: bool,
    /// Every agent's cost is its distance (and, under a rule whose handovers are kept out,
    /// no handover it forbids is left).
    pub optimal: bool,
}

/// An agent's cost in `path` (one cell per step, the last step at the goal for good): the
/// step it reaches its goal for good.
pub fn cost(path: &[u32]) -> usize {
    path.len().saturating_sub(1)
}

/// `path` cut after the step at which its agent reaches `goal` for good.
pub fn trimmed(path: &[u32], goal: u32) -> Vec<u32> {
    let end = path.iter().rposition(|&v| v != goal).map_or(1, |k| k + 2).min(path.len());
    path[..end].to_vec()
}

type Fast = CellHashing;

fn key(v: u32, t: u32) -> u64 {
    (u64::from(t) << 32) | u64::from(v)
}

/// Who is where when, for the agents in the solution.
struct Table {
    /// (cell, step) → agent, for the steps before each agent's last arrival.
    at: HashMap<u64, u32, Fast>,
    /// Cell → (agent, step): the agent rests there from that step on (its goal).
    rest: Vec<(u32, u32)>,
    /// Cell → (step, agent) of every visit in `at`.
    visits: Vec<Vec<(u32, u32)>>,
}

impl Table {
    fn new(free: usize) -> Table {
        Table { at: HashMap::default(), rest: vec![(NONE, 0); free], visits: vec![Vec::new(); free] }
    }

    #[inline]
    fn occupant(&self, v: u32, t: u32) -> u32 {
        let (a, from) = self.rest[v as usize];
        if a != NONE && t >= from {
            return a;
        }
        self.at.get(&key(v, t)).copied().unwrap_or(NONE)
    }

    fn insert(&mut self, agent: u32, path: &[u32]) {
        let last = path.len() - 1;
        for (t, &v) in path[..last].iter().enumerate() {
            self.at.insert(key(v, t as u32), agent);
            self.visits[v as usize].push((t as u32, agent));
        }
        self.rest[path[last] as usize] = (agent, last as u32);
    }

    fn remove(&mut self, agent: u32, path: &[u32]) {
        let last = path.len() - 1;
        for (t, &v) in path[..last].iter().enumerate() {
            self.at.remove(&key(v, t as u32));
            self.visits[v as usize].retain(|&(_, a)| a != agent);
        }
        self.rest[path[last] as usize] = (NONE, 0);
    }

    /// The first step at which an agent may rest on `v` for good: after every visit.
    fn free_from(&self, v: u32) -> u32 {
        self.visits[v as usize].iter().map(|&(t, _)| t + 1).max().unwrap_or(0)
    }
}

#[inline]
fn at(path: &[u32], t: u32) -> u32 {
    path[(t as usize).min(path.len() - 1)]
}

/// The handovers `rule` forbids that `agent`'s move from `v` to `w` at step `t` makes with
/// the agents in `table` (0, 1 or 2). The rule forbids only handovers (its tests): this one
/// entering `w` behind the agent leaving it, or another entering `v` behind this one.
fn handovers_at(
    table: &Table,
    paths: &[Vec<u32>],
    cells: &[Cell],
    rule: &PhysicalRule,
    agent: u32,
    (v, w): (u32, u32),
    t: u32,
) -> u64 {
    if v == w {
        return 0;
    }
    let c = |x: u32| cells[x as usize];
    let mut count = 0;
    let j = table.occupant(w, t);
    if j != NONE && j != agent {
        let next = at(&paths[j as usize], t + 1);
        count += u64::from(next != w && rule.forbids((c(v), c(w)), (c(w), c(next))));
    }
    let k = table.occupant(v, t + 1);
    if k != NONE && k != agent {
        let from = at(&paths[k as usize], t);
        count += u64::from(from != v && rule.forbids((c(v), c(w)), (c(from), c(v))));
    }
    count
}

/// Space-time A*'s buffers, kept from one search to the next.
#[derive(Default)]
struct Astar {
    /// (cell, step, parent, steps on other agents' goals).
    nodes: Vec<(u32, u32, u32, u32)>,
    /// (f, steps on other agents' goals, g, node) of a node: the cheapest first, then the
    /// one that has crossed fewer goals (each crossing may make that agent wait to rest).
    open: BinaryHeap<(Reverse<u32>, Reverse<u32>, u32, u32)>,
    closed: HashSet<u64, Fast>,
}

/// One agent's search and what it may use.
struct Query<'a> {
    agent: u32,
    start: u32,
    goal: u32,
    /// The highest cost the path may have.
    bound: u32,
    table: &'a Table,
    paths: &'a [Vec<u32>],
    /// Cell → the agent whose goal it is, or `NONE`.
    goal_of: &'a [u32],
    /// Forbid rotations.
    no_rotations: bool,
    /// The free cells' coordinates.
    cells: &'a [Cell],
    /// Forbid the handovers this rule forbids.
    handovers: Option<&'a PhysicalRule>,
}

impl Query<'_> {
    /// Whether moving from `v` at `t` to `w` at `t + 1` meets no agent of the table.
    fn allowed(&self, v: u32, w: u32, t: u32) -> bool {
        if self.table.occupant(w, t + 1) != NONE {
            return false;
        }
        if v == w {
            return true;
        }
        if let Some(rule) = self.handovers
            && handovers_at(self.table, self.paths, self.cells, rule, self.agent, (v, w), t) > 0
        {
            return false;
        }
        let j = self.table.occupant(w, t);
        if j == NONE {
            return true;
        }
        let next = at(&self.paths[j as usize], t + 1);
        if next == v {
            return false; // a swap
        }
        // Follow the handovers from `w`: a chain that comes back to `v` is a rotation.
        !(self.no_rotations
            && closes_rotation(v, w, self.paths.len(), |x| {
                let k = self.table.occupant(x, t);
                (k != NONE).then(|| at(&self.paths[k as usize], t + 1))
            }))
    }
}

impl Astar {
    /// The cheapest path of `q.agent` within `q.bound`, or `None`; the expansions made.
    fn search(&mut self, g: &Graph, dist: &mut Distances, q: &Query) -> Result<(Option<Vec<u32>>, u64), MapfError> {
        self.nodes.clear();
        self.open.clear();
        self.closed.clear();
        let rest_from = q.table.free_from(q.goal);
        let h = |dist: &mut Distances, v: u32, t: u32| -> Result<u32, MapfError> {
            let d = dist.get(g, q.agent, v)?;
            Ok(if d == NONE { NONE } else { (t + d).max(rest_from) })
        };
        let f0 = h(dist, q.start, 0)?;
        if f0 > q.bound {
            return Ok((None, 0));
        }
        self.nodes.push((q.start, 0, NONE, 0));
        self.open.push((Reverse(f0), Reverse(0), 0, 0));
        let mut expansions = 0u64;
        while let Some((_, _, _, id)) = self.open.pop() {
            let (v, t, _, crossed) = self.nodes[id as usize];
            if !self.closed.insert(key(v, t)) {
                continue;
            }
            if v == q.goal && t >= rest_from {
                let mut path = vec![0; t as usize + 1];
                let mut k = id;
                while k != NONE {
                    let (c, s, p, _) = self.nodes[k as usize];
                    path[s as usize] = c;
                    k = p;
                }
                return Ok((Some(path), expansions));
            }
            expansions += 1;
            if expansions as usize > SEARCH_LIMIT {
                return Ok((None, expansions));
            }
            let adj = g.adj[v as usize];
            for w in adj.into_iter().chain([v]) {
                if w == NONE || self.closed.contains(&key(w, t + 1)) || !q.allowed(v, w, t) {
                    continue;
                }
                let f = h(dist, w, t + 1)?;
                if f > q.bound {
                    continue;
                }
                let child = self.nodes.len() as u32;
                let owner = q.goal_of[w as usize];
                let crossed = crossed + u32::from(owner != NONE && owner != q.agent);
                self.nodes.push((w, t + 1, id, crossed));
                self.open.push((Reverse(f), Reverse(crossed), t + 1, child));
            }
        }
        Ok((None, expansions))
    }
}

/// How a group is chosen.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Way {
    /// Every agent, in a random order (prioritized planning): the first group.
    Everyone,
    Delayed,
    Crossing,
    Random,
}

const WAYS: [Way; 3] = [Way::Delayed, Way::Crossing, Way::Random];
/// How fast a way's weight follows its latest result.
const REACTION: f64 = 0.1;

struct Refiner<'a> {
    g: &'a Graph,
    start: &'a [u32],
    goal: &'a [u32],
    /// Each agent's distance from start to goal.
    lb: Vec<u32>,
    /// Cell → the agent whose goal it is, or `NONE`.
    goal_of: Vec<u32>,
    paths: Vec<Vec<u32>>,
    table: Table,
    astar: Astar,
    rng: ChaCha8Rng,
    /// Cells where three or more ways meet (every cell when there is none).
    crossings: Vec<u32>,
    /// The group from which each agent may be the delayed one again.
    eligible_from: Vec<usize>,
    weights: [f64; 3],
}

impl Refiner<'_> {
    fn delay(&self, a: usize) -> u32 {
        cost(&self.paths[a]) as u32 - self.lb[a]
    }

    /// Adds `a` to `group` unless it is there already or the group is full.
    fn take(group: &mut Vec<u32>, size: usize, a: u32) {
        if a != NONE && group.len() < size && !group.contains(&a) {
            group.push(a);
        }
    }

    fn delayed_group(&mut self, dist: &mut Distances, size: usize, iteration: usize) -> Result<Vec<u32>, MapfError> {
        let mut group = Vec::with_capacity(size);
        let n = self.paths.len();
        let pick = (0..n)
            .filter(|&a| self.delay(a) > 0 && iteration >= self.eligible_from[a])
            .max_by_key(|&a| (self.delay(a), Reverse(a)));
        let Some(a) = pick else { return Ok(group) };
        self.eligible_from[a] = iteration + TABU;
        group.push(a as u32);
        // Its shortest route, ties broken at random, and who is on it as it would pass.
        let mut route = vec![self.start[a]];
        let mut v = self.start[a];
        let mut d = dist.get(self.g, a as u32, v)?;
        while d > 0 {
            let mut next = Vec::with_capacity(4);
            for w in self.g.neighbours(v) {
                if dist.get(self.g, a as u32, w)? + 1 == d {
                    next.push(w);
                }
            }
            v = next[(self.rng.next_u32() as usize) % next.len()];
            d -= 1;
            route.push(v);
        }
        for (t, &c) in route.iter().enumerate() {
            Self::take(&mut group, size, self.table.occupant(c, t as u32));
            Self::take(&mut group, size, self.table.occupant(c, t as u32 + 1));
        }
        // Then those that pass the route's cells at any step, drawn at random.
        let mut passing: Vec<u32> = route
            .iter()
            .flat_map(|&c| self.table.visits[c as usize].iter().map(|&(_, b)| b).chain([self.table.rest[c as usize].0]))
            .filter(|&b| b != NONE && !group.contains(&b))
            .collect();
        passing.sort_unstable();
        passing.dedup();
        while group.len() < size && !passing.is_empty() {
            let k = (self.rng.next_u32() as usize) % passing.len();
            group.push(passing.swap_remove(k));
        }
        Ok(group)
    }

    fn crossing_group(&mut self, size: usize) -> Vec<u32> {
        let mut group = Vec::with_capacity(size);
        let centre = self.crossings[(self.rng.next_u32() as usize) % self.crossings.len()];
        let mut seen = HashSet::<u32, Fast>::default();
        let mut queue = VecDeque::from([centre]);
        seen.insert(centre);
        // A few cells out: far enough to gather a group where the agents are few.
        while let Some(c) = queue.pop_front() {
            let mut here: Vec<u32> = self.table.visits[c as usize].iter().map(|&(_, b)| b).collect();
            here.push(self.table.rest[c as usize].0);
            here.sort_unstable();
            here.dedup();
            for b in here {
                Self::take(&mut group, size, b);
            }
            if group.len() >= size || seen.len() > 64 {
                break;
            }
            for w in self.g.neighbours(c) {
                if seen.insert(w) {
                    queue.push_back(w);
                }
            }
        }
        group
    }

    fn random_group(&mut self, size: usize) -> Vec<u32> {
        let n = self.paths.len();
        let mut group = Vec::with_capacity(size);
        while group.len() < size.min(n) {
            Self::take(&mut group, size, (self.rng.next_u32() as usize % n) as u32);
        }
        group
    }

    /// Plans `group` again; keeps the new paths when they cost no more. The cost saved and
    /// the expansions made; `None` when the deadline passed while planning the group (the
    /// old paths are back).
    fn replan(
        &mut self,
        dist: &mut Distances,
        group: &mut [u32],
        no_rotations: bool,
        handovers: Option<&PhysicalRule>,
        control: &Control,
    ) -> Result<Option<(u64, u64)>, MapfError> {
        for k in (1..group.len()).rev() {
            let j = (self.rng.next_u32() as usize) % (k + 1);
            group.swap(k, j);
        }
        // Under a rule whose handovers are kept out, the old paths cost what their steps
        // cost plus a step for each handover the rule's timing will make wait (each pair
        // counted once: an agent is counted against those still in the table).
        let mut old_cost = 0u64;
        for &a in group.iter() {
            let path = &self.paths[a as usize];
            old_cost += cost(path) as u64;
            if let Some(rule) = handovers {
                old_cost += self.handovers(a, path, rule);
            }
            self.table.remove(a, path);
        }
        let old: Vec<Vec<u32>> = group.iter().map(|&a| std::mem::take(&mut self.paths[a as usize])).collect();
        let mut left: u64 = group.iter().map(|&a| u64::from(self.lb[a as usize])).sum();
        let mut spent = 0u64;
        let mut expansions = 0u64;
        let mut done = 0;
        let mut stopped = false;
        for &a in group.iter() {
            // A group of every agent can take a while: the deadline is read every 64 agents.
            if done % 64 == 63 {
                match control.check() {
                    Ok(()) => {}
                    Err(Stop::TimeLimit) => {
                        stopped = true;
                        break;
                    }
                    Err(stop) => return Err(MapfError::Stopped(stop)),
                }
            }
            left -= u64::from(self.lb[a as usize]);
            let bound = old_cost.saturating_sub(spent + left).min(u64::from(u32::MAX - 1)) as u32;
            let q = Query {
                agent: a,
                start: self.start[a as usize],
                goal: self.goal[a as usize],
                bound,
                table: &self.table,
                paths: &self.paths,
                goal_of: &self.goal_of,
                no_rotations,
                cells: &self.g.cell,
                handovers,
            };
            let (found, e) = self.astar.search(self.g, dist, &q)?;
            expansions += e;
            let Some(path) = found else { break };
            spent += cost(&path) as u64;
            self.table.insert(a, &path);
            self.paths[a as usize] = path;
            done += 1;
        }
        if done == group.len() {
            return Ok(Some((old_cost - spent, expansions)));
        }
        // Not all fit within the old cost: the old paths back.
        for &a in &group[..done] {
            let p = std::mem::take(&mut self.paths[a as usize]);
            self.table.remove(a, &p);
        }
        for (&a, p) in group.iter().zip(old) {
            self.table.insert(a, &p);
            self.paths[a as usize] = p;
        }
        Ok((!stopped).then_some((0, expansions)))
    }

    /// The handovers `rule` forbids between `agent`'s `path` and the agents in the table.
    fn handovers(&self, agent: u32, path: &[u32], rule: &PhysicalRule) -> u64 {
        let mut count = 0;
        for t in 0..path.len().saturating_sub(1) as u32 {
            count +=
                handovers_at(&self.table, &self.paths, &self.g.cell, rule, agent, (at(path, t), at(path, t + 1)), t);
        }
        count
    }

    fn choose_way(&mut self) -> Way {
        let total: f64 = self.weights.iter().sum();
        let mut x = self.rng.random::<f64>() * total;
        for (k, &w) in self.weights.iter().enumerate() {
            if x < w {
                return WAYS[k];
            }
            x -= w;
        }
        WAYS[WAYS.len() - 1]
    }
}

/// Refines `paths` (one per agent, each from its start to the step it reaches its goal for
/// good, valid together) of the agents from `start` to `goal` on `g`. The deadline of
/// `control` stops it with the paths of the groups done.
pub fn refine(
    g: &Graph,
    dist: &mut Distances,
    start: &[u32],
    goal: &[u32],
    paths: Vec<Vec<u32>>,
    opts: &RefineOptions,
    control: &Control,
) -> Result<Refined, MapfError> {
    let n = paths.len();
    let mut lb = Vec::with_capacity(n);
    for a in 0..n {
        lb.push(dist.get(g, a as u32, start[a])?);
    }
    let mut table = Table::new(g.free());
    for (a, p) in paths.iter().enumerate() {
        table.insert(a as u32, p);
    }
    let mut crossings: Vec<u32> = (0..g.free() as u32).filter(|&v| g.neighbours(v).count() >= 3).collect();
    if crossings.is_empty() {
        crossings = (0..g.free() as u32).collect();
    }
    let mut goal_of = vec![NONE; g.free()];
    for (a, &v) in goal.iter().enumerate() {
        goal_of[v as usize] = a as u32;
    }
    let mut r = Refiner {
        g,
        start,
        goal,
        lb,
        goal_of,
        paths,
        table,
        astar: Astar::default(),
        rng: ChaCha8Rng::seed_from_u64(opts.seed ^ 0x4c4e_5300),
        crossings,
        eligible_from: vec![0; n],
        weights: [1.0; 3],
    };
    let size = opts.group.clamp(1, n.max(1));
    let no_rotations = opts.rule.is_some_and(PhysicalRule::forbids_rotations);
    let mut out =
        Refined { paths: Vec::new(), iterations: 0, improved: 0, expansions: 0, cut_short: false, optimal: false };
    loop {
        // Every agent at its distance is optimal; under a rule whose handovers are kept out,
        // only once none is left for the timing to wait on.
        out.optimal = (0..n).all(|a| r.delay(a) == 0)
            && opts
                .rule
                .filter(|r| r.forbids_rotations())
                .is_none_or(|rule| (0..n as u32).all(|a| r.handovers(a, &r.paths[a as usize], rule) == 0));
        if out.optimal || n == 0 {
            break;
        }
        match opts.iterations {
            Some(k) if out.iterations >= k => break,
            None if out.expansions >= DEFAULT_WORK || out.iterations >= DEFAULT_MAX_ITERATIONS => break,
            _ => {}
        }
        match control.check() {
            Ok(()) => {}
            Err(Stop::TimeLimit) => {
                out.cut_short = true;
                break;
            }
            Err(stop) => return Err(MapfError::Stopped(stop)),
        }
        let way = if out.iterations == 0 { Way::Everyone } else { r.choose_way() };
        let mut group = match way {
            Way::Everyone => (0..n as u32).collect(),
            Way::Delayed => r.delayed_group(dist, size, out.iterations)?,
            Way::Crossing => r.crossing_group(size),
            Way::Random => r.random_group(size),
        };
        if group.len() < size.min(2) {
            // No delayed agent left outside the tabu: a random group instead.
            group = r.random_group(size);
        }
        // Every agent at once keeps out only rotations (with the rule's handovers too it
        // fails where agents wait long for their goals); the groups keep out its handovers.
        let handovers = opts.rule.filter(|r| r.forbids_rotations() && way != Way::Everyone);
        let Some((saved, expansions)) = r.replan(dist, &mut group, no_rotations, handovers, control)? else {
            out.cut_short = true;
            break;
        };
        out.iterations += 1;
        out.expansions += expansions;
        if saved > 0 {
            out.improved += 1;
        }
        if let Some(k) = WAYS.iter().position(|&w| w == way) {
            r.weights[k] = (1.0 - REACTION) * r.weights[k] + REACTION * (saved as f64 / group.len() as f64);
            r.weights[k] = r.weights[k].max(0.01);
        }
        if out.iterations % 256 == 0 {
            let soc: usize = r.paths.iter().map(|p| cost(p)).sum();
            control.report(|| format!("refinement group {}: sum of costs {soc}", out.iterations));
        }
    }
    out.paths = r.paths;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mapf_grid::distance::Storage;
    use coati_model::mapf::GridMap;

    fn open(w: u32, h: u32) -> GridMap {
        let rows = format!("{}\n", ".".repeat(w as usize)).repeat(h as usize);
        GridMap::parse(&format!("type octile\nheight {h}\nwidth {w}\nmap\n{rows}"), "open.map")
            .unwrap_or_else(|e| panic!("{e}"))
            .map
    }

    /// A corridor of 5 cells: one agent from its left end to the middle, one resting on its
    /// right end.
    fn corridor() -> (Graph, Vec<u32>, Vec<u32>) {
        (Graph::new(&open(5, 1)), vec![0, 4], vec![2, 4])
    }

    /// Two agents in a corridor, one made to wait needlessly: refinement takes the wait out
    /// and every path stays valid.
    #[test]
    fn a_needless_wait_is_taken_out() {
        let (g, start, goal) = corridor();
        let mut dist = Distances::new(&g, &start, &goal, Storage::Narrow, u64::MAX);
        let paths = vec![vec![0, 0, 0, 1, 2], vec![4]];
        let opts = RefineOptions { seed: 1, iterations: Some(10), group: 2, rule: None };
        let r = refine(&g, &mut dist, &start, &goal, paths, &opts, &Control::NONE).unwrap();
        assert_eq!(r.paths, vec![vec![0, 1, 2], vec![4]]);
        assert!(r.optimal);
        assert_eq!(r.improved, 1);
    }

    /// A deadline already passed stops it before the first group, with the paths as given.
    #[test]
    fn a_passed_deadline_keeps_the_paths() {
        let (g, start, goal) = corridor();
        let mut dist = Distances::new(&g, &start, &goal, Storage::Narrow, u64::MAX);
        let paths = vec![vec![0, 0, 0, 1, 2], vec![4]];
        let opts = RefineOptions { seed: 1, iterations: None, group: 2, rule: None };
        let control = Control::NONE.with_deadline(Some(std::time::Instant::now()));
        let r = refine(&g, &mut dist, &start, &goal, paths.clone(), &opts, &control).unwrap();
        assert_eq!((r.paths, r.iterations, r.cut_short), (paths, 0, true));
    }

    /// Four agents on a 3 x 2 map each one cell clockwise round the left 2 x 2 block: a
    /// rotation does it in one step each (cost 4). Given a plan where one of them goes round
    /// by the free cells (cost 6), the refinement finds the rotation, or, with rotations
    /// forbidden, a plan the physical rule can time (no rotation) that costs no more.
    #[test]
    fn forbidden_rotations_are_not_planned() {
        let map = open(3, 2);
        let g = Graph::new(&map);
        // Cells 0 1 2 / 3 4 5.
        let (start, goal) = (vec![0, 1, 4, 3], vec![1, 4, 3, 0]);
        let slow = vec![vec![0, 1], vec![1, 2, 5, 4], vec![4, 3], vec![3, 0]];
        let cells = |paths: &[Vec<u32>]| -> Vec<Vec<Cell>> {
            let len = paths.iter().map(Vec::len).max().unwrap_or(1);
            paths.iter().map(|p| (0..len).map(|t| g.cell[at(p, t as u32) as usize]).collect()).collect()
        };
        let rule = crate::mapf_grid::physical::PhysicalRule::new(0.9).unwrap();
        assert!(crate::mapf_grid::physical::retime(&cells(&slow), &rule).is_ok());
        let mut dist = Distances::new(&g, &start, &goal, Storage::Narrow, u64::MAX);
        let opts = RefineOptions { seed: 1, iterations: Some(50), group: 4, rule: None };
        let r = refine(&g, &mut dist, &start, &goal, slow.clone(), &opts, &Control::NONE).unwrap();
        assert_eq!(r.paths, vec![vec![0, 1], vec![1, 4], vec![4, 3], vec![3, 0]]);
        assert!(r.optimal);
        assert!(matches!(crate::mapf_grid::physical::retime(&cells(&r.paths), &rule), Err(MapfError::Rotation { .. })));
        let opts = RefineOptions { rule: Some(&rule), ..opts };
        let r = refine(&g, &mut dist, &start, &goal, slow.clone(), &opts, &Control::NONE).unwrap();
        let soc: usize = r.paths.iter().map(|p| cost(p)).sum();
        assert!(soc > 4 && soc <= 6, "{:?}", r.paths);
        assert!(crate::mapf_grid::physical::retime(&cells(&r.paths), &rule).is_ok(), "{:?}", r.paths);
    }

    /// A follower entering at a right angle the cell its leader leaves: the rule's timing
    /// would make it wait a step. Under the rule the refinement plans that wait itself, so
    /// the plan keeps no handover the rule forbids and its timing adds nothing; without the
    /// rule the plan stays as it is.
    #[test]
    fn under_the_rule_no_forbidden_handover_is_left_to_the_timing() {
        let g = Graph::new(&open(3, 2));
        // Cells 0 1 2 / 3 4 5: the leader from 1 down to 4, the follower from 0 along to 2.
        let (start, goal) = (vec![1, 0], vec![4, 2]);
        let given = vec![vec![1, 4], vec![0, 1, 2]];
        let rule = crate::mapf_grid::physical::PhysicalRule::new(0.9).unwrap();
        let cells = |paths: &[Vec<u32>]| -> Vec<Vec<Cell>> {
            let len = paths.iter().map(Vec::len).max().unwrap_or(1);
            paths.iter().map(|p| (0..len).map(|t| g.cell[at(p, t as u32) as usize]).collect()).collect()
        };
        let timed_cost = |paths: &[Vec<u32>]| {
            coati_model::mapf::sum_of_costs(&crate::mapf_grid::physical::retime(&cells(paths), &rule).unwrap())
        };
        assert_eq!(timed_cost(&given), 4, "the timing makes the follower wait");
        let mut dist = Distances::new(&g, &start, &goal, Storage::Narrow, u64::MAX);
        let opts = RefineOptions { seed: 1, iterations: Some(50), group: 2, rule: None };
        let r = refine(&g, &mut dist, &start, &goal, given.clone(), &opts, &Control::NONE).unwrap();
        assert_eq!(r.paths, given);
        let opts = RefineOptions { rule: Some(&rule), ..opts };
        let r = refine(&g, &mut dist, &start, &goal, given.clone(), &opts, &Control::NONE).unwrap();
        assert_eq!(r.paths, vec![vec![1, 4], vec![0, 0, 1, 2]]);
        assert_eq!(timed_cost(&r.paths), 4);
        assert_eq!(crate::mapf_grid::physical::retime(&cells(&r.paths), &rule).unwrap(), cells(&r.paths));
    }

    #[test]
    fn trimming_keeps_the_last_arrival() {
        assert_eq!(trimmed(&[0, 1, 2, 2, 2], 2), vec![0, 1, 2]);
        assert_eq!(trimmed(&[2, 1, 2, 2], 2), vec![2, 1, 2]);
        assert_eq!(trimmed(&[2, 2], 2), vec![2]);
    }
}
