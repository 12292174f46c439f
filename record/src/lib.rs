//! coati's recordings: [`Recorder`] turns an executed plan into a [Rerun](https://rerun.io)
//! recording, an `.rrd` file or a live stream to a viewer ([`Destination`]).
//!
//! Data comes in one way: the scenario and the plan when the recorder is created, every
//! [`coati_model::StepRecord`] as the simulator pushes it (the recorder is an
//! [`coati_model::Observer`]), and the validation [`coati_validate::Report`] when it is
//! closed. This crate never plans, simulates or validates.
//!
//! One recording per executed plan, on the `step` sequence timeline (one step is one unit
//! of simulated time, so no second clock is logged). What it holds, by entity path:
//!
//! | path | what | when |
//! | --- | --- | --- |
//! | `world` | a transform that flips y, so the map is the right way up in a 2D view (none for a grid map, whose rows count from the top) | static |
//! | `world/bounds` | the world's rectangle | static |
//! | `world/static/circles`, `world/static/rects` | the static obstacles, exact circles (`Ellipses2D`) and rectangles (`Boxes2D`) | static |
//! | `world/static/labels` | their ids, at their centres | static |
//! | `world/starts`, `world/goals` | small start disks and translucent goal disks of the robot's radius, labelled with robot ids | static |
//! | `world/plans` | one line strip per robot: its planned path | static |
//! | `world/robots` | one disk per robot, of its true radius, labelled with its id | positions every step |
//! | `world/dynamic` | one disk per dynamic obstacle, of its radius | positions every step |
//! | `world/trails` | the piece of path each robot drove during the step, one strip per robot; the map shows every row up to the time cursor, so the whole path driven so far | every step someone moved |
//! | `world/contacts` | a marker where each contact episode began, labelled with the pair and the step; shown from then on | each step one began |
//! | `events` | the event log: a WARN entry per contact episode; INFO entries at its end, for margins below d_safe (start and end) and arrivals | |
//! | `metrics/min_clearance` | the smallest clearance of each kind over the robots: one scalar per kind the scenario has (robots, static, dynamic), series named `smallest to robots`… (`baseline: smallest to robots` on a side of a pair) | every step |
//! | `metrics/clearance/robot\|static\|dynamic` | the clearance to the nearest robot, static or dynamic obstacle of each robot that touched something or broke a margin ([`robots_with_series`], at most [`MAX_ROBOT_SERIES`]): one scalar per such robot, series named `R1 to robots`… in the robots' colours (absent when no robot touched, or the scenario has nothing of that kind) | every step, sent when the run has ended |
//! | `metrics/clearance/d_safe` | the threshold, a line through the first and last step of each block | |
//! | `metrics/arrived` | how many robots have arrived, a stepped line | where it changes, and at the last step |
//! | `report` | verdict and totals of the validation report (markdown) | static, at the end |
//!
//! Instances are in scenario order (robot `i` is instance `i` of `world/robots`,
//! `world/trails` and `world/plans`; instance `j` of a clearance entity is the `j`-th robot
//! that touched). Each robot has one colour
//! ([`PALETTE`], by scenario order) for its disk, markers, paths and clearance lines. A
//! default blueprint comes with the recording: the map large on the left (trails and
//! contact markers over every step up to the cursor); the smallest clearances, the
//! clearances of the robots that touched, the event log, report and arrivals on the right.
//! A run of more than [`DETAILED_UP_TO`] robots is drawn as the map and the robots: dots,
//! ids on hover, no trails, planned paths, starts and goals hidden.
//!
//! Per-step data, event-log entries and contact markers included, is buffered and sent as
//! columns, one chunk per entity, every [`FILE_FLUSH_STEPS`] steps (and at the end; a live
//! viewer gets it at least every [`VIEWER_FLUSH_INTERVAL`]). rerun's cost is mostly per
//! chunk and per entity (encoding each chunk, and the file's footer, which indexes every
//! chunk and every entity's components), so the layout keeps both few and independent of
//! the number of robots, contacts and steps: a clearance entity per kind whose instances
//! are the robots that touched, one trail and one marker entity whose rows hold only what a step added,
//! one event log; a constant (`d_safe`) is two rows, not one per step.
//!
//! A file is written through a temporary name beside it ([`temp_path`]) and renamed when
//! complete (the footer written and synced), so an interrupted run never leaves a truncated
//! recording under the final name. A file's chunks are encoded straight into it by the
//! thread that logs them, without rerun's batcher and stream threads; a live viewer gets
//! them through a `RecordingStream`.
//! [`Recorder::close`] reports any write error with the file's name ([`Error`]), and a
//! recorder dropped without it removes its file.
//!
//! Modules: `recorder` (the observer's life), `steps` (what each step brings, sent as
//! columns), `series` (which clearance series, and every robot's clearances kept until the
//! run has ended), `trails` (what stays on the map: driven paths, contact markers), `events` (the
//! event log), `map` (everything known before the run), `blueprint` (the layout), `report`
//! (the report as markdown), `out` (where chunks go: the file's encoder or a viewer's
//! stream), `sink` (the file), `paths` (every entity path), `destination`, `style`, `error`.

mod blueprint;
mod destination;
mod error;
mod events;
mod map;
mod out;
mod paths;
mod recorder;
mod report;
mod series;
mod side;
mod sink;
mod steps;
mod style;
mod trails;

pub use destination::{DEFAULT_VIEWER, Destination, recording_name, viewer_url};
pub use error::Error;
pub use recorder::Recorder;
pub use report::{comparison_markdown, report_markdown};
pub use series::{KEPT_STEPS, MAX_ROBOT_SERIES, robots_with_series};
pub use side::{PAIR_APPLICATION_ID, Pair, Side};
pub use sink::temp_path;
pub use style::{PALETTE, robot_color};

use std::time::Duration;

/// The application id every recording carries (the viewer keys its blueprints on it).
pub const APPLICATION_ID: &str = "coati";
/// The sequence timeline.
pub const TIMELINE: &str = "step";
/// A run of at most this many robots is drawn in detail: robot ids shown on the map, the
/// paths driven as trails, the planned paths, starts and goals shown. A larger run's map
/// shows the map and the robots (ids on hover, planned paths, starts and goals logged but
/// hidden, no trails), so that its first view is not a hairball and the viewer opens it.
pub const DETAILED_UP_TO: usize = 500;

/// Whether a recording of `scenario` is drawn in detail (see [`DETAILED_UP_TO`]).
pub(crate) fn detailed(scenario: &coati_model::Scenario) -> bool {
    scenario.robots.len() <= DETAILED_UP_TO
}

/// Per-step data goes to a file every this many steps (and at the end).
pub const FILE_FLUSH_STEPS: usize = 256;
/// Per-step data goes to a live viewer this often, or every [`FILE_FLUSH_STEPS`] steps
/// if that comes first (and at the end).
pub const VIEWER_FLUSH_INTERVAL: Duration = Duration::from_millis(100);
