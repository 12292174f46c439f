//! `coati.Plan`: a plan read from a file of any format `coati sim` reads (`read_plan`), or
//! made by one of coati's planners (`plan`), with the bytes its report's digest is of.

use crate::options::{self, Takes};
use crate::scenario::PyScenario;
use crate::{errors, files, interrupt};
use coati_model::{Plan, PlanFormat, PlannerKind};
use coati_planner::PlanRequest;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// A plan: one path per robot, optionally timed (`coati-plan/1`).
#[pyclass(name = "Plan", module = "coati", frozen)]
pub struct PyPlan {
    pub plan: Plan,
    /// The file's bytes as read, or the plan's JSON as written: a report's `plan_digest`.
    pub bytes: Vec<u8>,
}

#[pymethods]
impl PyPlan {
    /// The planner that made the plan (`None` for a plan of another tool without one).
    #[getter]
    fn planner(&self) -> Option<String> {
        self.plan.planner.clone()
    }

    /// The planner's seed, when it has one.
    #[getter]
    fn seed(&self) -> Option<u64> {
        self.plan.seed
    }

    /// The total planned length, map units.
    #[getter]
    fn total_length(&self) -> f64 {
        self.plan.total_length()
    }

    /// The plan as `coati-plan/1` JSON (a plan read from a solver's file: that file's text).
    fn to_json(&self) -> String {
        String::from_utf8_lossy(&self.bytes).into_owned()
    }

    /// Writes the plan's bytes to `path` (whole or not at all), as `coati plan -o` does.
    fn write(&self, path: PathBuf) -> PyResult<()> {
        files::write_atomic(&path, &self.bytes)
    }

    fn __repr__(&self) -> String {
        format!(
            "<coati.Plan {} ({} robots, seed {})>",
            self.plan.planner.as_deref().unwrap_or("external"),
            self.plan.robots.len(),
            self.plan.seed.map(|s| s.to_string()).unwrap_or_else(|| "-".into())
        )
    }
}

/// A plan format by name (`coati`, `lacam`, `eecbs`).
fn format(name: &str) -> PyResult<PlanFormat> {
    PlanFormat::ALL.into_iter().find(|f| f.name() == name).ok_or_else(|| {
        let names: Vec<&str> = PlanFormat::ALL.iter().map(|f| f.name()).collect();
        errors::input(format!(
            "format: is {name:?}; give one of {} (or None to tell it from the content)",
            names.join(", ")
        ))
    })
}

/// Reads the plan file `path` for `scenario`: `coati-plan/1` (JSON, from any planner), a
/// LaCAM result file or an EECBS paths file, told apart by their content unless `format`
/// names it. A solver's plan becomes a timed plan through cell centres, `step_time` steps of
/// the simulation per solver time step. Bad input raises `InputError` with the command
/// line's message.
#[pyfunction]
#[pyo3(signature = (path, scenario, format = None, step_time = 1.0))]
pub fn read_plan(path: PathBuf, scenario: &PyScenario, format: Option<&str>, step_time: f64) -> PyResult<PyPlan> {
    let format = format.map(self::format).transpose()?;
    if !(step_time.is_finite() && step_time > 0.0) {
        return Err(errors::input(format!(
            "step_time: is {step_time}; give the steps (coati's unit of time) of one solver time step, above 0"
        )));
    }
    let text = files::read_text(&path)?;
    let plan = coati_model::read_plan(&text, &path.display().to_string(), &scenario.scenario, format, step_time)
        .map_err(|e| errors::input(e.to_string()))?;
    Ok(PyPlan { plan, bytes: text.into_bytes() })
}

/// Plans `scenario` with `planner` (`coa`, `astar`, `thetastar`, `prioritized`, `pibt`, `lacam`)
/// and `seed`, as `coati plan` does; `options` are the planners' options by their keys
/// (`iterations=500`, `objective="sound"`, `time_limit=10`), with the command line's defaults
/// (`coati.defaults("plan")`). A planner that finds no plan raises `PlanError`; Ctrl-C raises
/// `KeyboardInterrupt`.
#[pyfunction]
#[pyo3(signature = (scenario, planner = "prioritized", seed = 1, **options))]
pub fn plan(
    py: Python<'_>,
    scenario: &PyScenario,
    planner: &str,
    #[pyo3(from_py_with = options::whole::seed)] seed: u64,
    options: Option<&Bound<'_, PyDict>>,
) -> PyResult<PyPlan> {
    let kind = PlannerKind::from_name(planner)
        .ok_or_else(|| errors::input(format!("planner: is {planner:?}; give one of {}", PlannerKind::names())))?;
    let options = options::read("plan", Takes::Plan, options, &[])?.plan;
    let request = PlanRequest { planner: kind, seed, options };
    let s = &scenario.scenario;
    let planned = interrupt::run(py, |control| coati_pipeline::plan(s, &request, control))?;
    let doing = format!("planning {} with {}", s.name, kind);
    let planned = planned.map_err(|e| errors::plan(e, &doing))?;
    Ok(PyPlan { plan: planned.plan, bytes: planned.json.into_bytes() })
}
