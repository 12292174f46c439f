//! `delay_from`: the delay model of a League of Robot Runners problem, read as `coati robust
//! --delay-from FILE` reads it (the model reads no files; the command line and the package
//! each read them).

use crate::{errors, files, scenario};
use coati_model::NoiseOptions;
use coati_model::lorr::{self, DelayConfig};
use pyo3::prelude::*;
use std::path::PathBuf;

/// Fills `noise.lorr_delay` from `noise.delay_from`, when it names a file: the problem's
/// `delayConfig` (a JSON file), or the `[lorr.delay]` of a scenario imported from one.
pub fn read(py: Python<'_>, noise: &mut NoiseOptions) -> PyResult<()> {
    let Some(file) = noise.delay_from.clone() else { return Ok(()) };
    noise.lorr_delay = Some(delay_of(py, &file)?);
    Ok(())
}

fn delay_of(py: Python<'_>, file: &str) -> PyResult<DelayConfig> {
    let path = PathBuf::from(file);
    let text = files::read_text(&path)?;
    let delay = if lorr::is_problem_text(&text) {
        lorr::problem_delay(&text, file, "delay_from")
    } else {
        lorr::scenario_delay(scenario::load_scenario(py, path)?.scenario, file, "delay_from")
    };
    delay.map_err(errors::input)
}
