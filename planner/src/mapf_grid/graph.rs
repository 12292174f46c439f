//! The free cells of a grid map as a graph, and the checks every grid planner makes of an
//! instance's starts and goals before it plans.

use coati_model::mapf::{Cell, GridMap, MapfError};

/// A multiplicative hash of a cell number, or of a cell and a step in one `u64`: the keys
/// are small integers chosen by the map, not by an adversary, and the standard SipHash
/// would cost more than the search step.
#[derive(Default, Clone, Copy)]
pub struct CellHash(u64);

impl std::hash::Hasher for CellHash {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0.rotate_left(5) ^ u64::from(b)).wrapping_mul(0x517c_c1b7_2722_0a95);
        }
    }
    fn write_u32(&mut self, x: u32) {
        self.0 = (u64::from(x) ^ 0x9e37_79b9).wrapping_mul(0x9e37_79b9_7f4a_7c15);
    }
    fn write_u64(&mut self, x: u64) {
        self.0 = (x ^ (x >> 29)).wrapping_mul(0x9e37_79b9_7f4a_7c15);
    }
}

/// Hash maps and sets keyed by cells.
pub type CellHashing = std::hash::BuildHasherDefault<CellHash>;

/// "No cell": the free numbers are below it.
pub const NONE: u32 = u32::MAX;

/// The free cells of a map, numbered in row-major order, with their free 4-neighbours.
pub struct Graph {
    /// Map index → free number, or `NONE`.
    pub id: Vec<u32>,
    /// Free number → cell.
    pub cell: Vec<Cell>,
    /// Free number → neighbours (+x, -x, +y, -y), `NONE` where there is none.
    pub adj: Vec<[u32; 4]>,
    pub width: u32,
    pub height: u32,
}

impl Graph {
    pub fn new(map: &GridMap) -> Graph {
        let mut id = vec![NONE; map.cells()];
        let mut cell = Vec::new();
        for (i, b) in map.blocked.iter().enumerate() {
            if !b {
                id[i] = cell.len() as u32;
                cell.push(map.cell(i));
            }
        }
        let adj = cell
            .iter()
            .map(|&c| {
                let mut a = [NONE; 4];
                for (k, n) in map.neighbours(c).enumerate() {
                    a[k] = map.index(n).map_or(NONE, |i| id[i]);
                }
                a
            })
            .collect();
        Graph { id, cell, adj, width: map.width, height: map.height }
    }

    /// Bytes a graph of a map of `cells` cells, `free` of them free, holds.
    pub fn bytes(cells: usize, free: usize) -> u64 {
        (cells * 4 + free * (8 + 16)) as u64
    }

    pub fn free(&self) -> usize {
        self.cell.len()
    }

    /// The free neighbours of `v`.
    #[inline]
    pub fn neighbours(&self, v: u32) -> impl Iterator<Item = u32> + '_ {
        self.adj[v as usize].iter().copied().filter(|&w| w != NONE)
    }

    /// The free number of the cell at `(x, y)`, or `NONE` when it is off the map or blocked.
    #[inline]
    pub fn at(&self, x: i64, y: i64) -> u32 {
        if x < 0 || y < 0 || x >= i64::from(self.width) || y >= i64::from(self.height) {
            return NONE;
        }
        self.id[(y as usize) * self.width as usize + x as usize]
    }

    /// An upper bound of every finite distance between two free cells: twice the largest
    /// eccentricity, over the connected regions, of each region's first cell (by the
    /// triangle inequality through it). One breadth-first search per region.
    pub fn distance_bound(&self) -> u64 {
        let mut dist = vec![NONE; self.free()];
        let mut queue = std::collections::VecDeque::new();
        let mut bound = 0u64;
        for root in 0..self.free() as u32 {
            if dist[root as usize] != NONE {
                continue;
            }
            dist[root as usize] = 0;
            queue.push_back(root);
            let mut ecc = 0;
            while let Some(u) = queue.pop_front() {
                let d = dist[u as usize];
                ecc = d;
                for w in self.neighbours(u) {
                    if dist[w as usize] == NONE {
                        dist[w as usize] = d + 1;
                        queue.push_back(w);
                    }
                }
            }
            bound = bound.max(2 * u64::from(ecc));
        }
        bound
    }

    /// The Manhattan distance between two free cells: a lower bound of their distance.
    #[inline]
    pub fn manhattan(&self, a: u32, b: u32) -> u32 {
        let (p, q) = (self.cell[a as usize], self.cell[b as usize]);
        p.0.abs_diff(q.0) + p.1.abs_diff(q.1)
    }
}

/// The instance's starts and goals as free numbers, after the checks every grid planner
/// makes: as many goals as starts, each on the map, free, and no two agents sharing one.
pub fn endpoints(map: &GridMap, g: &Graph, starts: &[Cell], goals: &[Cell]) -> Result<(Vec<u32>, Vec<u32>), MapfError> {
    let n = starts.len();
    if goals.len() != n {
        return Err(MapfError::AgentCount { starts: n, goals: goals.len() });
    }
    if g.cell.len() >= NONE as usize {
        return Err(MapfError::MapTooLarge { free: g.cell.len() });
    }
    // The first agent at each cell, per kind (map-sized, dropped before planning).
    let mut first = [vec![NONE; map.cells()], vec![NONE; map.cells()]];
    let mut at = [Vec::with_capacity(n), Vec::with_capacity(n)];
    for agent in 0..n {
        for (k, (which, cell)) in [("start", starts[agent]), ("goal", goals[agent])].into_iter().enumerate() {
            let Some(index) = map.index(cell) else {
                return Err(MapfError::OutOfMap { agent, which, cell, width: map.width, height: map.height });
            };
            if map.blocked[index] {
                return Err(MapfError::Blocked { agent, which, cell });
            }
            if first[k][index] != NONE {
                return Err(MapfError::Shared { which, first: first[k][index] as usize, second: agent, cell });
            }
            first[k][index] = agent as u32;
            at[k].push(g.id[index]);
        }
    }
    let [start, goal] = at;
    Ok((start, goal))
}
