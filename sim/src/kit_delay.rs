//! The League of Robot Runners' delays (`--delay-from`): drawn tick by tick as a problem's
//! `delayConfig` says ([`DelayConfig`]), on the trial's own stream (model 4 of `noise.rs`),
//! so a trial's delays are the same alone, in a batch, under either policy and on any
//! machine.
//!
//! A tick is one solver step of the plan (its `step_time` option, 1 step when absent; a
//! LoRR output's tick is `--step-time` steps). At tick `k`, as the kit's generator does:
//! every robot's delay left shrinks by a tick; then each robot with none left may start
//! one: bernoulli, each such robot with probability `p_delay` (one draw per free robot, in
//! robot order); poisson, a Poisson number with mean `p_delay` × robots, at most the free
//! robots, picked uniformly (a partial Fisher–Yates shuffle of the free robots). Each delay
//! lasts `d` ticks, uniform in `min_delay..=max_delay` or gaussian (rounded, halves away
//! from zero, clamped), and holds the robot in ticks `k` to `k + d - 1`: run time
//! `[k · tick, (k + d) · tick)`. What holding means for the reference is `clock.rs`'s.
//!
//! The draws depend on nothing the run does, only on the seed and the trial: a robot's
//! delays are a fixed schedule of the trial. Only `+ − × ÷ sqrt` and libm's portable `exp`,
//! `log` and `cos` touch the numbers.

use coati_model::lorr::{DelayConfig, DurationModel, EventModel};
use rand::RngExt;
use rand_chacha::ChaCha8Rng;

/// A Poisson draw is a sum of draws of means at most this (Knuth's product of uniforms,
/// whose `exp(-mean)` stays far from underflow).
const POISSON_CHUNK: f64 = 16.0;

pub(crate) struct KitDelays {
    config: DelayConfig,
    /// Run time of one tick, steps.
    tick: f64,
    /// The next tick to draw.
    next: u64,
    /// Ticks of delay each robot has left, the kit's `remaining_delay`.
    remaining: Vec<u32>,
    rng: ChaCha8Rng,
    free: Vec<usize>,
    /// The delays the last tick drawn started, as (robot, ticks).
    events: Vec<(usize, u32)>,
}

impl KitDelays {
    pub(crate) fn new(config: DelayConfig, robots: usize, tick: f64, rng: ChaCha8Rng) -> KitDelays {
        KitDelays {
            config,
            tick,
            next: 0,
            remaining: vec![0; robots],
            rng,
            free: Vec::with_capacity(robots),
            events: Vec::new(),
        }
    }

    /// Draws tick `self.next`: each delay that starts, as (robot, ticks).
    pub(crate) fn draw_tick(&mut self) -> &[(usize, u32)] {
        let mut events = std::mem::take(&mut self.events);
        events.clear();
        self.next += 1;
        for r in &mut self.remaining {
            *r = r.saturating_sub(1);
        }
        let p = self.config.p_delay;
        match self.config.event_model {
            EventModel::Bernoulli => {
                for i in 0..self.remaining.len() {
                    if self.remaining[i] == 0 && self.rng.random::<f64>() < p {
                        let d = self.duration();
                        self.remaining[i] = d;
                        events.push((i, d));
                    }
                }
            }
            EventModel::Poisson => {
                self.free.clear();
                self.free.extend((0..self.remaining.len()).filter(|&i| self.remaining[i] == 0));
                let mean = self.remaining.len() as f64 * p;
                let count = (poisson(&mut self.rng, mean) as usize).min(self.free.len());
                for j in 0..count {
                    let left = (self.free.len() - j) as u64;
                    let k = j + (self.rng.random::<u64>() % left) as usize;
                    self.free.swap(j, k);
                }
                for j in 0..count {
                    let (i, d) = (self.free[j], self.duration());
                    self.remaining[i] = d;
                    events.push((i, d));
                }
            }
        }
        self.events = events;
        &self.events
    }

    /// Draws every tick that starts before run time `t` and hands each delay to `hold` as
    /// the robot and its run-time window `[from, until)`.
    pub(crate) fn before(&mut self, t: f64, mut hold: impl FnMut(usize, f64, f64)) {
        let tick = self.tick;
        while (self.next as f64) * tick < t - 1e-9 {
            let k = self.next;
            for &(i, d) in self.draw_tick() {
                hold(i, k as f64 * tick, (k + d as u64) as f64 * tick);
            }
        }
    }

    /// One delay's length in ticks.
    fn duration(&mut self) -> u32 {
        let c = &self.config;
        let (lo, hi) = (c.min_delay, c.max_delay);
        if lo == hi {
            return lo;
        }
        match c.duration_model {
            DurationModel::Uniform => {
                let span = (hi - lo) as u64 + 1;
                lo + (self.rng.random::<u64>() % span) as u32
            }
            DurationModel::Gaussian => {
                let (mean, sd) = c.gaussian();
                let x = if sd > 0.0 {
                    let (u, v): (f64, f64) = (self.rng.random(), self.rng.random());
                    // u in (0, 1]: the logarithm is finite.
                    let z = (-2.0 * libm::log(1.0 - u)).sqrt() * libm::cos(2.0 * std::f64::consts::PI * v);
                    mean + sd * z
                } else {
                    mean
                };
                x.round().clamp(lo as f64, hi as f64) as u32
            }
        }
    }
}

/// A Poisson draw of mean `mean`: Knuth's count of uniforms whose product stays above
/// `exp(-mean)`, over chunks of mean at most [`POISSON_CHUNK`].
fn poisson(rng: &mut ChaCha8Rng, mean: f64) -> u64 {
    if !(mean > 0.0) {
        return 0;
    }
    let chunks = (mean / POISSON_CHUNK).ceil().max(1.0);
    let floor = libm::exp(-mean / chunks);
    let mut count = 0;
    for _ in 0..chunks as u64 {
        let mut product = 1.0;
        loop {
            product *= rng.random::<f64>();
            if product <= floor {
                break;
            }
            count += 1;
        }
    }
    count
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    fn config(event: EventModel, duration: DurationModel, p: f64, lo: u32, hi: u32) -> DelayConfig {
        DelayConfig {
            seed: 0,
            min_delay: lo,
            max_delay: hi,
            event_model: event,
            p_delay: p,
            duration_model: duration,
            gauss_mean_ratio: Some(0.5),
            gauss_std_ratio: Some(0.22),
        }
    }

    fn rng(index: u64) -> ChaCha8Rng {
        let mut r = ChaCha8Rng::seed_from_u64(9);
        r.set_stream(index);
        r
    }

    /// Every tick of `ticks`: the events, and how many robots were free before it.
    fn run(c: DelayConfig, robots: usize, ticks: u64) -> (Vec<Vec<(usize, u32)>>, Vec<usize>) {
        let mut k = KitDelays::new(c, robots, 1.0, rng(0));
        let (mut all, mut free) = (Vec::new(), Vec::new());
        for _ in 0..ticks {
            // Free at this tick: no delay left after the tick's decrement.
            free.push(k.remaining.iter().filter(|&&r| r <= 1).count());
            all.push(k.draw_tick().to_vec());
        }
        (all, free)
    }

    #[test]
    fn bernoulli_events_start_at_rate_p_per_free_robot_and_tick_and_last_within_the_range() {
        let c = config(EventModel::Bernoulli, DurationModel::Uniform, 0.01, 3, 7);
        let (events, free) = run(c, 50, 20_000);
        let starts: usize = events.iter().map(Vec::len).sum();
        let chances: usize = free.iter().sum();
        let rate = starts as f64 / chances as f64;
        // About 9,500 starts: 3 sigma of the rate is 0.0003.
        assert!((rate - 0.01).abs() < 0.0003, "{rate} over {chances} chances");
        let mut lengths = [0usize; 8];
        for &(_, d) in events.iter().flatten() {
            lengths[d as usize] += 1;
        }
        assert_eq!(lengths[..3].iter().sum::<usize>(), 0, "{lengths:?}");
        // Uniform over 3..=7: each about a fifth, within 4 sigma (about 160).
        assert!(lengths[3..].iter().all(|&n| (n as f64 - starts as f64 / 5.0).abs() < 180.0), "{lengths:?}");
    }

    #[test]
    fn a_robot_in_a_delay_starts_no_other_until_it_is_over() {
        let c = config(EventModel::Bernoulli, DurationModel::Uniform, 0.3, 2, 6);
        let (events, _) = run(c, 4, 5_000);
        for robot in 0..4 {
            let mut busy_until = 0u64;
            for (t, tick) in events.iter().enumerate() {
                for &(i, d) in tick {
                    if i == robot {
                        assert!(t as u64 >= busy_until, "robot {robot} at tick {t}, in a delay until {busy_until}");
                        busy_until = t as u64 + d as u64;
                    }
                }
            }
        }
    }

    #[test]
    fn gaussian_durations_have_the_kit_mean_and_deviation_clamped_to_the_range() {
        // The maze problem's model: 5 to 12 ticks, mean 5 + 7 · 0.5 = 8.5, deviation 7 · 0.22.
        let c = config(EventModel::Bernoulli, DurationModel::Gaussian, 0.05, 5, 12);
        let (events, _) = run(c, 100, 4_000);
        let d: Vec<f64> = events.iter().flatten().map(|&(_, d)| d as f64).collect();
        assert!(d.len() > 5_000, "{}", d.len());
        assert!(d.iter().all(|&x| (5.0..=12.0).contains(&x)));
        let mean = d.iter().sum::<f64>() / d.len() as f64;
        let sd = (d.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / d.len() as f64).sqrt();
        // What the rounded and clamped normal gives: P(k) from the normal's distribution
        // function over [k - 1/2, k + 1/2), the ends taking the tails.
        let phi = |x: f64| 0.5 * (1.0 + libm::erf((x - 8.5) / (1.54 * std::f64::consts::SQRT_2)));
        let p = |k: f64| {
            let lo = if k == 5.0 { 0.0 } else { phi(k - 0.5) };
            let hi = if k == 12.0 { 1.0 } else { phi(k + 0.5) };
            hi - lo
        };
        let want_mean: f64 = (5..=12).map(|k| k as f64 * p(k as f64)).sum();
        let want_sd = (5..=12).map(|k| (k as f64 - want_mean).powi(2) * p(k as f64)).sum::<f64>().sqrt();
        assert!((want_mean - 8.5).abs() < 1e-9 && (want_sd - 1.5).abs() < 0.1, "{want_mean} {want_sd}");
        assert!((mean - want_mean).abs() < 0.05, "{mean} against {want_mean}");
        assert!((sd - want_sd).abs() < 0.04, "{sd} against {want_sd}");
        // min = max: always that, no draw.
        let c = config(EventModel::Bernoulli, DurationModel::Gaussian, 0.5, 4, 4);
        assert!(run(c, 10, 200).0.iter().flatten().all(|&(_, d)| d == 4));
    }

    #[test]
    fn poisson_events_start_at_mean_p_times_robots_per_tick_on_free_robots() {
        let c = config(EventModel::Poisson, DurationModel::Uniform, 0.002, 1, 1);
        // Delays of one tick: every robot is free at every tick. Mean 1000 · 0.002 = 2 per
        // tick; over 10,000 ticks 20,000 events, 3 sigma 424.
        let (events, _) = run(c, 1000, 10_000);
        let n: Vec<usize> = events.iter().map(Vec::len).collect();
        let total: usize = n.iter().sum();
        assert!((total as f64 - 20_000.0).abs() < 430.0, "{total}");
        let var = n.iter().map(|&k| (k as f64 - 2.0).powi(2)).sum::<f64>() / n.len() as f64;
        assert!((var - 2.0).abs() < 0.15, "the variance of a Poisson count is its mean: {var}");
        // No robot twice in a tick, and every robot is picked about as often.
        let mut per = vec![0usize; 1000];
        for tick in &events {
            let mut ids: Vec<usize> = tick.iter().map(|e| e.0).collect();
            ids.sort();
            ids.dedup();
            assert_eq!(ids.len(), tick.len());
            for i in ids {
                per[i] += 1;
            }
        }
        assert!(per.iter().all(|&k| k < 60), "{:?}", per.iter().max());
        // A large mean (10 · 0.5 · 1000 = 5000 per tick) is capped at the free robots.
        let c = config(EventModel::Poisson, DurationModel::Uniform, 0.5, 3, 3);
        let (events, free) = run(c, 10_000, 6);
        assert!((events[0].len() as f64 - 5_000.0).abs() < 300.0, "{}", events[0].len());
        for (tick, f) in events.iter().zip(&free) {
            assert!(tick.len() <= *f, "{} > {f}", tick.len());
        }
    }

    #[test]
    fn delays_hold_whole_ticks_of_run_time() {
        // Two steps per tick: the delay of tick k of d ticks holds [2k, 2k + 2d).
        let c = config(EventModel::Bernoulli, DurationModel::Uniform, 1.0, 3, 3);
        let mut k = KitDelays::new(c, 2, 2.0, rng(1));
        let mut held = Vec::new();
        for step in 1..=8u64 {
            k.before(step as f64, |i, from, until| held.push((step, i, from, until)));
        }
        // Ticks 0 and 3 start delays (each of 3 ticks, the robot free again at tick 3).
        assert_eq!(held, vec![(1, 0, 0.0, 6.0), (1, 1, 0.0, 6.0), (7, 0, 6.0, 12.0), (7, 1, 6.0, 12.0)]);
    }
}
