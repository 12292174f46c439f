//! A scenario's tables as read, before they are checked and assembled: every value that
//! could be read, and where (shared by the readers, `read.rs`, and the placement checks,
//! `placement.rs`).

use super::{Drive, DynamicObstacle, GridSource, StaticObstacle};
use crate::geom::{Shape, Vec2};

/// A `[[robots]]` entry as read: every value that could be read, and where.
pub(super) struct RawRobot {
    pub(super) at: usize,
    pub(super) entry: String,
    pub(super) id: Option<String>,
    pub(super) start: Option<Vec2>,
    pub(super) goal: Option<Vec2>,
    pub(super) start_at: usize,
    pub(super) goal_at: usize,
    pub(super) radius: Option<f64>,
    pub(super) max_speed: Option<f64>,
    pub(super) max_accel: Option<f64>,
    /// `None` when a drive key has a problem (reported).
    pub(super) drive: Option<Drive>,
}

/// What the tables hold, as far as they could be read.
pub(super) struct Raw {
    pub(super) robots: Vec<RawRobot>,
    pub(super) statics: Vec<(usize, String, Shape)>,
    pub(super) dynamics: Vec<(usize, String, DynamicObstacle)>,
    /// A grid's map and its obstacles, and where `[grid]` is.
    pub(super) grid: Option<(GridSource, Vec<StaticObstacle>, usize)>,
}
