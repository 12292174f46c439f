//! The two objectives COA can minimise over a team's waypoints (Eq. 2 to 5).
//!
//! - [`ObjectiveKind::Paper`] is Eq. 2 to 5 exactly: waypoints only, robots compared at
//!   equal waypoint indices, no dynamic obstacles, no walls.
//! - [`ObjectiveKind::Sound`] measures the same terms on the continuous motion the robots
//!   will drive: every segment against every static obstacle (exact distance), the world's
//!   walls, and robot pairs and robot–dynamic-obstacle pairs compared at equal times under
//!   the timing model, sampled every `sample_dt` steps. Its time terms are integrals
//!   (violation depth × duration), so their size does not depend on the sampling rate.
//!
//! Distances are from a robot's centre to an obstacle's surface (negative inside); the
//! static threshold is `radius + d_safe`, the robot threshold D_min = r_i + r_j + d_safe.
//! [`Evaluator::evaluate`] allocates nothing: all buffers live in a reusable [`Scratch`].

use crate::geom::{Aabb, Shape, Vec2};
use crate::plan::Objective;
use crate::scenario::{RobotParams, Scenario};
use crate::timing::{TimingModel, Trajectory};

#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum ObjectiveKind {
    Paper,
    Sound,
}

impl ObjectiveKind {
    pub fn name(self) -> &'static str {
        match self {
            ObjectiveKind::Paper => "paper",
            ObjectiveKind::Sound => "sound",
        }
    }
}

/// Penalty weights and the sound objective's settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObjectiveSettings {
    pub kind: ObjectiveKind,
    /// w_obs of Eq. 3 (paper: 1000).
    pub w_obs: f64,
    /// w_coll of Eq. 4 (paper: 2000); the sound objective uses it for dynamic obstacles too.
    pub w_coll: f64,
    /// Sound only: extra clearance required on top of `d_safe`, map units, to leave room
    /// for the controller's tracking error in physics.
    pub margin: f64,
    /// Sound only: sampling interval of the time terms, steps.
    pub sample_dt: f64,
}

impl ObjectiveSettings {
    pub fn paper() -> Self {
        ObjectiveSettings { kind: ObjectiveKind::Paper, w_obs: 1000.0, w_coll: 2000.0, margin: 0.0, sample_dt: 0.5 }
    }
    pub fn sound(margin: f64) -> Self {
        ObjectiveSettings { kind: ObjectiveKind::Sound, margin, ..Self::paper() }
    }
}

/// A dynamic obstacle sampled once on the objective's clock (it holds at its goal after
/// the last sample).
#[derive(Clone, Debug)]
struct Dyn {
    arrival: f64,
    radius: f64,
    bbox: Aabb,
    /// Every sample known from the start.
    samples: Samples,
}

/// Samples per block: pairs whose blocks are far apart skip the block's samples.
const BLOCK: usize = 16;

/// Bounding boxes of consecutive blocks of `BLOCK` samples.
fn blocks_into(xs: &[f64], ys: &[f64], out: &mut Vec<Aabb>) {
    out.clear();
    for start in (0..xs.len()).step_by(BLOCK) {
        let end = (start + BLOCK).min(xs.len());
        let (mut lo, mut hi) = (Vec2::new(xs[start], ys[start]), Vec2::new(xs[start], ys[start]));
        for k in start + 1..end {
            lo = Vec2::new(lo.x.min(xs[k]), lo.y.min(ys[k]));
            hi = Vec2::new(hi.x.max(xs[k]), hi.y.max(ys[k]));
        }
        out.push(Aabb::new(lo, hi));
    }
}

/// Whether two boxes are more than `gap` apart on some axis.
#[inline]
fn apart(a: &Aabb, b: &Aabb, gap: f64) -> bool {
    a.min.x - gap > b.max.x || b.min.x - gap > a.max.x || a.min.y - gap > b.max.y || b.min.y - gap > a.max.y
}

/// Added to a threshold before a box test prunes terms, so that rounding in the test can
/// never skip a term that is not zero.
const PRUNE_SLACK: f64 = 1e-6;

/// The box around a path's points.
fn path_box(path: &[Vec2]) -> Aabb {
    let (mut lo, mut hi) = (path[0], path[0]);
    for &p in &path[1..] {
        lo = Vec2::new(lo.x.min(p.x), lo.y.min(p.y));
        hi = Vec2::new(hi.x.max(p.x), hi.y.max(p.y));
    }
    Aabb::new(lo, hi)
}

/// dist(p, shape) of Eq. 3, or a value of at least `thr` when a circle is out of reach
/// (then without a square root).
#[inline]
fn waypoint_distance(shape: &Shape, p: Vec2, thr: f64) -> f64 {
    match *shape {
        Shape::Circle { center, radius } => {
            let reach = radius + thr;
            let d2 = (p - center).norm_sq();
            if d2 >= reach * reach { f64::INFINITY } else { d2.sqrt() - radius }
        }
        Shape::Rect { .. } => shape.sdf(p),
    }
}

/// Cells over the world and the obstacles' reach around it, each listing (in ascending
/// order) the static obstacles that come within the largest static threshold of it: a
/// waypoint looks only at its cell's obstacles, and every obstacle it skips is beyond its
/// threshold, so the sum it adds to is the same, term for term, as over all obstacles. A
/// point outside the cells (a scenario may place obstacles outside the world) tests every
/// obstacle.
#[derive(Clone, Debug)]
struct ShapeGrid {
    origin: Vec2,
    inv_cell: f64,
    cols: usize,
    rows: usize,
    /// Cell `c` lists `index[start[c]..start[c + 1]]`.
    start: Vec<u32>,
    index: Vec<u32>,
    all: Vec<u32>,
}

/// Cells per side of the world; a world of 100 × 100 gets cells of 2 × 2.
const GRID_CELLS: usize = 50;

impl ShapeGrid {
    fn new(world: &Aabb, boxes: &[Aabb], reach: f64) -> ShapeGrid {
        let reach = reach + PRUNE_SLACK;
        let size = world.size();
        let cell = (size.x.max(size.y) / GRID_CELLS as f64).max(1e-9);
        let inv_cell = 1.0 / cell;
        let margin = Vec2::new(reach + cell, reach + cell);
        let origin = world.min - margin;
        let count = |extent: f64| (((extent + 2.0 * (reach + cell)) * inv_cell).ceil() as usize).max(1);
        let (cols, rows) = (count(size.x), count(size.y));
        // The cells a box (widened by `reach` and one cell for rounding) overlaps.
        let span = |lo: f64, hi: f64, n: usize| {
            let a = ((lo - reach) * inv_cell).floor() as i64 - 1;
            let b = ((hi + reach) * inv_cell).floor() as i64 + 1;
            (b >= 0 && a < n as i64).then(|| (a.max(0) as usize)..=(b.min(n as i64 - 1) as usize))
        };
        let mut lists = vec![Vec::new(); cols * rows];
        for (o, b) in boxes.iter().enumerate() {
            let (Some(rs), Some(cs)) = (
                span(b.min.y - origin.y, b.max.y - origin.y, rows),
                span(b.min.x - origin.x, b.max.x - origin.x, cols),
            ) else {
                continue;
            };
            for r in rs {
                for c in cs.clone() {
                    lists[r * cols + c].push(o as u32);
                }
            }
        }
        let mut start = Vec::with_capacity(lists.len() + 1);
        let mut index = Vec::new();
        start.push(0);
        for l in &lists {
            index.extend_from_slice(l);
            start.push(index.len() as u32);
        }
        let all = (0..boxes.len() as u32).collect();
        ShapeGrid { origin, inv_cell, cols, rows, start, index, all }
    }

    /// The obstacles to test for a waypoint at `p`.
    #[inline]
    fn obstacles_near(&self, p: Vec2) -> &[u32] {
        let fx = (p.x - self.origin.x) * self.inv_cell;
        let fy = (p.y - self.origin.y) * self.inv_cell;
        // Also false for NaN, whose terms are all zero anyway.
        if fx >= 0.0 && fy >= 0.0 && fx < self.cols as f64 && fy < self.rows as f64 {
            let cell = (fy as usize).min(self.rows - 1) * self.cols + (fx as usize).min(self.cols - 1);
            &self.index[self.start[cell] as usize..self.start[cell + 1] as usize]
        } else {
            &self.all
        }
    }
}

/// Positions on the sound objective's clock (`k · dt` for `k < count`; beyond, held at
/// `end`), the box of each block of [`BLOCK`] samples, and which blocks are computed.
#[derive(Clone, Debug, Default)]
struct Samples {
    count: usize,
    xs: Vec<f64>,
    ys: Vec<f64>,
    blocks: Vec<Aabb>,
    sampled: Vec<bool>,
    end: (f64, f64),
}

impl Samples {
    /// All samples given, block boxes from them.
    fn complete(xs: Vec<f64>, ys: Vec<f64>) -> Samples {
        let mut blocks = Vec::new();
        blocks_into(&xs, &ys, &mut blocks);
        let end = (xs[xs.len() - 1], ys[ys.len() - 1]);
        Samples { count: xs.len(), sampled: vec![true; blocks.len()], blocks, xs, ys, end }
    }

    /// Box of block `b`; past the last block, the point held.
    #[inline]
    fn block(&self, b: usize) -> Aabb {
        match self.blocks.get(b) {
            Some(bx) => *bx,
            None => {
                let end = Vec2::new(self.end.0, self.end.1);
                Aabb::new(end, end)
            }
        }
    }

    /// Makes sure the samples of block `b` (if it has any) are computed from `traj`.
    #[inline]
    fn ensure(&mut self, traj: &Trajectory, b: usize, dt: f64) {
        if b < self.sampled.len() && !self.sampled[b] {
            let (k0, k1) = (b * BLOCK, ((b + 1) * BLOCK).min(self.count));
            traj.sample_range(dt, k0, &mut self.xs[k0..k1], &mut self.ys[k0..k1]);
            self.sampled[b] = true;
        }
    }

    /// Sample `k` (of a block made sure of), held after the last one.
    #[inline]
    fn at(&self, k: usize) -> (f64, f64) {
        if k < self.count { (self.xs[k], self.ys[k]) } else { self.end }
    }
}

/// One robot's timed motion for the sound objective and its samples, computed a block at
/// a time when a pair first needs them.
#[derive(Clone, Debug, Default)]
struct Track {
    traj: Trajectory,
    samples: Samples,
}

impl Track {
    /// Block boxes of the new trajectory, no samples yet. Along each segment the motion
    /// goes one way, so a block's samples lie in the box of its first and last samples and
    /// the waypoints passed between them (widened by [`PRUNE_SLACK`] for rounding).
    fn reset(&mut self, path: &[Vec2], dt: f64) {
        let (traj, s) = (&self.traj, &mut self.samples);
        s.count = (traj.end_time() / dt).ceil() as usize + 1;
        let end = traj.position(traj.end_time());
        s.end = (end.x, end.y);
        let nblocks = s.count.div_ceil(BLOCK);
        s.xs.resize(s.count, 0.0);
        s.ys.resize(s.count, 0.0);
        s.sampled.clear();
        s.sampled.resize(nblocks, false);
        s.blocks.clear();
        let knots = traj.knot_times();
        let mut knot = 0;
        let slack = Vec2::new(PRUNE_SLACK, PRUNE_SLACK);
        for b in 0..nblocks {
            let (k0, k1) = (b * BLOCK, ((b + 1) * BLOCK).min(s.count) - 1);
            let (t0, t1) = (k0 as f64 * dt, k1 as f64 * dt);
            let (p0, p1) = (traj.position(t0), traj.position(t1));
            let (mut lo, mut hi) =
                (Vec2::new(p0.x.min(p1.x), p0.y.min(p1.y)), Vec2::new(p0.x.max(p1.x), p0.y.max(p1.y)));
            while knot < knots.len() && knots[knot] <= t0 {
                knot += 1;
            }
            let mut k = knot;
            while k < knots.len() && knots[k] < t1 {
                let w = path[k];
                lo = Vec2::new(lo.x.min(w.x), lo.y.min(w.y));
                hi = Vec2::new(hi.x.max(w.x), hi.y.max(w.y));
                k += 1;
            }
            s.blocks.push(Aabb::new(lo - slack, hi + slack));
        }
    }

    #[inline]
    fn ensure(&mut self, b: usize, dt: f64) {
        self.samples.ensure(&self.traj, b, dt);
    }
}

/// Adds max(0, thr − distance) over the samples of block `blk` below `count` to `acc`.
#[inline]
fn add_block_depths(a: &Samples, b: &Samples, blk: usize, count: usize, thr: f64, acc: &mut f64) {
    let thr2 = thr * thr;
    for k in blk * BLOCK..((blk + 1) * BLOCK).min(count) {
        let ((ax, ay), (bx, by)) = (a.at(k), b.at(k));
        let (dx, dy) = (ax - bx, ay - by);
        let d2 = dx * dx + dy * dy;
        if d2 < thr2 {
            *acc += thr - d2.sqrt();
        }
    }
}

/// Sum over the samples `0..count` of two robots of max(0, thr − distance), visiting only
/// the blocks where the two come within `thr` of each other.
fn pair_depth_sum(a: &mut Track, b: &mut Track, count: usize, thr: f64, dt: f64) -> f64 {
    let mut acc = 0.0;
    for blk in 0..count.div_ceil(BLOCK) {
        if apart(&a.samples.block(blk), &b.samples.block(blk), thr) {
            continue;
        }
        a.ensure(blk, dt);
        b.ensure(blk, dt);
        add_block_depths(&a.samples, &b.samples, blk, count, thr, &mut acc);
    }
    acc
}

/// The same for a robot and a dynamic obstacle, whose samples are all known.
fn dynamic_depth_sum(a: &mut Track, d: &Samples, count: usize, thr: f64, dt: f64) -> f64 {
    let mut acc = 0.0;
    for blk in 0..count.div_ceil(BLOCK) {
        if apart(&a.samples.block(blk), &d.block(blk), thr) {
            continue;
        }
        a.ensure(blk, dt);
        add_block_depths(&a.samples, d, blk, count, thr, &mut acc);
    }
    acc
}

/// An objective value from its terms (the total in the order of Eq. 5).
fn objective(length: f64, stat: f64, robot: f64, dynamic: f64) -> Objective {
    Objective { total: length + stat + robot + dynamic, length, static_: stat, robot, dynamic }
}

/// The objective over one scenario, prepared once and evaluated many times.
#[derive(Clone, Debug)]
pub struct Evaluator {
    pub settings: ObjectiveSettings,
    /// Robots M and waypoints per robot N: a team is M·N points, robot by robot.
    pub robots: usize,
    pub waypoints: usize,
    params: Vec<RobotParams>,
    /// Static threshold per robot: radius + d_safe (+ margin for sound).
    static_thr: Vec<f64>,
    /// Squared robot threshold per pair (row-major M×M) and the threshold itself.
    pair_thr: Vec<f64>,
    shapes: Vec<Shape>,
    shape_boxes: Vec<Aabb>,
    /// Paper: the obstacles near each cell.
    near: ShapeGrid,
    dyns: Vec<Dyn>,
    /// Robot + dynamic obstacle threshold offset: r_i + r_d + d_safe (+ margin).
    d_safe: f64,
    world: Aabb,
}

/// Reusable buffers of one evaluation at a time.
#[derive(Clone, Debug, Default)]
pub struct Scratch {
    speeds: Vec<f64>,
    boxes: Vec<Aabb>,
    tracks: Vec<Track>,
}

impl Evaluator {
    pub fn new(scenario: &Scenario, waypoints: usize, settings: ObjectiveSettings) -> Evaluator {
        let margin = if settings.kind == ObjectiveKind::Sound { settings.margin } else { 0.0 };
        let m = scenario.robots.len();
        let mut pair_thr = vec![0.0; m * m];
        for i in 0..m {
            for j in 0..m {
                pair_thr[i * m + j] = scenario.d_min(i, j) + margin;
            }
        }
        let static_thr: Vec<f64> = (0..m).map(|i| scenario.inflation(i) + margin).collect();
        let shapes: Vec<Shape> = scenario.static_obstacles.iter().map(|o| o.shape).collect();
        let shape_boxes: Vec<Aabb> = shapes
            .iter()
            .map(|s| match *s {
                Shape::Circle { center, radius } => {
                    Aabb::new(center - Vec2::new(radius, radius), center + Vec2::new(radius, radius))
                }
                Shape::Rect { min, max } => Aabb::new(min, max),
            })
            .collect();
        let near = ShapeGrid::new(&scenario.world, &shape_boxes, static_thr.iter().copied().fold(0.0, f64::max));
        let dt = settings.sample_dt;
        let dyns = scenario
            .dynamic_obstacles
            .iter()
            .map(|d| {
                let lo = Vec2::new(d.start.x.min(d.goal.x), d.start.y.min(d.goal.y));
                let hi = Vec2::new(d.start.x.max(d.goal.x), d.start.y.max(d.goal.y));
                let count = (d.arrival_time() / dt).ceil() as usize + 1;
                let (xs, ys): (Vec<f64>, Vec<f64>) =
                    (0..count).map(|k| d.position_at(k as f64 * dt)).map(|p| (p.x, p.y)).unzip();
                Dyn {
                    arrival: d.arrival_time(),
                    radius: d.radius,
                    bbox: Aabb::new(lo, hi),
                    samples: Samples::complete(xs, ys),
                }
            })
            .collect();
        Evaluator {
            settings,
            robots: m,
            waypoints,
            params: scenario.robots.iter().map(|r| r.params).collect(),
            static_thr,
            pair_thr,
            near,
            shapes,
            shape_boxes,
            dyns,
            d_safe: scenario.d_safe + margin,
            world: scenario.world,
        }
    }

    pub fn scratch(&self) -> Scratch {
        Scratch::default()
    }

    /// F(X) of Eq. 5 for a team of M·N waypoints (robot by robot), with its terms.
    pub fn evaluate(&self, team: &[Vec2], scratch: &mut Scratch) -> Objective {
        self.evaluate_below(team, f64::INFINITY, scratch)
    }

    /// Like [`Evaluator::evaluate`], but may stop as soon as the total is known to be at
    /// least `cutoff` (every term is non-negative); the terms returned then add up to a
    /// value `>= cutoff` that is not the exact total. Greedy selection only asks whether a
    /// candidate beats its parent, so most rejected candidates cost a fraction of a full
    /// evaluation.
    pub fn evaluate_below(&self, team: &[Vec2], cutoff: f64, scratch: &mut Scratch) -> Objective {
        debug_assert_eq!(team.len(), self.robots * self.waypoints);
        match self.settings.kind {
            ObjectiveKind::Paper => self.paper(team, cutoff, scratch),
            ObjectiveKind::Sound => self.sound(team, cutoff, scratch),
        }
    }

    /// The box around each robot's waypoints, into `out`.
    fn path_boxes(&self, team: &[Vec2], out: &mut Vec<Aabb>) {
        out.clear();
        out.extend((0..self.robots).map(|i| path_box(self.path(team, i))));
    }

    fn path<'t>(&self, team: &'t [Vec2], i: usize) -> &'t [Vec2] {
        &team[i * self.waypoints..(i + 1) * self.waypoints]
    }

    fn length(&self, team: &[Vec2]) -> f64 {
        let mut length = 0.0;
        for i in 0..self.robots {
            for w in self.path(team, i).windows(2) {
                length += w[0].dist(w[1]);
            }
        }
        length
    }

    /// Eq. 2 to 5 as printed: waypoints against obstacles, robots at equal indices.
    ///
    /// The sums visit their terms in the printed order (robot, waypoint, obstacle; pair,
    /// index) and skip only terms that are exactly zero, so the value does not depend on
    /// the shortcuts: a waypoint tests only the obstacles of its [`ShapeGrid`] cell, and a
    /// pair of robots is skipped when their paths' boxes are apart or no index is within
    /// reach (a first pass without square roots or additions).
    fn paper(&self, team: &[Vec2], cutoff: f64, sc: &mut Scratch) -> Objective {
        let s = &self.settings;
        let (m, n) = (self.robots, self.waypoints);
        let length = self.length(team);
        if length >= cutoff {
            return objective(length, 0.0, 0.0, 0.0);
        }
        self.path_boxes(team, &mut sc.boxes);

        let mut stat = 0.0;
        for i in 0..m {
            let thr = self.static_thr[i];
            for &p in self.path(team, i) {
                for &o in self.near.obstacles_near(p) {
                    // Eq. 3: max(0, thr - dist(p, O_m)) · w_obs.
                    let d = waypoint_distance(&self.shapes[o as usize], p, thr);
                    if d < thr {
                        stat += (thr - d) * s.w_obs;
                    }
                }
            }
            if length + stat >= cutoff {
                return objective(length, stat, 0.0, 0.0);
            }
        }

        let mut robot = 0.0;
        for i in 0..m {
            let pi = self.path(team, i);
            for j in (i + 1)..m {
                let thr = self.pair_thr[i * m + j];
                if apart(&sc.boxes[i], &sc.boxes[j], thr + PRUNE_SLACK) {
                    continue;
                }
                let pj = self.path(team, j);
                let thr2 = thr * thr;
                // Over every index without a branch: faster, measured, than stopping at
                // the first one within reach and starting the sum there.
                let mut any = false;
                for k in 0..n {
                    any |= (pi[k] - pj[k]).norm_sq() < thr2;
                }
                if !any {
                    continue;
                }
                for k in 0..n {
                    // Eq. 4: max(0, D_min - dist(p_ik, p_jk)) · w_coll.
                    let d2 = (pi[k] - pj[k]).norm_sq();
                    if d2 < thr2 {
                        robot += (thr - d2.sqrt()) * s.w_coll;
                    }
                }
            }
        }
        objective(length, stat, robot, 0.0)
    }

    /// The same terms on the continuous, timed motion.
    fn sound(&self, team: &[Vec2], cutoff: f64, sc: &mut Scratch) -> Objective {
        let s = &self.settings;
        let (m, dt) = (self.robots, s.sample_dt);
        let length = self.length(team);
        if length >= cutoff {
            return objective(length, 0.0, 0.0, 0.0);
        }
        self.path_boxes(team, &mut sc.boxes);

        // Static obstacles: every segment, exact distance; walls: every waypoint (the
        // world is convex, so a segment between two points inside stays inside).
        let mut stat = 0.0;
        for i in 0..m {
            let path = self.path(team, i);
            let thr = self.static_thr[i];
            let radius = self.params[i].radius;
            for &p in path {
                let inner = self.world.inner_margin(p);
                if inner < radius {
                    stat += (radius - inner) * s.w_obs;
                }
            }
            for w in path.windows(2) {
                let (a, b) = (w[0], w[1]);
                let seg_lo = Vec2::new(a.x.min(b.x) - thr, a.y.min(b.y) - thr);
                let seg_hi = Vec2::new(a.x.max(b.x) + thr, a.y.max(b.y) + thr);
                for (shape, bx) in self.shapes.iter().zip(&self.shape_boxes) {
                    if bx.min.x > seg_hi.x || bx.max.x < seg_lo.x || bx.min.y > seg_hi.y || bx.max.y < seg_lo.y {
                        continue;
                    }
                    let d = shape.segment_sdf(a, b);
                    if d < thr {
                        stat += (thr - d) * s.w_obs;
                    }
                }
            }
            // Most rejected candidates are decided here, often before the last robot.
            if length + stat >= cutoff {
                return objective(length, stat, 0.0, 0.0);
            }
        }

        // Timed motion: one trajectory per robot on a common clock of `dt`. A robot's
        // samples are computed a block at a time, only where some pair comes near.
        for i in 0..m {
            if sc.tracks.len() <= i {
                sc.tracks.push(Track::default());
            }
            let track = &mut sc.tracks[i];
            track.traj.set_profiled(self.path(team, i), &self.params[i], &TimingModel::DEFAULT, &mut sc.speeds);
            track.reset(self.path(team, i), dt);
        }
        let samples = |t_end: f64| (t_end / dt).ceil() as usize + 1;

        // Robot pairs at equal times (beyond a robot's last sample it holds at its goal).
        let mut robot = 0.0;
        for i in 0..m {
            for j in (i + 1)..m {
                let thr = self.pair_thr[i * m + j];
                if apart(&sc.boxes[i], &sc.boxes[j], thr) {
                    continue;
                }
                let count = samples(sc.tracks[i].traj.end_time().max(sc.tracks[j].traj.end_time()));
                let (lo, hi) = sc.tracks.split_at_mut(j);
                let acc = pair_depth_sum(&mut lo[i], &mut hi[0], count, thr, dt);
                robot += acc * s.w_coll * dt;
            }
            if length + stat + robot >= cutoff {
                return objective(length, stat, robot, 0.0);
            }
        }

        // Robots against dynamic obstacles at equal times.
        let mut dynamic = 0.0;
        for i in 0..m {
            let bi = &sc.boxes[i];
            for d in &self.dyns {
                let thr = self.params[i].radius + d.radius + self.d_safe;
                if apart(bi, &d.bbox, thr) {
                    continue;
                }
                let track = &mut sc.tracks[i];
                let count = samples(track.traj.end_time().max(d.arrival));
                let acc = dynamic_depth_sum(track, &d.samples, count, thr, dt);
                dynamic += acc * s.w_coll * dt;
            }
        }
        objective(length, stat, robot, dynamic)
    }
}

/// Length, static and robot terms of Eq. 2 to 5 as a plain loop over every term in the
/// printed order, with a square root for each: what [`Evaluator`] computes with its
/// shortcuts (it is tested to agree bit for bit) and the reference its benchmark is read
/// against. Not for planning: it is several times slower.
pub fn plain_paper_terms(sc: &Scenario, n: usize, team: &[Vec2], s: &ObjectiveSettings) -> [f64; 3] {
    let m = sc.robots.len();
    let path = |i: usize| &team[i * n..(i + 1) * n];
    let mut length = 0.0;
    for i in 0..m {
        for w in path(i).windows(2) {
            length += w[0].dist(w[1]);
        }
    }
    let mut stat = 0.0;
    for i in 0..m {
        let thr = sc.inflation(i);
        for &p in path(i) {
            for o in &sc.static_obstacles {
                let d = o.shape.sdf(p);
                if d < thr {
                    stat += (thr - d) * s.w_obs;
                }
            }
        }
    }
    let mut robot = 0.0;
    for i in 0..m {
        for j in (i + 1)..m {
            let thr = sc.d_min(i, j);
            for k in 0..n {
                let d = path(i)[k].dist(path(j)[k]);
                if d < thr {
                    robot += (thr - d) * s.w_coll;
                }
            }
        }
    }
    [length, stat, robot]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::with_world;

    fn eval(sc: &Scenario, n: usize, settings: ObjectiveSettings, team: &[Vec2]) -> Objective {
        Evaluator::new(sc, n, settings).evaluate(team, &mut Scratch::default())
    }

    const CIRCLE: &str = "[[robots]]\nid = \"R1\"\nstart = [2.0, 5.0]\ngoal = [18.0, 5.0]\n[[static_obstacles]]\nshape = \"circle\"\ncenter = [10.0, 5.0]\nradius = 2.0\n";

    #[test]
    fn segment_through_a_circle_is_penalised_by_sound_only() {
        let sc = with_world(20.0, 10.0, CIRCLE);
        let team = [Vec2::new(2.0, 5.0), Vec2::new(18.0, 5.0)];
        let paper = eval(&sc, 2, ObjectiveSettings::paper(), &team);
        assert_eq!(paper, Objective { total: 16.0, length: 16.0, static_: 0.0, robot: 0.0, dynamic: 0.0 });
        // The segment passes through the centre: distance −2, threshold 2, (2 − (−2))·1000.
        let sound = eval(&sc, 2, ObjectiveSettings::sound(0.0), &team);
        assert_eq!(sound.static_, 4000.0);
        assert_eq!(sound.total, 4016.0);
        // With the margin, the threshold grows by it.
        assert_eq!(eval(&sc, 2, ObjectiveSettings::sound(0.5), &team).static_, 4500.0);
    }

    #[test]
    fn paper_static_term_per_waypoint() {
        let sc = with_world(20.0, 10.0, CIRCLE);
        // Middle waypoint 1 from the circle's surface: (2 − 1)·1000; a detour keeps the
        // segments out of the circle, so sound agrees.
        let team = [Vec2::new(2.0, 5.0), Vec2::new(10.0, 8.0), Vec2::new(18.0, 5.0)];
        let p = eval(&sc, 3, ObjectiveSettings::paper(), &team);
        assert_eq!(p.static_, 1000.0);
        let len = 2.0 * (64.0f64 + 9.0).sqrt();
        assert!((p.length - len).abs() < 1e-12);
    }

    #[test]
    fn rectangle_depth_and_walls() {
        let sc = with_world(
            20.0,
            10.0,
            "[[robots]]\nid = \"R1\"\nstart = [2.0, 5.0]\ngoal = [18.0, 5.0]\n[[static_obstacles]]\nshape = \"rect\"\nmin = [8.0, 2.0]\nmax = [12.0, 4.0]\n",
        );
        // Waypoint 1 inside the rectangle (1 from its nearest side): (2 + 1)·1000.
        let team = [Vec2::new(2.0, 5.0), Vec2::new(10.0, 3.0), Vec2::new(18.0, 5.0)];
        assert_eq!(eval(&sc, 3, ObjectiveSettings::paper(), &team).static_, 3000.0);
        // Sound: a waypoint 0.25 from the wall costs (radius − 0.25)·1000 more, and the
        // segments are measured too (both reach depth 1 at the waypoint): 3 terms of 3000.
        let team = [Vec2::new(2.0, 5.0), Vec2::new(10.0, 3.0), Vec2::new(10.0, 9.75), Vec2::new(18.0, 5.0)];
        let s = eval(&sc, 4, ObjectiveSettings::sound(0.0), &team);
        assert!((s.static_ - (3000.0 + 3000.0 + 750.0)).abs() < 1e-9, "{s:?}");
    }

    #[test]
    fn paper_robot_term_compares_equal_indices() {
        let sc = with_world(
            20.0,
            20.0,
            "[[robots]]\nid = \"R1\"\nstart = [2.0, 2.0]\ngoal = [2.0, 18.0]\n[[robots]]\nid = \"R2\"\nstart = [18.0, 2.0]\ngoal = [18.0, 18.0]\n",
        );
        let team = [
            Vec2::new(2.0, 2.0),
            Vec2::new(9.0, 10.0),
            Vec2::new(2.0, 18.0),
            Vec2::new(18.0, 2.0),
            Vec2::new(11.0, 10.0),
            Vec2::new(18.0, 18.0),
        ];
        // Middle waypoints 2 apart, D_min 3: (3 − 2)·2000; no other index is close.
        assert_eq!(eval(&sc, 3, ObjectiveSettings::paper(), &team).robot, 2000.0);
        // The same waypoints shifted by one index along R2 are not compared at all.
        let shifted = [
            Vec2::new(2.0, 2.0),
            Vec2::new(9.0, 10.0),
            Vec2::new(2.0, 18.0),
            Vec2::new(18.0, 2.0),
            Vec2::new(18.0, 2.0),
            Vec2::new(11.0, 10.0),
        ];
        assert_eq!(eval(&sc, 3, ObjectiveSettings::paper(), &shifted[..]).robot, 0.0);
    }

    #[test]
    fn sound_dynamic_term_integrates_depth_over_time() {
        // A robot that stays at (10, 10); an obstacle of radius 1 crosses it at 0.5 per step
        // from 10 before to 10 after. Distance 0.5|t − 20|, threshold 1 + 1 + 1 = 3:
        // ∫ (3 − 0.5|τ|) dτ over |τ| < 6 = 18, times w_coll = 36000 (the sampled sum is
        // exact for this piecewise-linear integrand).
        let sc = with_world(
            20.0,
            20.0,
            "[[robots]]\nid = \"R1\"\nstart = [10.0, 10.0]\ngoal = [10.0, 10.0]\n[[dynamic_obstacles]]\nid = \"D1\"\nstart = [0.0, 10.0]\ngoal = [20.0, 10.0]\nradius = 1.0\nspeed = 0.5\n",
        );
        let team = [Vec2::new(10.0, 10.0), Vec2::new(10.0, 10.0)];
        let s = eval(&sc, 2, ObjectiveSettings::sound(0.0), &team);
        assert!((s.dynamic - 36000.0).abs() < 1e-6, "{s:?}");
        assert_eq!(eval(&sc, 2, ObjectiveSettings::paper(), &team).dynamic, 0.0);
    }

    #[test]
    fn sound_robot_term_matches_an_independent_integration() {
        // R2 stays at (10, 12); R1 drives along y = 10 past it: closest centre distance 2.
        let sc = with_world(
            20.0,
            20.0,
            "[[robots]]\nid = \"R1\"\nstart = [2.0, 10.0]\ngoal = [18.0, 10.0]\n[[robots]]\nid = \"R2\"\nstart = [10.0, 14.0]\ngoal = [10.0, 14.0]\n",
        );
        let team = [Vec2::new(2.0, 10.0), Vec2::new(18.0, 10.0), Vec2::new(10.0, 12.0), Vec2::new(10.0, 12.0)];
        let s = eval(&sc, 2, ObjectiveSettings::sound(0.0), &team);
        let traj = Trajectory::profiled(&team[..2], &sc.robots[0].params);
        let mut expected = 0.0;
        let mut k = 0;
        while (k as f64) * 0.5 <= traj.end_time() + 0.5 {
            let d = traj.position(k as f64 * 0.5).dist(Vec2::new(10.0, 12.0));
            expected += (3.0 - d).max(0.0) * 2000.0 * 0.5;
            k += 1;
        }
        assert!(s.robot > 1000.0, "{s:?}");
        assert!((s.robot - expected).abs() < 1e-6, "{} vs {expected}", s.robot);
    }

    /// A scenario may place obstacles outside the world: the paper objective's grid stays
    /// the world's size, and an obstacle beyond it still counts for a waypoint beside it.
    #[test]
    fn obstacles_far_outside_the_world_keep_the_grid_small_and_still_count() {
        let far = "[[static_obstacles]]\nshape = \"circle\"\ncenter = [1e12, -1e12]\nradius = 2.0\n\
                   [[static_obstacles]]\nshape = \"rect\"\nmin = [21.0, 4.0]\nmax = [23.0, 6.0]\n";
        let sc = with_world(20.0, 10.0, &format!("{CIRCLE}{far}"));
        let ev = Evaluator::new(&sc, 3, ObjectiveSettings::paper());
        assert!(ev.near.cols * ev.near.rows <= 60 * 60, "{} × {} cells", ev.near.cols, ev.near.rows);
        // Waypoint 2 is 0.5 beyond the world's edge, 0.5 from the rectangle outside it:
        // (2 − 0.5)·1000; waypoint 1 sits 1 from the circle inside: (2 − 1)·1000.
        let team = [Vec2::new(2.0, 5.0), Vec2::new(10.0, 8.0), Vec2::new(20.5, 5.0)];
        let o = ev.evaluate(&team, &mut Scratch::default());
        assert_eq!(o.static_, 2500.0, "{o:?}");
    }

    #[test]
    fn cutoff_returns_a_bound_at_least_the_cutoff() {
        let sc = with_world(20.0, 10.0, CIRCLE);
        let ev = Evaluator::new(&sc, 2, ObjectiveSettings::sound(0.0));
        let team = [Vec2::new(2.0, 5.0), Vec2::new(18.0, 5.0)];
        let mut scratch = Scratch::default();
        let cut = ev.evaluate_below(&team, 10.0, &mut scratch);
        assert!(cut.total >= 10.0 && cut.total <= 4016.0, "{cut:?}");
        assert_eq!(ev.evaluate_below(&team, f64::INFINITY, &mut scratch).total, 4016.0);
    }
}
