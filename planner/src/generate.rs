//! Random valid scenarios for Monte Carlo suites and scale tests (`coati gen`).
//!
//! Obstacles are placed apart from each other and from the walls by at least twice the
//! inflation plus D_min, so the free space stays connected and every goal is reachable;
//! starts and goals then go where format v1's rules allow them. Coordinates are rounded to
//! a tenth of a map unit (and checked after rounding), so files read well; the same
//! options and seed always give the same file.

use coati_model::control::{Control, Stop};
use coati_model::geom::{Aabb, Shape, Vec2};
use coati_model::scenario::{DynamicObstacle, Robot, RobotParams, Scenario, StaticObstacle};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GenOptions {
    pub robots: usize,
    pub statics: usize,
    pub dynamics: usize,
    /// Side of the square world, map units.
    pub world: f64,
    pub seed: u64,
}

/// Placements tried per entity before giving up.
const ATTEMPTS: usize = 10_000;

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GenError {
    #[error(
        "cannot place {what} in a {world} x {world} world after {ATTEMPTS} tries each; use a larger world or fewer robots and obstacles"
    )]
    NoRoom { what: String, world: f64 },
    /// Cancelled, or out of time.
    #[error("generating stopped: {0}")]
    Stopped(#[from] Stop),
}

fn tenth(x: f64) -> f64 {
    (x * 10.0).round() / 10.0
}

/// A random scenario that passes validation; `control` is checked before each placement.
///
/// One function: obstacles and robots are placed in one order against everything placed
/// before them, and the draws must stay in that order for a seed to give its scenario.
pub fn generate(o: &GenOptions, control: &Control) -> Result<Scenario, GenError> {
    let params = RobotParams { radius: 1.0, max_speed: 1.0, max_accel: 0.5 };
    let d_safe = 1.0;
    let infl = params.radius + d_safe;
    let d_min = 2.0 * params.radius + d_safe;
    let world = Aabb::new(Vec2::ZERO, Vec2::new(o.world, o.world));
    let mut rng = ChaCha8Rng::seed_from_u64(o.seed);
    let fail = |what: String| GenError::NoRoom { what, world: o.world };
    let point = |rng: &mut ChaCha8Rng, inset: f64| {
        let (a, b): (f64, f64) = (rng.random(), rng.random());
        Vec2::new(tenth(inset + a * (o.world - 2.0 * inset)), tenth(inset + b * (o.world - 2.0 * inset)))
    };

    // Static obstacles: two circles for every rectangle, kept apart.
    let gap = 2.0 * infl + d_min;
    let mut statics: Vec<StaticObstacle> = Vec::with_capacity(o.statics);
    for k in 0..o.statics {
        control.check()?;
        let placed = (0..ATTEMPTS).find_map(|_| {
            let c = point(&mut rng, gap);
            let shape = if k % 3 == 2 {
                let (w, h): (f64, f64) = (rng.random(), rng.random());
                let half = Vec2::new(tenth(2.0 + 4.0 * w), tenth(2.0 + 4.0 * h));
                Shape::Rect { min: c - half, max: c + half }
            } else {
                let r: f64 = rng.random();
                Shape::Circle { center: c, radius: tenth(2.0 + 3.0 * r) }
            };
            let (bc, br) = shape.bounding();
            let inside = world.inner_margin(bc) >= br + gap;
            let apart = statics.iter().all(|s| {
                let (oc, or) = s.shape.bounding();
                bc.dist(oc) >= br + or + gap
            });
            (inside && apart).then_some(shape)
        });
        let shape = placed.ok_or_else(|| fail(format!("static obstacle {} of {}", k + 1, o.statics)))?;
        statics.push(StaticObstacle { id: format!("S{}", k + 1), shape });
    }

    // Starts and goals: inside the world, clear of obstacles, D_min apart (and a unit
    // more, so that rounding never brings two too close).
    let mut starts: Vec<Vec2> = Vec::with_capacity(o.robots);
    let mut goals: Vec<Vec2> = Vec::with_capacity(o.robots);
    for k in 0..o.robots {
        control.check()?;
        for (list, what) in [(&mut starts, "start"), (&mut goals, "goal")] {
            let p = (0..ATTEMPTS)
                .map(|_| point(&mut rng, params.radius + 0.5))
                .find(|p| {
                    statics.iter().all(|s| s.shape.sdf(*p) >= infl + 0.5)
                        && list.iter().all(|q| p.dist(*q) >= d_min + 1.0)
                })
                .ok_or_else(|| fail(format!("the {what} of robot {} of {}", k + 1, o.robots)))?;
            list.push(p);
        }
    }
    let robots = (0..o.robots)
        .map(|k| Robot {
            id: format!("R{}", k + 1),
            start: starts[k],
            goal: goals[k],
            params,
            drive: Default::default(),
        })
        .collect();

    // Dynamic obstacles: not starting on a robot's start, not parking on its goal.
    let mut dynamics = Vec::with_capacity(o.dynamics);
    for k in 0..o.dynamics {
        let radius = 1.5;
        let clear = params.radius + radius + d_safe + 1.0;
        let mut end = |avoid: &[Vec2]| {
            (0..ATTEMPTS).map(|_| point(&mut rng, radius)).find(|p| avoid.iter().all(|q| p.dist(*q) >= clear))
        };
        let start = end(&starts).ok_or_else(|| fail(format!("dynamic obstacle {} of {}", k + 1, o.dynamics)))?;
        let goal = end(&goals).ok_or_else(|| fail(format!("dynamic obstacle {} of {}", k + 1, o.dynamics)))?;
        let s: f64 = rng.random();
        dynamics.push(DynamicObstacle {
            id: format!("D{}", k + 1),
            start,
            goal,
            radius,
            speed: tenth(0.2 + 0.5 * s).max(0.1),
        });
    }

    Ok(Scenario {
        name: format!("gen-r{}-s{}-d{}-w{}-seed{}", o.robots, o.statics, o.dynamics, o.world, o.seed),
        description: format!(
            "Generated by coati gen: {} robots, {} static and {} dynamic obstacles in a {} x {} world, seed {}.",
            o.robots, o.statics, o.dynamics, o.world, o.world, o.seed
        ),
        world,
        robot_defaults: params,
        d_safe,
        robots,
        static_obstacles: statics,
        dynamic_obstacles: dynamics,
        grid: None,
        lorr: None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn generated_scenarios_validate_and_repeat() {
        for (seed, robots, statics, dynamics, world) in
            [(1, 12, 9, 5, 100.0), (2, 40, 20, 10, 200.0), (3, 1, 0, 0, 20.0)]
        {
            let o = GenOptions { robots, statics, dynamics, world, seed };
            let s = generate(&o, &Control::NONE).unwrap();
            let text = s.to_toml();
            let parsed = Scenario::parse(&text, "gen.toml").unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(parsed.scenario, s);
            assert_eq!(parsed.scenario.robots.len(), robots);
            assert_eq!(generate(&o, &Control::NONE).unwrap().to_toml(), text, "same seed, same file");
            // Every robot has a way to its goal among the static obstacles.
            let b = crate::tangent::bounds(&s, &Control::NONE).unwrap();
            assert!(b.shortest.is_some(), "seed {seed}: some goal is unreachable");
        }
        let a =
            generate(&GenOptions { robots: 5, statics: 3, dynamics: 1, world: 60.0, seed: 1 }, &Control::NONE).unwrap();
        let b =
            generate(&GenOptions { robots: 5, statics: 3, dynamics: 1, world: 60.0, seed: 2 }, &Control::NONE).unwrap();
        assert_ne!(a.to_toml(), b.to_toml());
    }

    #[test]
    fn a_world_too_small_is_a_clear_error() {
        let e = generate(&GenOptions { robots: 200, statics: 0, dynamics: 0, world: 20.0, seed: 1 }, &Control::NONE)
            .unwrap_err();
        assert!(e.to_string().starts_with("cannot place the start of robot "), "{e}");
        assert!(e.to_string().ends_with("use a larger world or fewer robots and obstacles"));
    }
}
