//! Where starts and goals may be: every robot's disk inside the world and `radius + d_safe`
//! clear of every static obstacle, two starts (or two goals) at least D_min apart.
//!
//! A file of 10,000 robots on a map of tens of thousands of blocked rectangles would cost
//! 10^8 distance checks robot by robot and obstacle by obstacle, and 5·10^7 per pair of
//! starts: so both checks first look up the candidates in a grid of bins ([`Bins`]), and
//! only those nearer than the largest distance that can matter are measured. The bins
//! only choose candidates; every check and message is the one a check of every pair gives,
//! in the same order.

use super::raw::{Raw, RawRobot};
use super::reader::{Reader, round4};
use crate::geom::{Aabb, Shape, Vec2};

/// A uniform grid of square bins over a box, each listing the items whose (widened) boxes
/// meet it, in the order they were added. A point's bin lists every item whose box holds
/// the point; points and boxes outside the grid fall into its edge bins, so a lookup never
/// misses an item.
pub(crate) struct Bins {
    origin: Vec2,
    size: f64,
    nx: usize,
    ny: usize,
    /// Bin `b` lists `items[start[b]..start[b + 1]]` (compressed rows).
    start: Vec<u32>,
    items: Vec<u32>,
}

/// At most this many bins per item and lookup (and never more than [`MAX_BINS`]): enough that
/// a bin holds about one item, few enough that empty bins cost little.
const BINS_PER_ITEM: usize = 4;
const MAX_BINS: usize = 1 << 22;
/// At most this many entries per bin on average over all the bins' lists.
const MAX_ENTRIES_PER_ITEM: usize = 16;

impl Bins {
    /// Bins over `extent` for `boxes` (item `k` is `boxes[k]`), at least `min_size` wide, for
    /// about `lookups` lookups.
    pub(crate) fn new(extent: Aabb, min_size: f64, boxes: &[Aabb], lookups: usize) -> Bins {
        let span = extent.size();
        let area = (span.x * span.y).max(f64::MIN_POSITIVE);
        let target = (BINS_PER_ITEM * (boxes.len() + lookups)).clamp(1, MAX_BINS);
        let mut size = min_size.max((area / target as f64).sqrt());
        if !(size.is_finite() && size > 0.0) {
            size = 1.0;
        }
        let count = |len: f64, size: f64| ((len / size).ceil() as usize).max(1);
        let (mut nx, mut ny) = (count(span.x, size), count(span.y, size));
        // A long thin world can ask for too many bins, and boxes much larger than a bin
        // would be filed in too many: grow the bins until both fit.
        let entries = |size: f64, nx: usize, ny: usize| -> usize {
            let span = |lo: f64, hi: f64, o: f64, n: usize| index(hi - o, size, n) - index(lo - o, size, n) + 1;
            boxes
                .iter()
                .map(|b| span(b.min.x, b.max.x, extent.min.x, nx) * span(b.min.y, b.max.y, extent.min.y, ny))
                .fold(0usize, usize::saturating_add)
        };
        while nx.saturating_mul(ny) > MAX_BINS || entries(size, nx, ny) > MAX_ENTRIES_PER_ITEM * target {
            size *= 2.0;
            (nx, ny) = (count(span.x, size), count(span.y, size));
        }
        let cells = |b: &Aabb, f: &mut dyn FnMut(usize)| for_each_bin(extent.min, size, nx, ny, b, f);
        // Two passes: count the items of each bin, then file them in the order given.
        let mut start = vec![0u32; nx * ny + 1];
        for b in boxes {
            cells(b, &mut |k| start[k + 1] += 1);
        }
        for k in 1..start.len() {
            start[k] += start[k - 1];
        }
        let mut items = vec![0u32; start[nx * ny] as usize];
        let mut fill = start.clone();
        for (i, b) in boxes.iter().enumerate() {
            cells(b, &mut |k| {
                items[fill[k] as usize] = i as u32;
                fill[k] += 1;
            });
        }
        Bins { origin: extent.min, size, nx, ny, start, items }
    }

    /// The items whose boxes may hold `p`, in the order they were added.
    pub(crate) fn at(&self, p: Vec2) -> &[u32] {
        let (x, y) = (index(p.x - self.origin.x, self.size, self.nx), index(p.y - self.origin.y, self.size, self.ny));
        let k = y * self.nx + x;
        &self.items[self.start[k] as usize..self.start[k + 1] as usize]
    }
}

/// The bin of offset `d` along an axis of `n` bins of `size`, clamped to the grid (NaN to
/// the first).
fn index(d: f64, size: f64, n: usize) -> usize {
    let i = (d / size).floor();
    if i >= 0.0 { (i as usize).min(n - 1) } else { 0 }
}

fn for_each_bin(origin: Vec2, size: f64, nx: usize, ny: usize, b: &Aabb, f: &mut dyn FnMut(usize)) {
    let (x0, x1) = (index(b.min.x - origin.x, size, nx), index(b.max.x - origin.x, size, nx));
    let (y0, y1) = (index(b.min.y - origin.y, size, ny), index(b.max.y - origin.y, size, ny));
    for y in y0..=y1 {
        for x in x0..=x1 {
            f(y * nx + x);
        }
    }
}

/// The box of `shape` widened by `by` (and a little more, so that rounding in the lookup
/// can only add candidates).
fn widened(shape: &Shape, by: f64) -> Aabb {
    let (lo, hi) = match *shape {
        Shape::Circle { center, radius } => (center - Vec2::new(radius, radius), center + Vec2::new(radius, radius)),
        Shape::Rect { min, max } => (min, max),
    };
    point_box(lo, hi, by)
}

fn point_box(lo: Vec2, hi: Vec2, by: f64) -> Aabb {
    let scale = lo.x.abs().max(lo.y.abs()).max(hi.x.abs()).max(hi.y.abs());
    let by = by + 1e-9 * (1.0 + scale);
    Aabb::new(lo - Vec2::new(by, by), hi + Vec2::new(by, by))
}

/// Starts and goals: every robot's disk inside the world and `radius + d_safe` clear of
/// every static obstacle, two starts (or two goals) at least D_min apart; dynamic
/// obstacles start and end inside the world.
pub(super) fn check_placement(r: &mut Reader, raw: &Raw, world: &Aabb, d_safe: f64) {
    let largest = raw.robots.iter().filter_map(|rr| rr.radius).fold(0.0, f64::max);
    check_world_and_obstacles(r, raw, world, d_safe, largest);
    for what in ["start", "goal"] {
        check_spacing(r, raw, world, d_safe, largest, what);
    }
    for (at, entry, d) in &raw.dynamics {
        for (what, p) in [("start", d.start), ("goal", d.goal)] {
            if !world.contains(p) {
                r.problem(
                    Some(*at),
                    format!("{entry}.{what}"),
                    format!("[{}, {}] is outside the world; move it inside", p.x, p.y),
                );
            }
        }
    }
}

/// Each start and goal inside the world and `radius + d_safe` clear of every static
/// obstacle (the file's, then the grid's), the obstacles looked up in bins.
fn check_world_and_obstacles(r: &mut Reader, raw: &Raw, world: &Aabb, d_safe: f64, largest: f64) {
    let corner = |b: Vec2| [b.x, b.y];
    let mut shapes: Vec<Shape> = raw.statics.iter().map(|(_, _, shape)| *shape).collect();
    let files = shapes.len();
    if let Some((_, obstacles, _)) = &raw.grid {
        shapes.extend(obstacles.iter().map(|o| o.shape));
    }
    let reach = largest + d_safe;
    let boxes: Vec<Aabb> = shapes.iter().map(|s| widened(s, reach)).collect();
    let bins = Bins::new(*world, reach, &boxes, 2 * raw.robots.len());
    let name = |k: usize| match &raw.grid {
        Some((g, obstacles, _)) if k >= files => format!("the blocked {} of {}", obstacles[k - files].id, g.path),
        _ => raw.statics[k].1.clone(),
    };
    for rr in &raw.robots {
        let (Some(start), Some(goal), Some(radius)) = (rr.start, rr.goal, rr.radius) else { continue };
        for (what, p, at) in [("start", start, rr.start_at), ("goal", goal, rr.goal_at)] {
            if world.inner_margin(p) < radius {
                let message = format!(
                    "[{}, {}] puts the robot's disk (radius {radius}) outside the world {:?}..{:?}; move it at least {radius} inside",
                    p.x,
                    p.y,
                    corner(world.min),
                    corner(world.max)
                );
                r.problem(Some(at), format!("{}.{what}", rr.entry), message);
            }
            for &k in bins.at(p) {
                let d = shapes[k as usize].sdf(p);
                if d < radius + d_safe {
                    let message = format!(
                        "[{}, {}] is {} from {}, closer than radius + d_safe = {}; move it away from the obstacle",
                        p.x,
                        p.y,
                        round4(d),
                        name(k as usize),
                        radius + d_safe
                    );
                    r.problem(Some(at), format!("{}.{what}", rr.entry), message);
                }
            }
        }
    }
}

/// Two starts (or two goals, `what`) at least D_min apart: each robot's end against those
/// of the robots before it that the bins find within the largest D_min.
fn check_spacing(r: &mut Reader, raw: &Raw, world: &Aabb, d_safe: f64, largest: f64, what: &str) {
    let end = |rr: &RawRobot| if what == "start" { (rr.start, rr.start_at) } else { (rr.goal, rr.goal_at) };
    let reach = 2.0 * largest + d_safe;
    // Robots whose end or radius could not be read take no part (their own problem is
    // reported); they keep their place in the numbering.
    let known: Vec<(usize, Vec2, f64)> =
        raw.robots.iter().enumerate().filter_map(|(i, rr)| Some((i, end(rr).0?, rr.radius?))).collect();
    let boxes: Vec<Aabb> = known.iter().map(|&(_, p, _)| point_box(p, p, reach)).collect();
    let bins = Bins::new(*world, reach, &boxes, known.len());
    let mut later = Vec::new();
    // Pairs in the order of a check of every pair: by the first robot, then the second.
    for (k, &(i, pa, ra)) in known.iter().enumerate() {
        later.clear();
        // Bins list items in the order they were added: already ascending.
        later.extend(bins.at(pa).iter().map(|&m| m as usize).filter(|&m| m > k));
        for &m in &later {
            let (j, pb, rb) = known[m];
            let dmin = ra + rb + d_safe;
            let d = pa.dist(pb);
            if d < dmin {
                let (a, b) = (&raw.robots[i], &raw.robots[j]);
                let message = format!(
                    "is {} from the {what} of {}, closer than D_min = {dmin}; place the two {what}s at least {dmin} apart",
                    round4(d),
                    a.entry
                );
                r.problem(Some(end(b).1), format!("{}.{what}", b.entry), message);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The checks of every robot against every obstacle and every pair of robots, as they
    /// were before the bins: the reference the binned checks must equal.
    fn all_pairs(r: &mut Reader, raw: &Raw, world: &Aabb, d_safe: f64) {
        for rr in &raw.robots {
            let (Some(start), Some(goal), Some(radius)) = (rr.start, rr.goal, rr.radius) else { continue };
            for (what, p, at) in [("start", start, rr.start_at), ("goal", goal, rr.goal_at)] {
                if world.inner_margin(p) < radius {
                    r.problem(Some(at), format!("{}.{what}", rr.entry), "outside");
                }
                let grid = raw.grid.iter().flat_map(|(g, obstacles, _)| {
                    obstacles.iter().map(move |o| (format!("the blocked {} of {}", o.id, g.path), o.shape))
                });
                let file = raw.statics.iter().map(|(_, e, shape)| (e.clone(), *shape));
                for (oentry, shape) in file.chain(grid) {
                    let d = shape.sdf(p);
                    if d < radius + d_safe {
                        r.problem(Some(at), format!("{}.{what}", rr.entry), format!("{} {oentry}", round4(d)));
                    }
                }
            }
        }
        for what in ["start", "goal"] {
            let end = |rr: &RawRobot| if what == "start" { (rr.start, rr.start_at) } else { (rr.goal, rr.goal_at) };
            for i in 0..raw.robots.len() {
                for j in (i + 1)..raw.robots.len() {
                    let (a, b) = (&raw.robots[i], &raw.robots[j]);
                    let ((pa, _), (pb, at)) = (end(a), end(b));
                    let (Some(pa), Some(pb), Some(ra), Some(rb)) = (pa, pb, a.radius, b.radius) else { continue };
                    if pa.dist(pb) < ra + rb + d_safe {
                        r.problem(
                            Some(at),
                            format!("{}.{what}", b.entry),
                            format!("{} {}", round4(pa.dist(pb)), a.entry),
                        );
                    }
                }
            }
        }
    }

    /// Deterministic numbers in [0, 1) (xorshift64*).
    struct Rng(u64);

    impl Rng {
        fn unit(&mut self) -> f64 {
            self.0 ^= self.0 >> 12;
            self.0 ^= self.0 << 25;
            self.0 ^= self.0 >> 27;
            (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// `n` robots of mixed radii (one robot's radius and one goal unknown) and obstacles of
    /// both shapes crowded into a 30 x 20 world, some of them partly outside it.
    fn crowded(n: usize, seed: u64) -> Raw {
        let mut g = Rng(seed);
        let point = |g: &mut Rng| Vec2::new(g.unit() * 34.0 - 2.0, g.unit() * 24.0 - 2.0);
        let robots = (0..n)
            .map(|i| RawRobot {
                at: 10 * i,
                entry: format!("robots[{i}]"),
                id: Some(format!("R{i}")),
                start: Some(point(&mut g)),
                goal: if i == 7 { None } else { Some(point(&mut g)) },
                start_at: 10 * i + 1,
                goal_at: 10 * i + 2,
                radius: if i == 3 { None } else { Some(0.2 + g.unit() * if i % 50 == 0 { 2.0 } else { 0.5 }) },
                max_speed: Some(1.0),
                max_accel: Some(1.0),
                drive: Some(crate::scenario::Drive::Omni),
            })
            .collect();
        let statics = (0..40)
            .map(|k| {
                let c = point(&mut g);
                let shape = if k % 2 == 0 {
                    Shape::Circle { center: c, radius: g.unit() * 3.0 }
                } else {
                    Shape::Rect { min: c, max: c + Vec2::new(g.unit() * 6.0, g.unit() * 0.5) }
                };
                (10 * n + k, format!("static_obstacles[{k}]"), shape)
            })
            .collect();
        Raw { robots, statics, dynamics: Vec::new(), grid: None }
    }

    #[test]
    fn binned_checks_find_what_checking_every_pair_finds_in_the_same_order() {
        let world = Aabb::new(Vec2::ZERO, Vec2::new(30.0, 20.0));
        for (n, seed, d_safe) in [(60, 1, 0.3), (300, 2, 0.0), (300, 3, 1.5), (1, 4, 0.1)] {
            let raw = crowded(n, seed);
            let (mut binned, mut reference) = (Reader::new(""), Reader::new(""));
            check_world_and_obstacles(&mut binned, &raw, &world, d_safe, 2.2);
            for what in ["start", "goal"] {
                check_spacing(&mut binned, &raw, &world, d_safe, 2.2, what);
            }
            all_pairs(&mut reference, &raw, &world, d_safe);
            // Same problems (entry, and the distance and other party the message names), in
            // the same order.
            let key = |p: &(usize, crate::input::Problem)| (p.0, p.1.entry.clone());
            let keys = |r: &Reader| r.problems.iter().map(key).collect::<Vec<_>>();
            assert_eq!(keys(&binned), keys(&reference), "n {n} seed {seed}");
            assert!(reference.problems.len() > n / 10 || n == 1, "the case is crowded: {}", reference.problems.len());
            for ((_, b), (_, r)) in binned.problems.iter().zip(&reference.problems) {
                let words: Vec<&str> = r.message.split(' ').collect();
                if words.len() == 2 {
                    assert!(b.message.contains(&format!("is {} from ", words[0])), "{} / {}", b.message, r.message);
                    assert!(b.message.contains(words[1]), "{} / {}", b.message, r.message);
                }
            }
        }
    }

    #[test]
    fn a_point_finds_every_box_that_holds_it_even_outside_the_grid() {
        let extent = Aabb::new(Vec2::ZERO, Vec2::new(10.0, 10.0));
        let boxes = [
            Aabb::new(Vec2::new(-5.0, -5.0), Vec2::new(-1.0, -1.0)),
            Aabb::new(Vec2::new(2.0, 2.0), Vec2::new(3.0, 3.0)),
            Aabb::new(Vec2::new(-100.0, 4.0), Vec2::new(100.0, 4.5)),
        ];
        let bins = Bins::new(extent, 0.5, &boxes, 10);
        assert!(bins.nx > 1 && bins.ny > 1, "{} x {}", bins.nx, bins.ny);
        assert!(bins.at(Vec2::new(-3.0, -3.0)).contains(&0));
        assert!(bins.at(Vec2::new(2.5, 2.5)).contains(&1));
        assert!(bins.at(Vec2::new(50.0, 4.2)).contains(&2));
        assert!(bins.at(Vec2::new(7.0, 9.0)).is_empty());
        // A box far larger than the bins grows them rather than fill millions of lists.
        let huge = vec![Aabb::new(Vec2::new(-1e6, -1e6), Vec2::new(1e6, 1e6)); 100];
        let bins = Bins::new(Aabb::new(Vec2::ZERO, Vec2::new(1e4, 1e4)), 1.0, &huge, 10_000);
        assert!(bins.items.len() <= MAX_ENTRIES_PER_ITEM * BINS_PER_ITEM * 10_100, "{}", bins.items.len());
        assert_eq!(bins.at(Vec2::new(5.0, 5.0)).len(), 100);
    }
}
