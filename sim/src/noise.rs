//! What makes one execution of a plan differ from another: the noise models of robust
//! trials, defined once ([`NoiseOptions`]), and the draws of one trial ([`TrialNoise`]).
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

use coati_planner::{DynamicObstacle, OptionError, Scenario, Vec2};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::fmt;
use std::str::FromStr;

/// Which trial: the seed of the noise and the trial's index. The ideal run needs none.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Trial {
    pub seed: u64,
    pub index: u64,
}

/// Random stops: at every step each robot that is moving is stopped with `probability`,
/// for a whole number of steps drawn uniformly from `min..=max`. Written `P:MIN-MAX`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Delay {
    pub probability: f64,
    pub min: u32,
    pub max: u32,
}

/// The longest stop a delay may ask for, steps: beyond it a run is a different question.
pub const MAX_DELAY_STEPS: u32 = 1_000_000;

impl FromStr for Delay {
    type Err = String;

    fn from_str(s: &str) -> Result<Delay, String> {
        let form = "write it P:MIN-MAX, e.g. 0.02:1-5 (probability per step, stop of MIN to MAX steps)";
        let (p, range) = s.split_once(':').ok_or_else(|| format!("{s:?} has no ':'; {form}"))?;
        let (min, max) = range.split_once('-').ok_or_else(|| format!("{s:?} has no MIN-MAX range; {form}"))?;
        let probability: f64 = p.trim().parse().map_err(|_| format!("probability {p:?} is not a number; {form}"))?;
        let steps =
            |x: &str| x.trim().parse::<u32>().map_err(|_| format!("{x:?} is not a whole number of steps; {form}"));
        let d = Delay { probability, min: steps(min)?, max: steps(max)? };
        d.check()?;
        Ok(d)
    }
}

impl Delay {
    fn check(&self) -> Result<(), String> {
        if !(self.probability.is_finite() && (0.0..=1.0).contains(&self.probability)) {
            return Err(format!("the probability must be between 0 and 1, got {}", self.probability));
        }
        if self.min == 0 || self.min > self.max || self.max > MAX_DELAY_STEPS {
            return Err(format!(
                "the stop must last 1 to {MAX_DELAY_STEPS} steps with MIN <= MAX, got {}-{}",
                self.min, self.max
            ));
        }
        Ok(())
    }
}

impl fmt::Display for Delay {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}-{}", self.probability, self.min, self.max)
    }
}

/// Dynamic obstacles off schedule: each starts up to `steps` early or late and moves at its
/// speed times a factor up to `1 ± speed` (both uniform). Written `T` or `T:F`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Jitter {
    pub steps: f64,
    pub speed: f64,
}

impl FromStr for Jitter {
    type Err = String;

    fn from_str(s: &str) -> Result<Jitter, String> {
        let form = "write it T or T:F, e.g. 3:0.1 (up to 3 steps early or late, speed within ±10%)";
        let (t, f) = s.split_once(':').unwrap_or((s, "0"));
        let number = |x: &str| x.trim().parse::<f64>().map_err(|_| format!("{x:?} is not a number; {form}"));
        let j = Jitter { steps: number(t)?, speed: number(f)? };
        j.check()?;
        Ok(j)
    }
}

impl Jitter {
    fn check(&self) -> Result<(), String> {
        if !(self.steps.is_finite() && self.steps >= 0.0) {
            return Err(format!("the shift T must be a non-negative number of steps, got {}", self.steps));
        }
        if !(self.speed.is_finite() && (0.0..1.0).contains(&self.speed)) {
            return Err(format!("the speed factor F must be at least 0 and below 1, got {}", self.speed));
        }
        Ok(())
    }
}

impl fmt::Display for Jitter {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}", self.steps, self.speed)
    }
}

/// Serde for the `P:MIN-MAX` and `T:F` forms: the string a suite file and the command line
/// share (a jitter may also be a bare number of steps).
macro_rules! string_form {
    ($t:ty) => {
        impl Serialize for $t {
            fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                s.collect_str(self)
            }
        }

        impl<'de> Deserialize<'de> for $t {
            fn deserialize<D: Deserializer<'de>>(d: D) -> Result<$t, D::Error> {
                #[derive(Deserialize)]
                #[serde(untagged)]
                enum Form {
                    Text(String),
                    Number(f64),
                }
                let text = match Form::deserialize(d)? {
                    Form::Text(s) => s,
                    Form::Number(x) => x.to_string(),
                };
                text.parse().map_err(serde::de::Error::custom)
            }
        }
    };
}

string_form!(Delay);
string_form!(Jitter);

/// The noise of robust trials, each model off by default and drawn anew for every trial.
/// Defined once, like [`crate::SimOptions`]: the command line (`--delay 0.02:1-5`) and
/// suite files (`delay = "0.02:1-5"`) read this struct.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "cli", derive(clap::Args))]
#[serde(default, deny_unknown_fields)]
pub struct NoiseOptions {
    /// P:MIN-MAX: at every step each moving robot stops with probability P for MIN to MAX
    /// whole steps (uniform). Its reference waits: it brakes at 0.8 × max_accel, stands
    /// for the drawn number of steps, then goes on from where it stopped.
    #[cfg_attr(feature = "cli", arg(long, value_name = "P:MIN-MAX"))]
    pub delay: Option<Delay>,
    /// SIGMA: Gaussian noise on the velocity the controller commands, per axis and redrawn
    /// every step, of standard deviation SIGMA × max_speed (map units per step; the robot
    /// still keeps to max_speed and max_accel). 0: off.
    #[cfg_attr(feature = "cli", arg(long, value_name = "SIGMA", default_value_t = 0.0))]
    pub actuation_noise: f64,
    /// T[:F]: every dynamic obstacle starts up to T steps early or late and moves at its
    /// speed times up to 1 ± F (both uniform).
    #[cfg_attr(feature = "cli", arg(long, value_name = "T[:F]"))]
    pub obstacle_jitter: Option<Jitter>,
    /// R: robots start up to R map units from their start (uniform in the disk), never
    /// touching anything. 0: off.
    #[cfg_attr(feature = "cli", arg(long, value_name = "R", default_value_t = 0.0))]
    pub start_noise: f64,
}

impl NoiseOptions {
    /// Checks every model under its key.
    pub fn validate(&self) -> Result<(), OptionError> {
        if let Some(d) = &self.delay {
            d.check().map_err(|m| OptionError::new("delay", m))?;
        }
        if let Some(j) = &self.obstacle_jitter {
            j.check().map_err(|m| OptionError::new("obstacle_jitter", m))?;
        }
        if !(self.actuation_noise.is_finite() && self.actuation_noise >= 0.0) {
            return Err(OptionError::new(
                "actuation_noise",
                format!("must be a non-negative number (a fraction of max_speed), got {}", self.actuation_noise),
            ));
        }
        if !(self.start_noise.is_finite() && self.start_noise >= 0.0) {
            return Err(OptionError::new(
                "start_noise",
                format!("must be a non-negative number of map units, got {}", self.start_noise),
            ));
        }
        Ok(())
    }

    /// Whether any model is on: without one, every trial is the ideal run.
    pub fn any(&self) -> bool {
        self.delay.is_some_and(|d| d.probability > 0.0)
            || self.actuation_noise > 0.0
            || self.obstacle_jitter.is_some_and(|j| j.steps > 0.0 || j.speed > 0.0)
            || self.start_noise > 0.0
    }
}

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
fn stream(trial: Trial, model: u128) -> ChaCha8Rng {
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

    #[test]
    fn the_string_forms_read_and_write_back() {
        let d: Delay = "0.02:1-5".parse().unwrap();
        assert_eq!(d, Delay { probability: 0.02, min: 1, max: 5 });
        assert_eq!(d.to_string(), "0.02:1-5");
        let j: Jitter = "3:0.1".parse().unwrap();
        assert_eq!((j.steps, j.speed), (3.0, 0.1));
        assert_eq!("2.5".parse::<Jitter>().unwrap(), Jitter { steps: 2.5, speed: 0.0 });
        let o: NoiseOptions = toml::from_str("delay = \"0.05:2-2\"\nobstacle_jitter = 4\nstart_noise = 0.3\n").unwrap();
        assert_eq!(o.delay, Some(Delay { probability: 0.05, min: 2, max: 2 }));
        assert_eq!(o.obstacle_jitter, Some(Jitter { steps: 4.0, speed: 0.0 }));
        assert!(serde_json::to_string(&o).unwrap().contains("\"delay\":\"0.05:2-2\""));
        assert!(!NoiseOptions::default().any());
        assert!(o.any());
    }

    #[test]
    fn bad_forms_and_values_say_what_to_write() {
        let cases = [
            ("0.02", "\"0.02\" has no ':'; write it P:MIN-MAX, e.g. 0.02:1-5"),
            ("0.02:5", "\"0.02:5\" has no MIN-MAX range"),
            ("x:1-5", "probability \"x\" is not a number"),
            ("0.02:1-y", "\"y\" is not a whole number of steps"),
            ("1.5:1-5", "the probability must be between 0 and 1, got 1.5"),
            ("0.1:5-1", "the stop must last 1 to 1000000 steps with MIN <= MAX, got 5-1"),
            ("0.1:0-3", "the stop must last 1 to 1000000 steps with MIN <= MAX, got 0-3"),
        ];
        for (text, message) in cases {
            let e = text.parse::<Delay>().unwrap_err();
            assert!(e.starts_with(message), "{text}: {e}");
        }
        assert!("-1".parse::<Jitter>().unwrap_err().starts_with("the shift T must be a non-negative number"));
        assert!("2:1".parse::<Jitter>().unwrap_err().starts_with("the speed factor F must be at least 0 and below 1"));
        let e = NoiseOptions { actuation_noise: -0.1, ..Default::default() }.validate().unwrap_err();
        assert_eq!(e.to_string(), "actuation_noise: must be a non-negative number (a fraction of max_speed), got -0.1");
        let e = NoiseOptions { start_noise: f64::NAN, ..Default::default() }.validate().unwrap_err();
        assert_eq!(e.to_string(), "start_noise: must be a non-negative number of map units, got NaN");
        let e = NoiseOptions { delay: Some(Delay { probability: 2.0, min: 1, max: 1 }), ..Default::default() }
            .validate()
            .unwrap_err();
        assert_eq!(e.to_string(), "delay: the probability must be between 0 and 1, got 2");
        let e = toml::from_str::<NoiseOptions>("delay = \"0.1:3-1\"\n").unwrap_err();
        assert!(e.to_string().contains("the stop must last 1 to 1000000 steps with MIN <= MAX, got 3-1"), "{e}");
    }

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
