//! What a run produces, as data: the per-step records pushed to observers, the episodes,
//! the end-of-run summary and the [`TraceCollector`] observer. The simulator produces
//! them; the validator, the recorder and the binary read them.
//!
//! Every float is an `f64` in map units and steps, every list is in a fixed order (robots
//! and dynamic obstacles in scenario order, events in the order they were produced), so
//! the same run gives the same bytes when serialised.

pub mod event;
pub mod kind;

pub use event::Event;
pub use kind::{Kind, PerKind, margin_kinds};

use crate::geom::Vec2;
pub use crate::timing::{Demand, DemandKind};
use kind::clearances;
use serde::{Deserialize, Serialize};

/// What an observer that could not do its work returns; the run stops with it.
pub type ObserverError = Box<dyn std::error::Error + Send + Sync>;

/// Receives the run as it is produced: every step (step 0 is the initial state), then the
/// summary once. The recording and [`TraceCollector`] are observers. An observer that fails
/// (a recording that cannot be written) stops the run with its error.
pub trait Observer {
    fn step(&mut self, record: &StepRecord) -> Result<(), ObserverError>;
    fn finish(&mut self, summary: &Summary) -> Result<(), ObserverError>;
}

/// Surface-to-surface distance from a robot to the nearest thing of each kind, map units:
/// negative when they overlap, `f64::INFINITY` when there is nothing of that kind.
pub type Clearance = PerKind<f64>;

/// Contact episodes by kind.
pub type ContactCounts = PerKind<u32>;

/// One robot at the end of a step.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RobotState {
    pub position: Vec2,
    /// Map units per step.
    pub velocity: Vec2,
    /// Where the reference trajectory is at this step (the goal once it has ended).
    pub reference: Vec2,
    pub arrived: bool,
    #[serde(with = "clearances")]
    pub clearance: Clearance,
    /// A differential robot's heading, radians counter-clockwise from +x in (−π, π];
    /// absent for an omni robot, which does not turn.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub heading: Option<f64>,
}

/// The world at the end of one step, and what happened during it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StepRecord {
    pub step: u64,
    /// In scenario order; ids are in [`Summary::robots`].
    pub robots: Vec<RobotState>,
    /// Dynamic obstacle centres, in scenario order; ids are in [`Summary::dynamic_ids`].
    pub dynamic: Vec<Vec2>,
    /// Events produced by this step, in order. A [`Event::ContactEnded`] is produced
    /// one step after the separation it reports (the debounce window, see
    /// [`ContactEpisode`]), so its `step` may be the previous step.
    pub events: Vec<Event>,
}

/// Two bodies touching, from rapier's collision events. A pair that separates and touches
/// again within one step (`substeps` physics steps) continues the same episode, so a
/// robot sliding along an obstacle or jittering against another is one episode.
///
/// rapier counts a pair as touching once its solver holds a contact for it: the shapes
/// are within the contact prediction distance (0.02 map units) or would meet during the
/// next physics step. A grazing pass can therefore be a contact with a clearance of a
/// hundredth of a unit.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ContactEpisode {
    pub kind: Kind,
    /// A robot id (for robot-robot, the one that comes first in the scenario).
    pub a: String,
    pub b: String,
    pub start_step: u64,
    /// Step of the separation; `None` when still touching at the end of the run.
    pub end_step: Option<u64>,
    /// World point where they touched at the start.
    pub point: Vec2,
    /// The smallest clearance of the pair during the episode, measured within every
    /// physics step (negative: they overlapped by that much; up to rapier's contact
    /// prediction distance of 0.02 for a grazing pass).
    pub depth: f64,
}

/// A stretch of steps during which a robot's clearance of one kind was below `d_safe`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MarginEpisode {
    pub robot: String,
    pub kind: Kind,
    /// The nearest thing of that kind when the clearance was smallest.
    pub other: String,
    pub start_step: u64,
    /// First step back at or above `d_safe`; `None` when still below at the end of the run.
    pub end_step: Option<u64>,
    pub min: f64,
    pub min_step: u64,
    /// The physics step of `min_step` in which the clearance was smallest.
    pub min_substep: u32,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RobotSummary {
    pub id: String,
    pub arrived: bool,
    pub arrival_step: Option<u64>,
    /// Length actually driven: the sum of the displacements of every physics step.
    pub travelled: f64,
    /// Smallest clearance of each kind over the run (step 0 included).
    #[serde(with = "clearances")]
    pub min_clearance: Clearance,
    pub contacts: ContactCounts,
    /// Empty unless the plan's `times` ask more than `max_speed` or `max_accel`.
    pub demands: Vec<Demand>,
    /// Steps (after step 0) in which the robot's clearance to a robot, a static or a dynamic
    /// obstacle went below `d_safe`: MRPB's time in the danger zone.
    #[serde(default)]
    pub steps_below_d_safe: u64,
    /// The largest distance between the robot and its reference at the end of a step
    /// (map units): how far the controller fell behind or was pushed off.
    #[serde(default)]
    pub max_tracking_error: f64,
    /// A differential robot's largest heading error, radians: the angle between its
    /// heading and the direction its reference moves in, at the end of a step while the
    /// reference moves. Absent for an omni robot.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_heading_error: Option<f64>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// The last step simulated (the trace has this many steps plus step 0).
    pub steps_simulated: u64,
    pub substeps: u32,
    /// Every robot arrived and came to rest before the step limit.
    pub finished: bool,
    pub robots: Vec<RobotSummary>,
    pub dynamic_ids: Vec<String>,
    /// In the order they started.
    pub episodes: Vec<ContactEpisode>,
    /// In the order they started.
    pub margin_episodes: Vec<MarginEpisode>,
    /// Every event of the run, in the order the steps produced them.
    pub events: Vec<Event>,
    /// SHA-256 of the canonical encoding of every step record, lowercase hex.
    pub digest: String,
}

impl Summary {
    pub fn robot(&self, id: &str) -> Option<&RobotSummary> {
        self.robots.iter().find(|r| r.id == id)
    }

    /// Contact episodes of one kind.
    pub fn contacts(&self, kind: Kind) -> impl Iterator<Item = &ContactEpisode> {
        self.episodes.iter().filter(move |e| e.kind == kind)
    }
}

/// A whole run, as written by `--trace trace.json`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Trace {
    pub steps: Vec<StepRecord>,
    pub summary: Option<Summary>,
}

/// The observer that keeps everything.
#[derive(Clone, Debug, Default)]
pub struct TraceCollector {
    pub trace: Trace,
}

impl TraceCollector {
    pub fn new() -> Self {
        Self::default()
    }

    pub fn into_trace(self) -> Trace {
        self.trace
    }
}

impl Observer for TraceCollector {
    fn step(&mut self, record: &StepRecord) -> Result<(), ObserverError> {
        self.trace.steps.push(record.clone());
        Ok(())
    }
    fn finish(&mut self, summary: &Summary) -> Result<(), ObserverError> {
        self.trace.summary = Some(summary.clone());
        Ok(())
    }
}
