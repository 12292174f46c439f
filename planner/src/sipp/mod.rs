//! Prioritized planning on safe intervals: the pieces [`crate::prioritized`] puts
//! together.
//!
//! - [`windows`]: exact conflict windows of straight pieces of motion (a quadratic per
//!   pair), and the start times at which a piece of the robot's own motion conflicts.
//! - [`intervals`]: interval sets, the grid index of reserved motion ([`intervals::Reservations`])
//!   and the safe intervals of a point.
//! - [`roadmap`]: the tangent graph of the inflated obstacles, shared, and each robot's view
//!   of it with its start, goal and the circles around parked robots.
//! - [`motion`]: how a route is timed in the search, and how it is written as waypoints and
//!   times within the speed and acceleration limits.
//! - [`search`]: SIPP over the roadmap for one robot.
//! - [`team`]: the team's planning state: order, fitting one robot in, naming a blocker.

pub mod intervals;
pub mod motion;
pub mod roadmap;
pub mod search;
pub mod team;
pub mod windows;

#[cfg(test)]
mod proptests;
