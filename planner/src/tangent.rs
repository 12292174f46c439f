//! Exact shortest paths for one robot among the inflated static obstacles, ignoring every
//! other robot and the dynamic obstacles: the tangent (reduced visibility) graph.
//!
//! Inflating a circle by `radius + d_safe` gives a larger circle; inflating a rectangle
//! gives a rounded rectangle, whose shortest way around runs along circles of the
//! inflation radius at its four corners. The graph's nodes are the start, the goal and the
//! points where lines tangent to two of these circles (or to a circle through the start or
//! goal) touch them; its edges are those tangent segments and the arcs between neighbouring
//! tangent points on each circle. A segment or arc is kept only if it keeps the required
//! clearance from every obstacle's true inflated shape and stays inside the world inset by
//! the robot's radius. The shortest path of this graph (Dijkstra, `pathfinding`) is the
//! shortest collision-free path; its length is exact (arcs as radius × angle).
//!
//! Geometry uses only `+ − × ÷ sqrt` and [`portable_atan2`], so results are the same on
//! every machine.

use coati_model::Bounds;
use coati_model::control::{Control, Stop};
use coati_model::geom::{Aabb, Shape, Vec2, portable_atan2};
use coati_model::scenario::Scenario;
use pathfinding::num_traits::Zero;
use pathfinding::prelude::dijkstra;
use rayon::prelude::*;
use std::cmp::Ordering;
use std::ops::Add;

/// A path cost that orders like an `f64` (`pathfinding` needs `Ord`).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
struct Cost(f64);
impl Eq for Cost {}
impl PartialOrd for Cost {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Cost {
    fn cmp(&self, o: &Self) -> Ordering {
        self.0.total_cmp(&o.0)
    }
}
impl Add for Cost {
    type Output = Cost;
    fn add(self, o: Cost) -> Cost {
        Cost(self.0 + o.0)
    }
}
impl Zero for Cost {
    fn zero() -> Self {
        Cost(0.0)
    }
    fn is_zero(&self) -> bool {
        self.0 == 0.0
    }
}

/// How far (map units) the polyline drawn for an arc may stand off the circle it wraps.
const ARC_TOLERANCE: f64 = 0.02;
/// Slack of the clearance tests: a tangent segment touches its circle exactly.
pub(crate) const EPS: f64 = 1e-7;

/// The obstacles for one robot: each static obstacle with the clearance it needs, and the
/// circles that paths wrap around.
#[derive(Clone, Debug)]
pub struct Map {
    shapes: Vec<(Shape, f64)>,
    circles: Vec<(Vec2, f64)>,
    inside: Aabb,
    /// The shapes by where they reach, so that a clearance test looks only at those near.
    bins: Bins,
}

/// A uniform grid of bins over the inflated shapes' boxes: each bin lists the shapes whose
/// box meets it. A test over a box visits the bins it meets and tests a shape only in the
/// bin where the box and the shape's box first overlap, so each shape at most once.
#[derive(Clone, Debug)]
struct Bins {
    boxes: Vec<Aabb>,
    origin: Vec2,
    side: f64,
    nx: usize,
    ny: usize,
    /// Per bin (row-major), the shapes whose box meets it; empty with few shapes (then
    /// every shape is tested).
    cells: Vec<Vec<u32>>,
}

impl Bins {
    /// Below this many shapes a plain scan is as fast.
    const MIN_SHAPES: usize = 32;

    fn new(shapes: &[(Shape, f64)]) -> Bins {
        let boxes: Vec<Aabb> = shapes
            .iter()
            .map(|(s, infl)| {
                let (c, r) = s.bounding();
                let (lo, hi) = match *s {
                    Shape::Rect { min, max } => (min, max),
                    Shape::Circle { .. } => (c - Vec2::new(r, r), c + Vec2::new(r, r)),
                };
                let grow = Vec2::new(infl + 1e-6, infl + 1e-6);
                Aabb::new(lo - grow, hi + grow)
            })
            .collect();
        let empty = Bins { boxes: boxes.clone(), origin: Vec2::ZERO, side: 1.0, nx: 0, ny: 0, cells: Vec::new() };
        if boxes.len() < Self::MIN_SHAPES {
            return empty;
        }
        let (mut lo, mut hi) = (boxes[0].min, boxes[0].max);
        for b in &boxes {
            lo = Vec2::new(lo.x.min(b.min.x), lo.y.min(b.min.y));
            hi = Vec2::new(hi.x.max(b.max.x), hi.y.max(b.max.y));
        }
        let size = hi - lo;
        // About one shape per bin, at most 256 bins a side.
        let side = ((size.x * size.y) / boxes.len() as f64).sqrt().max(size.x.max(size.y) / 256.0).max(1e-6);
        let nx = ((size.x / side).ceil() as usize).max(1);
        let ny = ((size.y / side).ceil() as usize).max(1);
        let mut bins = Bins { origin: lo, side, nx, ny, cells: vec![Vec::new(); nx * ny], ..empty };
        for (k, b) in boxes.iter().enumerate() {
            let (x0, y0, x1, y1) = bins.range(b.min, b.max);
            for y in y0..=y1 {
                for x in x0..=x1 {
                    bins.cells[y * nx + x].push(k as u32);
                }
            }
        }
        bins
    }

    /// The bin of `p`, clamped to the grid.
    fn bin(&self, p: Vec2) -> (usize, usize) {
        let at = |v: f64, o: f64, n: usize| (((v - o) / self.side).floor().max(0.0) as usize).min(n - 1);
        (at(p.x, self.origin.x, self.nx), at(p.y, self.origin.y, self.ny))
    }

    /// The bins `lo..hi` meets: the first and last column and row.
    fn range(&self, lo: Vec2, hi: Vec2) -> (usize, usize, usize, usize) {
        let ((x0, y0), (x1, y1)) = (self.bin(lo), self.bin(hi));
        (x0, y0, x1, y1)
    }

    /// Whether `test` holds for every shape whose box meets `lo..hi`.
    fn all_near(&self, lo: Vec2, hi: Vec2, mut test: impl FnMut(usize) -> bool) -> bool {
        let meets = |b: &Aabb| b.min.x <= hi.x && b.max.x >= lo.x && b.min.y <= hi.y && b.max.y >= lo.y;
        if self.cells.is_empty() {
            return (0..self.boxes.len()).all(|k| !meets(&self.boxes[k]) || test(k));
        }
        let (x0, y0, x1, y1) = self.range(lo, hi);
        for y in y0..=y1 {
            for x in x0..=x1 {
                for &k in &self.cells[y * self.nx + x] {
                    let b = &self.boxes[k as usize];
                    if !meets(b) {
                        continue;
                    }
                    // Test it in the first bin of its overlap with the query's box only.
                    let first = self.bin(Vec2::new(b.min.x.max(lo.x), b.min.y.max(lo.y)));
                    if first == (x, y) && !test(k as usize) {
                        return false;
                    }
                }
            }
        }
        true
    }
}

/// A shortest path: its exact length and a polyline that keeps the clearance.
#[derive(Clone, Debug, PartialEq)]
pub struct ShortestPath {
    pub length: f64,
    pub points: Vec<Vec2>,
}

impl Map {
    /// Obstacles inflated by `inflation` for a robot of `radius`. Where the robot's own
    /// start or goal is closer than that to an obstacle (possible when `inflation` adds a
    /// margin beyond `radius + d_safe`), that obstacle is inflated only as far as they allow.
    pub fn new(scenario: &Scenario, radius: f64, inflation: f64, ends: &[Vec2]) -> Map {
        let mut shapes = Vec::new();
        let mut circles = Vec::new();
        for o in &scenario.static_obstacles {
            let room = ends.iter().map(|p| o.shape.sdf(*p)).fold(f64::INFINITY, f64::min);
            let infl = inflation.min(room - 1e-6).max(0.0);
            shapes.push((o.shape, infl));
            match o.shape {
                Shape::Circle { center, radius } => circles.push((center, radius + infl)),
                Shape::Rect { min, max } => {
                    if infl > 0.0 {
                        for c in Aabb::new(min, max).corners() {
                            circles.push((c, infl));
                        }
                    }
                }
            }
        }
        let bins = Bins::new(&shapes);
        Map { shapes, circles, inside: scenario.world.shrunk(radius), bins }
    }

    /// Each static obstacle with the clearance a path must keep from it.
    pub fn shapes(&self) -> &[(Shape, f64)] {
        &self.shapes
    }

    /// The circles paths wrap around (inflated circles, corner circles of rectangles).
    pub fn circles(&self) -> &[(Vec2, f64)] {
        &self.circles
    }

    /// The world inset by the robot's radius: where its centre may go.
    pub fn inside(&self) -> Aabb {
        self.inside
    }

    /// Whether `p` keeps the clearance from everything.
    pub fn point_free(&self, p: Vec2) -> bool {
        self.inside.inner_margin(p) >= -EPS
            && self.bins.all_near(p, p, |k| {
                let (s, infl) = &self.shapes[k];
                s.sdf(p) >= infl - EPS
            })
    }

    /// Whether the straight segment keeps the clearance from everything.
    pub fn segment_free(&self, a: Vec2, b: Vec2) -> bool {
        self.inside.inner_margin(a) >= -EPS
            && self.inside.inner_margin(b) >= -EPS
            && self.bins.all_near(Vec2::new(a.x.min(b.x), a.y.min(b.y)), Vec2::new(a.x.max(b.x), a.y.max(b.y)), |k| {
                let (s, infl) = &self.shapes[k];
                s.segment_sdf(a, b) >= infl - EPS
            })
    }

    /// The arc on circle `k` from `a` to `b` (the shorter way, both on the circle) as the
    /// vertices after `a` up to `b` of a polyline around it: points of tangency found by
    /// bisection, joined through the corners where neighbouring tangent lines meet, so
    /// every edge is tangent to the circle and the polyline never cuts into it.
    fn arc_points(&self, k: usize, a: Vec2, b: Vec2) -> Vec<Vec2> {
        let (c, r) = self.circles[k];
        let unit = |p: Vec2| (p - c).normalized();
        let mut touch = vec![unit(a), unit(b)];
        // 1/cos(δ/2) = √(2 / (1 + cos δ)): how far the corner stands off the circle.
        let standoff = |u: Vec2, w: Vec2| r * ((2.0 / (1.0 + u.dot(w)).max(1e-12)).sqrt() - 1.0);
        while touch.len() < 4096 && touch.windows(2).any(|w| standoff(w[0], w[1]) > ARC_TOLERANCE) {
            let mut next = vec![touch[0]];
            for w in touch.windows(2) {
                if standoff(w[0], w[1]) > ARC_TOLERANCE {
                    let mid = w[0] + w[1];
                    next.push(if mid.norm() > 1e-12 { mid.normalized() } else { w[0].perp() });
                }
                next.push(w[1]);
            }
            touch = next;
        }
        let mut pts = Vec::with_capacity(touch.len());
        for w in touch.windows(2) {
            pts.push(c + (w[0] + w[1]) * (r / (1.0 + w[0].dot(w[1]))));
        }
        pts.push(b);
        pts
    }

    fn arc_free(&self, k: usize, a: Vec2, b: Vec2) -> bool {
        let mut prev = a;
        for p in self.arc_points(k, a, b) {
            if !self.segment_free(prev, p) {
                return false;
            }
            prev = p;
        }
        true
    }

    /// The shortest collision-free path from `s` to `g`, or `None` when there is none.
    ///
    /// One function: the search on the visibility graph and its lazily built edges share
    /// the open list and the per-node state; split, every part would take them all.
    pub fn shortest(&self, s: Vec2, g: Vec2) -> Option<ShortestPath> {
        if self.segment_free(s, g) {
            return Some(ShortestPath { length: s.dist(g), points: vec![s, g] });
        }
        // Nodes: 0 = s, 1 = g, then tangent points, each on one circle.
        let mut nodes: Vec<(Vec2, Option<usize>)> = vec![(s, None), (g, None)];
        let mut edges: Vec<Vec<(usize, f64, Option<usize>)>> = vec![Vec::new(), Vec::new()];
        let add_node = |nodes: &mut Vec<(Vec2, Option<usize>)>, edges: &mut Vec<Vec<_>>, p: Vec2, k: usize| {
            nodes.push((p, Some(k)));
            edges.push(Vec::new());
            nodes.len() - 1
        };
        let segment = |nodes: &mut Vec<(Vec2, Option<usize>)>,
                       edges: &mut Vec<Vec<(usize, f64, Option<usize>)>>,
                       a: usize,
                       b: usize| {
            let (pa, pb) = (nodes[a].0, nodes[b].0);
            if self.segment_free(pa, pb) {
                let d = pa.dist(pb);
                edges[a].push((b, d, None));
                edges[b].push((a, d, None));
            }
        };
        // Tangents from the start and the goal to each circle.
        for (end, node) in [(s, 0usize), (g, 1usize)] {
            for (k, &(c, r)) in self.circles.iter().enumerate() {
                for t in point_tangents(end, c, r) {
                    if self.point_free(t) {
                        let id = add_node(&mut nodes, &mut edges, t, k);
                        segment(&mut nodes, &mut edges, node, id);
                    }
                }
            }
        }
        // Tangents between every two circles.
        for i in 0..self.circles.len() {
            for j in (i + 1)..self.circles.len() {
                let (ci, ri) = self.circles[i];
                let (cj, rj) = self.circles[j];
                for (pi, pj) in bitangents(ci, ri, cj, rj) {
                    if self.point_free(pi) && self.point_free(pj) && self.segment_free(pi, pj) {
                        let a = add_node(&mut nodes, &mut edges, pi, i);
                        let b = add_node(&mut nodes, &mut edges, pj, j);
                        let d = pi.dist(pj);
                        edges[a].push((b, d, None));
                        edges[b].push((a, d, None));
                    }
                }
            }
        }
        // Arcs between neighbouring tangent points on each circle.
        for k in 0..self.circles.len() {
            let (c, r) = self.circles[k];
            let mut on: Vec<(f64, usize)> = nodes
                .iter()
                .enumerate()
                .filter(|(_, (_, kk))| *kk == Some(k))
                .map(|(id, (p, _))| (portable_atan2(p.y - c.y, p.x - c.x), id))
                .collect();
            if on.len() < 2 {
                continue;
            }
            on.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            for w in 0..on.len() {
                let (a0, ia) = on[w];
                let (b0, ib) = on[(w + 1) % on.len()];
                let mut sweep = b0 - a0;
                if w + 1 == on.len() {
                    sweep += 2.0 * std::f64::consts::PI;
                }
                // An arc of half a circle or more between neighbours is left out: a shortest
                // path wraps a single convex obstacle by less than half a turn. Points that
                // coincide (tangents of collinear circles) are joined at no cost.
                if sweep < 0.0 || sweep >= std::f64::consts::PI {
                    continue;
                }
                let (pa, pb) = (nodes[ia].0, nodes[ib].0);
                if self.arc_free(k, pa, pb) {
                    let d = r * sweep;
                    edges[ia].push((ib, d, Some(k)));
                    edges[ib].push((ia, d, Some(k)));
                }
            }
        }
        let (route, cost) =
            dijkstra(&0usize, |&n| edges[n].iter().map(|&(m, d, _)| (m, Cost(d))).collect::<Vec<_>>(), |&n| n == 1)?;
        let mut points = vec![s];
        for w in route.windows(2) {
            let (a, b) = (w[0], w[1]);
            let arc = edges[a].iter().filter(|e| e.0 == b).min_by(|x, y| x.1.total_cmp(&y.1)).and_then(|e| e.2);
            match arc {
                Some(k) => points.extend(self.arc_points(k, nodes[a].0, nodes[b].0)),
                None => points.push(nodes[b].0),
            }
        }
        points.dedup();
        Some(ShortestPath { length: cost.0, points })
    }
}

/// The arc of circle (`c`, `r`) from `a` to `b` (both on it, the shorter way) as the
/// vertices after `a` up to `b` of a polyline around it, as [`Map`] draws arcs, but split
/// at least once and until every edge is at most `max_len` long: the polyline of a
/// roadmap that robots drive at speed, where a single corner between two half edges
/// would ask twice the turning acceleration of the circle itself.
pub fn arc_polyline(c: Vec2, r: f64, a: Vec2, b: Vec2, max_len: f64) -> Vec<Vec2> {
    let unit = |p: Vec2| (p - c).normalized();
    let mut touch = vec![unit(a), unit(b)];
    let standoff = |u: Vec2, w: Vec2| r * ((2.0 / (1.0 + u.dot(w)).max(1e-12)).sqrt() - 1.0);
    // Half the edge between the corners around two touch points: r · tan(gap / 2).
    let half = |u: Vec2, w: Vec2| r * u.cross(w).abs() / (1.0 + u.dot(w)).max(1e-12);
    let split = |u: Vec2, w: Vec2| standoff(u, w) > ARC_TOLERANCE || 2.0 * half(u, w) > max_len;
    let mut first = true;
    while touch.len() < 4096 && (first || touch.windows(2).any(|w| split(w[0], w[1]))) {
        let mut next = vec![touch[0]];
        for w in touch.windows(2) {
            if first || split(w[0], w[1]) {
                let mid = w[0] + w[1];
                next.push(if mid.norm() > 1e-12 { mid.normalized() } else { w[0].perp() });
            }
            next.push(w[1]);
        }
        touch = next;
        first = false;
    }
    let mut pts = Vec::with_capacity(touch.len());
    for w in touch.windows(2) {
        pts.push(c + (w[0] + w[1]) * (r / (1.0 + w[0].dot(w[1]))));
    }
    pts.push(b);
    pts
}

/// Points where the lines through `p` tangent to circle (`c`, `r`) touch it (none if `p`
/// is inside; `p` itself if it is on the circle).
pub fn point_tangents(p: Vec2, c: Vec2, r: f64) -> Vec<Vec2> {
    let w = p - c;
    let d = w.norm();
    if d < r - 1e-9 {
        return Vec::new();
    }
    if d <= r + 1e-9 {
        return vec![p];
    }
    let u = w / d;
    let cos = r / d;
    let sin = (1.0 - cos * cos).max(0.0).sqrt();
    vec![c + (u * cos + u.perp() * sin) * r, c + (u * cos - u.perp() * sin) * r]
}

/// The tangent segments between two circles: outer ones always (unless one circle holds
/// the other), inner ones when the circles are apart. Each as (point on 1, point on 2).
pub fn bitangents(c1: Vec2, r1: f64, c2: Vec2, r2: f64) -> Vec<(Vec2, Vec2)> {
    let d = c1.dist(c2);
    let mut out = Vec::new();
    if d <= 1e-12 {
        return out;
    }
    let u = (c2 - c1) / d;
    // Outer: normal n with n·u = (r1 − r2)/d, both points on the same side.
    let cos = (r1 - r2) / d;
    if cos.abs() <= 1.0 {
        let sin = (1.0 - cos * cos).sqrt();
        for sgn in [1.0, -1.0] {
            let n = u * cos + u.perp() * (sgn * sin);
            out.push((c1 + n * r1, c2 + n * r2));
        }
    }
    // Inner: n·u = (r1 + r2)/d, points on opposite sides.
    let cos = (r1 + r2) / d;
    if cos <= 1.0 {
        let sin = (1.0 - cos * cos).sqrt();
        for sgn in [1.0, -1.0] {
            let n = u * cos + u.perp() * (sgn * sin);
            out.push((c1 + n * r1, c2 - n * r2));
        }
    }
    out
}

/// The most circles (static circles, and four per rectangle) the tangent graph is built
/// for: its bitangents grow with their square and each is checked against every obstacle,
/// so beyond this a graph (the lower bounds', prioritized planning's roadmap) takes minutes.
/// Grid maps usually have more.
pub const MAX_CIRCLES: usize = 1000;

/// The circles a tangent graph of `scenario` wraps: each static circle, and the four
/// corners of each rectangle.
pub fn circle_count(scenario: &Scenario) -> usize {
    scenario.static_obstacles.iter().map(|o| if matches!(o.shape, Shape::Circle { .. }) { 1 } else { 4 }).sum()
}

/// Both lower bounds on the total distance of `scenario`; `control` is checked before each
/// robot's shortest path.
pub fn bounds(scenario: &Scenario, control: &Control) -> Result<Bounds, Stop> {
    let circles = circle_count(scenario);
    if circles > MAX_CIRCLES {
        let straight = scenario.robots.iter().map(|r| r.start.dist(r.goal)).sum();
        let robots = scenario.robots.iter().map(|r| (r.start.dist(r.goal), None)).collect();
        let skipped = Some(format!(
            "not computed: the tangent graph would wrap {circles} circles (static circles and rectangle corners), more than {MAX_CIRCLES}"
        ));
        return Ok(Bounds { straight, shortest: None, robots, skipped });
    }
    // Each robot's bound is its own search, so they run on every core; the sums below are
    // taken in the robots' order, so the figures do not depend on the threads.
    let robots = scenario
        .robots
        .par_iter()
        .enumerate()
        .map(|(i, r)| {
            control.check()?;
            let map = Map::new(scenario, r.params.radius, scenario.inflation(i), &[r.start, r.goal]);
            Ok((r.start.dist(r.goal), map.shortest(r.start, r.goal).map(|p| p.length)))
        })
        .collect::<Result<Vec<_>, Stop>>()?;
    let straight = robots.iter().map(|r| r.0).sum();
    let shortest = robots.iter().map(|r| r.1).sum::<Option<f64>>();
    Ok(Bounds { straight, shortest, robots, skipped: None })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::with_world;

    fn one(rest: &str) -> (Scenario, Map) {
        let sc = with_world(
            40.0,
            20.0,
            &format!("[[robots]]\nid = \"R1\"\nstart = [2.0, 10.0]\ngoal = [38.0, 10.0]\n{rest}"),
        );
        let r = &sc.robots[0];
        let map = Map::new(&sc, 1.0, 2.0, &[r.start, r.goal]);
        (sc, map)
    }

    #[test]
    fn free_space_is_the_straight_line() {
        let (sc, map) = one("");
        let p = map.shortest(sc.robots[0].start, sc.robots[0].goal).unwrap();
        assert_eq!(p, ShortestPath { length: 36.0, points: vec![Vec2::new(2.0, 10.0), Vec2::new(38.0, 10.0)] });
    }

    #[test]
    fn around_one_circle_is_tangent_arc_tangent() {
        // Circle of radius 3 at (20, 10), inflated to 5, on the straight line.
        let (sc, map) = one("[[static_obstacles]]\nshape = \"circle\"\ncenter = [20.0, 10.0]\nradius = 3.0\n");
        let p = map.shortest(sc.robots[0].start, sc.robots[0].goal).unwrap();
        // Two tangents of √(18² − 5²) and the arc between the tangent points: each tangent
        // point is at angle acos(5/18) from the axis, so the arc spans π − 2·acos(5/18).
        let tangent = (18.0f64 * 18.0 - 25.0).sqrt();
        let arc = 5.0 * (std::f64::consts::PI - 2.0 * (5.0f64 / 18.0).acos());
        assert!((p.length - (2.0 * tangent + arc)).abs() < 1e-9, "{} vs {}", p.length, 2.0 * tangent + arc);
        // The polyline keeps the clearance and is a little longer than the exact length.
        let poly: f64 = p.points.windows(2).map(|w| w[0].dist(w[1])).sum();
        assert!(poly >= p.length && poly < p.length + 0.05, "{poly}");
        for w in p.points.windows(2) {
            assert!(sc.static_obstacles[0].shape.segment_sdf(w[0], w[1]) >= 2.0 - 1e-6);
        }
    }

    #[test]
    fn around_a_rectangle_wraps_its_rounded_corners() {
        // Rectangle 18..22 × 6..14 inflated by 2: the way round passes the corner circles
        // at (18, 14) and (22, 14) (or mirrored below): tangent, quarter-ish arc, the top
        // edge (4 long), arc, tangent.
        let (sc, map) = one("[[static_obstacles]]\nshape = \"rect\"\nmin = [18.0, 6.0]\nmax = [22.0, 14.0]\n");
        let p = map.shortest(sc.robots[0].start, sc.robots[0].goal).unwrap();
        // From (2, 10) to circle (18, 14) r 2: tangent length √(16² + 4² − 4).
        let t = (256.0f64 + 16.0 - 4.0).sqrt();
        // Seen from the corner the start lies at angle φ (left and down, taken in (π/2, 2π));
        // the tangent point is β = acos(2 / d) from it towards the top, and the arc runs
        // from there to the top of the circle (π/2).
        let phi = portable_atan2(10.0 - 14.0, 2.0 - 18.0) + 2.0 * std::f64::consts::PI;
        let d = (256.0f64 + 16.0).sqrt();
        let sweep = phi - (2.0 / d).acos() - std::f64::consts::FRAC_PI_2;
        let expected = 2.0 * t + 2.0 * 2.0 * sweep + 4.0;
        assert!((p.length - expected).abs() < 1e-6, "{} vs {expected}", p.length);
        // Not the bounding circle's way: that would be longer.
        assert!(p.points.iter().all(|q| sc.static_obstacles[0].shape.sdf(*q) >= 2.0 - 1e-6));
    }

    #[test]
    fn collinear_circles_share_their_tangent_points() {
        // Regression: three circles on one line give coincident tangent points on the middle
        // one; they must stay connected, or the path around the first two is lost.
        let sc = with_world(
            200.0,
            200.0,
            "[[robots]]\nid = \"R1\"\nstart = [70.0, 170.0]\ngoal = [70.0, 90.0]\n[[static_obstacles]]\nshape = \"circle\"\ncenter = [70.0, 110.0]\nradius = 3.0\n[[static_obstacles]]\nshape = \"circle\"\ncenter = [70.0, 150.0]\nradius = 3.0\n[[static_obstacles]]\nshape = \"circle\"\ncenter = [70.0, 20.0]\nradius = 3.0\n",
        );
        let r = &sc.robots[0];
        let p = Map::new(&sc, 1.0, 2.0, &[r.start, r.goal]).shortest(r.start, r.goal).unwrap();
        // Tangent from the start to the first circle (√(20² − 5²)), half its way round to the
        // shared side line, 40 along it, and the same at the second circle to the goal.
        let t = (400.0f64 - 25.0).sqrt();
        let arc = 5.0 * (std::f64::consts::FRAC_PI_2 - (5.0f64 / 20.0).acos());
        assert!((p.length - (2.0 * t + 2.0 * arc + 40.0)).abs() < 1e-9, "{}", p.length);
    }

    #[test]
    fn wall_of_obstacles_has_no_path() {
        let (sc, map) = one("[[static_obstacles]]\nshape = \"rect\"\nmin = [18.0, 0.0]\nmax = [22.0, 20.0]\n");
        assert_eq!(map.shortest(sc.robots[0].start, sc.robots[0].goal), None);
        let b = bounds(&sc, &Control::NONE).unwrap();
        assert_eq!(b.straight, 36.0);
        assert_eq!(b.shortest, None);
    }
}
