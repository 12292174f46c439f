//! Distances from each agent's goal, exact, computed only as far as the planner asks, shared
//! by the agents with the same goal, and counted against a memory budget.
//!
//! Two storages, chosen by what fits, never by what the plan will be (both give the exact
//! distance, so the plan's bytes do not depend on the choice):
//!
//! - **dense**: one table per distinct goal with a slot per free cell, filled by a
//!   breadth-first search from the goal resumed until the asked cell is labelled. The slot
//!   is a `u16` when every distance of the map is below 65,535 (the "unseen" mark), which
//!   one search per connected region bounds ([`Graph::distance_bound`]), a `u32` otherwise:
//!   the 1912 x 1800 game map of LoRR's iron-harvest instance (2.2 million free cells) gets
//!   `u16`. Lookups are one load; the table costs
//!   free cells × 2 (or 4) bytes per goal whatever the agent asks.
//! - **sparse**: a reverse resumable A* (Silver, "Cooperative pathfinding", AIIDE 2005) from
//!   the goal towards the first agent's start, with the Manhattan distance as its
//!   (consistent) heuristic: a cell's distance is exact once the search closes it, and a
//!   query of a cell still open resumes the search until it is closed. Only the cells near
//!   the agents' routes are stored, in a hash map, so a map of millions of cells with
//!   thousands of agents costs megabytes per agent, not the map's size.
//!
//! Dense is used when every table fits in the tables' share of the budget, sparse when its
//! size, measured on a sample of agents, does; the tables' bytes are counted as they grow, and a search that would pass the budget stops planning with
//! [`MapfError::Memory`], which names the estimate.

use super::graph::{CellHashing, Graph, NONE};
use coati_model::mapf::MapfError;
use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap, VecDeque};

/// A stored distance: `UNSEEN` until the search labels the cell.
trait Slot: Copy + Eq {
    const UNSEEN: Self;
    const BYTES: u64;
    fn get(self) -> u32;
    fn of(x: u32) -> Self;
}

impl Slot for u16 {
    const UNSEEN: u16 = u16::MAX;
    const BYTES: u64 = 2;
    fn get(self) -> u32 {
        u32::from(self)
    }
    fn of(x: u32) -> u16 {
        // Distances are below the number of free cells, below u16::MAX for this slot.
        x as u16
    }
}

impl Slot for u32 {
    const UNSEEN: u32 = NONE;
    const BYTES: u64 = 4;
    fn get(self) -> u32 {
        self
    }
    fn of(x: u32) -> u32 {
        x
    }
}

/// A breadth-first search from one goal over a slot per free cell, resumed on demand.
struct Bfs<S> {
    d: Vec<S>,
    queue: VecDeque<u32>,
}

impl<S: Slot> Bfs<S> {
    fn new(goal: u32, free: usize) -> Self {
        let mut d = vec![S::UNSEEN; free];
        d[goal as usize] = S::of(0);
        Bfs { d, queue: VecDeque::from([goal]) }
    }

    /// Runs the search on until `v` is labelled; its distance, or `NONE` when it cannot
    /// reach the goal. Monomorphic per slot, so the loop does not branch on it.
    fn get(&mut self, adj: &[[u32; 4]], v: u32) -> u32 {
        let d = &mut self.d;
        while d[v as usize] == S::UNSEEN {
            let Some(u) = self.queue.pop_front() else { return NONE };
            let next = S::of(d[u as usize].get() + 1);
            for &w in &adj[u as usize] {
                if w != NONE && d[w as usize] == S::UNSEEN {
                    d[w as usize] = next;
                    self.queue.push_back(w);
                }
            }
        }
        d[v as usize].get()
    }

    fn bytes(&self) -> u64 {
        self.d.len() as u64 * S::BYTES + self.queue.capacity() as u64 * 4
    }
}

type CellMap = HashMap<u32, u32, CellHashing>;

/// The closed mark of a stored distance (`g << 1 | CLOSED`).
const CLOSED: u32 = 1;

/// A reverse resumable A* from one goal towards `target`.
struct Rra {
    target: u32,
    /// Cell → `g << 1`, `| CLOSED` once its distance is exact.
    g: CellMap,
    /// Open cells: (f, u32::MAX - g, cell), smallest f first, deeper first among equals.
    open: BinaryHeap<Reverse<(u32, u32, u32)>>,
}

impl Rra {
    fn new(g: &Graph, goal: u32, target: u32) -> Rra {
        let mut map = CellMap::default();
        map.insert(goal, 0);
        let open = BinaryHeap::from([Reverse((g.manhattan(goal, target), u32::MAX, goal))]);
        Rra { target, g: map, open }
    }

    fn get(&mut self, graph: &Graph, v: u32) -> u32 {
        if let Some(&x) = self.g.get(&v)
            && x & CLOSED != 0
        {
            return x >> 1;
        }
        while let Some(Reverse((_, deep, u))) = self.open.pop() {
            let gu = u32::MAX - deep;
            let entry = self.g.get_mut(&u).expect("an open cell has a distance");
            if *entry & CLOSED != 0 || *entry >> 1 != gu {
                continue; // closed already, or a better way to it was found since
            }
            *entry |= CLOSED;
            let gw = gu + 1;
            for w in graph.neighbours(u) {
                let e = self.g.entry(w).or_insert(u32::MAX);
                if *e != u32::MAX && (*e & CLOSED != 0 || *e >> 1 <= gw) {
                    continue;
                }
                *e = gw << 1;
                self.open.push(Reverse((gw + graph.manhattan(w, self.target), u32::MAX - gw, w)));
            }
            if u == v {
                return gu;
            }
        }
        NONE
    }

    /// The hash map's buckets (8 bytes of entry and 1 of control each, at most 7/8 full)
    /// and the heap's entries.
    fn bytes(&self) -> u64 {
        let buckets = (self.g.capacity() as u64 * 8).div_ceil(7).next_power_of_two();
        buckets * 9 + self.open.capacity() as u64 * 12
    }
}

enum Table {
    Narrow(Bfs<u16>),
    Wide(Bfs<u32>),
    Sparse(Rra),
}

impl Table {
    fn bytes(&self) -> u64 {
        match self {
            Table::Narrow(b) => b.bytes(),
            Table::Wide(b) => b.bytes(),
            Table::Sparse(r) => r.bytes(),
        }
    }
}

/// How the tables are stored.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Storage {
    /// A `u16` per free cell: every distance of the map is below 65,535.
    Narrow,
    /// A `u32` per free cell.
    Wide,
    Sparse,
}

impl Storage {
    pub fn name(self) -> &'static str {
        match self {
            Storage::Narrow => "dense u16",
            Storage::Wide => "dense u32",
            Storage::Sparse => "sparse",
        }
    }
}

/// The storage chosen for an instance, and what its tables are expected to hold.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Layout {
    pub storage: Storage,
    /// What the chosen tables are expected to hold, bytes.
    pub bytes: u64,
    /// What the dense tables hold, bytes.
    pub dense: u64,
    /// What sparse tables are expected to hold, measured on a sample of agents, when dense
    /// ones did not fit.
    pub sparse: Option<u64>,
}

impl Layout {
    /// The estimate in words, for a refusal.
    pub fn describe(&self) -> String {
        let mb = |b: u64| b.div_ceil(1_000_000);
        match self.sparse {
            None => format!("{} MB of {} distance tables", mb(self.dense), self.storage.name()),
            Some(sparse) => format!(
                "{} MB of dense distance tables, or about {} MB of sparse ones as measured on {} agents",
                mb(self.dense),
                mb(sparse),
                SPARSE_SAMPLE
            ),
        }
    }
}

/// The distinct goals a sparse estimate is measured on (evenly spread over the agents).
pub const SPARSE_SAMPLE: usize = 8;

/// How much a sparse table grows past its first search, to the agent's start, while the
/// agent moves off its shortest route (measured: 2.9 for 1000 agents on a 1912 x 1800 game
/// map).
pub const SPARSE_GROWTH: u64 = 3;

/// The distance tables of every agent, within a budget of bytes.
pub struct Distances {
    /// Agent → its goal's table.
    of_agent: Vec<u32>,
    tables: Vec<Table>,
    bytes: u64,
    limit: u64,
    storage: Storage,
}

impl Distances {
    /// The storage for `goals` (one per agent) on `g` within `limit` bytes: dense when every
    /// distinct goal's table fits, `u16` when the map's distances allow
    /// ([`Graph::distance_bound`]); sparse otherwise, its size measured by searching from
    /// [`SPARSE_SAMPLE`] goals to their agents' starts.
    pub fn layout(g: &Graph, starts: &[u32], goals: &[u32], limit: u64) -> Layout {
        let firsts = distinct(goals);
        let narrow = g.distance_bound() < u64::from(u16::MAX);
        let slot = if narrow { 2 } else { 4 };
        let dense = (firsts.len() as u64).saturating_mul(g.free() as u64 * slot);
        let storage = if narrow { Storage::Narrow } else { Storage::Wide };
        if dense <= limit {
            return Layout { storage, bytes: dense, dense, sparse: None };
        }
        let k = firsts.len().min(SPARSE_SAMPLE);
        let mut sampled = 0u64;
        for s in 0..k {
            let a = firsts[s * firsts.len() / k];
            let mut r = Rra::new(g, goals[a], starts[a]);
            r.get(g, starts[a]);
            sampled += r.bytes();
        }
        let sparse = (sampled / k.max(1) as u64).saturating_mul(firsts.len() as u64).saturating_mul(SPARSE_GROWTH);
        Layout { storage: Storage::Sparse, bytes: sparse, dense, sparse: Some(sparse) }
    }

    /// The tables, none searched yet but the dense ones allocated; `limit` bounds what
    /// they may grow to, bytes.
    pub fn new(g: &Graph, starts: &[u32], goals: &[u32], storage: Storage, limit: u64) -> Distances {
        let mut table_of_goal: HashMap<u32, u32> = HashMap::new();
        let mut tables = Vec::new();
        let mut of_agent = Vec::with_capacity(goals.len());
        for (agent, &goal) in goals.iter().enumerate() {
            let t = *table_of_goal.entry(goal).or_insert_with(|| {
                tables.push(match storage {
                    Storage::Narrow => Table::Narrow(Bfs::new(goal, g.free())),
                    Storage::Wide => Table::Wide(Bfs::new(goal, g.free())),
                    Storage::Sparse => Table::Sparse(Rra::new(g, goal, starts[agent])),
                });
                tables.len() as u32 - 1
            });
            of_agent.push(t);
        }
        let bytes = tables.iter().map(Table::bytes).sum();
        Distances { of_agent, tables, bytes, limit, storage }
    }

    /// The distance from `agent`'s goal to `v`, or `NONE` when `v` cannot reach it; an
    /// error when the search would pass the budget.
    #[inline]
    pub fn get(&mut self, g: &Graph, agent: u32, v: u32) -> Result<u32, MapfError> {
        let table = &mut self.tables[self.of_agent[agent as usize] as usize];
        match table {
            Table::Narrow(b) => Ok(b.get(&g.adj, v)),
            Table::Wide(b) => Ok(b.get(&g.adj, v)),
            Table::Sparse(r) => {
                if let Some(&x) = r.g.get(&v)
                    && x & CLOSED != 0
                {
                    return Ok(x >> 1);
                }
                let before = r.bytes();
                let d = r.get(g, v);
                self.bytes = self.bytes - before + r.bytes();
                if self.bytes > self.limit {
                    return Err(MapfError::Memory {
                        what: format!("the distance tables of {} goals grew past their share", self.tables.len()),
                        needed_mb: self.bytes.div_ceil(1_000_000),
                        limit_mb: self.limit / 1_000_000,
                    });
                }
                Ok(d)
            }
        }
    }

    /// What the tables hold now, bytes.
    pub fn bytes(&self) -> u64 {
        // The dense queues grow as the searches run; they are counted here, at the end.
        match self.storage {
            Storage::Narrow | Storage::Wide => self.tables.iter().map(Table::bytes).sum(),
            Storage::Sparse => self.bytes,
        }
    }

    pub fn storage_kind(&self) -> Storage {
        self.storage
    }
}

/// The first agent of each distinct goal, in agent order.
fn distinct(goals: &[u32]) -> Vec<usize> {
    let mut seen = std::collections::HashSet::new();
    (0..goals.len()).filter(|&a| seen.insert(goals[a])).collect()
}
