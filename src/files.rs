//! Everything that touches the disk: reading inputs with errors that name the file, and
//! writing outputs atomically (a temporary name in the same directory, then a rename), so
//! an interrupted or failed write never leaves a partial file under the final name.

use anyhow::{Context, Result, anyhow};
use coati_model::{Parsed, Plan, PlanFormat, Scenario};
// The one definition of the temporary name, shared with the recordings' file sink.
use coati_record::temp_path;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Reads a whole text file, naming it in the error.
pub fn read_text(path: &Path) -> Result<String> {
    std::fs::read_to_string(path).with_context(|| format!("{}: cannot read", path.display()))
}

/// Reads and validates a scenario, and the map of a grid scenario (its path relative to the
/// scenario file's directory); warnings go to standard error.
pub fn load_scenario(path: &Path) -> Result<Scenario> {
    let text = read_text(path)?;
    let dir = path.parent().unwrap_or(Path::new(""));
    let maps = |name: &str| -> Result<(String, String), String> {
        let map = dir.join(name);
        let text = std::fs::read_to_string(&map).map_err(|e| e.to_string())?;
        Ok((map.display().to_string(), text))
    };
    let Parsed { scenario, warnings } =
        Scenario::parse_with(&text, &path.display().to_string(), &maps).map_err(|e| anyhow!("{e}"))?;
    for w in warnings {
        eprintln!("warning: {w}");
    }
    Ok(scenario)
}

/// `noise` with the delay model its `--delay-from FILE` names read in
/// ([`load_delay_from`]), as the simulator takes it.
pub fn with_delay_from(noise: &coati_model::NoiseOptions) -> Result<coati_model::NoiseOptions> {
    let mut noise = noise.clone();
    if let Some(file) = &noise.delay_from {
        noise.lorr_delay = Some(load_delay_from(Path::new(file))?);
    }
    Ok(noise)
}

/// The delay model of `--delay-from FILE` (or a suite's `delay_from`): a League of Robot
/// Runners problem's `delayConfig` (a JSON file), or the `[lorr.delay]` a scenario imported
/// from one keeps (any other file, read as a scenario with its map).
pub fn load_delay_from(path: &Path) -> Result<coati_model::lorr::DelayConfig> {
    use coati_model::lorr;
    let text = read_text(path)?;
    let source = path.display().to_string();
    let delay = if lorr::is_problem_text(&text) {
        lorr::problem_delay(&text, &source, "--delay-from")
    } else {
        lorr::scenario_delay(load_scenario(path)?, &source, "--delay-from")
    };
    delay.map_err(|e| anyhow!("{e}"))
}

/// Reads a plan in `format` (detected from the content when `None`) and checks that it fits
/// `scenario` ([`coati_model::read_plan`]). Returns the plan and the file's bytes (whose
/// digest the report carries).
pub fn load_plan(
    path: &Path,
    scenario: &Scenario,
    format: Option<PlanFormat>,
    step_time: f64,
) -> Result<(Plan, Vec<u8>)> {
    let text = read_text(path)?;
    let plan = coati_model::read_plan(&text, &path.display().to_string(), scenario, format, step_time)
        .map_err(|e| anyhow!("{e}"))?;
    Ok((plan, text.into_bytes()))
}

/// The plan of the command line's plan options ([`coati_model::read_plan_with`]), as
/// [`load_plan`]; what a LoRR output contradicts is said once on standard error.
pub fn load_plan_file(input: &crate::cli::PlanFile, scenario: &Scenario) -> Result<(Plan, Vec<u8>)> {
    let text = read_text(&input.plan)?;
    let source = input.plan.display().to_string();
    let plan =
        coati_model::read_plan_with(&text, &source, scenario, input.plan_format, input.step_time, input.lorr_paths)
            .map_err(|e| anyhow!("{e}"))?;
    if let Some(kit) = coati_model::lorr::KitVerdict::of(&plan) {
        for note in &kit.notes {
            eprintln!("note: {source}: {note}");
        }
    }
    Ok((plan, text.into_bytes()))
}

/// Writes `bytes` to `path` atomically: a temporary file beside it, flushed and synced,
/// then renamed over the final name. On any failure the temporary file is removed.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    stage(path, bytes)?.commit()
}

/// A file written under its temporary name, waiting to be renamed to its final one.
/// Dropping it without [`Staged::commit`] removes it.
pub struct Staged {
    tmp: PathBuf,
    path: PathBuf,
    done: bool,
}

/// Writes `bytes` under the temporary name of `path` (flushed and synced), to be committed
/// later: writing several files first and renaming them all at the end keeps a set of
/// files (the baselines) whole when something fails or an interrupt arrives in between.
pub fn stage(path: &Path, bytes: &[u8]) -> Result<Staged> {
    let tmp = temp_path(path);
    let staged = Staged { tmp: tmp.clone(), path: path.to_path_buf(), done: false };
    let result = (|| -> std::io::Result<()> {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()
    })();
    result.map_err(|e| anyhow!("{}: cannot write: {e}", path.display()))?;
    Ok(staged)
}

impl Staged {
    /// Renames the file to its final name.
    pub fn commit(mut self) -> Result<()> {
        std::fs::rename(&self.tmp, &self.path).map_err(|e| anyhow!("{}: cannot write: {e}", self.path.display()))?;
        self.done = true;
        Ok(())
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        if !self.done {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// Creates an output directory, naming it in the error.
pub fn ensure_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("{}: cannot create the output directory", dir.display()))
}
