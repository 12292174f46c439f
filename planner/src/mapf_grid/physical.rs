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

use coati_model::mapf::Cell;
use coati_model::mapf::check::{Motion, classify, closest_approach};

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
        Some(PhysicalRule { spacing, forbidden })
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
}
