//! coati's errors as Python exceptions, with coati's messages.
//!
//! Bad input (a file, an option value, a plan that does not fit its scenario) is
//! `coati.InputError`, a `ValueError`; a planner that finds no plan is `coati.PlanError`, a
//! `RuntimeError`; a file that cannot be read or written is an `OSError`. Options are named by
//! their keyword (`substeps`), where the command line names them as flags (`--substeps`).
//! Violations found in a run are never errors: they are data in the report.

use coati_model::{OptionError, OptionNames, Stop};
use coati_planner::PlanError as CoatiPlanError;
use coati_sim::SimError;
use pyo3::PyErr;
use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};

pyo3::create_exception!(
    coati,
    InputError,
    PyValueError,
    "Bad input: a file coati cannot read as what it should be, an option value it cannot take, or a plan that does not fit its scenario. The message names the file, the entry and what to change, as the command line's does."
);
pyo3::create_exception!(
    coati,
    PlanError,
    PyRuntimeError,
    "A planner found no plan (no path, a size limit, the time limit); the message says which option to change."
);

/// `InputError(message)`.
pub fn input(message: impl Into<String>) -> PyErr {
    InputError::new_err(message.into())
}

/// An option's error, naming the option by its keyword.
pub fn option(e: OptionError) -> PyErr {
    input(e.describe(OptionNames::Keys))
}

/// An `OSError` for a file that could not be read or written.
pub fn os(message: impl Into<String>) -> PyErr {
    PyOSError::new_err(message.into())
}

/// A planner's error; `None` for a cancellation (the caller raises `KeyboardInterrupt`).
pub fn plan(e: CoatiPlanError, doing: &str) -> PyErr {
    match e {
        CoatiPlanError::Stopped(Stop::TimeLimit) => {
            PlanError::new_err(format!("{doing}: the time limit was reached before a plan was found; raise time_limit"))
        }
        CoatiPlanError::Option(e) => option(e),
        other => PlanError::new_err(other.describe(OptionNames::Keys)),
    }
}

/// The simulator's error: the plan or an option does not fit (`InputError`), an observer
/// failed (a recording that cannot be written: `OSError`).
pub fn sim(e: SimError) -> PyErr {
    match e {
        SimError::Observer(e) => os(e.to_string()),
        SimError::Stopped { .. } => PyRuntimeError::new_err(e.to_string()),
        other => input(other.describe(OptionNames::Keys)),
    }
}
