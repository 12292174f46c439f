//! What a run produces: the per-step records pushed to observers, the events and episodes,
//! the end-of-run summary, the trace digest and the [`TraceCollector`] observer.
//!
//! Every float is an `f64` in map units and steps, every list is in a fixed order (robots
//! and dynamic obstacles in scenario order, events in the order they were produced), so
//! the same run gives the same bytes when serialised.

use coati_planner::Vec2;
pub use coati_planner::timing::{Demand, DemandKind};
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

/// Receives the run as it is produced: every step (step 0 is the initial state), then the
/// summary once. The validation report and the recording are observers; so is
/// [`TraceCollector`].
pub trait Observer {
    fn step(&mut self, record: &StepRecord);
    fn finish(&mut self, summary: &Summary);
}

/// Surface-to-surface distance from a robot to the nearest thing of each kind, map units:
/// negative when they overlap, `f64::INFINITY` when there is nothing of that kind.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Clearance {
    #[serde(with = "infinite_as_null")]
    pub robot: f64,
    #[serde(rename = "static", with = "infinite_as_null")]
    pub static_: f64,
    #[serde(with = "infinite_as_null")]
    pub dynamic: f64,
    /// To the world's bounds. Recorded, but not held to `d_safe`: the planners only ask a
    /// robot to stay inside the world, so only touching a wall counts (as a contact).
    #[serde(with = "infinite_as_null")]
    pub wall: f64,
}

impl Clearance {
    pub const NONE: Clearance =
        Clearance { robot: f64::INFINITY, static_: f64::INFINITY, dynamic: f64::INFINITY, wall: f64::INFINITY };

    pub fn get(&self, kind: ClearanceKind) -> f64 {
        match kind {
            ClearanceKind::Robot => self.robot,
            ClearanceKind::Static => self.static_,
            ClearanceKind::Dynamic => self.dynamic,
            ClearanceKind::Wall => self.wall,
        }
    }

    pub(crate) fn set(&mut self, kind: ClearanceKind, value: f64) {
        match kind {
            ClearanceKind::Robot => self.robot = value,
            ClearanceKind::Static => self.static_ = value,
            ClearanceKind::Dynamic => self.dynamic = value,
            ClearanceKind::Wall => self.wall = value,
        }
    }

    /// The smaller of each component.
    pub fn min(&self, o: &Clearance) -> Clearance {
        Clearance {
            robot: self.robot.min(o.robot),
            static_: self.static_.min(o.static_),
            dynamic: self.dynamic.min(o.dynamic),
            wall: self.wall.min(o.wall),
        }
    }
}

/// What a clearance is measured to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ClearanceKind {
    Robot,
    Static,
    Dynamic,
    Wall,
}

impl ClearanceKind {
    pub const ALL: [ClearanceKind; 4] =
        [ClearanceKind::Robot, ClearanceKind::Static, ClearanceKind::Dynamic, ClearanceKind::Wall];
    /// The kinds held to `d_safe` (margin episodes).
    pub const MARGIN: [ClearanceKind; 3] = [ClearanceKind::Robot, ClearanceKind::Static, ClearanceKind::Dynamic];

    pub fn contact_kind(self) -> ContactKind {
        match self {
            ClearanceKind::Robot => ContactKind::RobotRobot,
            ClearanceKind::Static => ContactKind::RobotStatic,
            ClearanceKind::Dynamic => ContactKind::RobotDynamic,
            ClearanceKind::Wall => ContactKind::RobotWall,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ContactKind {
    RobotRobot,
    RobotStatic,
    RobotDynamic,
    RobotWall,
}

/// One robot at the end of a step.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RobotState {
    pub position: Vec2,
    /// Map units per step.
    pub velocity: Vec2,
    /// Where the reference trajectory is at this step (the goal once it has ended).
    pub reference: Vec2,
    pub arrived: bool,
    pub clearance: Clearance,
}

/// The world at the end of one step, and what happened during it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StepRecord {
    pub step: u64,
    /// In scenario order; ids are in [`Summary::robots`].
    pub robots: Vec<RobotState>,
    /// Dynamic obstacle centres, in scenario order; ids are in [`Summary::dynamic_ids`].
    pub dynamic: Vec<Vec2>,
    /// Events produced by this step, in order. A [`EventKind::ContactEnded`] is produced
    /// one step after the separation it reports (the debounce window, see
    /// [`ContactEpisode`]), so its `step` may be the previous step.
    pub events: Vec<Event>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EventKind {
    ContactStarted,
    ContactEnded,
    Arrived,
    MarginStarted,
    MarginEnded,
}

/// Something that happened. `a` is always a robot id; `b` is the other party (a robot id,
/// a dynamic obstacle id `D1`, a static id `S1` or a wall `wall-xmin`/`wall-xmax`/
/// `wall-ymin`/`wall-ymax`), absent for [`EventKind::Arrived`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Event {
    /// The step the event is about (see [`StepRecord::events`]).
    pub step: u64,
    pub kind: EventKind,
    pub a: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub b: Option<String>,
    /// Contact events: what touched what.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub contact: Option<ContactKind>,
    /// Margin events: which clearance went below `d_safe`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub margin: Option<ClearanceKind>,
    /// ContactStarted: the world point where the two touch.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub point: Option<Vec2>,
    /// MarginStarted: the clearance at the start; MarginEnded: the episode's minimum.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub value: Option<f64>,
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
    pub kind: ContactKind,
    /// A robot id (for robot-robot, the one that comes first in the scenario).
    pub a: String,
    pub b: String,
    pub start_step: u64,
    /// Step of the separation; `None` when still touching at the end of the run.
    pub end_step: Option<u64>,
    /// World point where they touched at the start.
    pub point: Vec2,
}

/// A stretch of steps during which a robot's clearance of one kind was below `d_safe`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MarginEpisode {
    pub robot: String,
    pub kind: ClearanceKind,
    /// The nearest thing of that kind when the clearance was smallest.
    pub other: String,
    pub start_step: u64,
    /// First step back at or above `d_safe`; `None` when still below at the end of the run.
    pub end_step: Option<u64>,
    pub min: f64,
    pub min_step: u64,
}

/// Contact episodes a robot took part in, by kind.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct ContactCounts {
    pub robot_robot: u32,
    pub robot_static: u32,
    pub robot_dynamic: u32,
    pub robot_wall: u32,
}

impl ContactCounts {
    pub fn get(&self, kind: ContactKind) -> u32 {
        match kind {
            ContactKind::RobotRobot => self.robot_robot,
            ContactKind::RobotStatic => self.robot_static,
            ContactKind::RobotDynamic => self.robot_dynamic,
            ContactKind::RobotWall => self.robot_wall,
        }
    }

    pub fn total(&self) -> u32 {
        self.robot_robot + self.robot_static + self.robot_dynamic + self.robot_wall
    }

    pub(crate) fn add(&mut self, kind: ContactKind) {
        match kind {
            ContactKind::RobotRobot => self.robot_robot += 1,
            ContactKind::RobotStatic => self.robot_static += 1,
            ContactKind::RobotDynamic => self.robot_dynamic += 1,
            ContactKind::RobotWall => self.robot_wall += 1,
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RobotSummary {
    pub id: String,
    pub arrived: bool,
    pub arrival_step: Option<u64>,
    /// Length actually driven: the sum of the displacements of every physics step.
    pub travelled: f64,
    /// Smallest clearance of each kind over the run (step 0 included).
    pub min_clearance: Clearance,
    pub contacts: ContactCounts,
    /// Empty unless the plan's `times` ask more than `max_speed` or `max_accel`.
    pub demands: Vec<Demand>,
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
    pub fn contacts(&self, kind: ContactKind) -> impl Iterator<Item = &ContactEpisode> {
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
    fn step(&mut self, record: &StepRecord) {
        self.trace.steps.push(record.clone());
    }
    fn finish(&mut self, summary: &Summary) {
        self.trace.summary = Some(summary.clone());
    }
}

/// The running SHA-256 of a trace. The encoding is fixed: little-endian integers, the
/// bits of every `f64`, strings as their length and UTF-8 bytes, absent values as a 0
/// byte and present ones as a 1 byte before them.
pub(crate) struct TraceDigest(Sha256);

impl TraceDigest {
    pub(crate) fn new() -> Self {
        let mut h = Sha256::new();
        h.update(b"coati-trace/1");
        TraceDigest(h)
    }

    fn u64(&mut self, x: u64) {
        self.0.update(x.to_le_bytes());
    }
    fn f64(&mut self, x: f64) {
        self.0.update(x.to_bits().to_le_bytes());
    }
    fn vec2(&mut self, v: Vec2) {
        self.f64(v.x);
        self.f64(v.y);
    }
    fn str(&mut self, s: &str) {
        self.u64(s.len() as u64);
        self.0.update(s.as_bytes());
    }
    fn tag(&mut self, t: u8) {
        self.0.update([t]);
    }

    pub(crate) fn step(&mut self, r: &StepRecord) {
        self.u64(r.step);
        self.u64(r.robots.len() as u64);
        for s in &r.robots {
            self.vec2(s.position);
            self.vec2(s.velocity);
            self.vec2(s.reference);
            self.tag(s.arrived as u8);
            for k in ClearanceKind::ALL {
                self.f64(s.clearance.get(k));
            }
        }
        self.u64(r.dynamic.len() as u64);
        for &p in &r.dynamic {
            self.vec2(p);
        }
        self.u64(r.events.len() as u64);
        for e in &r.events {
            self.u64(e.step);
            self.tag(e.kind as u8);
            self.str(&e.a);
            match &e.b {
                Some(b) => {
                    self.tag(1);
                    self.str(b);
                }
                None => self.tag(0),
            }
            self.tag(e.contact.map_or(0, |c| c as u8 + 1));
            self.tag(e.margin.map_or(0, |m| m as u8 + 1));
            match e.point {
                Some(p) => {
                    self.tag(1);
                    self.vec2(p);
                }
                None => self.tag(0),
            }
            match e.value {
                Some(v) => {
                    self.tag(1);
                    self.f64(v);
                }
                None => self.tag(0),
            }
        }
    }

    pub(crate) fn hex(self) -> String {
        use std::fmt::Write;
        let mut s = String::with_capacity(64);
        for b in self.0.finalize() {
            let _ = write!(s, "{b:02x}");
        }
        s
    }
}

/// JSON has no infinity: "nothing of that kind" is written as `null` and read back.
mod infinite_as_null {
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
        if x.is_finite() { s.serialize_f64(*x) } else { s.serialize_none() }
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::INFINITY))
    }
}
