//! The yardstick of the execution benchmarks (`scale`, `grid`): a scenario's robots as plain
//! rapier disks driven along their trajectories, nothing measured, no controller's limits.
//! Each benchmark adds the obstacles its question is about.

use coati_model::{Scenario, Trajectory, Vec2};
use rapier2d::prelude::*;

pub fn v(p: Vec2) -> Vector {
    Vector::new(p.x as f32, p.y as f32)
}

/// The world with the robots in it (inserted first, in the scenario's order), and the time
/// the last [`Robots::run`] reached.
pub struct Robots {
    pub world: PhysicsWorld,
    pub bodies: Vec<RigidBodyHandle>,
    time: f32,
}

impl Robots {
    /// A world without gravity, physics steps of 0.1 steps, a disk per robot.
    pub fn new(sc: &Scenario) -> Robots {
        let mut world = PhysicsWorld::new();
        world.gravity = Vector::ZERO;
        world.integration_parameters.dt = 0.1;
        let bodies = sc
            .robots
            .iter()
            .map(|r| {
                let body = RigidBodyBuilder::dynamic().translation(v(r.start)).lock_rotations().can_sleep(false);
                let collider = ColliderBuilder::ball(r.params.radius as f32)
                    .friction(0.0)
                    .active_events(ActiveEvents::COLLISION_EVENTS);
                world.insert(body, collider).0
            })
            .collect();
        Robots { world, bodies, time: 0.0 }
    }

    /// `substeps` physics steps, each body's velocity set to its trajectory's plus a
    /// correction toward its reference position (what a tracking controller does); the sum
    /// of the robots' x, so the work cannot be optimised away.
    pub fn run(&mut self, trajectories: &[Trajectory], substeps: u64) -> f64 {
        let dt = self.world.integration_parameters.dt;
        for _ in 0..substeps {
            self.time += dt;
            for (&h, t) in self.bodies.iter().zip(trajectories) {
                let (p, vel) = t.state(self.time as f64);
                let rb = &mut self.world.bodies[h];
                let correction = (v(p) - rb.translation()) * 2.0;
                rb.set_linvel(v(vel) + correction, true);
            }
            self.world.step();
        }
        self.bodies.iter().map(|&h| self.world.bodies[h].translation().x as f64).sum()
    }
}
