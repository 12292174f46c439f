//! Each robot's reference clock: the plan time its reference trajectory is at.
//!
//! In the ideal run every clock is the run's own time. A LoRR delay (`kit_delay.rs`) holds
//! a robot's clock over a window of run time where its plan moves ([`Clocks::hold`]). A
//! delay (`noise.rs`) stops a robot's clock: the reference slows at the timing model's acceleration (0.8 × `max_accel`, so the
//! controller keeps headroom), stands for the drawn number of steps, and speeds up again
//! at that rate. Under the `adg` policy a clock may not enter a piece of the Action
//! Dependency Graph (`adg.rs`) before the pieces it waits for are done; the reference
//! brakes in time to stop at the piece's start (its speed at most √(2 a d) with d the path
//! length left), so a robot never has to stop faster than it can.
//!
//! A clock is the run's own time for as long as its reference runs at the planned rate
//! (so the ideal run computes exactly the numbers it always did), and its own plan time,
//! which never decreases, from the first time it does not.

use crate::adg::Adg;
use coati_model::timing::TimingModel;
use coati_model::{Scenario, Trajectory, Vec2};

/// Below this speed (map units per step) a reference is not moving.
const MOVING: f64 = 1e-6;

#[derive(Clone, Copy, Debug, PartialEq)]
enum Stop {
    Going,
    /// Slowing to a stop, then standing for `stand` physics steps.
    Braking {
        stand: u64,
    },
    /// Standing, `left` more physics steps.
    Standing {
        left: u64,
    },
}

pub(crate) struct Clocks {
    /// Whether the clock still is the run's time; else its plan time, `now`.
    on_time: Vec<bool>,
    now: Vec<f64>,
    /// Plan time per unit of run time during the last physics step (1: as planned).
    rate: Vec<f64>,
    stop: Vec<Stop>,
    /// Each robot's last LoRR delay (`kit_delay.rs`), a window `[from, until)` of run time
    /// in which its reference does not advance where the plan moves it.
    held: Vec<(f64, f64)>,
    /// Under `adg`: each robot's first piece that may not start yet, and its current piece.
    blocked: Vec<usize>,
    current: Vec<usize>,
    /// At the start of the physics step being planned, per robot: its clock, its reference
    /// (position, velocity at the planned rate), how far along its path it is and how fast
    /// its reference moves (map units per step).
    tau: Vec<f64>,
    state: Vec<(Vec2, Vec2)>,
    here: Vec<f64>,
    speed: Vec<f64>,
    /// Per robot, where in its trajectory its reference was last found
    /// ([`Trajectory::state_from`]): the next physics step looks from there.
    cursor: Vec<usize>,
    /// Whether any clock can leave the run's time (delays or `adg`).
    warped: bool,
}

/// What a robot's reference may count on from another: the share of its braking progress
/// trusted when predicting that a piece it waits for will be done in time.
const TRUSTED: f64 = 0.8;

impl Clocks {
    pub(crate) fn new(robots: usize, warped: bool) -> Clocks {
        Clocks {
            on_time: vec![true; robots],
            now: vec![0.0; robots],
            rate: vec![1.0; robots],
            stop: vec![Stop::Going; robots],
            held: vec![(0.0, 0.0); robots],
            blocked: vec![0; robots],
            current: vec![0; robots],
            tau: vec![0.0; robots],
            state: vec![(Vec2::ZERO, Vec2::ZERO); robots],
            here: vec![0.0; robots],
            speed: vec![0.0; robots],
            cursor: vec![0; robots],
            warped,
        }
    }

    /// Robot `i`'s plan time now, at run time `t` (the end of the last physics step).
    pub(crate) fn at(&self, i: usize, t: f64) -> f64 {
        if self.on_time[i] { t } else { self.now[i] }
    }

    /// Whether robot `i` may count as arrived: under `adg`, only once nothing it still has
    /// to drive waits for anyone (else holding at its goal would skip a wait).
    pub(crate) fn may_arrive(&self, i: usize, adg: Option<&Adg>) -> bool {
        adg.is_none_or(|g| self.blocked[i] >= g.pieces(i).len())
    }

    /// A LoRR delay of robot `i` over run time `[from, until)`: while a physics step starts
    /// within it, the robot's reference slows to a stand (at the timing model's rate) where
    /// the plan moves it, and runs on as planned where the plan holds it still (the kit's
    /// delayed robot waits, and a wait it was to make is made), then goes on at that rate.
    pub(crate) fn hold(&mut self, i: usize, from: f64, until: f64) {
        self.held[i] = (from, until);
    }

    /// The delays drawn for a step that starts at run time `t`: each robot whose reference
    /// is moving (and who has not arrived and is not already stopped) begins to brake.
    pub(crate) fn start_step(
        &mut self,
        t: f64,
        stops: &[Option<u32>],
        substeps: u32,
        trajectories: &[Trajectory],
        arrived: impl Fn(usize) -> bool,
    ) {
        for (i, stop) in stops.iter().enumerate() {
            let Some(steps) = *stop else { continue };
            if self.stop[i] != Stop::Going || arrived(i) {
                continue;
            }
            let speed = trajectories[i].state(self.at(i, t)).1.norm() * self.rate[i];
            if speed > MOVING {
                self.stop[i] = Stop::Braking { stand: steps as u64 * substeps as u64 };
            }
        }
    }

    /// The reference of every robot for the physics step from `t0` to `t0 + dt`, into
    /// `out` (position and velocity at its start); the clocks then advance over it.
    pub(crate) fn physics_step(
        &mut self,
        scenario: &Scenario,
        trajectories: &[Trajectory],
        adg: Option<&Adg>,
        t0: f64,
        dt: f64,
        out: &mut [(Vec2, Vec2)],
    ) {
        if !self.warped {
            for ((o, traj), cursor) in out.iter_mut().zip(trajectories).zip(&mut self.cursor) {
                *o = traj.state_from(t0, cursor);
            }
            return;
        }
        // Where everything is at the start of the physics step, before any clock moves.
        for (i, traj) in trajectories.iter().enumerate() {
            self.tau[i] = self.at(i, t0);
            self.state[i] = traj.state_from(self.tau[i], &mut self.cursor[i]);
            self.speed[i] = self.state[i].1.norm() * self.rate[i];
        }
        if let Some(g) = adg {
            for i in 0..self.tau.len() {
                self.blocked[i] = g.first_blocked(i, self.blocked[i], &self.tau);
                let pieces = g.pieces(i);
                let mut k = self.current[i];
                while k + 1 < pieces.len() && pieces[k + 1].t0 <= self.tau[i] {
                    k += 1;
                }
                self.current[i] = k;
                self.here[i] = pieces.get(k).map_or(0.0, |p| p.along + p.p0.dist(self.state[i].0));
            }
        }
        for i in 0..self.tau.len() {
            let (tau, (p, v)) = (self.tau[i], self.state[i]);
            let speed = v.norm();
            let a = braking(scenario, i);
            // The change of rate that changes the reference's speed by `a` per step.
            let change = if speed > MOVING { a * dt / speed } else { f64::INFINITY };
            let (from, until) = self.held[i];
            let held = t0 >= from - 1e-9 && t0 < until - 1e-9 && speed > MOVING;
            let mut rate = match self.stop[i] {
                Stop::Going if !held => (self.rate[i] + change).min(1.0),
                _ => (self.rate[i] - change).max(0.0),
            };
            if let Some(g) = adg {
                let pieces = g.pieces(i);
                if let Some(piece) = pieces.get(self.blocked[i]) {
                    // Never into a blocked piece.
                    rate = rate.min(((piece.t0 - tau) / dt).max(0.0));
                }
                if speed > MOVING
                    && let Some(stop_at) = self.must_stop_at(g, scenario, i)
                {
                    // Slow enough to stop at the start of the first piece that may not be
                    // free in time.
                    let left = (pieces[stop_at].along - self.here[i]).max(0.0);
                    rate = rate.min((2.0 * a * left).sqrt() / speed);
                }
            }
            self.stop[i] = match self.stop[i] {
                Stop::Braking { stand } if rate == 0.0 => Stop::Standing { left: stand },
                Stop::Standing { left } if left <= 1 => Stop::Going,
                Stop::Standing { left } => Stop::Standing { left: left - 1 },
                other => other,
            };
            out[i] = (p, v * rate);
            self.rate[i] = rate;
            if rate < 1.0 {
                self.on_time[i] = false;
            }
            self.now[i] = tau + rate * dt;
        }
    }

    /// The first piece of robot `i` that is blocked and may still be when its reference
    /// gets there, within its braking distance (beyond it, braking can wait).
    fn must_stop_at(&self, g: &Adg, scenario: &Scenario, i: usize) -> Option<usize> {
        let pieces = g.pieces(i);
        let a = braking(scenario, i);
        let reach = self.here[i] + self.speed[i] * self.speed[i] / (2.0 * a) + 1e-9;
        (self.blocked[i]..pieces.len()).take_while(|&b| pieces[b].along <= reach).find(|&b| {
            let soon = pieces[b].t0 - self.tau[i];
            g.deps(i, b).iter().any(|d| self.tau[d.robot] < d.until && !self.done_within(g, scenario, d, soon))
        })
    }

    /// Whether robot `d.robot` is certain to be done with piece `d.piece` within `time`
    /// steps: even if it begins to brake now (at the most its limits allow), its reference
    /// covers the rest of the piece in time, and nothing it waits for stops it first.
    fn done_within(&self, g: &Adg, scenario: &Scenario, d: &crate::adg::Dep, time: f64) -> bool {
        let k = d.robot;
        if self.blocked[k] <= d.piece || g.waits_within(k, self.current[k], d.piece) {
            return false;
        }
        let a = braking(scenario, k);
        let u = self.speed[k].min(self.rate[k] * g.slowest_within(k, self.current[k], d.piece));
        let left = g.along_end(k, d.piece) - self.here[k];
        if left <= 0.0 {
            return true;
        }
        if left > TRUSTED * u * u / (2.0 * a) {
            return false;
        }
        (u - (u * u - 2.0 * a * left).max(0.0).sqrt()) / a <= time
    }
}

/// How fast a reference slows down and speeds up: the timing model's acceleration.
fn braking(scenario: &Scenario, i: usize) -> f64 {
    TimingModel::DEFAULT.accel_fraction * scenario.robots[i].params.max_accel
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::{path, robot, scenario};

    /// The plan time of one robot's clock at every step up to `steps`, held over `hold`.
    fn clock(hold: Option<(f64, f64)>, steps: usize) -> Vec<f64> {
        let sc = scenario([30.0, 10.0], 0.5, 0.1, &robot("R1", [5.0, 5.0], [15.0, 5.0]));
        // Waits at its start until plan time 5, then drives 10 units in 10 steps.
        let rp = path("R1", &[[5.0, 5.0], [5.0, 5.0], [15.0, 5.0]], Some(vec![0.0, 5.0, 15.0]));
        let trajectories = vec![Trajectory::for_plan(&rp, &sc.robots[0].params)];
        let mut c = Clocks::new(1, true);
        if let Some((from, until)) = hold {
            c.hold(0, from, until);
        }
        let substeps = 10;
        let dt = 1.0 / substeps as f64;
        let mut out = vec![(Vec2::ZERO, Vec2::ZERO)];
        let mut at = vec![0.0];
        for step in 0..steps {
            for j in 0..substeps {
                c.physics_step(&sc, &trajectories, None, step as f64 + j as f64 * dt, dt, &mut out);
            }
            at.push(c.at(0, (step + 1) as f64));
        }
        at
    }

    #[test]
    fn a_lorr_hold_makes_the_planned_wait_and_stops_the_clock_where_the_plan_moves() {
        let free = clock(None, 30);
        assert!(free.iter().enumerate().all(|(t, &c)| (c - t as f64).abs() < 1e-9), "{free:?}");
        // Held from run time 2 to 12: the wait (to plan time 5) is made on time, then the
        // reference brakes (at 0.8 × 0.5 from 1 unit per step: 1.25 steps of plan time) and
        // stands until 12, then speeds up again (losing another 1.25).
        let held = clock(Some((2.0, 12.0)), 30);
        for t in 0..=5 {
            assert!((held[t] - t as f64).abs() < 1e-9, "step {t}: {}", held[t]);
        }
        let stood = held[12];
        assert!(stood > 5.0 && stood < 6.5, "{held:?}");
        assert!((held[9] - stood).abs() < 1e-9, "standing from step 9 on: {held:?}");
        // Back to the planned rate: 30 - 12 steps later, 1.25 lost to speeding up again.
        let d = held[30] - held[29];
        assert!((d - 1.0).abs() < 1e-9, "{d}");
        assert!((held[30] - (stood + 18.0 - 1.25)).abs() < 0.1, "{held:?}");
    }
}
