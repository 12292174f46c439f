//! coati's recordings: [`Recorder`] turns an executed plan into a [Rerun](https://rerun.io)
//! recording, an `.rrd` file or a live stream to a viewer ([`Destination`]).
//!
//! Data comes in one way: the scenario and the plan when the recorder is created, every
//! [`coati_sim::StepRecord`] as the simulator pushes it (the recorder is an
//! [`coati_sim::Observer`]), and the validation [`coati_validate::Report`] when it is
//! closed. This crate never plans, simulates or validates.
//!
//! One recording per executed plan, on the `step` sequence timeline (one step is one unit
//! of simulated time, so no second clock is logged). What it holds, by entity path:
//!
//! | path | what | when |
//! | --- | --- | --- |
//! | `world` | a transform that flips y, so the map is the right way up in a 2D view | static |
//! | `world/bounds` | the world's rectangle | static |
//! | `world/static/circles`, `world/static/rects` | the static obstacles, exact circles (`Ellipses2D`) and rectangles (`Boxes2D`) | static |
//! | `world/static/labels` | their ids, at their centres | static |
//! | `world/starts`, `world/goals` | small start disks and translucent goal disks of the robot's radius, labelled with robot ids | static |
//! | `world/plans` | one line strip per robot: its planned path | static |
//! | `world/robots` | one disk per robot, of its true radius, labelled with its id | positions every step |
//! | `world/trails/<k>` | the paths driven during steps `64k ..< 64(k+1)`, one strip per robot | every step someone moved |
//! | `world/dynamic` | one disk per dynamic obstacle, of its radius | positions every step |
//! | `world/contacts/<k>` | a marker where each contact episode that started during steps `64k ..< 64(k+1)` started, labelled with the pair and the step | each step one started |
//! | `events/contacts` | one WARN entry per contact episode; an INFO entry at its end | |
//! | `events/margins` | clearance below d_safe: INFO entries at start and end | |
//! | `events/arrivals` | INFO entries | |
//! | `metrics/clearance/<robot>/robot\|static\|dynamic` | surface-to-surface clearance to the nearest thing of that kind (absent when there is none) | every step |
//! | `metrics/clearance/d_safe` | the threshold, as a series | every step |
//! | `metrics/arrived` | how many robots have arrived | every step |
//! | `report` | verdict and totals of the validation report (markdown) | static, at the end |
//!
//! Instances are in scenario order (robot `i` is instance `i` of `world/robots`, of each
//! trail window and of `world/plans`). Each robot has one colour ([`PALETTE`], by scenario
//! order) for its disk, markers, paths and clearance series. A default blueprint comes
//! with the recording: the map large on the left; clearance plot, event log and report on
//! the right.
//!
//! Per-step data, event-log entries and contact markers included, is buffered and sent as
//! columns, one chunk per entity, every [`FILE_FLUSH_STEPS`] steps (and at the end; a live
//! viewer gets it at least every [`VIEWER_FLUSH_INTERVAL`]): rerun's cost is mostly per
//! chunk and per entity (encoding, and the file's footer, which indexes every chunk and
//! every entity's components), so few chunks and entities keep both the recorder's time and
//! the file small. That is why contact markers are cut by time like the trails rather than
//! one entity per episode, and the clearance lines' width is a default of their view.
//!
//! A file is written through a temporary name beside it ([`temp_path`]) and renamed when
//! complete (the stream flushed and dropped, the footer written and synced), so an
//! interrupted run never leaves a truncated recording under the final name;
//! [`Recorder::close`] reports any write error with the file's name ([`Error`]), and a
//! recorder dropped without it removes its file.
//!
//! Modules: `recorder` (the observer's life), `steps` (what each step brings, sent as
//! columns), `windows` (trails and contact markers cut by time), `events` (the event log),
//! `map` (everything known before the run), `blueprint` (the layout), `report` (the
//! report as markdown), `sink` (the file), `destination`, `style`, `error`.

mod blueprint;
mod destination;
mod error;
mod events;
mod map;
mod recorder;
mod report;
mod sink;
mod steps;
mod style;
mod windows;

pub use destination::{DEFAULT_VIEWER, Destination, recording_name, viewer_url};
pub use error::Error;
pub use recorder::Recorder;
pub use report::report_markdown;
pub use sink::temp_path;
pub use style::{PALETTE, robot_color};

use std::time::Duration;

/// The application id every recording carries (the viewer keys its blueprints on it).
pub const APPLICATION_ID: &str = "coati";
/// The sequence timeline.
pub const TIMELINE: &str = "step";
/// Per-step data goes to a file every this many steps (and at the end).
pub const FILE_FLUSH_STEPS: usize = 256;
/// Per-step data goes to a live viewer this often, or every [`FILE_FLUSH_STEPS`] steps
/// if that comes first (and at the end).
pub const VIEWER_FLUSH_INTERVAL: Duration = Duration::from_millis(100);
/// Steps per trail window (`world/trails/<k>`).
pub const TRAIL_WINDOW: usize = 64;
