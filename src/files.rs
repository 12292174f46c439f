//! Everything that touches the disk: reading inputs with errors that name the file, and
//! writing outputs atomically (a temporary name in the same directory, then a rename), so
//! an interrupted or failed write never leaves a partial file under the final name.

use anyhow::{Context, Result, anyhow};
use coati_planner::{Parsed, Plan, Scenario};
// The one definition of the temporary name, shared with the recordings' file sink.
use coati_record::temp_path;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Reads a whole text file, naming it in the error.
pub fn read_text(path: &Path) -> Result<String> {
    std::fs::read_to_string(path).with_context(|| format!("{}: cannot read", path.display()))
}

/// Reads and validates a scenario; warnings go to standard error.
pub fn load_scenario(path: &Path) -> Result<Scenario> {
    let text = read_text(path)?;
    let Parsed { scenario, warnings } =
        Scenario::parse(&text, &path.display().to_string()).map_err(|e| anyhow!("{e}"))?;
    for w in warnings {
        eprintln!("warning: {w}");
    }
    Ok(scenario)
}

/// Reads a plan and checks that it fits `scenario`.
pub fn load_plan(path: &Path, scenario: &Scenario) -> Result<Plan> {
    let source = path.display().to_string();
    let text = read_text(path)?;
    let plan = Plan::parse(&text, &source).map_err(|e| anyhow!("{e}"))?;
    plan.check(scenario, &source).map_err(|e| anyhow!("{e}"))?;
    Ok(plan)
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
