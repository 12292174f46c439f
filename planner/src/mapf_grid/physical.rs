//! The physical rule of the grid planners: which pairs of simultaneous moves (each a wait or
//! a step to a 4-neighbour) bring two disks closer than the spacing they need, `2r + d_safe`,
//! although MAPF allows them.
//!
//! The rule is derived, not listed: for every offset of two agents within two cells of each
//! other and every pair of their moves, [`coati_model::mapf::check::closest_approach`] gives
//! the smallest centre distance over the step (both centres moving linearly from cell centre
//! to cell centre), and the pair is forbidden when that distance is below the spacing.
//! Vertex and swap conflicts are left to the planners' own checks. At a spacing of one cell
//! or less only following at a right angle (√2/2 cells halfway) is forbidden, from a spacing
//! above √2/2; pairs further than two cells apart in x or y stay at least a cell apart, and
//! a spacing above a cell is refused (robots waiting on neighbouring cells would already
//! break it).

//!
//! The rule forbids only handovers (one agent entering the cell another leaves, in the same
//! step), so it is kept by timing rather than by routing: [`retime`] executes a valid MAPF
//! plan's cell sequences as an Action Dependency Graph would, each agent's next move as early
//! as its own previous move and the cell's previous occupant allow, and a handover the rule
//! forbids a step after the occupant's move out has ended. What timing cannot fix is a
//! rotation (agents each entering the cell the next leaves, round a cycle: a closed loop turns,
//! so one of its handovers is at a right angle); the planners forbid those under the rule
//! ([`PhysicalRule::forbids_rotations`]).

use coati_model::mapf::check::{Motion, classify, closest_approach};
use coati_model::mapf::{Cell, MapfError};
use std::collections::{BTreeMap, VecDeque};

/// The moves: a wait, then +x, -x, +y, -y.
pub const MOVES: [(i64, i64); 5] = [(0, 0), (1, 0), (-1, 0), (0, 1), (0, -1)];

/// Offsets of the other agent considered, each way.
pub const REACH: i64 = 2;
const SIDE: usize = (2 * REACH + 1) as usize;

/// The forbidden pairs of moves for one spacing.
#[derive(Clone, Debug, PartialEq)]
pub struct PhysicalRule {
    /// Centre distance two agents must keep, cells.
    pub spacing: f64,
    /// [offset of b from a][move of a][move of b].
    forbidden: Vec<[[bool; 5]; 5]>,
    /// Whether any pair is forbidden.
    any: bool,
}

fn move_index(d: (i64, i64)) -> Option<usize> {
    MOVES.iter().position(|&m| m == d)
}

impl PhysicalRule {
    /// The rule for `spacing` cells (2r + d_safe over the cell size); `None` when it is
    /// above a cell, where no grid plan with agents on neighbouring cells keeps it.
    pub fn new(spacing: f64) -> Option<PhysicalRule> {
        if !(spacing.is_finite() && spacing <= 1.0) {
            return None;
        }
        let mut forbidden = vec![[[false; 5]; 5]; SIDE * SIDE];
        let base = (REACH as u32 + 1, REACH as u32 + 1);
        for ox in -REACH..=REACH {
            for oy in -REACH..=REACH {
                let b0 = ((base.0 as i64 + ox) as u32, (base.1 as i64 + oy) as u32);
                for (ia, ma) in MOVES.iter().enumerate() {
                    for (ib, mb) in MOVES.iter().enumerate() {
                        let a = (base, ((base.0 as i64 + ma.0) as u32, (base.1 as i64 + ma.1) as u32));
                        let b = (b0, ((b0.0 as i64 + mb.0) as u32, (b0.1 as i64 + mb.1) as u32));
                        let mapf_conflict = matches!(classify(a, b), Motion::Vertex | Motion::Swap);
                        forbidden[Self::slot(ox, oy)][ia][ib] = !mapf_conflict && closest_approach(a, b) < spacing;
                    }
                }
            }
        }
        let any = forbidden.iter().any(|o| o.iter().flatten().any(|&f| f));
        Some(PhysicalRule { spacing, forbidden, any })
    }

    /// [`Self::new`], or the error that names a spacing above a cell.
    pub fn checked(spacing: f64) -> Result<PhysicalRule, MapfError> {
        PhysicalRule::new(spacing).ok_or_else(|| MapfError::Spacing { spacing: format!("{spacing:.4}") })
    }

    fn slot(ox: i64, oy: i64) -> usize {
        ((ox + REACH) as usize) * SIDE + (oy + REACH) as usize
    }

    /// Whether `a` moving from `.0` to `.1` and `b` likewise in the same step come closer
    /// than the spacing (vertex and swap conflicts excepted, they are MAPF's own).
    #[inline]
    pub fn forbids(&self, a: (Cell, Cell), b: (Cell, Cell)) -> bool {
        let ox = i64::from(b.0.0) - i64::from(a.0.0);
        let oy = i64::from(b.0.1) - i64::from(a.0.1);
        if ox.abs() > REACH || oy.abs() > REACH {
            return false;
        }
        let d = |m: (Cell, Cell)| (i64::from(m.1.0) - i64::from(m.0.0), i64::from(m.1.1) - i64::from(m.0.1));
        match (move_index(d(a)), move_index(d(b))) {
            (Some(ia), Some(ib)) => self.forbidden[Self::slot(ox, oy)][ia][ib],
            _ => false,
        }
    }

    /// Whether any handover is forbidden (the spacing is above √2/2), so that a rotation
    /// could not be timed to keep the rule.
    #[inline]
    pub fn forbids_rotations(&self) -> bool {
        self.any
    }

    /// Every forbidden pair with `a` starting at the origin: (offset of b, move of a, move
    /// of b), for tests and documentation.
    pub fn pairs(&self) -> Vec<((i64, i64), (i64, i64), (i64, i64))> {
        let mut out = Vec::new();
        for ox in -REACH..=REACH {
            for oy in -REACH..=REACH {
                for (ia, ma) in MOVES.iter().enumerate() {
                    for (ib, mb) in MOVES.iter().enumerate() {
                        if self.forbidden[Self::slot(ox, oy)][ia][ib] {
                            out.push(((ox, oy), *ma, *mb));
                        }
                    }
                }
            }
        }
        out
    }
}

/// Whether an agent moving from `home` into `into` closes a rotation with the moves of one
/// step that `next_of` gives (the cell the occupant of a cell moves to, itself when it stays,
/// `None` when the cell is empty or its occupant's move is not known): following them from
/// `into` leads back to `home`. The chain is followed for at most `links` cells (the number
/// of agents).
pub fn closes_rotation(home: u32, into: u32, links: usize, next_of: impl Fn(u32) -> Option<u32>) -> bool {
    let mut w = into;
    for _ in 0..links {
        if w == home {
            return false;
        }
        match next_of(w) {
            None => return false,
            Some(n) if n == w => return false,
            Some(n) if n == home => return true,
            Some(n) => w = n,
        }
    }
    false
}

/// Each move of an agent's cell sequence: `(agent, index of the cell it leaves)`.
type MoveId = (usize, usize);

/// `paths` (a valid MAPF plan: one cell per step per agent) timed again so that no two
/// simultaneous moves break `rule`: each agent visits the same cells in the same order and
/// every cell's visitors come in the same order, the plan's waits are dropped, each move
/// starts as soon as the agent's previous move has ended and the cell's previous occupant
/// has started to leave it, or, where the rule forbids the two moves at once (following at
/// a right angle), once the occupant's move out has ended. Every path runs to the new
/// makespan. An error names the agents of a rotation, which no timing can keep apart. A
/// rule that forbids nothing (spacing up to √2/2) leaves the plan as it is.
///
/// The moves' earliest steps are the longest paths of the dependency graph, in topological
/// order (Kahn); the graph is acyclic unless the plan rotates agents in a step.
pub fn retime(paths: &[Vec<Cell>], rule: &PhysicalRule) -> Result<Vec<Vec<Cell>>, MapfError> {
    if !rule.forbids_rotations() {
        // Nothing to keep apart: the plan as it is.
        return Ok(paths.to_vec());
    }
    // Each agent's cells without its waits, and the step it entered each of them.
    let mut seqs: Vec<Vec<Cell>> = Vec::with_capacity(paths.len());
    let mut visits: BTreeMap<Cell, Vec<(usize, usize, usize)>> = BTreeMap::new();
    for (a, path) in paths.iter().enumerate() {
        let mut seq: Vec<Cell> = Vec::new();
        for (t, &c) in path.iter().enumerate() {
            if seq.last() != Some(&c) {
                visits.entry(c).or_default().push((t, a, seq.len()));
                seq.push(c);
            }
        }
        if seq.is_empty() {
            return Err(MapfError::EmptyPath { agent: a });
        }
        seqs.push(seq);
    }
    let offset: Vec<usize> = seqs
        .iter()
        .scan(0, |acc, s| {
            let o = *acc;
            *acc += s.len() - 1;
            Some(o)
        })
        .collect();
    let moves = offset.last().zip(seqs.last()).map_or(0, |(o, s)| o + s.len() - 1);
    let id = |(a, k): MoveId| offset[a] + k;
    // Edges: (from, to, steps after the start of `from` that `to` may start).
    let mut next: Vec<Vec<(usize, u32)>> = vec![Vec::new(); moves];
    let mut indegree = vec![0u32; moves];
    let mut edge = |from: usize, to: usize, lag: u32, next: &mut Vec<Vec<(usize, u32)>>| {
        next[from].push((to, lag));
        indegree[to] += 1;
    };
    for (a, seq) in seqs.iter().enumerate() {
        for k in 1..seq.len().saturating_sub(1) {
            edge(id((a, k - 1)), id((a, k)), 1, &mut next);
        }
    }
    for (&c, order) in visits.iter_mut() {
        order.sort_unstable();
        for pair in order.windows(2) {
            let ((t, i, ki), (_, j, kj)) = (pair[0], pair[1]);
            if ki + 1 >= seqs[i].len() || kj == 0 {
                // The earlier visitor never leaves, or the later one started there: the plan
                // has two agents in one cell.
                return Err(MapfError::Conflict { agents: (i, j), cell: c, step: t });
            }
            let (out, into) = ((c, seqs[i][ki + 1]), (seqs[j][kj - 1], c));
            edge(id((i, ki)), id((j, kj - 1)), u32::from(rule.forbids(out, into)), &mut next);
        }
    }
    // Earliest starts, in topological order.
    let mut start = vec![0u32; moves];
    let mut queue: VecDeque<usize> = (0..moves).filter(|&m| indegree[m] == 0).collect();
    let mut done = 0;
    while let Some(m) = queue.pop_front() {
        done += 1;
        for &(to, lag) in &next[m] {
            start[to] = start[to].max(start[m] + lag);
            indegree[to] -= 1;
            if indegree[to] == 0 {
                queue.push_back(to);
            }
        }
    }
    if done < moves {
        let mut agents: Vec<usize> =
            (0..seqs.len()).filter(|&a| (0..seqs[a].len() - 1).any(|k| indegree[id((a, k))] > 0)).collect();
        agents.truncate(8);
        return Err(MapfError::Rotation { agents });
    }
    // The paths: at each step, the cell of the last move ended by then.
    let ends: Vec<usize> = (0..seqs.len())
        .map(|a| if seqs[a].len() > 1 { start[id((a, seqs[a].len() - 2))] as usize + 1 } else { 0 })
        .collect();
    let makespan = ends.iter().copied().max().unwrap_or(0);
    Ok(seqs
        .iter()
        .enumerate()
        .map(|(a, seq)| {
            let mut path = Vec::with_capacity(makespan + 1);
            let mut k = 0;
            for t in 0..=makespan {
                while k + 1 < seq.len() && start[id((a, k))] as usize + 1 <= t {
                    k += 1;
                }
                path.push(seq[k]);
            }
            path
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The geometry gives the rule: nothing below √2/2, right-angle following (8 cases: 4
    /// directions of the leader, 2 turns) from just above it up to a cell, and every
    /// forbidden pair is a right-angle following by `classify`.
    #[test]
    fn the_rule_is_right_angle_following_up_to_a_cell() {
        let half = std::f64::consts::FRAC_1_SQRT_2;
        assert!(PhysicalRule::new(half).unwrap().pairs().is_empty(), "at √2/2 exactly, nothing is closer");
        for spacing in [half + 1e-9, 0.8, 0.9, 1.0] {
            let rule = PhysicalRule::new(spacing).unwrap();
            let pairs = rule.pairs();
            // a follows b (b leaves the cell a enters) or b follows a: 8 each way.
            assert_eq!(pairs.len(), 16, "spacing {spacing}: {pairs:?}");
            for (o, ma, mb) in pairs {
                let a = ((3, 3), ((3 + ma.0) as u32, (3 + ma.1) as u32));
                let b0 = ((3 + o.0) as u32, (3 + o.1) as u32);
                let b = (b0, ((b0.0 as i64 + mb.0) as u32, (b0.1 as i64 + mb.1) as u32));
                assert_eq!(classify(a, b), Motion::FollowTurn, "{a:?} {b:?}");
            }
        }
        assert_eq!(PhysicalRule::new(1.0 + 1e-9), None);
        // The leader at (1, 0) turns up while the follower enters its cell from the left.
        let rule = PhysicalRule::new(0.9).unwrap();
        assert!(rule.forbids(((0, 0), (1, 0)), ((1, 0), (1, 1))));
        assert!(!rule.forbids(((0, 0), (1, 0)), ((1, 0), (2, 0))), "following straight keeps a cell");
        assert!(!PhysicalRule::new(0.7).unwrap().forbids(((0, 0), (1, 0)), ((1, 0), (1, 1))));
    }

    /// A follower entering, at a right angle, the cell its leader leaves waits a step; a
    /// straight follower does not; the plan's own waits are dropped.
    #[test]
    fn retiming_delays_only_the_handovers_the_rule_forbids() {
        let rule = PhysicalRule::new(0.95).unwrap();
        // B leaves (1, 0) upwards while A enters it from the left: A goes a step later.
        let turn = vec![vec![(0, 0), (1, 0)], vec![(1, 0), (1, 1)]];
        assert_eq!(retime(&turn, &rule).unwrap(), [vec![(0, 0), (0, 0), (1, 0)], vec![(1, 0), (1, 1), (1, 1)]]);
        // Straight: both at once. A wait of the plan before the move is dropped.
        let straight = vec![vec![(0, 0), (0, 0), (1, 0)], vec![(1, 0), (1, 0), (2, 0)]];
        assert_eq!(retime(&straight, &rule).unwrap(), [vec![(0, 0), (1, 0)], vec![(1, 0), (2, 0)]]);
        // A chain: B follows A straight, at once; C enters B's cell at a right angle, a step
        // after B has left it.
        let chain = vec![vec![(2, 0), (3, 0)], vec![(1, 0), (2, 0)], vec![(1, 1), (1, 0)]];
        assert_eq!(
            retime(&chain, &rule).unwrap(),
            [vec![(2, 0), (3, 0), (3, 0)], vec![(1, 0), (2, 0), (2, 0)], vec![(1, 1), (1, 1), (1, 0)]]
        );
        // Below √2/2 nothing waits.
        assert_eq!(retime(&turn, &PhysicalRule::new(0.7).unwrap()).unwrap(), turn);
    }

    /// Four agents rotating round a 2 x 2 block cannot be timed apart; two in one cell are
    /// not a plan.
    #[test]
    fn a_rotation_or_a_conflict_is_refused_by_name() {
        let rule = PhysicalRule::new(0.95).unwrap();
        let spin = vec![vec![(0, 0), (1, 0)], vec![(1, 0), (1, 1)], vec![(1, 1), (0, 1)], vec![(0, 1), (0, 0)]];
        let e = retime(&spin, &rule).unwrap_err();
        assert_eq!(e, MapfError::Rotation { agents: vec![0, 1, 2, 3] });
        assert!(e.to_string().contains("rotate round a cycle"), "{e}");
        // Without the rule's concern (spacing below √2/2) a rotation is timed as it is.
        assert_eq!(retime(&spin, &PhysicalRule::new(0.5).unwrap()).unwrap(), spin);
        let clash = vec![vec![(0, 0), (1, 0)], vec![(2, 0), (1, 0)]];
        assert!(matches!(retime(&clash, &rule), Err(MapfError::Conflict { agents: (0, 1) | (1, 0), .. })));
    }
}
