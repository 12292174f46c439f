//! When a robot is where along its path: the execution timing model and timed plans.
//!
//! A [`Trajectory`] is a list of pieces of constant acceleration along straight segments.
//! Two sources build one:
//! - [`Trajectory::profiled`], the timing model for paths without `times`: leave the start
//!   at rest at step 0, accelerate at a fraction of `max_accel` to a cruise speed that is a
//!   fraction of `max_speed` (the controller keeps the rest as headroom to correct), slow
//!   down before corners so that turning needs at most one step of `max_accel`, stop at the
//!   goal and hold there;
//! - [`Trajectory::timed`], for plans that carry `times`: constant velocity between
//!   consecutive waypoints, waiting where a waypoint repeats;
//! - [`Trajectory::timed_stops`], for timed plans whose robots stop at every waypoint
//!   ([`Motion::StopAtWaypoints`]): each segment from rest to rest, half accelerating and
//!   half braking.
//!
//! The sound objective samples these trajectories and the simulator's controller tracks
//! them, so planner and simulator can never disagree on the timing.

use crate::geom::Vec2;
use crate::plan::{Motion, RobotPlan};
use crate::scenario::RobotParams;

/// The timing model's fixed settings. They are constants, not options, because a plan
/// without `times` must mean the same trajectory to every planner and every simulator run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TimingModel {
    /// Cruise speed as a fraction of `max_speed`.
    pub cruise_fraction: f64,
    /// Acceleration as a fraction of `max_accel`.
    pub accel_fraction: f64,
    /// At a corner the velocity turns at once; its change may be at most this many steps
    /// of `max_accel`, which caps the speed through sharp turns.
    pub corner_steps: f64,
}

impl TimingModel {
    pub const DEFAULT: TimingModel = TimingModel { cruise_fraction: 0.8, accel_fraction: 0.8, corner_steps: 1.0 };
}

/// A stretch of constant acceleration along a straight line, from `t0` to the next piece.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Piece {
    t0: f64,
    p0: Vec2,
    dir: Vec2,
    v0: f64,
    a: f64,
}

impl Piece {
    fn at(&self, t: f64) -> (Vec2, Vec2) {
        let tau = t - self.t0;
        let s = self.v0 * tau + 0.5 * self.a * tau * tau;
        (self.p0 + self.dir * s, self.dir * (self.v0 + self.a * tau))
    }
}

/// A robot's reference motion: position and velocity at any time, holding at the end.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Trajectory {
    pieces: Vec<Piece>,
    start: Vec2,
    end: Vec2,
    end_time: f64,
    /// Time at which the robot is at each waypoint of the path it was built from.
    knot_times: Vec<f64>,
}

impl Trajectory {
    /// The timing model applied to `path` (see the module documentation).
    pub fn profiled(path: &[Vec2], params: &RobotParams) -> Trajectory {
        let mut t = Trajectory::default();
        t.set_profiled(path, params, &TimingModel::DEFAULT, &mut Vec::new());
        t
    }

    /// The trajectory of a plan entry: timed when it has `times`, profiled otherwise.
    pub fn for_plan(rp: &RobotPlan, params: &RobotParams) -> Trajectory {
        match (&rp.times, rp.motion) {
            (Some(times), Motion::ConstantVelocity) => Trajectory::timed(&rp.waypoints, times),
            (Some(times), Motion::StopAtWaypoints) => Trajectory::timed_stops(&rp.waypoints, times),
            (None, _) => Trajectory::profiled(&rp.waypoints, params),
        }
    }

    /// Rebuilds `self` in place as the timing model on `path`, reusing its memory;
    /// `speeds` is scratch space. Hot loops call this instead of [`Trajectory::profiled`].
    pub fn set_profiled(&mut self, path: &[Vec2], params: &RobotParams, model: &TimingModel, speeds: &mut Vec<f64>) {
        self.pieces.clear();
        self.knot_times.clear();
        let n = path.len();
        self.start = path[0];
        self.end = path[n - 1];
        let v_c = model.cruise_fraction * params.max_speed;
        let a = model.accel_fraction * params.max_accel;
        let corner_dv = model.corner_steps * params.max_accel;

        // Speed caps at the waypoints: rest at both ends and wherever the path doubles
        // back on itself or repeats a point, a corner limit elsewhere.
        speeds.clear();
        speeds.resize(n, v_c);
        speeds[0] = 0.0;
        speeds[n - 1] = 0.0;
        for k in 1..n.saturating_sub(1) {
            let u = (path[k] - path[k - 1]).normalized();
            let w = (path[k + 1] - path[k]).normalized();
            if u == Vec2::ZERO || w == Vec2::ZERO {
                speeds[k] = 0.0;
                continue;
            }
            let turn = (w - u).norm(); // |Δv| per unit of speed = 2 sin(θ/2)
            if turn > 0.0 {
                speeds[k] = speeds[k].min(corner_dv / turn);
            }
        }
        // Forward and backward passes: reachable with acceleration `a` over each segment.
        for k in 1..n {
            let len = path[k].dist(path[k - 1]);
            speeds[k] = speeds[k].min((speeds[k - 1] * speeds[k - 1] + 2.0 * a * len).sqrt());
        }
        for k in (0..n.saturating_sub(1)).rev() {
            let len = path[k].dist(path[k + 1]);
            speeds[k] = speeds[k].min((speeds[k + 1] * speeds[k + 1] + 2.0 * a * len).sqrt());
        }

        let mut t = 0.0;
        self.knot_times.push(0.0);
        for k in 0..n - 1 {
            let (p, q) = (path[k], path[k + 1]);
            let len = p.dist(q);
            if len == 0.0 {
                self.knot_times.push(t);
                continue;
            }
            let dir = (q - p) / len;
            let (va, vb) = (speeds[k], speeds[k + 1]);
            let vp = v_c.min(((2.0 * a * len + va * va + vb * vb) * 0.5).sqrt()).max(va.max(vb));
            let d_acc = ((vp * vp - va * va) / (2.0 * a)).max(0.0);
            let d_dec = ((vp * vp - vb * vb) / (2.0 * a)).max(0.0);
            let cruise = (len - d_acc - d_dec).max(0.0);
            let mut s = 0.0;
            if vp > va {
                self.pieces.push(Piece { t0: t, p0: p + dir * s, dir, v0: va, a });
                t += (vp - va) / a;
                s += d_acc;
            }
            if cruise > 0.0 {
                self.pieces.push(Piece { t0: t, p0: p + dir * s, dir, v0: vp, a: 0.0 });
                t += cruise / vp;
                s += cruise;
            }
            if vp > vb {
                self.pieces.push(Piece { t0: t, p0: p + dir * s, dir, v0: vp, a: -a });
                t += (vp - vb) / a;
            }
            self.knot_times.push(t);
        }
        self.end_time = t;
    }

    /// The timing model with stops: the robot waits `duration` steps at waypoint `index` for
    /// each `(index, duration)` in `waits` (index 0 delays the start), coming to rest there
    /// first; between stops each leg is profiled as by [`Trajectory::profiled`].
    pub fn profiled_with_waits(path: &[Vec2], waits: &[(usize, f64)], params: &RobotParams) -> Trajectory {
        let n = path.len();
        let mut out = Trajectory {
            pieces: Vec::new(),
            start: path[0],
            end: path[n - 1],
            end_time: 0.0,
            knot_times: Vec::with_capacity(n),
        };
        let mut leg = Trajectory::default();
        let mut speeds = Vec::new();
        let mut t = 0.0;
        let mut from = 0;
        let mut stops: Vec<(usize, f64)> = waits.iter().copied().filter(|&(k, w)| k < n && w > 0.0).collect();
        stops.sort_by_key(|a| a.0);
        stops.push((n - 1, 0.0));
        for (k, wait) in stops {
            if k > from {
                leg.set_profiled(&path[from..=k], params, &TimingModel::DEFAULT, &mut speeds);
                for p in &leg.pieces {
                    out.pieces.push(Piece { t0: p.t0 + t, ..*p });
                }
                let skip = usize::from(!out.knot_times.is_empty());
                out.knot_times.extend(leg.knot_times.iter().skip(skip).map(|x| x + t));
                t += leg.end_time;
            } else if out.knot_times.is_empty() {
                out.knot_times.push(t);
            }
            if wait > 0.0 {
                out.pieces.push(Piece { t0: t, p0: path[k], dir: Vec2::ZERO, v0: 0.0, a: 0.0 });
                t += wait;
                if let Some(last) = out.knot_times.last_mut() {
                    *last = t; // the robot leaves the waypoint after the wait
                }
            }
            from = k;
        }
        out.end_time = t;
        out
    }

    /// Waypoints and times whose constant-velocity interpolation (the meaning of a plan's
    /// `times`) follows this trajectory: every piece's ends, and points every `max_dt`
    /// steps inside the pieces that accelerate. A repeated point with a later time waits.
    pub fn densified(&self, max_dt: f64) -> (Vec<Vec2>, Vec<f64>) {
        let mut pts = Vec::new();
        let mut times: Vec<f64> = Vec::new();
        let push = |p: Vec2, t: f64, pts: &mut Vec<Vec2>, times: &mut Vec<f64>| {
            if times.last().is_some_and(|&last| t <= last) {
                return;
            }
            pts.push(p);
            times.push(t);
        };
        for (i, piece) in self.pieces.iter().enumerate() {
            let t1 = self.pieces.get(i + 1).map_or(self.end_time, |n| n.t0);
            push(piece.at(piece.t0).0, piece.t0, &mut pts, &mut times);
            if piece.a != 0.0 {
                let n = ((t1 - piece.t0) / max_dt).ceil() as usize;
                for k in 1..n {
                    let t = piece.t0 + (t1 - piece.t0) * k as f64 / n as f64;
                    push(piece.at(t).0, t, &mut pts, &mut times);
                }
            }
        }
        push(self.end, self.end_time, &mut pts, &mut times);
        if pts.len() == 1 {
            pts.push(self.end);
            times.push(times[0] + 1.0);
        }
        (pts, times)
    }

    /// Constant velocity between consecutive waypoints at the given times; before the first
    /// time the robot waits at its start. `times` must be increasing, one per waypoint.
    pub fn timed(path: &[Vec2], times: &[f64]) -> Trajectory {
        Trajectory::timed_moving(path, times, Motion::ConstantVelocity)
    }

    /// From rest to rest between consecutive waypoints at the given times: on each segment
    /// of length `l` and duration `T` a constant acceleration `4l/T²` for `T/2`, then the
    /// same braking, so the robot is the fraction `2u²` (then `1 - 2(1-u)²`) of the way
    /// along at the fraction `u` of the duration, whatever the segment. Peak speed `2l/T`.
    /// Before the first time the robot waits at its start. `times` as for [`Self::timed`].
    pub fn timed_stops(path: &[Vec2], times: &[f64]) -> Trajectory {
        Trajectory::timed_moving(path, times, Motion::StopAtWaypoints)
    }

    fn timed_moving(path: &[Vec2], times: &[f64], motion: Motion) -> Trajectory {
        let n = path.len();
        let mut pieces = Vec::with_capacity(2 * n);
        if times[0] > 0.0 {
            pieces.push(Piece { t0: 0.0, p0: path[0], dir: Vec2::ZERO, v0: 0.0, a: 0.0 });
        }
        for k in 0..n - 1 {
            let dt = times[k + 1] - times[k];
            let d = path[k + 1] - path[k];
            let len = d.norm();
            if !(len > 0.0 && dt > 0.0) {
                pieces.push(Piece { t0: times[k], p0: path[k], dir: Vec2::ZERO, v0: 0.0, a: 0.0 });
                continue;
            }
            let dir = d / len;
            match motion {
                Motion::ConstantVelocity => pieces.push(Piece { t0: times[k], p0: path[k], dir, v0: len / dt, a: 0.0 }),
                Motion::StopAtWaypoints => {
                    let (a, half) = (4.0 * len / (dt * dt), 0.5 * dt);
                    pieces.push(Piece { t0: times[k], p0: path[k], dir, v0: 0.0, a });
                    pieces.push(Piece { t0: times[k] + half, p0: path[k] + d * 0.5, dir, v0: a * half, a: -a });
                }
            }
        }
        Trajectory { pieces, start: path[0], end: path[n - 1], end_time: times[n - 1], knot_times: times.to_vec() }
    }

    /// Step at which the robot reaches its goal and stops, in the reference.
    pub fn end_time(&self) -> f64 {
        self.end_time
    }

    /// Time at each waypoint of the path the trajectory was built from.
    pub fn knot_times(&self) -> &[f64] {
        &self.knot_times
    }

    /// The times at which the motion changes: each piece's start, then the end time.
    /// Between two consecutive ones the robot moves along one straight line with a
    /// constant acceleration (its speed never changes sign), or waits.
    pub fn breaks(&self) -> impl Iterator<Item = f64> + '_ {
        self.pieces.iter().map(|p| p.t0).chain(std::iter::once(self.end_time))
    }

    /// Reference position and velocity at time `t`.
    pub fn state(&self, t: f64) -> (Vec2, Vec2) {
        // No cursor: the piece is found by a binary search.
        let mut cursor = usize::MAX;
        self.state_from(t, &mut cursor)
    }

    /// [`Self::state`], found from `cursor` (the count of pieces that had started at the
    /// time of the last call): a later time steps forward from there instead of searching
    /// every piece, an earlier one (or a cursor past the pieces) searches. The simulator keeps one cursor
    /// per robot, so a step of 10,000 references costs no binary searches.
    #[inline]
    pub fn state_from(&self, t: f64, cursor: &mut usize) -> (Vec2, Vec2) {
        if t >= self.end_time {
            return (self.end, Vec2::ZERO);
        }
        let mut i = *cursor;
        if i > self.pieces.len() || (i > 0 && self.pieces[i - 1].t0 > t) {
            i = self.pieces.partition_point(|p| p.t0 <= t);
        } else {
            while i < self.pieces.len() && self.pieces[i].t0 <= t {
                i += 1;
            }
        }
        *cursor = i;
        if i == 0 {
            return (self.start, Vec2::ZERO);
        }
        self.pieces[i - 1].at(t)
    }

    pub fn position(&self, t: f64) -> Vec2 {
        self.state(t).0
    }

    /// The direction the reference faces at time `t`, a unit vector: the direction it moves
    /// in; while it stands, the direction of its next move (a robot that faces a direction
    /// turns in place while its position holds), after its last move that move's. `None`
    /// for a reference that never moves.
    pub fn direction(&self, t: f64) -> Option<Vec2> {
        let moves = |p: &&Piece| p.dir != Vec2::ZERO;
        let i = if t >= self.end_time { self.pieces.len() } else { self.pieces.partition_point(|p| p.t0 <= t) };
        if let Some(p) = i.checked_sub(1).map(|k| &self.pieces[k]).filter(moves) {
            return Some(p.dir);
        }
        let next = self.pieces[i..].iter().find(moves);
        next.or_else(|| self.pieces[..i].iter().rev().find(moves)).map(|p| p.dir)
    }

    /// Positions at times `first · dt`, `(first + 1) · dt`, … into `xs` and `ys`, each
    /// bit for bit [`Trajectory::position`] at its time, in one pass over the pieces: the
    /// hot loop of the sound objective.
    pub fn sample_range(&self, dt: f64, first: usize, xs: &mut [f64], ys: &mut [f64]) {
        let count = xs.len().min(ys.len());
        let time = |k: usize| (first + k) as f64 * dt;
        // The pieces before `next` start at or before the current time.
        let mut next = self.pieces.partition_point(|p| p.t0 <= time(0));
        for k in 0..count {
            let t = time(k);
            let p = if t >= self.end_time {
                self.end
            } else {
                while next < self.pieces.len() && self.pieces[next].t0 <= t {
                    next += 1;
                }
                if next == 0 { self.start } else { self.pieces[next - 1].at(t).0 }
            };
            (xs[k], ys[k]) = (p.x, p.y);
        }
    }
}

/// A timed plan asking more of a robot than its limits allow.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Demand {
    /// Segment index (from waypoint `segment` to `segment + 1`); for an acceleration at a
    /// waypoint, the segment that starts there.
    pub segment: usize,
    pub kind: DemandKind,
    pub required: f64,
    pub limit: f64,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DemandKind {
    Speed,
    Accel,
}

/// What a plan entry's timed path demands beyond `max_speed` and `max_accel`, as it moves
/// ([`demands`] or [`stop_demands`]); nothing for an untimed one (the timing model keeps
/// to the limits).
pub fn plan_demands(rp: &RobotPlan, params: &RobotParams) -> Vec<Demand> {
    match (&rp.times, rp.motion) {
        (Some(times), Motion::ConstantVelocity) => demands(&rp.waypoints, times, params),
        (Some(times), Motion::StopAtWaypoints) => stop_demands(&rp.waypoints, times, params),
        (None, _) => Vec::new(),
    }
}

/// What a path that stops at every waypoint demands beyond the limits: on each segment of
/// length `l` and duration `T`, the peak speed `2l/T` and the acceleration `4l/T²`.
pub fn stop_demands(path: &[Vec2], times: &[f64], params: &RobotParams) -> Vec<Demand> {
    let mut out = Vec::new();
    for k in 0..path.len().saturating_sub(1) {
        let (len, dt) = (path[k + 1].dist(path[k]), times[k + 1] - times[k]);
        if len == 0.0 || dt <= 0.0 {
            continue;
        }
        let (speed, accel) = (2.0 * len / dt, 4.0 * len / (dt * dt));
        if speed > params.max_speed * (1.0 + 1e-9) {
            out.push(Demand { segment: k, kind: DemandKind::Speed, required: speed, limit: params.max_speed });
        }
        if accel > params.max_accel * (1.0 + 1e-9) {
            out.push(Demand { segment: k, kind: DemandKind::Accel, required: accel, limit: params.max_accel });
        }
    }
    out
}

/// What a timed path demands beyond `max_speed` and `max_accel`. Speed is the segment's
/// length over its duration; acceleration at a waypoint is the change of velocity there
/// over the mean of the two durations around it (the robot starts and ends at rest).
pub fn demands(path: &[Vec2], times: &[f64], params: &RobotParams) -> Vec<Demand> {
    let n = path.len();
    let mut out = Vec::new();
    let mut vel = Vec::with_capacity(n + 1);
    let mut dts = Vec::with_capacity(n + 1);
    vel.push(Vec2::ZERO);
    dts.push(0.0);
    for k in 0..n.saturating_sub(1) {
        let dt = times[k + 1] - times[k];
        let v = (path[k + 1] - path[k]) / dt;
        let speed = v.norm();
        if speed > params.max_speed * (1.0 + 1e-9) {
            out.push(Demand { segment: k, kind: DemandKind::Speed, required: speed, limit: params.max_speed });
        }
        vel.push(v);
        dts.push(dt);
    }
    vel.push(Vec2::ZERO);
    dts.push(0.0);
    for k in 0..n {
        let span = 0.5 * (dts[k] + dts[k + 1]);
        if span <= 0.0 {
            continue;
        }
        let acc = (vel[k + 1] - vel[k]).norm() / span;
        if acc > params.max_accel * (1.0 + 1e-9) {
            out.push(Demand {
                segment: k.min(n.saturating_sub(2)),
                kind: DemandKind::Accel,
                required: acc,
                limit: params.max_accel,
            });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    const P: RobotParams = RobotParams { radius: 1.0, max_speed: 1.0, max_accel: 0.5 };

    #[test]
    fn a_path_that_stops_at_waypoints_is_the_same_fraction_along_on_every_segment() {
        let path = [Vec2::new(0.0, 0.0), Vec2::new(1.0, 0.0), Vec2::new(1.0, 0.0), Vec2::new(1.0, 3.0)];
        let times = [1.0, 3.0, 4.0, 6.0];
        let t = Trajectory::timed_stops(&path, &times);
        assert_eq!((t.position(0.5), t.state(1.0).1), (path[0], Vec2::ZERO));
        // A quarter of the way in time is 2 · 0.25² = 1/8 of the way; halfway, half, at
        // the peak speed 2l/T; three quarters, 1 - 2 · 0.25² = 7/8.
        for (u, s) in [(0.25, 0.125), (0.5, 0.5), (0.75, 0.875)] {
            let (p1, p3) = (t.position(1.0 + 2.0 * u), t.position(4.0 + 2.0 * u));
            assert!((p1.x - s).abs() < 1e-12 && p1.y == 0.0, "{u}: {p1:?}");
            assert!((p3.y - 3.0 * s).abs() < 1e-12 && p3.x == 1.0, "{u}: {p3:?}");
        }
        assert!((t.state(2.0).1.x - 1.0).abs() < 1e-12 && (t.state(5.0).1.y - 3.0).abs() < 1e-12);
        // At rest at every waypoint and while it waits.
        for at in [3.0, 3.5, 4.0, 6.0, 9.0] {
            assert!(t.state(at).1.norm() < 1e-12, "{at}: {:?}", t.state(at));
        }
        assert_eq!(t.position(6.0), path[3]);
        // Peak speed 3 · 2 / 2 = 3 and acceleration 4 · 3 / 4 = 3 on the last segment.
        let p = RobotParams { radius: 0.5, max_speed: 2.0, max_accel: 2.0 };
        let d = stop_demands(&path, &times, &p);
        let got: Vec<_> = d.iter().map(|d| (d.segment, d.kind, d.required)).collect();
        assert_eq!(got, [(2, DemandKind::Speed, 3.0), (2, DemandKind::Accel, 3.0)]);
    }

    #[test]
    fn straight_path_is_a_trapezoid() {
        let path = [Vec2::new(0.0, 0.0), Vec2::new(20.0, 0.0)];
        let t = Trajectory::profiled(&path, &P);
        // cruise 0.8, accel 0.4: ramps of 2 steps and 0.8 units each, 18.4 units at 0.8.
        assert!((t.end_time() - (2.0 + 23.0 + 2.0)).abs() < 1e-9, "{}", t.end_time());
        assert_eq!(t.position(0.0), path[0]);
        assert!((t.position(2.0).x - 0.8).abs() < 1e-12);
        assert_eq!(t.position(100.0), path[1]);
        let (_, v) = t.state(10.0);
        assert!((v.x - 0.8).abs() < 1e-12);
    }

    #[test]
    fn short_path_never_reaches_cruise() {
        let path = [Vec2::new(0.0, 0.0), Vec2::new(0.4, 0.0)];
        let t = Trajectory::profiled(&path, &P);
        // Accelerate 0.2 and brake 0.2 at 0.4: 1 step each.
        assert!((t.end_time() - 2.0).abs() < 1e-9);
        assert!((t.position(1.0).x - 0.2).abs() < 1e-12);
    }

    #[test]
    fn right_angle_caps_the_corner_speed() {
        let path = [Vec2::new(0.0, 0.0), Vec2::new(20.0, 0.0), Vec2::new(20.0, 20.0)];
        let t = Trajectory::profiled(&path, &P);
        let corner = t.knot_times()[1];
        let (p, v) = t.state(corner);
        assert!((p.x - 20.0).abs() < 1e-9 && p.y.abs() < 1e-9);
        // |Δv| = v·√2 ≤ 0.5 gives v ≤ 0.3536.
        assert!((v.norm() - 0.5 / 2f64.sqrt()).abs() < 1e-9, "{v:?}");
    }

    #[test]
    fn state_from_a_cursor_is_state() {
        let path = [Vec2::new(0.0, 0.0), Vec2::new(4.0, 0.0), Vec2::new(4.0, 3.0), Vec2::new(0.0, 3.0)];
        let t = Trajectory::profiled(&path, &P);
        let mut cursor = 0;
        // Forward in small steps, then back, then past the end and back again.
        let times: Vec<f64> = (0..400).map(|k| k as f64 * 0.05).chain([3.0, 0.0, 1e9, 7.5]).collect();
        for &at in &times {
            assert_eq!(t.state_from(at, &mut cursor), t.state(at), "at {at}");
        }
    }

    #[test]
    fn sampling_matches_state() {
        let path =
            [Vec2::new(0.0, 0.0), Vec2::new(10.0, 3.0), Vec2::new(4.0, 9.0), Vec2::new(4.0, 9.0), Vec2::new(0.0, 0.0)];
        let t = Trajectory::profiled(&path, &P);
        // Past the end time too: the samples hold at the goal.
        let count = (t.end_time() / 0.5) as usize + 20;
        let (mut xs, mut ys) = (vec![f64::NAN; count], vec![f64::NAN; count]);
        t.sample_range(0.5, 0, &mut xs, &mut ys);
        for k in 0..count {
            let p = t.position(k as f64 * 0.5);
            assert_eq!((xs[k], ys[k]), (p.x, p.y), "sample {k}");
        }
        // A range from the middle, as the sound objective samples a block.
        for first in [1, 7, 16, count - 16] {
            let (mut bx, mut by) = ([f64::NAN; 16], [f64::NAN; 16]);
            t.sample_range(0.5, first, &mut bx, &mut by);
            assert_eq!((&bx[..], &by[..]), (&xs[first..first + 16], &ys[first..first + 16]), "from {first}");
        }
    }

    #[test]
    fn breaks_bound_straight_stretches() {
        let path = [Vec2::new(0.0, 0.0), Vec2::new(20.0, 0.0), Vec2::new(20.0, 20.0)];
        let t = Trajectory::profiled(&path, &P);
        let b: Vec<f64> = t.breaks().collect();
        assert!(b.windows(2).all(|w| w[1] > w[0]), "{b:?}");
        assert_eq!((b[0], *b.last().unwrap()), (0.0, t.end_time()));
        // Accelerate, cruise, brake into the corner, the same after it.
        assert_eq!(b.len(), 7, "{b:?}");
        let corner = t.knot_times()[1];
        assert!(b.iter().any(|&x| (x - corner).abs() < 1e-12), "{b:?}");
        let timed = Trajectory::timed(&path, &[3.0, 30.0, 50.0]);
        assert_eq!(timed.breaks().collect::<Vec<_>>(), [0.0, 3.0, 30.0, 50.0]);
    }

    #[test]
    fn timed_plan_waits_at_repeated_waypoints() {
        let path = [Vec2::new(0.0, 0.0), Vec2::new(4.0, 0.0), Vec2::new(4.0, 0.0), Vec2::new(4.0, 4.0)];
        let t = Trajectory::timed(&path, &[1.0, 5.0, 9.0, 13.0]);
        assert_eq!(t.position(0.5), path[0]);
        assert_eq!(t.position(3.0), Vec2::new(2.0, 0.0));
        assert_eq!(t.position(7.0), Vec2::new(4.0, 0.0));
        assert_eq!(t.state(11.0).1, Vec2::new(0.0, 1.0));
        assert_eq!(t.end_time(), 13.0);
    }

    #[test]
    fn the_direction_is_the_move_or_the_next_one_while_standing() {
        // Waits before the first move, then east, a wait (a turn in place), north, the goal.
        let path = [Vec2::new(0.0, 0.0), Vec2::new(4.0, 0.0), Vec2::new(4.0, 0.0), Vec2::new(4.0, 4.0)];
        let t = Trajectory::timed(&path, &[1.0, 5.0, 9.0, 13.0]);
        let (east, north) = (Vec2::new(1.0, 0.0), Vec2::new(0.0, 1.0));
        assert_eq!([t.direction(0.5), t.direction(1.0), t.direction(4.9)], [Some(east); 3]);
        assert_eq!([t.direction(5.0), t.direction(8.9), t.direction(9.0)], [Some(north); 3]);
        assert_eq!([t.direction(13.0), t.direction(100.0)], [Some(north); 2]);
        let still = Trajectory::timed(&[path[0], path[0]], &[0.0, 3.0]);
        assert_eq!([still.direction(0.0), still.direction(5.0)], [None, None]);
        // A profiled path faces its first segment from the start.
        let profiled = Trajectory::profiled(&[path[0], Vec2::new(3.0, 4.0)], &P);
        let d = profiled.direction(0.0).unwrap();
        assert!((d - Vec2::new(0.6, 0.8)).norm() < 1e-12, "{d:?}");
    }

    #[test]
    fn waits_stop_the_robot_and_shift_the_rest() {
        let path = [Vec2::new(0.0, 0.0), Vec2::new(10.0, 0.0), Vec2::new(10.0, 10.0)];
        let plain = Trajectory::profiled(&path, &P);
        let t = Trajectory::profiled_with_waits(&path, &[(0, 5.0), (1, 3.0)], &P);
        assert_eq!(t.position(4.9), path[0]);
        // Each leg is a plain trapezoid of 10 units: 2 + 10.5 + 2 = 14.5 steps.
        let leg = Trajectory::profiled(&path[..2], &P).end_time();
        assert!((leg - 14.5).abs() < 1e-9);
        assert_eq!(t.position(5.0 + leg + 1.0), path[1]);
        assert!((t.end_time() - (5.0 + 2.0 * leg + 3.0)).abs() < 1e-9);
        assert_eq!(t.knot_times().len(), 3);
        assert!((t.knot_times()[1] - (5.0 + leg + 3.0)).abs() < 1e-9);
        assert!(plain.end_time() < t.end_time());
    }

    #[test]
    fn densified_times_follow_the_profile() {
        let path = [Vec2::new(0.0, 0.0), Vec2::new(10.0, 0.0), Vec2::new(10.0, 10.0)];
        let t = Trajectory::profiled_with_waits(&path, &[(0, 2.0), (1, 3.0)], &P);
        let (pts, times) = t.densified(0.5);
        assert!(times.windows(2).all(|w| w[1] > w[0]));
        let lin = Trajectory::timed(&pts, &times);
        for k in 0..400 {
            let s = k as f64 * 0.1;
            // Linear interpolation of a quarter-step sampled parabola: error a·dt²/8.
            assert!(lin.position(s).dist(t.position(s)) < 0.4 * 0.25 / 8.0 + 1e-9, "t = {s}");
        }
        assert_eq!(lin.end_time(), t.end_time());
    }

    #[test]
    fn demands_name_segment_and_excess() {
        let path = [Vec2::new(0.0, 0.0), Vec2::new(4.0, 0.0), Vec2::new(10.0, 0.0)];
        let d = demands(&path, &[0.0, 8.0, 10.0], &P);
        // Segment 1 asks for speed 3; the jump from 0.5 to 3 at waypoint 1 asks 2.5/5 = 0.5
        // (allowed), the stop from 3 to 0 at the goal asks 3/1 = 3.
        assert!(d.contains(&Demand { segment: 1, kind: DemandKind::Speed, required: 3.0, limit: 1.0 }), "{d:?}");
        assert!(
            d.iter().any(|x| x.kind == DemandKind::Accel && x.segment == 1 && (x.required - 3.0).abs() < 1e-12),
            "{d:?}"
        );
        assert_eq!(d.len(), 2, "{d:?}");
    }
}
