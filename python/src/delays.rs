//! `delay_from`: the delay model of a League of Robot Runners problem, read as `coati robust
//! --delay-from FILE` reads it (the model reads no files; the command line and the package
//! each read them).

use crate::{errors, files, scenario};
use coati_model::NoiseOptions;
use coati_model::lorr::{DelayConfig, LorrProblem};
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
    if text.trim_start().starts_with('{') {
        let problem = LorrProblem::parse(&text, file).map_err(|e| errors::input(e.to_string()))?;
        return problem.delay.ok_or_else(|| {
            errors::input(format!(
                "{file}: delayConfig: missing; delay_from takes a LoRR problem with a delayConfig (or a scenario imported from one)"
            ))
        });
    }
    let s = scenario::load_scenario(py, path)?;
    s.scenario.lorr.and_then(|l| l.delay).ok_or_else(|| {
        errors::input(format!(
            "{file}: lorr.delay: missing; delay_from takes a scenario imported from a LoRR problem with a delayConfig (coati import lorr keeps it as [lorr.delay]), or the problem file itself"
        ))
    })
}
