//! Every entity path of a recording, written once: the map and the steps log to them, the
//! blueprint's views query them.

use coati_model::Kind;
use coati_model::Scenario;

pub(crate) const WORLD: &str = "world";
pub(crate) const BOUNDS: &str = "world/bounds";
pub(crate) const CIRCLES: &str = "world/static/circles";
pub(crate) const RECTS: &str = "world/static/rects";
pub(crate) const STATIC_LABELS: &str = "world/static/labels";
pub(crate) const STARTS: &str = "world/starts";
pub(crate) const GOALS: &str = "world/goals";
pub(crate) const PLANS: &str = "world/plans";
pub(crate) const ROBOTS: &str = "world/robots";
pub(crate) const DYNAMIC: &str = "world/dynamic";
pub(crate) const TRAILS: &str = "world/trails";
/// A differential robot's heading: a line from its centre to its rim, one instance per
/// differential robot (absent when every robot is omni).
pub(crate) const HEADINGS: &str = "world/headings";
pub(crate) const CONTACTS: &str = "world/contacts";
pub(crate) const EVENTS: &str = "events";
pub(crate) const CLEARANCE: &str = "metrics/clearance";
pub(crate) const D_SAFE: &str = "metrics/clearance/d_safe";
pub(crate) const ARRIVED: &str = "metrics/arrived";
/// A comparison pair's side only: the smallest clearance of each kind over the robots, one
/// instance per kind the scenario has.
pub(crate) const MIN_CLEARANCE: &str = "metrics/min_clearance";
pub(crate) const REPORT: &str = "report";

/// `metrics/clearance/robot|static|dynamic`: every robot's clearance to the nearest thing
/// of `kind`, one instance per robot.
pub(crate) fn clearance(kind: Kind) -> String {
    format!("{CLEARANCE}/{}", kind.other())
}

/// The kinds whose clearances a recording of `scenario` holds: those it has something of
/// (another robot, a static or a dynamic obstacle). Walls are not held to `d_safe`.
pub(crate) fn clearance_kinds(scenario: &Scenario) -> Vec<Kind> {
    Kind::MARGIN
        .into_iter()
        .filter(|k| match k {
            Kind::Robot => scenario.robots.len() > 1,
            Kind::Static => !scenario.static_obstacles.is_empty(),
            Kind::Dynamic => !scenario.dynamic_obstacles.is_empty(),
            Kind::Wall => false,
        })
        .collect()
}
