//! `coati.sim`: a plan executed in physics and validated, as `coati sim` does
//! (`coati_pipeline::execute_trial`), and `coati.Report`, its `coati-report/1` report.

use crate::options::{self, Takes};
use crate::plan::PyPlan;
use crate::scenario::PyScenario;
use crate::trace::{Arrays, PyTrace};
use crate::{delays, errors, interrupt};
use coati_model::{Observer, Trial};
use coati_pipeline::{Inputs, execute_trial};
use coati_validate::Report;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// The validation report of one executed run (`coati-report/1`): what `coati sim --report`
/// writes. Its violations (contacts, margins, robots that never arrived) are data.
#[pyclass(name = "Report", module = "coati", frozen)]
pub struct PyReport {
    report: Report,
    /// Every step, with `sim(..., trace=True)`.
    #[pyo3(get)]
    trace: Option<Py<PyTrace>>,
}

#[pymethods]
impl PyReport {
    /// The report as JSON: byte for byte what `coati sim --report` writes for the same
    /// inputs (but `timing_ms`, the wall-clock times, which only a run on the same machine
    /// at the same moment could repeat).
    fn to_json(&self) -> String {
        self.report.to_json()
    }

    /// The report as a dict (the JSON of [`to_json`] read by Python's `json`).
    fn to_dict(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        Ok(py.import("json")?.call_method1("loads", (self.report.to_json(),))?.unbind())
    }

    /// The same report with `timing_ms` zeroed: what every run of the same inputs shares.
    fn without_timing(&self) -> PyReport {
        PyReport { report: self.report.without_timing(), trace: None }
    }

    /// No contact, every margin kept, every robot arrived.
    #[getter]
    fn clean(&self) -> bool {
        self.report.verdict.clean()
    }

    /// The simulator's digest of every step: equal digests, equal runs.
    #[getter]
    fn trace_digest(&self) -> &str {
        &self.report.trace_digest
    }

    /// Steps the run took.
    #[getter]
    fn steps_simulated(&self) -> u64 {
        self.report.steps_simulated
    }

    /// The step the last robot arrived at; `None` when one never did.
    #[getter]
    fn makespan(&self) -> Option<u64> {
        self.report.makespan
    }

    fn __repr__(&self) -> String {
        format!(
            "<coati.Report {} · {}: {}, {} steps>",
            self.report.scenario,
            self.report.planner,
            if self.report.verdict.clean() { "clean" } else { "VIOLATION" },
            self.report.steps_simulated
        )
    }
}

/// The recorder of `rrd`, when the package was built with recordings.
#[cfg(feature = "rrd")]
mod recording {
    use crate::errors;
    use coati_record::{Destination, Recorder};
    use pyo3::PyResult;
    use std::path::PathBuf;

    pub type Rec = Recorder;

    pub fn open(path: PathBuf, s: &coati_model::Scenario, p: &coati_model::Plan) -> PyResult<Rec> {
        Recorder::new(Destination::File(path), s, p).map_err(|e| errors::os(e.to_string()))
    }

    pub fn close(r: Rec, report: &coati_validate::Report) -> Result<(), String> {
        r.close(report).map_err(|e| e.to_string())
    }
}

#[cfg(not(feature = "rrd"))]
mod recording {
    use crate::errors;
    use pyo3::PyResult;
    use std::path::PathBuf;

    pub type Rec = crate::trace::Arrays;

    pub fn open(_: PathBuf, _: &coati_model::Scenario, _: &coati_model::Plan) -> PyResult<Rec> {
        Err(errors::input("rrd: this build of coati has no recordings; build it with the `rrd` feature"))
    }

    pub fn close(_: Rec, _: &coati_validate::Report) -> Result<(), String> {
        Ok(())
    }
}

/// Executes `plan` in physics on `scenario` and validates it, as `coati sim` does. `options`
/// are the simulator's (`substeps`, `max_steps`, `arrival_tolerance`, `policy`,
/// `place_margin`, `place_cell`) and the noise's (`delay="P:MIN-MAX"`, `actuation_noise`,
/// `obstacle_jitter`, `start_noise`) by their keys, with the command line's defaults; with a
/// noise model on (or `trial` given) the run is trial `trial` (default 0) of `coati robust`
/// with noise `seed`. `trace=True` keeps every step (`report.trace`); `rrd=PATH` writes the
/// Rerun recording there. Bad input raises `InputError`; Ctrl-C raises `KeyboardInterrupt`.
#[pyfunction]
#[pyo3(signature = (scenario, plan, trace = false, rrd = None, trial = None, seed = 1, **options))]
#[allow(clippy::too_many_arguments)]
pub fn sim(
    py: Python<'_>,
    scenario: &PyScenario,
    plan: &PyPlan,
    trace: bool,
    rrd: Option<PathBuf>,
    #[pyo3(from_py_with = options::whole::trial)] trial: Option<u64>,
    #[pyo3(from_py_with = options::whole::seed)] seed: u64,
    options: Option<&Bound<'_, PyDict>>,
) -> PyResult<PyReport> {
    let mut o = options::read("sim", Takes::Execution, options, &[])?;
    delays::read(py, &mut o.noise)?;
    let (s, p) = (&scenario.scenario, &plan.plan);
    let trial = (trial.is_some() || o.noise.any()).then(|| Trial { seed, index: trial.unwrap_or(0) });
    let inputs = Inputs { scenario: s, plan: p, plan_bytes: &plan.bytes, sim: &o.sim, noise: &o.noise };
    let mut recorder = rrd.map(|path| recording::open(path, s, p)).transpose()?;
    let run = interrupt::run(py, move |control| {
        let mut arrays = Arrays::default();
        let mut observers: Vec<&mut dyn Observer> = Vec::new();
        if trace {
            observers.push(&mut arrays);
        }
        if let Some(r) = recorder.as_mut() {
            observers.push(r);
        }
        let executed = execute_trial(inputs, trial, &mut observers, control);
        drop(observers);
        let closed = match (&executed, recorder) {
            (Ok(e), Some(r)) => recording::close(r, &e.report),
            _ => Ok(()),
        };
        (executed, closed, arrays)
    })?;
    let (executed, closed, arrays) = run;
    let report = executed.map_err(errors::sim)?.report;
    closed.map_err(errors::os)?;
    let trace = if trace {
        let ids = s.robots.iter().map(|r| r.id.clone()).collect();
        Some(Py::new(py, PyTrace::new(py, ids, arrays)?)?)
    } else {
        None
    };
    Ok(PyReport { report, trace })
}
