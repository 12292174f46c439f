//! Rerun recordings of executed plans: the [`Recorder`] observer.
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
//! A file is written through a temporary name beside it and renamed when complete (the
//! stream flushed and dropped, the footer written and synced), so an interrupted run never
//! leaves a truncated recording under the final name; [`Recorder::close`] reports any
//! write error with the file's name, and a recorder dropped without it removes its file.

use anyhow::{Context, Result, anyhow};
use coati_planner::{Plan, Scenario, Shape, Vec2};
use coati_sim::{Event, Kind, Observer, ObserverError, StepRecord, Summary};
use coati_validate::Report;
use rerun::blueprint::components::{
    ColumnShare, ContainerKind, IncludedContent, PanelState, PlayState, QueryExpression, RootContainer, RowShare,
    TimelineName, ViewClass,
};
use rerun::components::Name;
use rerun::external::re_build_info::CrateVersion;
use rerun::external::re_log_types::{
    BlueprintActivationCommand, RecordingId, SetStoreInfo, StoreId, StoreInfo, StoreSource,
};
use rerun::external::re_sdk_types::blueprint::archetypes as bpa;
use rerun::external::re_tuid::Tuid;
use rerun::log::LogMsg;
use rerun::log::{Chunk, RowId};
use rerun::sink::{LogSink, SinkFlushError};
use rerun::{
    Boxes2D, Color, Ellipses2D, LineStrips2D, Points2D, Radius, RecordingStream, RecordingStreamBuilder, Scalars,
    SeriesLines, TextDocument, TextLog, TextLogLevel, TimeColumn, Transform3D,
};
use rerun::{StoreKind, TimePoint, Timeline};
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::{Duration, Instant};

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
/// The address `--connect` uses when none is given.
pub const DEFAULT_VIEWER: &str = "127.0.0.1:9876";

/// One colour per robot, by scenario order (repeating after the twelfth). None is red,
/// which marks contacts.
pub const PALETTE: [[u8; 3]; 12] = [
    [78, 121, 167],
    [242, 142, 43],
    [89, 161, 79],
    [118, 183, 178],
    [237, 201, 72],
    [176, 122, 161],
    [255, 157, 167],
    [156, 117, 95],
    [140, 210, 255],
    [180, 230, 100],
    [255, 120, 220],
    [160, 140, 255],
];
const CONTACT: [u8; 3] = [255, 40, 40];
const STATIC_GREY: [u8; 3] = [175, 175, 175];
const BOUNDS_GREY: [u8; 3] = [110, 110, 110];
const DYNAMIC: [u8; 4] = [220, 220, 235, 120];
/// A robot has moved when it is this far from the last point of its trail (map units).
const MOVED: f64 = 1e-3;
/// How long closing waits for a viewer to take the rest of a live stream.
const VIEWER_FLUSH: Duration = Duration::from_secs(10);

/// The colour of the robot at index `i` in the scenario.
pub fn robot_color(i: usize) -> Color {
    let [r, g, b] = PALETTE[i % PALETTE.len()];
    Color::from_rgb(r, g, b)
}

/// Where a recording goes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Destination {
    /// An `.rrd` file.
    File(PathBuf),
    /// A running viewer, streamed live over gRPC: `host:port` or a `rerun+http://…/proxy` URL.
    Viewer(String),
}

impl Destination {
    /// What the messages call it.
    pub fn describe(&self) -> String {
        match self {
            Destination::File(p) => p.display().to_string(),
            Destination::Viewer(a) => format!("the viewer at {}", viewer_url(a)),
        }
    }

    /// What to print once it is done.
    pub fn done_text(&self) -> String {
        match self {
            Destination::File(p) => format!("recording written to {}", p.display()),
            Destination::Viewer(_) => format!("recording streamed to {}", self.describe()),
        }
    }
}

/// The gRPC URL of a viewer address: `host:port` becomes `rerun+http://host:port/proxy`.
pub fn viewer_url(addr: &str) -> String {
    if addr.contains("://") { addr.to_string() } else { format!("rerun+http://{addr}/proxy") }
}

/// Checks that something listens at a viewer URL's address, within a few seconds.
fn reachable(url: &str) -> Result<()> {
    use std::net::{TcpStream, ToSocketAddrs};
    let rest = url.split_once("://").map(|(_, r)| r).unwrap_or(url);
    let hostport = rest.split('/').next().unwrap_or(rest);
    let addrs: Vec<_> = hostport
        .to_socket_addrs()
        .map_err(|e| anyhow!("{url}: not a viewer address ({e}); use --connect=HOST:PORT"))?
        .collect();
    let mut last = None;
    for a in addrs {
        match TcpStream::connect_timeout(&a, Duration::from_secs(3)) {
            Ok(_) => return Ok(()),
            Err(e) => last = Some(e),
        }
    }
    let why = last.map(|e| e.to_string()).unwrap_or_else(|| "no address".into());
    Err(anyhow!("cannot reach the viewer at {url}: {why} (start one with `rerun`, or write a file without --connect)"))
}

/// Records one executed plan. Create it before the run, pass it to the simulator as an
/// observer, then [`close`](Recorder::close) it with the report. What is known before the
/// run is logged on a thread of its own meanwhile.
pub struct Recorder {
    rec: Option<RecordingStream>,
    file: Option<RrdFile>,
    destination: Destination,
    robot_ids: Vec<String>,
    d_safe: f64,
    /// Steps whose data waits to be sent, and that data.
    steps: Vec<i64>,
    robot_positions: Vec<[f32; 2]>,
    dynamic_positions: Vec<[f32; 2]>,
    clearances: Vec<[ScalarBuffer; 3]>,
    arrived: Vec<f64>,
    trails: Trails,
    markers: Markers,
    contact_entries: Entries,
    margin_entries: Entries,
    arrival_entries: Entries,
    /// Open contact episodes: (a, b, start step), to name the start in the end entry.
    open_contacts: Vec<(String, String, u64)>,
    /// When per-step data was last sent.
    last_flush: Instant,
    /// The first logging error; reported by `close`.
    error: Option<anyhow::Error>,
    /// The thread that logs what is known before the run.
    before_run: Option<std::thread::JoinHandle<Result<()>>>,
}

impl Recorder {
    /// Opens the destination and starts logging everything known before the run (the
    /// blueprint, the map and the planned paths) on a thread of its own.
    pub fn new(destination: Destination, scenario: &Scenario, plan: &Plan) -> Result<Recorder> {
        // Named as the run's other outputs.
        let name = coati_planner::plan::run_id(&scenario.name, plan.planner.as_deref(), plan.seed);
        let builder = RecordingStreamBuilder::new(APPLICATION_ID).recording_name(name);
        let (rec, file) = match &destination {
            Destination::File(path) => {
                let file = RrdFile::create(path)?;
                let (_, store_info, properties, batcher, hooks, _) = builder.into_args();
                let sink = Box::new(SharedSink(file.state.clone()));
                let rec = RecordingStream::new(store_info, properties, batcher, hooks, sink)
                    .with_context(|| format!("{}: cannot start the recording", path.display()))?;
                (rec, Some(file))
            }
            Destination::Viewer(addr) => {
                let url = viewer_url(addr);
                // The stream would retry, and block once its queue is full, for ever:
                // a viewer that is not there is an error before the run, not a hang after.
                reachable(&url)?;
                let rec = builder
                    .enabled(true)
                    .connect_grpc_opts(url.clone())
                    .with_context(|| format!("cannot stream to the viewer at {url}"))?;
                (rec, None)
            }
        };
        rec.set_log_time_enabled(false);
        let n = scenario.robots.len();
        let mut recorder = Recorder {
            rec: Some(rec),
            file,
            destination,
            robot_ids: scenario.robots.iter().map(|r| r.id.clone()).collect(),
            d_safe: scenario.d_safe,
            steps: Vec::new(),
            robot_positions: Vec::new(),
            dynamic_positions: Vec::new(),
            clearances: (0..n).map(|_| Default::default()).collect(),
            arrived: Vec::new(),
            trails: Trails::new(n),
            markers: Markers::default(),
            contact_entries: Entries::default(),
            margin_entries: Entries::default(),
            arrival_entries: Entries::default(),
            open_contacts: Vec::new(),
            last_flush: Instant::now(),
            error: None,
            before_run: None,
        };
        // The map, the plans and the blueprint are logged on a thread of their own and
        // handed to the sink at once, so that they are built and encoded while the run goes on.
        let (stream, scenario, plan) = (recorder.rec().clone(), scenario.clone(), plan.clone());
        let thread = std::thread::Builder::new().name("coati-recorder".into()).spawn(move || {
            let result = log_before_run(&stream, &scenario, &plan);
            let _ = stream.flush_async();
            result
        });
        let thread = thread.with_context(|| format!("{}: cannot start recording", recorder.destination.describe()))?;
        recorder.before_run = Some(thread);
        Ok(recorder)
    }

    /// Where this recording goes.
    pub fn destination(&self) -> &Destination {
        &self.destination
    }

    fn rec(&self) -> &RecordingStream {
        self.rec.as_ref().expect("the stream lives until close")
    }

    /// What the run stops with when recording fails: the error, naming the recording.
    fn failed(&self, e: anyhow::Error) -> ObserverError {
        format!("{}: cannot record: {e:#}", self.destination.describe()).into()
    }

    fn keep(&mut self, result: Result<()>) {
        if let Err(e) = result
            && self.error.is_none()
        {
            self.error = Some(e);
        }
    }

    /// Waits for what is logged before the run; keeps its error.
    fn join_before_run(&mut self) {
        if let Some(thread) = self.before_run.take() {
            let result = thread.join().unwrap_or_else(|_| Err(anyhow!("the map could not be logged")));
            self.keep(result);
        }
    }

    fn record_step(&mut self, r: &StepRecord) -> Result<()> {
        let step = r.step as i64;
        self.steps.push(step);
        for (i, s) in r.robots.iter().enumerate() {
            self.robot_positions.push(xy(s.position));
            for (k, kind) in Kind::MARGIN.into_iter().enumerate() {
                let v = s.clearance[kind];
                if v.is_finite() {
                    self.clearances[i][k].push(step, v);
                }
            }
        }
        self.trails.visit(step, r.robots.iter().map(|s| s.position));
        self.dynamic_positions.extend(r.dynamic.iter().map(|&p| xy(p)));
        self.arrived.push(r.robots.iter().filter(|s| s.arrived).count() as f64);
        for e in &r.events {
            self.note_event(e);
        }
        let live = self.file.is_none() && self.last_flush.elapsed() >= VIEWER_FLUSH_INTERVAL;
        if self.steps.len() >= FILE_FLUSH_STEPS || live {
            self.flush_steps()?;
        }
        Ok(())
    }

    fn note_event(&mut self, e: &Event) {
        let step = e.step() as i64;
        match e {
            Event::ContactStarted { step: at, robot, other, kind, point } => {
                self.markers.add(step, xy(*point), format!("{robot}–{other} @{at}"));
                let text = format!(
                    "step {at}: contact {robot} – {other} ({}) at ({:.2}, {:.2})",
                    kind.label(),
                    point.x,
                    point.y
                );
                self.contact_entries.push(step, text, TextLogLevel::WARN);
                self.open_contacts.push((robot.clone(), other.clone(), *at));
            }
            Event::ContactEnded { step: at, robot, other, depth, .. } => {
                let start = self.open_contacts.iter().position(|(a, b, _)| a == robot && b == other);
                let since = start.map(|k| self.open_contacts.remove(k).2);
                let since = since.map(|s| format!(" (began at step {s})")).unwrap_or_default();
                let text = format!("step {at}: contact {robot} – {other} ended{since}; deepest clearance {depth:.3}");
                self.contact_entries.push(step, text, TextLogLevel::INFO);
            }
            Event::MarginStarted { step: at, robot, other, kind, clearance, .. } => {
                let what = margin_text(*kind);
                let text = format!(
                    "step {at}: {robot} within d_safe = {} of {what} {other}: clearance {clearance:.3}",
                    self.d_safe
                );
                self.margin_entries.push(step, text, TextLogLevel::INFO);
            }
            Event::MarginEnded { step: at, robot, other, kind, min, .. } => {
                let what = margin_text(*kind);
                let text = format!("step {at}: {robot} clear of {what} {other} again; smallest clearance {min:.3}");
                self.margin_entries.push(step, text, TextLogLevel::INFO);
            }
            Event::Arrived { step: at, robot, .. } => {
                let text = format!("step {at}: {robot} arrived");
                self.arrival_entries.push(step, text, TextLogLevel::INFO);
            }
        }
    }

    /// Sends the buffered per-step data as columns: one chunk per entity.
    fn flush_steps(&mut self) -> Result<()> {
        if self.steps.is_empty() {
            return Ok(());
        }
        self.last_flush = Instant::now();
        let rec = self.rec.as_ref().expect("the stream lives until close");
        let steps = std::mem::take(&mut self.steps);
        let rows = steps.len();
        let index = || [TimeColumn::new_sequence(TIMELINE, steps.iter().copied())];
        let per_row = |n: usize| std::iter::repeat_n(n, rows);

        let robots = std::mem::take(&mut self.robot_positions);
        let n = robots.len() / rows;
        rec.send_columns(
            "world/robots",
            index(),
            Points2D::update_fields().with_positions(robots).columns(per_row(n))?,
        )?;
        let dynamic = std::mem::take(&mut self.dynamic_positions);
        if !dynamic.is_empty() {
            let n = dynamic.len() / rows;
            rec.send_columns(
                "world/dynamic",
                index(),
                Points2D::update_fields().with_positions(dynamic).columns(per_row(n))?,
            )?;
        }

        for (id, series) in self.robot_ids.iter().zip(&mut self.clearances) {
            for (kind, buf) in ["robot", "static", "dynamic"].into_iter().zip(series.iter_mut()) {
                if buf.steps.is_empty() {
                    continue;
                }
                let (s, v) = (std::mem::take(&mut buf.steps), std::mem::take(&mut buf.values));
                rec.send_columns(
                    format!("metrics/clearance/{id}/{kind}"),
                    [TimeColumn::new_sequence(TIMELINE, s)],
                    Scalars::new(v).columns_of_unit_batches()?,
                )?;
            }
        }
        rec.send_columns(
            "metrics/clearance/d_safe",
            index(),
            Scalars::new(std::iter::repeat_n(self.d_safe, rows)).columns_of_unit_batches()?,
        )?;
        rec.send_columns(
            "metrics/arrived",
            index(),
            Scalars::new(std::mem::take(&mut self.arrived)).columns_of_unit_batches()?,
        )?;

        let n = self.robot_ids.len();
        for Window { index, rows, new } in self.trails.rows.take() {
            let path = format!("world/trails/{index}");
            if new {
                rec.log_static(
                    path.as_str(),
                    &LineStrips2D::update_fields()
                        .with_colors((0..n).map(robot_color))
                        .with_radii([Radius::new_ui_points(2.0)])
                        .with_draw_order(30.0),
                )?;
            }
            let (s, strips): (Vec<i64>, Vec<Vec<Strip>>) = rows.into_iter().unzip();
            let lengths = std::iter::repeat_n(n, s.len());
            let cols = LineStrips2D::update_fields().with_strips(strips.into_iter().flatten()).columns(lengths)?;
            rec.send_columns(path, [TimeColumn::new_sequence(TIMELINE, s)], cols)?;
        }
        for (path, entries) in [
            ("events/contacts", &mut self.contact_entries),
            ("events/margins", &mut self.margin_entries),
            ("events/arrivals", &mut self.arrival_entries),
        ] {
            if entries.steps.is_empty() {
                continue;
            }
            let Entries { steps, texts, levels } = std::mem::take(entries);
            let cols =
                TextLog::update_fields().with_many_text(texts).with_many_level(levels).columns_of_unit_batches()?;
            rec.send_columns(path, [TimeColumn::new_sequence(TIMELINE, steps)], cols)?;
        }
        for Window { index, rows, new } in self.markers.rows.take() {
            let path = format!("world/contacts/{index}");
            if new {
                rec.log_static(
                    path.as_str(),
                    &Points2D::update_fields()
                        .with_radii([Radius::new_ui_points(5.0)])
                        .with_colors([rgb(CONTACT)])
                        .with_draw_order(60.0),
                )?;
            }
            let lengths: Vec<usize> = rows.iter().map(|(_, (points, _))| points.len()).collect();
            let (s, markers): (Vec<i64>, Vec<_>) = rows.into_iter().unzip();
            let (points, labels): (Vec<_>, Vec<_>) = markers.into_iter().unzip();
            let cols = Points2D::update_fields()
                .with_positions(points.into_iter().flatten())
                .with_labels(labels.into_iter().flatten())
                .columns(lengths)?;
            rec.send_columns(path, [TimeColumn::new_sequence(TIMELINE, s)], cols)?;
        }
        Ok(())
    }

    /// Logs the report, then finishes the recording: a file is flushed, completed, synced
    /// and renamed to its final name; a live stream is flushed to the viewer.
    pub fn close(mut self, report: &Report) -> Result<()> {
        let what = self.destination.describe();
        self.join_before_run();
        let doc = report_markdown(report);
        if let Some(rec) = &self.rec {
            let result = rec.log_static("report", &TextDocument::from_markdown(doc)).map_err(anyhow::Error::from);
            self.keep(result);
        }
        if let Some(e) = self.error.take() {
            return Err(e.context(format!("{what}: cannot record")));
        }
        let rec = self.rec.take().expect("the stream lives until close");
        match self.file.take() {
            Some(file) => {
                // Flushing reaches the sink; dropping the last handle joins the stream's
                // threads, after which nothing more can arrive.
                let flushed = rec.flush_blocking();
                drop(rec);
                file.finish(flushed.err())
            }
            None => match rec.flush_with_timeout(VIEWER_FLUSH) {
                Ok(()) => {
                    drop(rec);
                    Ok(())
                }
                Err(e) => {
                    // Dropping would wait for the lost viewer; the process is about to end.
                    std::mem::forget(rec);
                    Err(anyhow!("{what}: the recording did not get through: {e}"))
                }
            },
        }
    }
}

impl Observer for Recorder {
    fn step(&mut self, record: &StepRecord) -> Result<(), ObserverError> {
        self.record_step(record).map_err(|e| self.failed(e))
    }

    fn finish(&mut self, _summary: &Summary) -> Result<(), ObserverError> {
        self.flush_steps().map_err(|e| self.failed(e))
    }
}

impl Drop for Recorder {
    /// A recorder that was not closed (an error elsewhere, a panic) leaves no file: the
    /// stream goes first (once the thread that logs the map has let go of it), so nothing is
    /// written after the file is removed.
    fn drop(&mut self) {
        self.join_before_run();
        drop(self.rec.take());
        drop(self.file.take());
    }
}

/// One clearance series waiting to be sent.
#[derive(Default)]
struct ScalarBuffer {
    steps: Vec<i64>,
    values: Vec<f64>,
}

impl ScalarBuffer {
    fn push(&mut self, step: i64, v: f64) {
        self.steps.push(step);
        self.values.push(v);
    }
}

/// Text-log entries of one entity waiting to be sent.
#[derive(Default)]
struct Entries {
    steps: Vec<i64>,
    texts: Vec<String>,
    levels: Vec<&'static str>,
}

impl Entries {
    fn push(&mut self, step: i64, text: String, level: &'static str) {
        self.steps.push(step);
        self.texts.push(text);
        self.levels.push(level);
    }
}

/// A line strip's points.
type Strip = Vec<[f32; 2]>;

/// Rows of entities cut by time (`<path>/<k>` for steps `k·W ..< (k+1)·W`, W =
/// [`TRAIL_WINDOW`]) waiting to be sent, and how many windows have been sent before (a
/// window's style is logged once, with its first rows).
struct Windows<T> {
    rows: Vec<(usize, i64, T)>,
    sent: usize,
    /// The window of the last step entered.
    current: Option<usize>,
}

/// One window's rows to send: (step, row), and whether the window was never sent before.
struct Window<T> {
    index: usize,
    rows: Vec<(i64, T)>,
    new: bool,
}

impl<T> Default for Windows<T> {
    fn default() -> Self {
        Windows { rows: Vec::new(), sent: 0, current: None }
    }
}

impl<T> Windows<T> {
    /// Whether `step` begins another window than the steps entered before.
    fn enter(&mut self, step: i64) -> bool {
        let window = Some(step as usize / TRAIL_WINDOW);
        std::mem::replace(&mut self.current, window) != window
    }

    /// Adds the row of `step`, or replaces it when `step` already has one.
    fn set(&mut self, step: i64, row: T) {
        let window = step as usize / TRAIL_WINDOW;
        match self.rows.last_mut() {
            Some(last) if last.1 == step => last.2 = row,
            _ => self.rows.push((window, step, row)),
        }
    }

    /// The waiting rows by window, in order.
    fn take(&mut self) -> Vec<Window<T>> {
        let mut out: Vec<Window<T>> = Vec::new();
        for (index, step, row) in self.rows.drain(..) {
            match out.last_mut() {
                Some(w) if w.index == index => w.rows.push((step, row)),
                _ => out.push(Window { index, rows: vec![(step, row)], new: index + 1 > self.sent }),
            }
        }
        if let Some(w) = out.last() {
            self.sent = self.sent.max(w.index + 1);
        }
        out
    }
}

/// The robots' paths so far, cut by time: entity `world/trails/<k>` holds one strip per
/// robot for steps `k·W ..< (k+1)·W`, starting where the previous window's ended. Each row
/// is every robot's strip of the window as it stands at that step, so the data grows with
/// W times the number of steps, not with its square.
struct Trails {
    last: Vec<Option<Vec2>>,
    strips: Vec<Strip>,
    rows: Windows<Vec<Strip>>,
}

impl Trails {
    fn new(robots: usize) -> Trails {
        Trails { last: vec![None; robots], strips: vec![Vec::new(); robots], rows: Windows::default() }
    }

    fn visit(&mut self, step: i64, positions: impl Iterator<Item = Vec2>) {
        if self.rows.enter(step) {
            for strip in &mut self.strips {
                let end = strip.last().copied();
                strip.clear();
                strip.extend(end);
            }
        }
        let mut moved = false;
        for ((p, last), strip) in positions.zip(&mut self.last).zip(&mut self.strips) {
            if last.is_some_and(|q| q.dist(p) < MOVED) {
                continue;
            }
            *last = Some(p);
            strip.push(xy(p));
            moved = true;
        }
        if moved {
            self.rows.set(step, self.strips.clone());
        }
    }
}

/// The contact markers, cut by time as the trails are: entity `world/contacts/<k>` holds
/// the markers of the episodes that started during steps `k·W ..< (k+1)·W`. Its row at a
/// step where one started holds every marker of the window so far, so a marker stays in
/// view from its start on, and the entities grow with the steps, not with the contacts.
#[derive(Default)]
struct Markers {
    points: Vec<[f32; 2]>,
    labels: Vec<String>,
    rows: Windows<(Vec<[f32; 2]>, Vec<String>)>,
}

impl Markers {
    fn add(&mut self, step: i64, at: [f32; 2], label: String) {
        if self.rows.enter(step) {
            self.points.clear();
            self.labels.clear();
        }
        self.points.push(at);
        self.labels.push(label);
        // Episodes that start at one step share its row.
        self.rows.set(step, (self.points.clone(), self.labels.clone()));
    }
}

/// Logs everything known before the run: the blueprint, the map and the planned paths.
fn log_before_run(rec: &RecordingStream, scenario: &Scenario, plan: &Plan) -> Result<()> {
    send_blueprint(rec, scenario.d_safe)?;
    // Image convention has y down: flip it, so the map reads as drawn.
    rec.log_static("world", &Transform3D::from_scale([1.0, -1.0, 1.0]))?;
    let w = scenario.world;
    rec.log_static(
        "world/bounds",
        &Boxes2D::from_mins_and_sizes([xy(w.min)], [xy(w.size())])
            .with_colors([rgb(BOUNDS_GREY)])
            .with_radii([Radius::new_ui_points(1.0)]),
    )?;
    // Labels go on points at the centres: a 2D view places box and ellipse labels as if
    // y pointed down, which the flip puts outside the map.
    let (mut circles, mut rects, mut labels) = ((Vec::new(), Vec::new()), (Vec::new(), Vec::new()), Vec::new());
    for o in &scenario.static_obstacles {
        match o.shape {
            Shape::Circle { center, radius } => {
                circles.0.push(xy(center));
                circles.1.push([radius as f32; 2]);
                labels.push((xy(center), o.id.as_str()));
            }
            Shape::Rect { min, max } => {
                rects.0.push(xy(min));
                rects.1.push(xy(max - min));
                labels.push((xy((min + max) * 0.5), o.id.as_str()));
            }
        }
    }
    if !circles.0.is_empty() {
        rec.log_static(
            "world/static/circles",
            &Ellipses2D::from_centers_and_half_sizes(circles.0, circles.1)
                .with_colors([rgb(STATIC_GREY)])
                .with_line_radii([Radius::new_ui_points(1.5)]),
        )?;
    }
    if !rects.0.is_empty() {
        rec.log_static(
            "world/static/rects",
            &Boxes2D::from_mins_and_sizes(rects.0, rects.1)
                .with_colors([rgb(STATIC_GREY)])
                .with_radii([Radius::new_ui_points(1.5)]),
        )?;
    }
    if !labels.is_empty() {
        rec.log_static(
            "world/static/labels",
            &Points2D::new(labels.iter().map(|(p, _)| *p))
                .with_radii([Radius::new_ui_points(1.5)])
                .with_colors([rgb(STATIC_GREY)])
                .with_labels(labels.iter().map(|(_, id)| *id))
                .with_draw_order(12.0),
        )?;
    }
    let colors: Vec<Color> = (0..scenario.robots.len()).map(robot_color).collect();
    let ids: Vec<&str> = scenario.robots.iter().map(|r| r.id.as_str()).collect();
    rec.log_static(
        "world/starts",
        &Points2D::new(scenario.robots.iter().map(|r| xy(r.start)))
            .with_radii(scenario.robots.iter().map(|r| 0.35 * r.params.radius as f32))
            .with_colors(colors.iter().copied())
            .with_labels(ids.iter().copied())
            .with_draw_order(25.0),
    )?;
    rec.log_static(
        "world/goals",
        &Points2D::new(scenario.robots.iter().map(|r| xy(r.goal)))
            .with_radii(scenario.robots.iter().map(|r| r.params.radius as f32))
            .with_colors((0..scenario.robots.len()).map(|i| {
                let [r, g, b] = PALETTE[i % PALETTE.len()];
                Color::from_unmultiplied_rgba(r, g, b, 90)
            }))
            .with_labels(ids.iter().copied())
            .with_draw_order(24.0),
    )?;
    rec.log_static(
        "world/plans",
        &LineStrips2D::new(
            plan.ordered(scenario).iter().map(|rp| rp.waypoints.iter().map(|&p| xy(p)).collect::<Vec<_>>()),
        )
        .with_colors((0..scenario.robots.len()).map(|i| {
            let [r, g, b] = PALETTE[i % PALETTE.len()];
            Color::from_unmultiplied_rgba(r, g, b, 150)
        }))
        .with_radii([Radius::new_ui_points(1.0)])
        .with_draw_order(15.0),
    )?;
    // Styles only for the series that can have values.
    let kinds = [
        ("robot", "robots", scenario.robots.len() > 1),
        ("static", "static", !scenario.static_obstacles.is_empty()),
        ("dynamic", "dynamic", !scenario.dynamic_obstacles.is_empty()),
    ];
    for (i, id) in ids.iter().enumerate() {
        for (kind, what, _) in kinds.into_iter().filter(|k| k.2) {
            rec.log_static(
                format!("metrics/clearance/{id}/{kind}"),
                &SeriesLines::new().with_names([format!("{id} to {what}")]).with_colors([colors[i]]),
            )?;
        }
    }
    rec.log_static(
        "metrics/clearance/d_safe",
        &SeriesLines::new().with_names(["d_safe"]).with_colors([rgb(CONTACT)]).with_widths([2.5]),
    )?;
    rec.log_static(
        "metrics/arrived",
        &SeriesLines::new().with_names(["robots arrived"]).with_colors([rgb([230, 230, 230])]).with_widths([2.0]),
    )?;
    // The disks' looks are static; their positions come every step.
    rec.log_static(
        "world/robots",
        &Points2D::update_fields()
            .with_radii(scenario.robots.iter().map(|r| r.params.radius as f32))
            .with_colors(colors.iter().copied())
            .with_labels(ids.iter().copied())
            .with_draw_order(50.0),
    )?;
    if !scenario.dynamic_obstacles.is_empty() {
        let [r, g, b, a] = DYNAMIC;
        rec.log_static(
            "world/dynamic",
            &Points2D::update_fields()
                .with_radii(scenario.dynamic_obstacles.iter().map(|d| d.radius as f32))
                .with_colors([Color::from_unmultiplied_rgba(r, g, b, a)])
                .with_labels(scenario.dynamic_obstacles.iter().map(|d| d.id.as_str()))
                .with_draw_order(40.0),
        )?;
    }
    Ok(())
}

fn xy(p: Vec2) -> [f32; 2] {
    [p.x as f32, p.y as f32]
}

fn rgb([r, g, b]: [u8; 3]) -> Color {
    Color::from_rgb(r, g, b)
}

/// What a margin event's clearance is to, in words.
fn margin_text(k: Kind) -> &'static str {
    match k {
        Kind::Robot => "robot",
        Kind::Static => "static obstacle",
        Kind::Dynamic => "dynamic obstacle",
        Kind::Wall => "wall",
    }
}

/// The default layout: the map large on the left; on the right the clearance plot
/// (zoomed on the band around d_safe, legend hidden: names show on hover), the event log,
/// and the report beside the arrivals.
///
/// Built from the blueprint archetypes rather than `rerun::blueprint::Blueprint`, whose
/// views cannot yet set properties such as a plot's axis range; and as chunks of a
/// blueprint store directly, rather than through a second stream, whose threads would
/// outlive it.
fn send_blueprint(rec: &RecordingStream, d_safe: f64) -> Result<()> {
    let mut b = Layout::new();
    let map = b.view("2D", "map", "/", "world/**")?;
    let clearance = b.view("TimeSeries", "clearance (surface to surface)", "metrics/clearance", "$origin/**")?;
    let top = (4.0 * d_safe).max(d_safe + 2.0);
    b.log(&format!("{clearance}/ScalarAxis"), &bpa::ScalarAxis::new().with_range([-0.25 * top, top]))?;
    b.log(&format!("{clearance}/PlotLegend"), &bpa::PlotLegend::new().with_visible(false))?;
    // One line width for every series (a view default, rather than a component of each).
    b.log(&format!("{clearance}/defaults"), &SeriesLines::new().with_widths([1.5]))?;
    let events = b.view("TextLog", "events", "events", "$origin/**")?;
    let report = b.view("TextDocument", "report", "report", "$origin/**")?;
    let arrived = b.view("TimeSeries", "arrived", "metrics/arrived", "$origin/**")?;
    let bottom = b.container(ContainerKind::Horizontal, &[&report, &arrived], Some(&[3.0, 2.0]), None)?;
    let right = b.container(ContainerKind::Vertical, &[&clearance, &events, &bottom], None, Some(&[3.0, 2.0, 2.0]))?;
    let root = b.container(ContainerKind::Horizontal, &[&map, &right], Some(&[3.0, 2.0]), None)?;
    b.log("viewport", &bpa::ViewportBlueprint::new().with_root_container(RootContainer(uuid_of(&root))))?;
    b.log("blueprint_panel", &bpa::PanelBlueprint::new().with_state(PanelState::Collapsed))?;
    b.log("selection_panel", &bpa::PanelBlueprint::new().with_state(PanelState::Collapsed))?;
    b.log(
        "time_panel",
        &bpa::TimePanelBlueprint::new()
            .with_state(PanelState::Collapsed)
            .with_timeline(TimelineName(TIMELINE.into()))
            .with_play_state(PlayState::Following),
    )?;
    let blueprint_id = b.store.clone();
    rec.send_blueprint(b.msgs, BlueprintActivationCommand { blueprint_id, make_active: true, make_default: true });
    Ok(())
}

/// The messages of a blueprint store: views and containers return their blueprint paths.
struct Layout {
    store: StoreId,
    msgs: Vec<LogMsg>,
}

impl Layout {
    fn new() -> Layout {
        let store = StoreId::new(StoreKind::Blueprint, APPLICATION_ID, RecordingId::random());
        let info = StoreInfo::new(store.clone(), StoreSource::Other("coati".into()));
        let msgs = vec![LogMsg::SetStoreInfo(SetStoreInfo { row_id: Tuid::new(), info })];
        Layout { store, msgs }
    }

    fn log(&mut self, path: &str, arch: &dyn rerun::AsComponents) -> Result<()> {
        let time = TimePoint::default().with(Timeline::new_sequence("blueprint"), 0);
        let chunk = Chunk::builder(path).with_archetype(RowId::new(), time, arch).build()?;
        self.msgs.push(LogMsg::ArrowMsg(self.store.clone(), chunk.to_arrow_msg()?));
        Ok(())
    }

    fn view(&mut self, class: &str, name: &str, origin: &str, contents: &str) -> Result<String> {
        let path = format!("view/{}", new_uuid());
        self.log(&format!("{path}/ViewContents"), &bpa::ViewContents::new([QueryExpression(contents.into())]))?;
        self.log(
            &path,
            &bpa::ViewBlueprint::new(ViewClass(class.into()))
                .with_display_name(Name(name.into()))
                .with_space_origin(origin),
        )?;
        Ok(path)
    }

    fn container(
        &mut self,
        kind: ContainerKind,
        children: &[&String],
        col_shares: Option<&[f32]>,
        row_shares: Option<&[f32]>,
    ) -> Result<String> {
        let path = format!("container/{}", new_uuid());
        let mut arch = bpa::ContainerBlueprint::new(kind)
            .with_contents(children.iter().map(|c| IncludedContent(c.as_str().into())));
        if let Some(s) = col_shares {
            arch = arch.with_col_shares(s.iter().map(|&x| ColumnShare(x.into())));
        }
        if let Some(s) = row_shares {
            arch = arch.with_row_shares(s.iter().map(|&x| RowShare(x.into())));
        }
        self.log(&path, &arch)?;
        Ok(path)
    }
}

/// A random UUID (version 4), hyphenated, as blueprint paths spell them.
fn new_uuid() -> String {
    let mut b = Tuid::new().as_u128().to_be_bytes();
    // The time-ordered id mixed through a fixed odd multiplier keeps paths unique; the
    // version and variant bits make it a well-formed v4 UUID.
    let x = u128::from_be_bytes(b).wrapping_mul(0x9e37_79b9_7f4a_7c15_f39c_c060_5ced_c835);
    b = x.to_be_bytes();
    b[6] = (b[6] & 0x0f) | 0x40;
    b[8] = (b[8] & 0x3f) | 0x80;
    let h: String = b.iter().map(|x| format!("{x:02x}")).collect();
    format!("{}-{}-{}-{}-{}", &h[0..8], &h[8..12], &h[12..16], &h[16..20], &h[20..32])
}

/// The UUID at the end of a blueprint path.
fn uuid_of(path: &str) -> rerun::datatypes::Uuid {
    let hex: String = path.rsplit('/').next().unwrap_or_default().chars().filter(|c| *c != '-').collect();
    let n = u128::from_str_radix(&hex, 16).unwrap_or_default();
    rerun::datatypes::Uuid { bytes: n.to_be_bytes() }
}

/// The report's verdict and totals as markdown.
pub fn report_markdown(r: &Report) -> String {
    let yes = |b: bool| if b { "yes" } else { "**NO**" };
    let opt = |x: Option<f64>| x.map(|v| format!("{v:.3}")).unwrap_or_else(|| "–".into());
    let v = &r.verdict;
    let mut s = format!(
        "# {} · {} · seed {}\n\n## Verdict: {}\n\n| collision-free | margins kept | all arrived |\n| --- | --- | --- |\n| {} | {} | {} |\n\n",
        r.scenario,
        r.planner,
        r.seed.map(|s| s.to_string()).unwrap_or_else(|| "–".into()),
        if v.clean() { "clean" } else { "VIOLATION" },
        yes(v.collision_free),
        yes(v.margins_ok),
        yes(v.all_arrived),
    );
    let c = r.contacts;
    s.push_str(&format!(
        "**Contact episodes:** {} (robot-robot {}, robot-static {}, robot-dynamic {}, robot-wall {})\n\n",
        c.total(),
        c[Kind::Robot],
        c[Kind::Static],
        c[Kind::Dynamic],
        c[Kind::Wall]
    ));
    let m = r.min_clearance;
    s.push_str(&format!(
        "**Minimum clearance:** to robots {}, to static {}, to dynamic {}\n\n",
        opt(m[Kind::Robot]),
        opt(m[Kind::Static]),
        opt(m[Kind::Dynamic])
    ));
    s.push_str(&format!(
        "**Totals:** planned length {:.3}, travelled {:.3}, arrival steps {}; makespan {}; {} steps simulated\n\n",
        r.totals.planned_length,
        r.totals.travelled_length,
        r.totals.arrival_steps,
        r.makespan.map(|m| m.to_string()).unwrap_or_else(|| "– (not all arrived)".into()),
        r.steps_simulated
    ));
    s.push_str(
        "| robot | arrival | planned | travelled | contacts | min to robots | min to static | min to dynamic |\n",
    );
    s.push_str("| --- | --- | --- | --- | --- | --- | --- | --- |\n");
    for rr in &r.robots {
        s.push_str(&format!(
            "| {} | {} | {:.3} | {:.3} | {} | {} | {} | {} |\n",
            rr.id,
            rr.arrival_step.map(|a| a.to_string()).unwrap_or_else(|| "never".into()),
            rr.planned_length,
            rr.travelled_length,
            rr.contacts.total(),
            opt(rr.min_clearance[Kind::Robot]),
            opt(rr.min_clearance[Kind::Static]),
            opt(rr.min_clearance[Kind::Dynamic])
        ));
    }
    s
}

// ---- The file: a sink that writes through our own file handle, so errors are ours. ----

/// What the sink writes to, shared between the sink (the stream's thread) and the
/// recorder, which finishes the file once the stream is gone.
struct FileState {
    encoder: Option<re_log_encoding::Encoder<BufWriter<File>>>,
    /// The first write error; nothing more is written after it.
    error: Option<String>,
}

fn lock(state: &Mutex<FileState>) -> MutexGuard<'_, FileState> {
    state.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

fn encode_error_text(e: &re_log_encoding::EncodeError) -> String {
    match e {
        re_log_encoding::EncodeError::Write(io) => io.to_string(),
        other => other.to_string(),
    }
}

struct SharedSink(Arc<Mutex<FileState>>);

impl LogSink for SharedSink {
    fn send(&self, msg: LogMsg) {
        let mut st = lock(&self.0);
        if st.error.is_some() {
            return;
        }
        if let Some(enc) = st.encoder.as_mut()
            && let Err(e) = enc.append(&msg)
        {
            st.error = Some(encode_error_text(&e));
        }
    }

    fn flush_blocking(&self, _timeout: Duration) -> Result<(), SinkFlushError> {
        let mut st = lock(&self.0);
        if let Some(e) = &st.error {
            return Err(SinkFlushError::failed(e.clone()));
        }
        if let Some(enc) = st.encoder.as_mut()
            && let Err(e) = enc.flush_blocking()
        {
            let text = encode_error_text(&e);
            st.error = Some(text.clone());
            return Err(SinkFlushError::failed(text));
        }
        Ok(())
    }
}

/// A recording file being written under a temporary name.
/// Dropped unfinished (an error, a panic), it removes the temporary file.
struct RrdFile {
    path: PathBuf,
    tmp: PathBuf,
    state: Arc<Mutex<FileState>>,
    renamed: bool,
}

impl RrdFile {
    fn create(path: &Path) -> Result<RrdFile> {
        let tmp = crate::files::temp_path(path);
        let file = File::create(&tmp).map_err(|e| anyhow!("{}: cannot create the recording: {e}", path.display()))?;
        let encoder = re_log_encoding::Encoder::new_eager(
            CrateVersion::LOCAL,
            re_log_encoding::EncodingOptions::PROTOBUF_COMPRESSED,
            BufWriter::new(file),
        );
        let encoder = match encoder {
            Ok(enc) => enc,
            Err(e) => {
                let _ = std::fs::remove_file(&tmp);
                return Err(anyhow!("{}: cannot write the recording: {}", path.display(), encode_error_text(&e)));
            }
        };
        Ok(RrdFile {
            path: path.to_path_buf(),
            tmp,
            state: Arc::new(Mutex::new(FileState { encoder: Some(encoder), error: None })),
            renamed: false,
        })
    }

    /// Writes the footer, syncs and renames; on any failure removes the temporary file.
    fn finish(mut self, flush_error: Option<SinkFlushError>) -> Result<()> {
        let result = (|| -> Result<(), String> {
            let mut st = lock(&self.state);
            if let Some(e) = st.error.take() {
                return Err(e);
            }
            if let Some(e) = flush_error {
                return Err(e.to_string());
            }
            let mut enc = st.encoder.take().ok_or("the recording was already finished")?;
            enc.finish().map_err(|e| encode_error_text(&e))?;
            let writer = enc.into_inner().map_err(|e| encode_error_text(&e))?;
            let file = writer.into_inner().map_err(|e| e.error().to_string())?;
            file.sync_all().map_err(|e| e.to_string())?;
            drop(file);
            std::fs::rename(&self.tmp, &self.path).map_err(|e| e.to_string())
        })();
        match result {
            Ok(()) => {
                self.renamed = true;
                Ok(())
            }
            Err(e) => Err(anyhow!("{}: cannot write the recording: {e}", self.path.display())),
        }
    }
}

impl Drop for RrdFile {
    /// Removes the temporary file unless it became the recording; the final name is never
    /// touched.
    fn drop(&mut self) {
        if self.renamed {
            return;
        }
        if let Some(enc) = lock(&self.state).encoder.take() {
            // Unwrapped, it writes nothing more when dropped.
            let _ = enc.into_inner();
        }
        let _ = std::fs::remove_file(&self.tmp);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn markers_accumulate_within_a_window_and_share_a_step_row() {
        let mut m = Markers::default();
        m.add(3, [1.0, 1.0], "a".into());
        m.add(3, [2.0, 2.0], "b".into());
        m.add(10, [3.0, 3.0], "c".into());
        let sent = m.rows.take();
        assert_eq!(sent.len(), 1, "one window so far");
        let Window { index, rows, new } = &sent[0];
        assert_eq!((*index, *new), (0, true));
        let steps: Vec<i64> = rows.iter().map(|(s, _)| *s).collect();
        assert_eq!(steps, [3, 10], "two episodes at step 3 share its row");
        assert_eq!(rows[0].1.1, ["a", "b"]);
        assert_eq!(rows[1].1.0, [[1.0, 1.0], [2.0, 2.0], [3.0, 3.0]], "a row holds every marker of its window so far");

        // Later rows of a sent window are not new; the next window starts empty.
        m.add(20, [4.0, 4.0], "d".into());
        m.add(TRAIL_WINDOW as i64 + 1, [5.0, 5.0], "e".into());
        let sent = m.rows.take();
        let summary: Vec<(usize, usize, bool)> = sent.iter().map(|w| (w.index, w.rows.len(), w.new)).collect();
        assert_eq!(summary, [(0, 1, false), (1, 1, true)]);
        assert_eq!(sent[0].rows[0].1.0.len(), 4, "window 0 keeps its earlier markers");
        assert_eq!(sent[1].rows[0].1.1, ["e"], "window 1 holds only its own");
    }
}
