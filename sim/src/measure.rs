//! Clearances over a whole step, not only at its end: the closest approach between two
//! measurements is where margins break when robots pass each other fast.
//!
//! Within a physics step every body moves in a straight line at constant velocity (rapier
//! integrates positions from the velocities after the solver, and kinematic bodies are
//! interpolated between their targets), so the exact smallest distance within it is known
//! in closed form: two points moving linearly come closest where their relative motion does
//! (a point-to-segment distance), and a disk moving along a segment comes closest to a
//! static circle or rectangle at [`coati_model::Shape::segment_sdf`]; a wall's clearance
//! is smallest at an end of the segment.
//!
//! Which pairs are worth it comes from the broad phase: the nearest body of each kind at
//! the end of the step bounds the step's minimum from above, and only bodies whose boxes,
//! widened by that bound and by how far everything moved during the step, reach the robot's
//! swept box can come nearer. A clearance that stays above `d_safe` +
//! [`EXACT_BEYOND_D_SAFE`] all step cannot break a margin: such a step keeps the nearest
//! thing's clearance at its end (which the step's exact minimum can undercut by at most how
//! far the two moved), so far-apart bodies cost nothing. For each robot, kind and physics
//! step this gives the smallest clearance and what it is to; the margin episodes run on
//! them, and a step's record holds their minimum.

use crate::world::{Body, World};
use coati_model::geom::point_segment_distance;
use coati_model::trace::kind::{Kind, PerKind};
use coati_model::{Scenario, Vec2};
use rayon::prelude::*;

/// Where every robot and dynamic obstacle is at each boundary of the physics steps of one
/// step: index 0 is the step's start, `n` its end.
pub(crate) struct StepMotion {
    n: usize,
    robots: Vec<Vec2>,
    dynamics: Vec<Vec2>,
}

impl StepMotion {
    pub(crate) fn new(robots: usize, dynamics: usize, substeps: usize) -> StepMotion {
        StepMotion {
            n: substeps,
            robots: vec![Vec2::ZERO; robots * (substeps + 1)],
            dynamics: vec![Vec2::ZERO; dynamics * (substeps + 1)],
        }
    }

    pub(crate) fn set_robot(&mut self, i: usize, k: usize, p: Vec2) {
        self.robots[i * (self.n + 1) + k] = p;
    }

    pub(crate) fn set_dynamic(&mut self, d: usize, k: usize, p: Vec2) {
        self.dynamics[d * (self.n + 1) + k] = p;
    }

    pub(crate) fn robot(&self, i: usize) -> &[Vec2] {
        &self.robots[i * (self.n + 1)..(i + 1) * (self.n + 1)]
    }

    pub(crate) fn dynamic(&self, d: usize) -> &[Vec2] {
        &self.dynamics[d * (self.n + 1)..(d + 1) * (self.n + 1)]
    }
}

/// The smallest clearance of each robot of each kind within each physics step of a step,
/// and what it is to: a buffer kept across steps, robot by robot, kind by kind.
pub(crate) struct Minima {
    n: usize,
    values: Vec<f64>,
    others: Vec<Option<Body>>,
}

impl Minima {
    pub(crate) fn new(robots: usize, substeps: usize) -> Minima {
        let len = robots * Kind::ALL.len() * substeps;
        Minima { n: substeps, values: vec![f64::INFINITY; len], others: vec![None; len] }
    }

    fn slot(&self, i: usize, kind: Kind) -> std::ops::Range<usize> {
        let start = (i * Kind::ALL.len() + kind.index()) * self.n;
        start..start + self.n
    }

    /// Each robot's part of the buffers, in robot order, for the robots to be measured in
    /// parallel: each part is written by its robot's measurement alone.
    pub(crate) fn par_robots_mut(&mut self) -> impl IndexedParallelIterator<Item = RobotMinima<'_>> {
        let len = Kind::ALL.len() * self.n;
        let n = self.n;
        self.values.par_chunks_mut(len).zip(self.others.par_chunks_mut(len)).map(move |(values, others)| RobotMinima {
            n,
            values,
            others,
        })
    }

    /// The same parts, one after the other on the calling thread.
    pub(crate) fn robots_mut(&mut self) -> impl Iterator<Item = RobotMinima<'_>> {
        let len = Kind::ALL.len() * self.n;
        let n = self.n;
        self.values.chunks_mut(len).zip(self.others.chunks_mut(len)).map(move |(values, others)| RobotMinima {
            n,
            values,
            others,
        })
    }

    /// Robot `i`'s smallest clearance of `kind` within each physics step, and what it is to.
    pub(crate) fn of(&self, i: usize, kind: Kind) -> (&[f64], &[Option<Body>]) {
        let r = self.slot(i, kind);
        (&self.values[r.clone()], &self.others[r])
    }
}

/// One robot's part of [`Minima`]: its kinds one after the other, a value per physics step.
pub(crate) struct RobotMinima<'m> {
    n: usize,
    values: &'m mut [f64],
    others: &'m mut [Option<Body>],
}

/// Clearances up to this far above `d_safe` (map units) are exact minima over every physics
/// step; above it, a step's clearance may be its nearest thing's at the end of the step.
pub const EXACT_BEYOND_D_SAFE: f64 = 1.0;

/// Robot `i`'s clearances of one kind within each physics step, being gathered.
struct Gather<'m> {
    values: &'m mut [f64],
    others: &'m mut [Option<Body>],
    /// The smallest value offered so far.
    best: f64,
    d_safe: f64,
    /// `d_safe` + [`EXACT_BEYOND_D_SAFE`]: exactness ends here.
    limit: f64,
}

impl Gather<'_> {
    fn offer(&mut self, k: usize, value: f64, other: Body) {
        if value < self.values[k] {
            self.values[k] = value;
            self.others[k] = Some(other);
            self.best = self.best.min(value);
        }
    }

    /// Whether a body no nearer than `lower` (a lower bound of its clearance over the whole
    /// step) can still matter: lower the step's minimum below the exact range's limit, or
    /// break `d_safe` in some physics step.
    fn matters(&self, lower: f64) -> bool {
        lower < self.best.max(self.d_safe).min(self.limit)
    }

    /// The smallest over the step and what it is to (the first physics step among equals).
    fn min(&self) -> (f64, Option<Body>) {
        let mut best = (f64::INFINITY, None);
        for (&v, &o) in self.values.iter().zip(self.others.iter()) {
            if v < best.0 {
                best = (v, o);
            }
        }
        best
    }
}

/// Reusable buffers of the measurement.
#[derive(Default)]
pub(crate) struct Scratch {
    near: Vec<Body>,
}

/// Distance between two points that move in straight lines from `a0`, `b0` to `a1`, `b1`
/// over the same interval, at their closest.
pub(crate) fn closest_approach(a0: Vec2, a1: Vec2, b0: Vec2, b1: Vec2) -> f64 {
    let (r0, r1) = (a0 - b0, a1 - b1);
    point_segment_distance(Vec2::ZERO, r0, r1)
}

/// The box around `points`, widened by `by` on every side.
fn sweep_box(points: &[Vec2], by: f64) -> (Vec2, Vec2) {
    let (mut lo, mut hi) = (points[0], points[0]);
    for p in &points[1..] {
        lo = Vec2::new(lo.x.min(p.x), lo.y.min(p.y));
        hi = Vec2::new(hi.x.max(p.x), hi.y.max(p.y));
    }
    (lo - Vec2::new(by, by), hi + Vec2::new(by, by))
}

/// Puts `nearest` first: it gives the bound that lets the others be skipped.
fn order_nearest_first(bodies: &mut [Body], nearest: Body) {
    if let Some(k) = bodies.iter().position(|&b| b == nearest) {
        bodies[..=k].rotate_right(1);
    }
}

/// How far from its end position `points` strays during the step.
fn sweep(points: &[Vec2]) -> f64 {
    let end = points[points.len() - 1];
    points.iter().map(|p| p.dist(end)).fold(0.0, f64::max)
}

/// Everything moved during a step, and how far things stray at most.
pub(crate) struct Step<'a> {
    pub scenario: &'a Scenario,
    pub world: &'a World,
    pub motion: &'a StepMotion,
    /// How far each robot and each dynamic obstacle strayed from its end position.
    robot_sweeps: Vec<f64>,
    dynamic_sweeps: Vec<f64>,
    /// The largest sweep of any robot, and of any dynamic obstacle.
    robot_sweep: f64,
    dynamic_sweep: f64,
    /// The largest radius plus sweep of any robot, and of any dynamic obstacle.
    robot_reach: f64,
    dynamic_reach: f64,
}

impl<'a> Step<'a> {
    pub(crate) fn new(scenario: &'a Scenario, world: &'a World, motion: &'a StepMotion) -> Step<'a> {
        let robot_sweeps: Vec<f64> = (0..scenario.robots.len()).map(|j| sweep(motion.robot(j))).collect();
        let dynamic_sweeps: Vec<f64> =
            (0..scenario.dynamic_obstacles.len()).map(|d| sweep(motion.dynamic(d))).collect();
        let robot_reach =
            scenario.robots.iter().zip(&robot_sweeps).map(|(r, s)| r.params.radius + s).fold(0.0, f64::max);
        let dynamic_reach =
            scenario.dynamic_obstacles.iter().zip(&dynamic_sweeps).map(|(d, s)| d.radius + s).fold(0.0, f64::max);
        let robot_sweep = robot_sweeps.iter().copied().fold(0.0, f64::max);
        let dynamic_sweep = dynamic_sweeps.iter().copied().fold(0.0, f64::max);
        Step {
            scenario,
            world,
            motion,
            robot_sweeps,
            dynamic_sweeps,
            robot_sweep,
            dynamic_sweep,
            robot_reach,
            dynamic_reach,
        }
    }

    /// Robot `i`'s clearances of every kind within each physics step, into `minima`, given
    /// the nearest thing of each kind at the end of the step (`end`, from the world's
    /// queries); returns the smallest of each kind over the step and what it is to.
    ///
    /// One function: the inner loop of every physics step over the kinds, on the hot path
    /// of every run; splitting it by kind would walk the substeps four times.
    pub(crate) fn minima(
        &self,
        i: usize,
        end: &PerKind<Option<(f64, Body)>>,
        minima: RobotMinima<'_>,
        sc: &mut Scratch,
    ) -> PerKind<(f64, Option<Body>)> {
        let n = self.motion.n;
        let path = self.motion.robot(i);
        let end_i = path[n];
        let radius = self.scenario.robots[i].params.radius;
        let sweep_i = self.robot_sweeps[i];
        let d_safe = self.scenario.d_safe;
        PerKind::from_fn(|kind| {
            let slot = kind.index() * minima.n..(kind.index() + 1) * minima.n;
            let (values, others) = (&mut minima.values[slot.clone()], &mut minima.others[slot]);
            values.fill(f64::INFINITY);
            others.fill(None);
            let limit = d_safe + EXACT_BEYOND_D_SAFE;
            let mut m = Gather { values, others, best: f64::INFINITY, d_safe, limit };
            let Some((bound, nearest)) = end[kind] else { return (f64::INFINITY, None) };
            // The end value as the world measured it is part of the last physics step.
            m.offer(n - 1, bound, nearest);
            // Everything of this kind was at least `bound` away at the end: how much nearer
            // it can have been during the step.
            let strayed = sweep_i
                + match kind {
                    Kind::Robot => self.robot_sweep,
                    Kind::Dynamic => self.dynamic_sweep,
                    Kind::Static | Kind::Wall => 0.0,
                };
            if bound - strayed >= limit {
                return m.min();
            }
            // Bodies farther than this at the end can neither be nearer during the step than
            // the nearest at its end, nor break d_safe, nor come within the exact range.
            let reach = bound.clamp(d_safe, limit);
            let within = |w: &[Vec2], k: usize| (w[k], w[k + 1]);
            match kind {
                Kind::Robot => {
                    let (lo, hi) = sweep_box(&path[n..], reach + radius + sweep_i + self.robot_reach);
                    self.world.near(i, kind, lo, hi, &mut sc.near);
                    order_nearest_first(&mut sc.near, nearest);
                    for &b in &sc.near {
                        let Body::Robot(j) = b else { continue };
                        let (other, rj) = (self.motion.robot(j), self.scenario.robots[j].params.radius);
                        let lower = end_i.dist(other[n]) - sweep_i - self.robot_sweeps[j] - radius - rj;
                        if !m.matters(lower) {
                            continue;
                        }
                        for k in 0..n {
                            let ((a0, a1), (b0, b1)) = (within(path, k), within(other, k));
                            m.offer(k, closest_approach(a0, a1, b0, b1) - radius - rj, b);
                        }
                    }
                }
                Kind::Static if sweep_i == 0.0 => {
                    // It did not move: its clearance to everything fixed held all step.
                    for k in 0..n {
                        m.offer(k, bound, nearest);
                    }
                }
                Kind::Static => {
                    let (lo, hi) = sweep_box(path, reach + radius);
                    self.world.near(i, kind, lo, hi, &mut sc.near);
                    order_nearest_first(&mut sc.near, nearest);
                    for &b in &sc.near {
                        let Body::Static(o) = b else { continue };
                        let shape = &self.scenario.static_obstacles[o].shape;
                        if !m.matters(shape.sdf(end_i) - radius - sweep_i) {
                            continue;
                        }
                        for k in 0..n {
                            let (a0, a1) = within(path, k);
                            m.offer(k, shape.segment_sdf(a0, a1) - radius, b);
                        }
                    }
                }
                Kind::Dynamic => {
                    let (lo, hi) = sweep_box(path, reach + radius + self.dynamic_reach);
                    self.world.near(i, kind, lo, hi, &mut sc.near);
                    order_nearest_first(&mut sc.near, nearest);
                    for &b in &sc.near {
                        let Body::Dynamic(d) = b else { continue };
                        let (other, rd) = (self.motion.dynamic(d), self.scenario.dynamic_obstacles[d].radius);
                        let lower = end_i.dist(other[n]) - sweep_i - self.dynamic_sweeps[d] - radius - rd;
                        if !m.matters(lower) {
                            continue;
                        }
                        for k in 0..n {
                            let ((a0, a1), (b0, b1)) = (within(path, k), within(other, k));
                            m.offer(k, closest_approach(a0, a1, b0, b1) - radius - rd, b);
                        }
                    }
                }
                Kind::Wall => {
                    // The world's inside margin is smallest at an end of a straight stretch.
                    let mut before = self.wall_clearance(path[0], radius);
                    for k in 0..n {
                        let after = self.wall_clearance(path[k + 1], radius);
                        m.offer(k, before.min(after), nearest);
                        before = after;
                    }
                }
            }
            m.min()
        })
    }

    fn wall_clearance(&self, p: Vec2, radius: f64) -> f64 {
        self.scenario.world.inner_margin(p) - radius
    }

    /// The smallest clearance of a contact pair (robot `i` and `other`) within the step.
    pub(crate) fn pair_minimum(&self, i: usize, other: Body) -> f64 {
        let n = self.motion.n;
        let path = self.motion.robot(i);
        let radius = self.scenario.robots[i].params.radius;
        let mut best = f64::INFINITY;
        for k in 0..n {
            let (a0, a1) = (path[k], path[k + 1]);
            let c = match other {
                Body::Robot(j) => {
                    let o = self.motion.robot(j);
                    closest_approach(a0, a1, o[k], o[k + 1]) - radius - self.scenario.robots[j].params.radius
                }
                Body::Static(s) => self.scenario.static_obstacles[s].shape.segment_sdf(a0, a1) - radius,
                Body::Dynamic(d) => {
                    let o = self.motion.dynamic(d);
                    closest_approach(a0, a1, o[k], o[k + 1]) - radius - self.scenario.dynamic_obstacles[d].radius
                }
                Body::Wall(_) => self.wall_clearance(a0, radius).min(self.wall_clearance(a1, radius)),
            };
            best = best.min(c);
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closest_approach_of_two_linear_motions() {
        // Head on along parallel lines 2.9 apart: they pass at the middle of the interval.
        let d = closest_approach(Vec2::new(-1.0, 0.0), Vec2::new(1.0, 0.0), Vec2::new(1.0, 2.9), Vec2::new(-1.0, 2.9));
        assert_eq!(d, 2.9);
        // Moving apart: closest at the start.
        let d = closest_approach(Vec2::ZERO, Vec2::new(-1.0, 0.0), Vec2::new(3.0, 4.0), Vec2::new(4.0, 4.0));
        assert_eq!(d, 5.0);
        // Moving together without a relative motion: the same distance throughout.
        let d = closest_approach(Vec2::ZERO, Vec2::new(1.0, 1.0), Vec2::new(0.0, 2.0), Vec2::new(1.0, 3.0));
        assert_eq!(d, 2.0);
    }
}
