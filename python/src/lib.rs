//! `coati._coati`: the native module behind the Python package `coati`.
//!
//! Every function calls the library functions the `coati` binary calls (the model's readers,
//! `coati_pipeline::plan`, `execute_trial`, `robust::report`), so a report made here is the
//! report the command line writes for the same inputs. The modules are by concern:
//!
//! - [`errors`]: coati's errors as Python exceptions (`InputError` is a `ValueError`).
//! - [`files`]: reading files with errors that name them, writing atomically.
//! - [`options`]: keyword arguments read into the option structs, by their own serde names.
//! - [`interrupt`]: Rust runs on a worker thread without the GIL while the calling thread
//!   checks for Ctrl-C, so `KeyboardInterrupt` comes within a tenth of a second.
//! - [`scenario`], [`plan`], [`sim`] (with [`trace`]), [`robust`]: the API.

mod delays;
mod errors;
mod files;
mod interrupt;
mod options;
mod plan;
mod robust;
mod scenario;
mod sim;
mod trace;

use pyo3::prelude::*;

#[pymodule]
fn _coati(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("InputError", py.get_type::<errors::InputError>())?;
    m.add("PlanError", py.get_type::<errors::PlanError>())?;
    m.add_class::<scenario::PyScenario>()?;
    m.add_class::<plan::PyPlan>()?;
    m.add_class::<sim::PyReport>()?;
    m.add_class::<trace::PyTrace>()?;
    m.add_class::<robust::PyRobustReport>()?;
    m.add_function(wrap_pyfunction!(scenario::load_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::import_movingai, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::import_lorr, m)?)?;
    m.add_function(wrap_pyfunction!(plan::read_plan, m)?)?;
    m.add_function(wrap_pyfunction!(plan::plan, m)?)?;
    m.add_function(wrap_pyfunction!(sim::sim, m)?)?;
    m.add_function(wrap_pyfunction!(robust::robust, m)?)?;
    m.add_function(wrap_pyfunction!(options::defaults, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
