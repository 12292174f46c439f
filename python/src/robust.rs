//! `coati.robust`: one plan executed many times under delays and noise
//! (`coati_pipeline::robust::report`, the batch of `coati robust`), and
//! `coati.RobustReport`, its `coati-robust/1` report.

use crate::options::{self, Takes};
use crate::plan::PyPlan;
use crate::scenario::PyScenario;
use crate::{delays, errors, interrupt};
use coati_pipeline::Inputs;
use coati_pipeline::robust::{self as batch, Batch};
use coati_validate::robust::RobustReport;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The report of a batch of noisy trials (`coati-robust/1`): what `coati robust --report`
/// writes for the same inputs, byte for byte.
#[pyclass(name = "RobustReport", module = "coati", frozen)]
pub struct PyRobustReport {
    report: RobustReport,
}

#[pymethods]
impl PyRobustReport {
    /// The report as JSON, as `coati robust --report` writes it.
    fn to_json(&self) -> String {
        self.report.to_json()
    }

    /// The report as a dict (the JSON of `to_json` read by Python's `json`).
    fn to_dict(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        Ok(py.import("json")?.call_method1("loads", (self.report.to_json(),))?.unbind())
    }

    /// The share of trials with a contact of any kind.
    #[getter]
    fn contact_share(&self) -> f64 {
        self.report.contact.share
    }

    /// Whether that share is at most `max_risk`.
    #[getter]
    fn passed(&self) -> bool {
        self.report.passed
    }

    fn __repr__(&self) -> String {
        let h = &self.report.header;
        format!(
            "<coati.RobustReport {} · {}: contact in {:.2}% of {} trials>",
            h.scenario,
            h.planner,
            self.report.contact.share * 100.0,
            h.trials
        )
    }
}

/// Executes `plan` `trials` times on `scenario`, each trial with its own noise drawn from
/// (`seed`, trial index), as `coati robust` does, and reports how likely a contact is.
/// `policy` (`"time"` or `"adg"`), `delay` (`"P:MIN-MAX"`) and the other `options` (the
/// simulator's and the noise's, by their keys) have the command line's defaults; the batch
/// fails when the share of trials with a contact exceeds `max_risk`. Trials run on every
/// core; Ctrl-C raises `KeyboardInterrupt`.
#[pyfunction]
#[pyo3(signature = (scenario, plan, trials = 1000, seed = 1, policy = "time", delay = None, max_risk = 0.0, **options))]
#[allow(clippy::too_many_arguments)]
pub fn robust(
    py: Python<'_>,
    scenario: &PyScenario,
    plan: &PyPlan,
    #[pyo3(from_py_with = options::whole::trials)] trials: u64,
    #[pyo3(from_py_with = options::whole::seed)] seed: u64,
    policy: &str,
    delay: Option<&str>,
    max_risk: f64,
    options: Option<&Bound<'_, PyDict>>,
) -> PyResult<PyRobustReport> {
    if trials == 0 {
        return Err(errors::input("trials: must be at least 1, got 0"));
    }
    if !(max_risk.is_finite() && (0.0..=1.0).contains(&max_risk)) {
        return Err(errors::input(format!("max_risk: must be a share of trials between 0 and 1, got {max_risk}")));
    }
    let extra = [
        ("policy", Some(toml::Value::String(policy.to_string()))),
        ("delay", delay.map(|d| toml::Value::String(d.to_string()))),
    ];
    let mut o = options::read("robust", Takes::Execution, options, &extra)?;
    delays::read(py, &mut o.noise)?;
    let inputs = Inputs {
        scenario: &scenario.scenario,
        plan: &plan.plan,
        plan_bytes: &plan.bytes,
        sim: &o.sim,
        noise: &o.noise,
    };
    let asked = Batch { seed, trials, max_risk };
    let report = interrupt::run(py, |control| batch::report(inputs, asked, control))?.map_err(errors::sim)?;
    Ok(PyRobustReport { report })
}
