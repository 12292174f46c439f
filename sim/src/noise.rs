//! What makes one execution of a plan differ from another: the draws of one trial
//! ([`TrialNoise`]) for the noise models of robust trials ([`NoiseOptions`], defined in
//! the model).
//!
//! Every model is off by default, so a run without noise is the ideal run, bit for bit.
//! A trial is named by a seed and an index ([`Trial`]); its draws come from ChaCha8 seeded
//! with `seed` on stream `index`, each model reading its own stretch of that stream (model
//! `m` from word `m · 2^64`): a trial is reproduced alone and on any machine, and turning
//! one model on or off leaves the draws of the others as they were. The draws are made in a
//! fixed order whatever happens in the run (every robot every step, whether it uses them or
//! not), so the same trial sees the same delays under either policy.
//!
//! - `start` (model 0): per robot in scenario order, points uniform in the square of side
//!   2R until one is inside the disk of radius R and clear of everything.
//! - `jitter` (model 1): per dynamic obstacle, its start shift, then its speed factor.
//! - `delay` (model 2): at the start of every step, per robot, whether it is stopped and
//!   for how long.
//! - `actuation` (model 3): at the start of every step, per robot, a Gaussian pair (Box–
//!   Muller with libm's `log`, `cos` and `sin`, the same bits on every platform).
//! - `delay_from` (model 4): the League of Robot Runners' delays, tick by tick
//!   (`kit_delay.rs`).

use coati_model::options::Delay;
#[cfg(test)]
use coati_model::options::Jitter;
use coati_model::{DynamicObstacle, NoiseOptions, Scenario, Trial, Vec2};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// How far a noisy start keeps from everything, map units: beyond rapier's contact
/// distance (0.02), so a start never is a contact.
pub const START_CLEARANCE: f64 = 0.05;

/// Points drawn for a noisy start before the robot keeps its own start.
const START_TRIES: usize = 1000;

/// Where a dynamic obstacle is in one trial: its motion model with the trial's speed,
/// `shift` steps late (early when negative).
#[derive(Clone, Debug)]
pub(crate) struct Motion {
    obstacle: DynamicObstacle,
    shift: f64,
}

impl Motion {
    pub(crate) fn position_at(&self, t: f64) -> Vec2 {
        self.obstacle.position_at(t - self.shift)
    }

    /// When it reaches its goal and stops (never before the start).
    pub(crate) fn arrival_time(&self) -> f64 {
        (self.obstacle.arrival_time() + self.shift).max(0.0)
    }
}

/// The draws of one trial.
pub(crate) struct TrialNoise {
    pub(crate) starts: Vec<Vec2>,
    pub(crate) dynamics: Vec<Motion>,
    delay: Option<(Delay, ChaCha8Rng)>,
    actuation: Option<(f64, ChaCha8Rng)>,
}

/// The generator of model `model` of `trial`.
pub(crate) fn stream(trial: Trial, model: u128) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(trial.seed);
    rng.set_stream(trial.index);
    rng.set_word_pos(model << 64);
    rng
}

impl TrialNoise {
    /// The draws that fix a trial before it starts (starts and obstacle schedules), and the
    /// generators of the ones made step by step.
    pub(crate) fn draw(scenario: &Scenario, noise: &NoiseOptions, trial: Trial) -> TrialNoise {
        let dynamics: Vec<Motion> = match noise.obstacle_jitter {
            Some(j) if j.steps > 0.0 || j.speed > 0.0 => {
                let mut rng = stream(trial, 1);
                scenario
                    .dynamic_obstacles
                    .iter()
                    .map(|d| {
                        let (u, v): (f64, f64) = (rng.random(), rng.random());
                        // The id stays behind: a trial's motions need no names.
                        let obstacle = DynamicObstacle {
                            id: String::new(),
                            speed: d.speed * (1.0 + j.speed * (2.0 * v - 1.0)),
                            ..*d
                        };
                        Motion { obstacle, shift: j.steps * (2.0 * u - 1.0) }
                    })
                    .collect()
            }
            _ => scenario
                .dynamic_obstacles
                .iter()
                .map(|d| Motion { obstacle: DynamicObstacle { id: String::new(), ..*d }, shift: 0.0 })
                .collect(),
        };
        let starts = if noise.start_noise > 0.0 {
            noisy_starts(scenario, &dynamics, noise.start_noise, &mut stream(trial, 0))
        } else {
            scenario.robots.iter().map(|r| r.start).collect()
        };
        TrialNoise {
            starts,
            dynamics,
            delay: noise.delay.filter(|d| d.probability > 0.0).map(|d| (d, stream(trial, 2))),
            actuation: (noise.actuation_noise > 0.0).then(|| (noise.actuation_noise, stream(trial, 3))),
        }
    }

    pub(crate) fn delay(&self) -> Option<Delay> {
        self.delay.as_ref().map(|(d, _)| *d)
    }

    /// The stops drawn at the start of a step, per robot: `Some(steps)` for a robot that
    /// stops if it is moving. Draws two numbers per robot whatever they decide.
    pub(crate) fn delays(&mut self, out: &mut [Option<u32>]) {
        let Some((d, rng)) = self.delay.as_mut() else {
            out.fill(None);
            return;
        };
        let span = (d.max - d.min) as u64 + 1;
        for o in out.iter_mut() {
            let (fire, length): (f64, u64) = (rng.random(), rng.random());
            *o = (fire < d.probability).then(|| d.min + (length % span) as u32);
        }
    }

    /// Whether actuation noise is on.
    pub(crate) fn actuated(&self) -> bool {
        self.actuation.is_some()
    }

    /// The velocity errors of a step, per robot, as fractions of `max_speed`: two
    /// standard Gaussians scaled by SIGMA.
    pub(crate) fn actuation(&mut self, out: &mut [Vec2]) {
        let Some((sigma, rng)) = self.actuation.as_mut() else {
            out.fill(Vec2::ZERO);
            return;
        };
        for o in out.iter_mut() {
            let (u, v): (f64, f64) = (rng.random(), rng.random());
            // u in (0, 1]: the logarithm is finite.
            let r = (-2.0 * libm::log(1.0 - u)).sqrt();
            let a = 2.0 * std::f64::consts::PI * v;
            *o = Vec2::new(r * libm::cos(a), r * libm::sin(a)) * *sigma;
        }
    }
}

/// Each robot's start in turn, up to `radius` from its own, clear of the static obstacles,
/// the walls, the robots placed before it and the dynamic obstacles where they are at step
/// 0; a robot for which no point is found within [`START_TRIES`] keeps its own start.
fn noisy_starts(scenario: &Scenario, dynamics: &[Motion], radius: f64, rng: &mut ChaCha8Rng) -> Vec<Vec2> {
    let mut starts: Vec<Vec2> = Vec::with_capacity(scenario.robots.len());
    let dynamic_at_0: Vec<(Vec2, f64)> = dynamics.iter().map(|m| (m.position_at(0.0), m.obstacle.radius)).collect();
    for (i, robot) in scenario.robots.iter().enumerate() {
        let r = robot.params.radius;
        let clear = |p: Vec2| {
            scenario.world.inner_margin(p) - r >= START_CLEARANCE
                && scenario.static_obstacles.iter().all(|o| o.shape.sdf(p) - r >= START_CLEARANCE)
                && starts
                    .iter()
                    .zip(&scenario.robots)
                    .all(|(&q, other)| p.dist(q) - r - other.params.radius >= START_CLEARANCE)
                && dynamic_at_0.iter().all(|&(q, rd)| p.dist(q) - r - rd >= START_CLEARANCE)
        };
        let mut chosen = robot.start;
        for _ in 0..START_TRIES {
            let (u, v): (f64, f64) = (rng.random(), rng.random());
            let offset = Vec2::new(2.0 * u - 1.0, 2.0 * v - 1.0) * radius;
            if offset.norm_sq() <= radius * radius && clear(robot.start + offset) {
                chosen = robot.start + offset;
                break;
            }
        }
        debug_assert!(starts.len() == i);
        starts.push(chosen);
    }
    starts
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil;

    fn two_robots() -> Scenario {
        let body = format!(
            "{}{}[[static_obstacles]]\nshape = \"circle\"\ncenter = [10.0, 14.0]\nradius = 2.0\n[[dynamic_obstacles]]\nid = \"D1\"\nstart = [30.0, 5.0]\ngoal = [30.0, 35.0]\nradius = 1.0\nspeed = 0.5\n",
            testutil::robot("R1", [10.0, 10.0], [30.0, 30.0]),
            testutil::robot("R2", [13.5, 10.0], [5.0, 30.0])
        );
        testutil::scenario([40.0, 40.0], 1.0, 0.5, &body)
    }

    #[test]
    fn a_trial_draws_the_same_numbers_alone_and_each_model_its_own() {
        let sc = two_robots();
        let all = NoiseOptions {
            delay: Some(Delay { probability: 0.5, min: 1, max: 3 }),
            actuation_noise: 0.1,
            obstacle_jitter: Some(Jitter { steps: 4.0, speed: 0.2 }),
            start_noise: 1.5,
            ..Default::default()
        };
        let trial = Trial { seed: 7, index: 3 };
        let (mut a, mut b) = (TrialNoise::draw(&sc, &all, trial), TrialNoise::draw(&sc, &all, trial));
        assert_eq!(a.starts, b.starts);
        let (mut da, mut db) = ([None; 2], [None; 2]);
        let (mut xa, mut xb) = ([Vec2::ZERO; 2], [Vec2::ZERO; 2]);
        for _ in 0..20 {
            a.delays(&mut da);
            b.delays(&mut db);
            a.actuation(&mut xa);
            b.actuation(&mut xb);
            assert_eq!((da, xa), (db, xb));
        }
        // Without the other models, the delays of the trial are the same numbers.
        let only = NoiseOptions { delay: all.delay, ..Default::default() };
        let (mut c, mut a) = (TrialNoise::draw(&sc, &only, trial), TrialNoise::draw(&sc, &all, trial));
        assert_eq!(c.starts, vec![sc.robots[0].start, sc.robots[1].start]);
        let mut dc = [None; 2];
        for _ in 0..20 {
            a.delays(&mut da);
            c.delays(&mut dc);
            assert_eq!(da, dc);
        }
        // Another trial, other numbers.
        let other = TrialNoise::draw(&sc, &all, Trial { seed: 7, index: 4 });
        assert_ne!(other.starts, a.starts);
    }

    #[test]
    fn noisy_starts_stay_within_the_radius_and_clear_of_everything() {
        let sc = two_robots();
        let noise = NoiseOptions { start_noise: 2.0, ..Default::default() };
        for index in 0..200 {
            let n = TrialNoise::draw(&sc, &noise, Trial { seed: 1, index });
            for (i, (p, r)) in n.starts.iter().zip(&sc.robots).enumerate() {
                assert!(p.dist(r.start) <= 2.0 + 1e-12, "trial {index} robot {i}: {p:?}");
                assert!(sc.static_obstacles[0].shape.sdf(*p) - 1.0 >= START_CLEARANCE, "{p:?}");
                assert!(p.dist(n.dynamics[0].position_at(0.0)) - 2.0 >= START_CLEARANCE, "{p:?}");
            }
            assert!(n.starts[0].dist(n.starts[1]) - 2.0 >= START_CLEARANCE, "{:?}", n.starts);
        }
    }

    #[test]
    fn jitter_shifts_and_scales_the_one_motion_model() {
        let sc = two_robots();
        let d = &sc.dynamic_obstacles[0];
        let noise = NoiseOptions { obstacle_jitter: Some(Jitter { steps: 5.0, speed: 0.2 }), ..Default::default() };
        let mut shifts = Vec::new();
        for index in 0..100 {
            let m = &TrialNoise::draw(&sc, &noise, Trial { seed: 3, index }).dynamics[0];
            assert!(m.shift.abs() <= 5.0 && (m.obstacle.speed / d.speed - 1.0).abs() <= 0.2 + 1e-12, "{m:?}");
            // position_at of the scaled obstacle, shift steps later.
            let t = 20.0;
            let expected = DynamicObstacle { speed: m.obstacle.speed, ..d.clone() }.position_at(t - m.shift);
            assert_eq!(m.position_at(t), expected);
            shifts.push(m.shift);
        }
        assert!(shifts.iter().any(|&s| s < -2.5) && shifts.iter().any(|&s| s > 2.5), "{shifts:?}");
        // Off: the scenario's own motion, bit for bit.
        let off = TrialNoise::draw(&sc, &NoiseOptions::default(), Trial { seed: 3, index: 0 });
        for k in 0..80 {
            let t = k as f64 * 0.7;
            assert_eq!(off.dynamics[0].position_at(t), d.position_at(t));
        }
    }

    #[test]
    fn delays_fire_at_their_rate_and_last_within_the_range() {
        let sc = two_robots();
        let noise = NoiseOptions { delay: Some(Delay { probability: 0.1, min: 2, max: 4 }), ..Default::default() };
        let mut n = TrialNoise::draw(&sc, &noise, Trial { seed: 11, index: 0 });
        let mut out = [None; 2];
        let (mut fired, mut lengths) = (0i32, [0i32; 5]);
        for _ in 0..10_000 {
            n.delays(&mut out);
            for d in out.into_iter().flatten() {
                fired += 1;
                lengths[d as usize] += 1;
            }
        }
        // 20,000 draws at 0.1: 2,000 expected, 3 sigma is 127.
        assert!((fired - 2000).abs() < 130, "{fired}");
        assert_eq!(lengths[0] + lengths[1], 0);
        assert!(lengths[2..].iter().all(|&k| (k - fired / 3).abs() < 120), "{lengths:?}");
    }

    #[test]
    fn actuation_draws_are_standard_gaussians_scaled_by_sigma() {
        let sc = two_robots();
        let noise = NoiseOptions { actuation_noise: 0.5, ..Default::default() };
        let mut n = TrialNoise::draw(&sc, &noise, Trial { seed: 5, index: 2 });
        let mut out = [Vec2::ZERO; 2];
        let (mut sum, mut sq, mut count) = (0.0, 0.0, 0.0);
        for _ in 0..20_000 {
            n.actuation(&mut out);
            for v in out {
                for x in [v.x, v.y] {
                    sum += x;
                    sq += x * x;
                    count += 1.0;
                }
            }
        }
        let (mean, var) = (sum / count, sq / count);
        assert!(mean.abs() < 0.01, "{mean}");
        assert!((var.sqrt() - 0.5).abs() < 0.005, "{}", var.sqrt());
    }
}
