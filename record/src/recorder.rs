//! [`Recorder`]: one recording of one executed plan, from the moment the destination is
//! opened to the moment the file has its final name (or the viewer has the whole stream).
//! It is an [`Observer`] of the simulator; what it takes from each step is buffered by
//! [`Steps`] and sent as columns.

use crate::destination::{Destination, reachable, recording_name, viewer_url};
use crate::error::{Error, Fault};
use crate::map::log_before_run;
use crate::paths::REPORT;
use crate::report::report_markdown;
use crate::sink::RrdFile;
use crate::steps::Steps;
use crate::{APPLICATION_ID, FILE_FLUSH_STEPS, VIEWER_FLUSH_INTERVAL};
use coati_planner::{Plan, Scenario};
use coati_sim::{Observer, ObserverError, StepRecord, Summary};
use coati_validate::Report;
use rerun::{RecordingStream, RecordingStreamBuilder, TextDocument};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// How long closing waits for a viewer to take the rest of a live stream.
const VIEWER_FLUSH: Duration = Duration::from_secs(10);

/// Records one executed plan. Create it before the run, pass it to the simulator as an
/// observer, then [`close`](Recorder::close) it with the report. What is known before the
/// run is logged on a thread of its own meanwhile.
pub struct Recorder {
    rec: Option<RecordingStream>,
    file: Option<RrdFile>,
    destination: Destination,
    steps: Steps,
    /// When per-step data was last sent.
    last_flush: Instant,
    /// The first logging error; reported by `close`.
    error: Option<Fault>,
    /// The thread that logs what is known before the run.
    before_run: Option<JoinHandle<Result<(), Fault>>>,
}

impl Recorder {
    /// Opens the destination and starts logging everything known before the run (the
    /// blueprint, the map and the planned paths) on a thread of its own. A file is created
    /// under its temporary name; a viewer must be listening already.
    pub fn new(destination: Destination, scenario: &Scenario, plan: &Plan) -> Result<Recorder, Error> {
        let what = destination.describe();
        let failed = |e: &dyn std::fmt::Display| Error::Log { what: what.clone(), reason: e.to_string() };
        let builder = RecordingStreamBuilder::new(APPLICATION_ID).recording_name(recording_name(scenario, plan));
        let (rec, file) = match &destination {
            Destination::File(path) => {
                let file = RrdFile::create(path)?;
                let (_, store_info, properties, batcher, hooks, _) = builder.into_args();
                let sink = Box::new(file.sink());
                let rec = RecordingStream::new(store_info, properties, batcher, hooks, sink).map_err(|e| failed(&e))?;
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
                    .map_err(|e| Error::Stream { url, reason: e.to_string() })?;
                (rec, None)
            }
        };
        rec.set_log_time_enabled(false);
        // The map, the plans and the blueprint are logged on a thread of their own and
        // handed to the sink at once, so that they are built and encoded while the run goes on.
        let (stream, scenario_copy, plan) = (rec.clone(), scenario.clone(), plan.clone());
        let thread = std::thread::Builder::new().name("coati-recorder".into()).spawn(move || {
            let result = log_before_run(&stream, &scenario_copy, &plan);
            let _ = stream.flush_async();
            result
        });
        let thread = thread.map_err(|e| failed(&e))?;
        Ok(Recorder {
            rec: Some(rec),
            file,
            destination,
            steps: Steps::new(scenario),
            last_flush: Instant::now(),
            error: None,
            before_run: Some(thread),
        })
    }

    /// Where this recording goes.
    pub fn destination(&self) -> &Destination {
        &self.destination
    }

    fn rec(&self) -> &RecordingStream {
        self.rec.as_ref().expect("the stream lives until close")
    }

    /// What the run stops with when recording fails: the error, naming the recording.
    fn failed(&self, e: Fault) -> ObserverError {
        Box::new(Error::Log { what: self.destination.describe(), reason: e.to_string() })
    }

    fn keep(&mut self, result: Result<(), Fault>) {
        if let Err(e) = result
            && self.error.is_none()
        {
            self.error = Some(e);
        }
    }

    /// Waits for what is logged before the run; keeps its error.
    fn join_before_run(&mut self) {
        if let Some(thread) = self.before_run.take() {
            let result = thread.join().unwrap_or_else(|_| Err("the map could not be logged".into()));
            self.keep(result);
        }
    }

    /// Sends what the steps since the last send brought.
    fn flush_steps(&mut self) -> Result<(), Fault> {
        self.last_flush = Instant::now();
        let rec = self.rec.as_ref().expect("the stream lives until close");
        self.steps.send(rec)
    }

    /// Logs the report, then finishes the recording: a file is flushed, completed, synced
    /// and renamed to its final name; a live stream is flushed to the viewer.
    pub fn close(mut self, report: &Report) -> Result<(), Error> {
        let what = self.destination.describe();
        self.join_before_run();
        let doc = report_markdown(report);
        let result = self.rec().log_static(REPORT, &TextDocument::from_markdown(doc)).map_err(Fault::from);
        self.keep(result);
        if let Some(e) = self.error.take() {
            return Err(Error::Log { what, reason: e.to_string() });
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
                    Err(Error::Undelivered { what, reason: e.to_string() })
                }
            },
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
