//! [`Recorder`]: one recording of one executed plan, from the moment the destination is
//! opened to the moment the file has its final name (or the viewer has the whole stream).
//! It is an [`Observer`] of the simulator; what it takes from each step is buffered by
//! [`Steps`] and sent as columns through [`Out`]. A recorder records one run on its own, or
//! one side of a comparison [`Pair`].

use crate::destination::{Destination, reachable, recording_name, viewer_url};
use crate::error::{Error, Fault};
use crate::map::log_before_run;
use crate::out::{Out, To};
use crate::paths::REPORT;
use crate::report::report_markdown;
use crate::side::{COMPARISON, PAIR_APPLICATION_ID, Pair, Side};
use crate::sink::RrdFile;
use crate::steps::Steps;
use crate::{APPLICATION_ID, FILE_FLUSH_STEPS, VIEWER_FLUSH_INTERVAL};
use coati_model::{Observer, ObserverError, StepRecord, Summary};
use coati_model::{Plan, Scenario};
use coati_validate::Report;
use rerun::{RecordingStreamBuilder, TextDocument};
use std::path::PathBuf;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// How long closing waits for a viewer to take the rest of a live stream.
const VIEWER_FLUSH: Duration = Duration::from_secs(10);

/// What a recording is.
#[derive(Clone, Debug)]
pub(crate) enum Role {
    /// One run, with the layout of one run.
    Single,
    /// One side of a comparison pair: entities under the side's root, the pair's ids, the
    /// comparison layout, and the smallest clearance of each kind.
    Side(Pair, Side),
}

impl Role {
    pub(crate) fn side(&self) -> Option<Side> {
        match self {
            Role::Single => None,
            Role::Side(_, side) => Some(*side),
        }
    }
}

/// Records one executed plan. Create it before the run, pass it to the simulator as an
/// observer, then [`close`](Recorder::close) it with the report. What is known before the
/// run is logged on a thread of its own meanwhile.
pub struct Recorder {
    out: Option<Out>,
    file: Option<RrdFile>,
    destination: Destination,
    steps: Steps,
    /// When per-step data was last sent.
    last_flush: Instant,
    /// The thread that logs what is known before the run.
    before_run: Option<JoinHandle<Result<(), Fault>>>,
}

impl Recorder {
    /// Opens the destination and starts logging everything known before the run (the
    /// blueprint, the map and the planned paths) on a thread of its own. A file is created
    /// under its temporary name; a viewer must be listening already.
    pub fn new(destination: Destination, scenario: &Scenario, plan: &Plan) -> Result<Recorder, Error> {
        Recorder::open(destination, scenario, plan, Role::Single)
    }

    /// Starts the recording of one side of `pair` into the file `path` (written under a
    /// temporary name until closed, as every recording is).
    pub fn side(pair: &Pair, side: Side, path: PathBuf, scenario: &Scenario, plan: &Plan) -> Result<Recorder, Error> {
        Recorder::open(Destination::File(path), scenario, plan, Role::Side(pair.clone(), side))
    }

    fn open(destination: Destination, scenario: &Scenario, plan: &Plan, role: Role) -> Result<Recorder, Error> {
        let what = destination.describe();
        let failed = |e: &dyn std::fmt::Display| Error::Log { what: what.clone(), reason: e.to_string() };
        let builder = match &role {
            Role::Single => RecordingStreamBuilder::new(APPLICATION_ID).recording_name(recording_name(scenario, plan)),
            // Both sides name the recording alike, so whichever comes last says the same.
            Role::Side(pair, _) => RecordingStreamBuilder::new(PAIR_APPLICATION_ID)
                .recording_id(pair.recording_id())
                .send_properties(true)
                .recording_name(pair.name()),
        };
        let (out, file) = match &destination {
            Destination::File(path) => {
                let file = RrdFile::create(path)?;
                let (_, store_info, properties, ..) = builder.into_args();
                let root = role.side().map(Side::root);
                let out = Out::file(file.writer(), store_info, properties.as_ref(), root).map_err(|e| failed(&e))?;
                (out, Some(file))
            }
            Destination::Viewer(_) if role.side().is_some() => {
                return Err(Error::Log { what, reason: "a comparison pair is written to files only".into() });
            }
            Destination::Viewer(addr) => {
                let url = viewer_url(addr);
                // The stream would retry, and block once its queue is full, for ever:
                // a viewer that is not there is an error before the run, not a hang after.
                reachable(&url)?;
                let rec = builder
                    .enabled(true)
                    .connect_grpc_opts(url.clone())
                    .map_err(|e| Error::Stream { url, reason: e.to_string() })?;
                rec.set_log_time_enabled(false);
                (Out::viewer(rec), None)
            }
        };
        // The map, the plans and the blueprint are logged and encoded on a thread of their
        // own while the run goes on.
        let side = role.side();
        let (map_out, scenario_copy, plan) = (out.clone(), scenario.clone(), plan.clone());
        let thread = std::thread::Builder::new()
            .name("coati-recorder".into())
            .spawn(move || log_before_run(&map_out, &scenario_copy, &plan, side));
        let thread = thread.map_err(|e| failed(&e))?;
        Ok(Recorder {
            out: Some(out),
            file,
            destination,
            steps: Steps::new(scenario),
            last_flush: Instant::now(),
            before_run: Some(thread),
        })
    }

    /// Where this recording goes.
    pub fn destination(&self) -> &Destination {
        &self.destination
    }

    fn out(&self) -> &Out {
        self.out.as_ref().expect("the destination lives until close")
    }

    /// What the run stops with when recording fails: the error, naming the recording.
    fn failed(&self, e: Fault) -> ObserverError {
        Box::new(Error::Log { what: self.destination.describe(), reason: e.to_string() })
    }

    /// Waits for what is logged before the run.
    fn join_before_run(&mut self) -> Result<(), Fault> {
        match self.before_run.take() {
            Some(thread) => thread.join().unwrap_or_else(|_| Err("the map could not be logged".into())),
            None => Ok(()),
        }
    }

    /// Sends what the steps since the last send brought.
    fn flush_steps(&mut self) -> Result<(), Fault> {
        self.last_flush = Instant::now();
        self.steps.send(self.out.as_ref().expect("the destination lives until close"))
    }

    /// Logs the report, then finishes the recording: a file gets its footer, is synced and
    /// renamed to its final name; a live stream is flushed to the viewer.
    pub fn close(self, report: &Report) -> Result<(), Error> {
        self.close_with(report, None)
    }

    /// [`close`](Recorder::close) for the current side of a pair, which also holds the
    /// comparison (`comparison`, markdown, shown in the pair's layout): what changed from
    /// the baseline, and whether the baseline's run was reproduced.
    pub fn close_compared(self, report: &Report, comparison: &str) -> Result<(), Error> {
        self.close_with(report, Some(comparison))
    }

    fn close_with(mut self, report: &Report, comparison: Option<&str>) -> Result<(), Error> {
        let what = self.destination.describe();
        let logged = self.join_before_run().and_then(|()| {
            let out = self.out();
            out.log_static(REPORT, &TextDocument::from_markdown(report_markdown(report)))?;
            match comparison {
                Some(text) => out.log_shared(COMPARISON, &TextDocument::from_markdown(text)),
                None => Ok(()),
            }
        });
        logged.map_err(|e| Error::Log { what: what.clone(), reason: e.to_string() })?;
        let out = self.out.take().expect("the destination lives until close");
        match (out.to, self.file.take()) {
            (To::File { .. }, Some(file)) => file.finish(),
            (To::Viewer(rec), _) => match rec.flush_with_timeout(VIEWER_FLUSH) {
                Ok(()) => Ok(()),
                Err(e) => {
                    // Dropping would wait for the lost viewer; the process is about to end.
                    std::mem::forget(rec);
                    Err(Error::Undelivered { what, reason: e.to_string() })
                }
            },
            (To::File { .. }, None) => unreachable!("a file destination has its file"),
        }
    }
}

impl Observer for Recorder {
    fn step(&mut self, record: &StepRecord) -> Result<(), ObserverError> {
        self.steps.push(record);
        let live = self.file.is_none() && self.last_flush.elapsed() >= VIEWER_FLUSH_INTERVAL;
        if self.steps.waiting() >= FILE_FLUSH_STEPS || live {
            self.flush_steps().map_err(|e| self.failed(e))?;
        }
        Ok(())
    }

    fn finish(&mut self, summary: &Summary) -> Result<(), ObserverError> {
        self.flush_steps().map_err(|e| self.failed(e))?;
        let out = self.out.as_ref().expect("the destination lives until close");
        self.steps.send_series(out, summary).map_err(|e| self.failed(e))
    }
}

impl Drop for Recorder {
    /// A recorder that was not closed (an error elsewhere, a panic) leaves no file: the
    /// thread that logs the map is waited for first, so nothing is written after the file is
    /// removed.
    fn drop(&mut self) {
        let _ = self.join_before_run();
        drop(self.out.take());
        drop(self.file.take());
    }
}
