//! The robots' velocity controller: what velocity change a robot asks for at each physics
//! step. The simulator turns the answer into an impulse, never into a position or a
//! velocity, so contacts keep their effect and the controller has to recover from them.

use coati_model::{RobotParams, Vec2};

/// Proportional position correction on top of the reference's feed-forward velocity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Controller {
    /// Velocity asked per unit of position error, 1/step. With 1.0 an error decays with a
    /// time constant of one step while no limit is reached; the physics step of
    /// `1/substeps` keeps the discrete loop stable for any gain below `2 × substeps`.
    pub gain: f64,
}

impl Controller {
    /// The velocity change (map units per step) the robot asks for in a physics step of
    /// `dt` steps, given its state and its target.
    ///
    /// Tracking: target velocity = reference velocity + gain × (reference − position).
    /// Holding (after arrival): the reference is the goal at rest, and the approach speed
    /// is also capped at √(2 · max_accel · distance), the speed from which the robot can
    /// still brake to a stop at the goal, so it does not overshoot.
    /// The target is capped at `max_speed`, the change at `max_accel · dt`.
    pub fn velocity_change(
        &self,
        params: &RobotParams,
        dt: f64,
        position: Vec2,
        velocity: Vec2,
        target: Target,
    ) -> Vec2 {
        (self.commanded(params, position, target) - velocity).clamp_norm(params.max_accel * dt)
    }

    /// The same with an actuator that does not do exactly what it is asked: the velocity it
    /// is commanded is off by `error` (map units per step); the robot still keeps to
    /// `max_speed` and `max_accel`.
    pub fn perturbed_velocity_change(
        &self,
        params: &RobotParams,
        dt: f64,
        position: Vec2,
        velocity: Vec2,
        target: Target,
        error: Vec2,
    ) -> Vec2 {
        let actual = (self.commanded(params, position, target) + error).clamp_norm(params.max_speed);
        (actual - velocity).clamp_norm(params.max_accel * dt)
    }

    /// The velocity the controller commands, off by an actuation `error` (map units per
    /// step; zero for none), capped at `max_speed`: what a differential robot's drive law
    /// (`drive.rs`) steers to.
    pub(crate) fn wanted(&self, params: &RobotParams, position: Vec2, target: Target, error: Vec2) -> Vec2 {
        (self.commanded(params, position, target) + error).clamp_norm(params.max_speed)
    }

    /// The velocity the controller commands, capped at `max_speed`.
    fn commanded(&self, params: &RobotParams, position: Vec2, target: Target) -> Vec2 {
        let wanted = match target {
            Target::Track { position: p_ref, velocity: v_ref } => v_ref + (p_ref - position) * self.gain,
            Target::Hold { goal } => {
                let error = goal - position;
                let dist = error.norm();
                let brake = (2.0 * params.max_accel * dist).sqrt();
                (error * self.gain).clamp_norm(brake)
            }
        };
        wanted.clamp_norm(params.max_speed)
    }
}

impl Default for Controller {
    fn default() -> Self {
        Controller { gain: 1.0 }
    }
}

/// What the controller steers to.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Target {
    /// A point of the reference trajectory and its velocity.
    Track { position: Vec2, velocity: Vec2 },
    /// The goal, after arrival.
    Hold { goal: Vec2 },
}

#[cfg(test)]
mod tests {
    use super::*;

    const P: RobotParams = RobotParams { radius: 0.5, max_speed: 1.0, max_accel: 0.5 };

    #[test]
    fn on_track_asks_only_the_feed_forward_change() {
        let c = Controller::default();
        let t = Target::Track { position: Vec2::new(3.0, 0.0), velocity: Vec2::new(0.8, 0.0) };
        let dv = c.velocity_change(&P, 0.1, Vec2::new(3.0, 0.0), Vec2::new(0.78, 0.0), t);
        assert!((dv.x - 0.02).abs() < 1e-12 && dv.y == 0.0, "{dv:?}");
    }

    #[test]
    fn limits_speed_and_acceleration() {
        let c = Controller { gain: 10.0 };
        let t = Target::Track { position: Vec2::new(100.0, 0.0), velocity: Vec2::new(1.0, 0.0) };
        // Far behind: the target speed is capped at max_speed, the change at max_accel * dt.
        let dv = c.velocity_change(&P, 0.1, Vec2::ZERO, Vec2::ZERO, t);
        assert!((dv.norm() - 0.05).abs() < 1e-12, "{dv:?}");
        let dv = c.velocity_change(&P, 0.1, Vec2::ZERO, Vec2::new(0.99, 0.0), t);
        assert!((dv.x - 0.01).abs() < 1e-12, "{dv:?}");
    }

    #[test]
    fn a_perturbed_command_keeps_the_limits() {
        let c = Controller::default();
        let t = Target::Track { position: Vec2::new(3.0, 0.0), velocity: Vec2::new(0.8, 0.0) };
        let (p, v) = (Vec2::new(3.0, 0.0), Vec2::new(0.8, 0.0));
        // No error: the plain change.
        assert_eq!(c.perturbed_velocity_change(&P, 0.1, p, v, t, Vec2::ZERO), c.velocity_change(&P, 0.1, p, v, t));
        // 0.3 sideways is asked, 0.05 per physics step (max_accel · dt) is done.
        let dv = c.perturbed_velocity_change(&P, 0.1, p, v, t, Vec2::new(0.0, 0.3));
        assert!((dv.norm() - 0.05).abs() < 1e-12 && dv.y > 0.0, "{dv:?}");
        // An error along the motion cannot push the robot beyond max_speed.
        let dv = c.perturbed_velocity_change(&P, 10.0, p, v, t, Vec2::new(0.9, 0.0));
        assert!(((v + dv).norm() - 1.0).abs() < 1e-12, "{dv:?}");
    }

    #[test]
    fn holding_caps_the_approach_at_braking_speed() {
        let c = Controller { gain: 5.0 };
        // 0.25 from the goal: gain asks 1.25, braking allows √(2 · 0.5 · 0.25) = 0.5
        // (and a step of dt = 2 would allow a change of 1).
        let dv = c.velocity_change(&P, 2.0, Vec2::new(-0.25, 0.0), Vec2::ZERO, Target::Hold { goal: Vec2::ZERO });
        assert!((dv.x - 0.5).abs() < 1e-12, "{dv:?}");
    }
}
