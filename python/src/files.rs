//! The package's files: reading with errors that name the file (the messages of the
//! binary's `files.rs`), writing atomically (a temporary name beside the final one, synced,
//! then renamed, so no partial file ever has a final name), and a map's path relative to
//! the directory of the scenario that names it.

use crate::errors;
use pyo3::PyResult;
use std::io::Write;
use std::path::{Path, PathBuf};

/// A whole text file; a file that cannot be read is bad input, named as the command line
/// names it (`PATH: cannot read: ...`).
pub fn read_text(path: &Path) -> PyResult<String> {
    std::fs::read_to_string(path).map_err(|e| errors::input(format!("{}: cannot read: {e}", path.display())))
}

/// Writes `bytes` to `path` through `.NAME.tmpPID` beside it, flushed and synced, then
/// renamed; on failure the temporary file is removed and nothing has the final name.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> PyResult<()> {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let tmp = path.with_file_name(format!(".{name}.tmp{}", std::process::id()));
    let result = (|| -> std::io::Result<()> {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    result.map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        errors::os(format!("{}: cannot write: {e}", path.display()))
    })
}

/// An existing file or directory as an absolute path.
pub fn absolute(p: &Path) -> PyResult<PathBuf> {
    let p = if p.as_os_str().is_empty() { Path::new(".") } else { p };
    std::fs::canonicalize(p).map_err(|e| errors::os(format!("{}: {e}", p.display())))
}

/// `target` (absolute) relative to the directory `base`, with `/` between components: how
/// a scenario written in `base` names its map.
pub fn relative_path(target: &Path, base: &Path) -> PyResult<String> {
    let base = absolute(base).map_err(|e| errors::os(format!("the output directory {e}; create it first")))?;
    let (t, b): (Vec<_>, Vec<_>) = (target.components().collect(), base.components().collect());
    let common = t.iter().zip(&b).take_while(|(x, y)| x == y).count();
    let mut parts: Vec<String> = vec!["..".to_string(); b.len() - common];
    parts.extend(t[common..].iter().map(|c| c.as_os_str().to_string_lossy().into_owned()));
    Ok(parts.join("/"))
}
