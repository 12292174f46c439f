//! coati's model: the data every stage reads, and the field's file formats.
//!
//! - [`Scenario`] (format v1, TOML) is the world, robots and obstacles; [`Plan`]
//!   (`coati-plan/1`, JSON) is one path per robot, optionally timed.
//! - [`geom`] is the exact geometry, [`timing`] the execution timing model ([`Trajectory`])
//!   and [`DynamicObstacle::position_at`] the one motion model of dynamic obstacles: the
//!   planners, the simulator and the validator call the same functions.
//! - [`options`] defines every option once: the planners', the simulator's and the noise of
//!   robust trials.
//! - [`trace`] is the vocabulary of an executed run: the kinds of things a robot meets
//!   ([`Kind`], [`PerKind`]), [`Event`]s, the per-step [`StepRecord`] pushed to an
//!   [`Observer`], and the run's [`Summary`]. The simulator produces them; the validator and
//!   the recorder read them without compiling the physics engine.
//! - [`mapf`] holds the multi-agent path finding formats (MovingAI maps and scenario files,
//!   LaCAM and EECBS plan files), the MAPF validity check and the cell paths of a grid plan;
//!   [`read_plan`] reads a plan file of any format coati knows.
//! - [`lorr`] holds the League of Robot Runners formats: its problems as grid scenarios,
//!   its outputs as plans.
//! - [`input`] is the one error of bad input ([`InputError`]: file, entry, message);
//!   [`control`] carries cancellation, deadline and progress into every long loop.
//!
//! Everything is a pure function of text and plain data: no files, no clock in results,
//! no printing, no physics.

pub mod bounds;
pub mod control;
pub mod geom;
pub mod input;
pub mod lorr;
pub mod mapf;
pub mod options;
pub mod plan;
pub mod plan_file;
pub mod scenario;
pub mod timing;
pub mod trace;

pub use bounds::Bounds;
pub use control::{Control, Stop};
pub use geom::{Aabb, Shape, Vec2};
pub use input::{InputError, Problem};
pub use options::{
    NoiseOptions, ObjectiveKind, OptionError, OptionNames, PlanOptions, PlannerKind, Policy, SimOptions, Trial,
};
pub use plan::{Motion, Objective, PLAN_FORMAT, Plan, RobotPlan};
pub use plan_file::{PlanFormat, read_plan, read_plan_with};
pub use scenario::{
    DiffDrive, Drive, DynamicObstacle, GridSource, Parsed, Robot, RobotParams, Scenario, StaticObstacle,
};
pub use timing::Trajectory;
pub use trace::{Event, Kind, Observer, ObserverError, PerKind, StepRecord, Summary};

#[cfg(test)]
mod testutil;
